// The periodic preparation route (MODEL.md §5) with its default protocol reaches void ratio
// 0.20 ± 0.01 on 10×10 samples (mean over 5 tessellation seeds; the grain turns use the
// protocol's default seed).
#include "dem/sample_preparation.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dem;

TEST(PeriodicPreparation, VoidRatioOfTenByTenSamples)
{
  std::vector<double> e;
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    {
      VoronoiParameters vp;
      vp.seed = seed;
      const PeriodicPreparationParameters prep;
      const PreparedSample                s =
          prepare_periodic_sample(generate_voronoi_tessellation(vp), SimulationParameters(), prep);
      ASSERT_TRUE(s.converged);
      e.push_back(s.void_ratio);
      std::printf("seed %llu: e = %.4f, coordination %.3f, %ld steps\n",
                  static_cast<unsigned long long>(seed),
                  s.void_ratio,
                  s.coordination,
                  s.steps);
    }
  double mean = 0, var = 0;
  for (double x : e)
    mean += x / e.size();
  for (double x : e)
    var += (x - mean) * (x - mean) / (e.size() - 1);
  const double stderr_mean = std::sqrt(var / e.size());
  std::printf("void ratio %.4f ± %.4f (standard error)\n", mean, stderr_mean);
  EXPECT_NEAR(mean, 0.20, 0.01);
}

TEST(PeriodicPreparation, TessellationThreeWithTurnSeedThree)
{
  // Once reported as stalling in the compression (unbalanced-force ratio creeping at 3e-3);
  // relaxes within its budget since the shared shrink-and-turn step.
  VoronoiParameters vp;
  vp.seed = 3;
  PeriodicPreparationParameters prep;
  prep.seed = 3;
  const PreparedSample s =
      prepare_periodic_sample(generate_voronoi_tessellation(vp), SimulationParameters(), prep);
  ASSERT_TRUE(s.converged);
  EXPECT_NEAR(s.void_ratio, 0.18, 0.02);
  EXPECT_LT(s.steps, prep.relaxation.max_steps);
  std::printf("%s\n", s.protocol.c_str());
}
