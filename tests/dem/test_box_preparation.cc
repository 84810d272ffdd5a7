// The thesis's box preparation (MODEL.md §5): shrunk grains consolidated by centripetal
// gravity in four servo walls, then cyclic wall loads compact the sample.
#include "dem/sample_preparation.h"

#include <gtest/gtest.h>

using namespace dem;

TEST(BoxPreparation, CyclicWallLoadsCompactTheSample)
{
  VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 8;
  BoxPreparationParameters prep;
  prep.cycle_time        = 0.01; // short cycles for the test (the thesis's t0 is 0.25 s)
  prep.max_cycles        = 6;
  prep.target_void_ratio = 0;
  const PreparedBoxSample s =
      prepare_dense_box_sample(box_voronoi_tessellation(vp), SimulationParameters(), prep);
  ASSERT_TRUE(s.step.ok()) << s.step.message;
  ASSERT_EQ(s.void_ratio_per_cycle.size(), 6u);
  for (double e : s.void_ratio_per_cycle)
    std::printf("e = %.4f\n", e);
  // Consolidation leaves a loose sample (the thesis's loosest stable packing has e ≈ 0.28);
  // every load cycle compacts it further.
  EXPECT_LT(s.void_ratio_per_cycle.front(), 0.3);
  for (std::size_t n = 1; n < s.void_ratio_per_cycle.size(); ++n)
    EXPECT_LT(s.void_ratio_per_cycle[n], s.void_ratio_per_cycle[n - 1]) << "cycle " << n;
  EXPECT_GT(s.void_ratio_per_cycle.front() - s.void_ratio_per_cycle.back(), 1e-3);
  EXPECT_GT(s.void_ratio, 0.0);
  EXPECT_FALSE(s.reached_target);
  std::printf("%s\n", s.protocol.c_str());
}

TEST(BoxPreparation, CyclesInBatchesContinueExactly)
{
  VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 6;
  BoxPreparationParameters prep;
  prep.cycle_time                   = 0.005;
  prep.max_cycles                   = 4;
  prep.target_void_ratio            = 0;
  const VoronoiTessellation tess    = box_voronoi_tessellation(vp);
  const PreparedBoxSample   once    = prepare_dense_box_sample(tess, SimulationParameters(), prep);
  PreparedBoxSample         batches = consolidate_box_sample(tess, SimulationParameters(), prep);
  EXPECT_EQ(cycle_box_loads(batches, prep, 1), 1);
  EXPECT_EQ(cycle_box_loads(batches, prep, 3), 3);
  ASSERT_EQ(batches.void_ratio_per_cycle.size(), 4u);
  for (int n = 0; n < 4; ++n)
    EXPECT_EQ(batches.void_ratio_per_cycle[n], once.void_ratio_per_cycle[n]) << "cycle " << n;
  EXPECT_EQ(batches.void_ratio, once.void_ratio);
  EXPECT_EQ(batches.protocol, once.protocol);
}

TEST(BoxPreparation, BadParametersAreRejected)
{
  BoxPreparationParameters prep;
  prep.load_amplitude = 0.5 * prep.pressure;
  EXPECT_THROW(prep.validate(), ParameterError);
  EXPECT_THROW(CentripetalGravity(Vec2::Zero(), -1.0), ParameterError);
}
