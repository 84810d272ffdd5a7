// TARGETS.md V1: edge-count statistics of 5 periodic Voronoi tessellations of 60×60
// cells at a = ℓ against the frequencies of MODEL.md §1.

#include "dem/voronoi_packing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

TEST(VoronoiStatistics, EdgeCountFrequenciesAtUnitDisorder)
{
  // MODEL.md §1, in percent.
  const std::map<int, double> target{
      {3, 0.19}, {4, 5.44}, {5, 26.9}, {6, 37.9}, {7, 22.0}, {8, 6.52}, {9, 0.97}, {10, 0.09}};

  std::vector<dem::VoronoiStatistics> samples;
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    {
      dem::VoronoiParameters p;
      p.cells_x     = 60;
      p.cells_y     = 60;
      p.disorder    = 1.0;
      p.seed        = seed;
      const auto t  = dem::generate_voronoi_tessellation(p);
      const auto st = dem::voronoi_statistics(t);
      EXPECT_EQ(st.n_polygons, 3600u) << "seed " << seed;
      EXPECT_EQ(st.sum_edges, 6 * 3600) << "seed " << seed << ": Σ edges = 6N";
      EXPECT_NEAR(st.sum_areas / (t.width * t.height), 1.0, 1e-12)
          << "seed " << seed << ": Σ areas = W·H";
      samples.push_back(st);
    }
  const auto pooled = dem::pool_statistics(samples);
  EXPECT_EQ(pooled.n_polygons, 5u * 3600u);
  EXPECT_DOUBLE_EQ(pooled.mean_edges, 6.0);
  EXPECT_NEAR(pooled.area_mean, 1.0, 1e-12);

  std::printf("edges  measured %%  MODEL.md %%  difference  tolerance\n");
  double in_4_to_8 = 0;
  for (int k = 3; k <= 10; ++k)
    {
      const double measured =
          pooled.edge_frequency.count(k) ? 100 * pooled.edge_frequency.at(k) : 0.0;
      const double tolerance = (k >= 4 && k <= 8) ? 1.0 : 0.3;
      std::printf("%5d  %10.3f  %10.3f  %+10.3f  %9.1f\n",
                  k,
                  measured,
                  target.at(k),
                  measured - target.at(k),
                  tolerance);
      EXPECT_NEAR(measured, target.at(k), tolerance) << k << "-gons, percentage points";
      if (k >= 4 && k <= 8)
        in_4_to_8 += measured;
    }
  double beyond = 0;
  for (const auto &[k, f] : pooled.edge_frequency)
    if (k < 3 || k > 10)
      beyond += 100 * f;
  std::printf("4-8 edges: %.2f %% (MODEL.md: 98.7 %%); outside 3-10: %.3f %%\n", in_4_to_8, beyond);
  std::printf("area mean %.6f l^2, variance %.6f l^4\n", pooled.area_mean, pooled.area_variance);
  EXPECT_LT(beyond, 0.1) << "polygons with fewer than 3 or more than 10 edges, percent";
}
