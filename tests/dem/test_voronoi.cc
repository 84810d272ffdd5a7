#include "dem/polygon.h"
#include "dem/polygon_intersection.h"
#include "dem/voronoi_packing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

using dem::Vec2;

namespace
{
dem::VoronoiParameters parameters(int nx, int ny, double disorder, std::uint64_t seed)
{
  dem::VoronoiParameters p;
  p.cells_x  = nx;
  p.cells_y  = ny;
  p.disorder = disorder;
  p.seed     = seed;
  return p;
}

/// Distance from x to the nearest periodic image of every seed, and how many seeds are
/// within `tie` of that minimum.
std::pair<double, int> nearest_seeds(const dem::VoronoiTessellation &t, const Vec2 &x, double tie)
{
  std::vector<double> d;
  for (const Vec2 &s : t.seeds)
    for (int ky = -2; ky <= 2; ++ky)
      for (int kx = -2; kx <= 2; ++kx)
        d.push_back((s + Vec2(kx * t.width, ky * t.height) - x).norm());
  const double m = *std::min_element(d.begin(), d.end());
  int          n = 0;
  for (const double v : d)
    n += v < m + tie;
  return {m, n};
}

void expect_identities(const dem::VoronoiTessellation &t, const std::string &what)
{
  const auto st = dem::voronoi_statistics(t);
  const auto n  = static_cast<long long>(t.cells.size());
  EXPECT_EQ(st.n_polygons, t.seeds.size()) << what;
  EXPECT_EQ(t.n_merged_vertices, 0u) << what;
  EXPECT_EQ(st.sum_edges, 6 * n) << what << ": Σ edges = 6N for a simple periodic tessellation";
  EXPECT_EQ(st.sum_edges, st.expected_sum_edges()) << what << ": Euler's formula on the torus";
  EXPECT_NEAR(st.sum_areas / (t.width * t.height), 1.0, 1e-12) << what << ": Σ areas = W·H";
  EXPECT_NEAR(st.area_mean, t.width * t.height / (n * t.cell_size * t.cell_size), 1e-12) << what;
  for (std::size_t c = 0; c < t.cells.size(); ++c)
    {
      const auto &cell = t.cells[c];
      ASSERT_TRUE(dem::is_convex_ccw(cell.data(), static_cast<int>(cell.size())))
          << what << ": cell " << c;
      ASSERT_LE(cell.size(), static_cast<std::size_t>(dem::max_polygon_vertices)) << what;
      bool inside = true;
      for (std::size_t k = 0; k < cell.size(); ++k)
        inside &= dem::cross(cell[(k + 1) % cell.size()] - cell[k], t.seeds[c] - cell[k]) > 0;
      EXPECT_TRUE(inside) << what << ": cell " << c << " is unwrapped around its seed";
    }
}
} // namespace

TEST(Voronoi, IdentitiesForSeedsDisordersAndDomains)
{
  for (const auto &[nx, ny] : {std::pair{10, 10}, {13, 7}, {4, 19}, {1, 5}, {2, 1}, {3, 3}})
    for (const double a : {0.05, 0.5, 1.0, 2.0, 5.0})
      for (const std::uint64_t seed : {1u, 2u, 77u})
        {
          const auto t = dem::generate_voronoi_tessellation(parameters(nx, ny, a, seed));
          ASSERT_EQ(t.cells.size(), static_cast<std::size_t>(nx * ny));
          EXPECT_DOUBLE_EQ(t.width, nx * 0.01);
          EXPECT_DOUBLE_EQ(t.height, ny * 0.01);
          expect_identities(t,
                            std::to_string(nx) + "x" + std::to_string(ny) +
                                " a=" + std::to_string(a) + " seed=" + std::to_string(seed));
        }
}

TEST(Voronoi, VerticesAreEquidistantFromThreeNearestSeeds)
{
  // Brute-force definition of the Voronoi diagram: every vertex of cell c is at the same
  // distance from seed c as from two other seeds, and no seed image is closer.
  for (const double a : {1.0, 3.0})
    {
      const auto   t   = dem::generate_voronoi_tessellation(parameters(7, 5, a, 11));
      const double tol = 1e-12 * t.cell_size;
      for (std::size_t c = 0; c < t.cells.size(); ++c)
        for (const Vec2 &v : t.cells[c])
          {
            const auto [d, n_tied] = nearest_seeds(t, v, tol);
            EXPECT_NEAR((v - t.seeds[c]).norm(), d, tol) << "a=" << a << " cell " << c;
            EXPECT_GE(n_tied, 3) << "a=" << a << " cell " << c;
          }
    }
}

TEST(Voronoi, ClusteredSeedsWidenTheBand)
{
  // Seeds crowded into a random sub-rectangle leave empty circles much larger than the
  // first band width (three mean spacings): the band must grow until every circumcircle
  // of a central triangle fits inside it. Without the circumcircle check about 6 % of
  // these configurations give wrong cells (e.g. trials 20, 27, 41, 58, 81).
  for (int trial = 0; trial < 100; ++trial)
    {
      std::mt19937_64   g(trial);
      const auto        uniform = [&g] { return static_cast<double>(g() >> 11) * 0x1.0p-53; };
      const int         n       = 3 + trial % 60;
      const double      W = 0.5 + uniform(), H = 0.5 + uniform();
      const double      cx = uniform() * W, cy = uniform() * H;
      const double      sx = 0.02 + 0.3 * uniform() * W, sy = 0.02 + 0.3 * uniform() * H;
      std::vector<Vec2> seeds;
      for (int i = 0; i < n; ++i)
        seeds.emplace_back(cx + sx * uniform(), cy + sy * uniform());
      const auto   t   = dem::periodic_voronoi(W, H, seeds, 0.1);
      const double tol = 1e-12;
      const auto   st  = dem::voronoi_statistics(t);
      EXPECT_EQ(st.sum_edges, st.expected_sum_edges()) << "trial " << trial;
      EXPECT_NEAR(st.sum_areas / (W * H), 1.0, 1e-12) << "trial " << trial;
      for (std::size_t c = 0; c < t.cells.size(); ++c)
        for (const Vec2 &v : t.cells[c])
          {
            const auto [d, n_tied] = nearest_seeds(t, v, tol);
            ASSERT_NEAR((v - t.seeds[c]).norm(), d, tol) << "trial " << trial << " cell " << c;
            ASSERT_GE(n_tied, 3) << "trial " << trial << " cell " << c;
          }
    }
}

TEST(Voronoi, SquareLatticeGivesSquares)
{
  for (const double a : {0.0, 1e-12})
    for (const auto &[nx, ny] : {std::pair{6, 6}, {5, 3}, {1, 1}})
      {
        const auto   t  = dem::generate_voronoi_tessellation(parameters(nx, ny, a, 5));
        const auto   st = dem::voronoi_statistics(t);
        const auto   n  = static_cast<std::size_t>(nx * ny);
        const double l  = t.cell_size;
        ASSERT_EQ(t.cells.size(), n);
        EXPECT_EQ(st.edge_count.size(), 1u);
        EXPECT_EQ(st.edge_count.count(4), 1u) << "a=" << a << ": all cells are squares";
        EXPECT_EQ(st.sum_edges, static_cast<long long>(4 * n));
        EXPECT_EQ(t.n_vertices, n) << "one vertex per lattice corner";
        EXPECT_EQ(st.sum_edges, st.expected_sum_edges());
        EXPECT_NEAR(st.sum_areas / (t.width * t.height), 1.0, 1e-12);
        for (std::size_t c = 0; c < n; ++c)
          {
            ASSERT_EQ(t.cells[c].size(), 4u);
            EXPECT_NEAR(dem::signed_area(t.cells[c]), l * l, 1e-12 * l * l) << "cell " << c;
            const Vec2 centre((c % nx + 0.5) * l, (c / nx + 0.5) * l);
            for (const Vec2 &v : t.cells[c])
              {
                EXPECT_NEAR(std::abs(v.x() - centre.x()), 0.5 * l, 1e-9 * l);
                EXPECT_NEAR(std::abs(v.y() - centre.y()), 0.5 * l, 1e-9 * l);
              }
          }
      }
}

TEST(Voronoi, OneCellDomainIsASquareForAnyDisorder)
{
  // The images of a single seed form a square lattice: always the degenerate case.
  for (const double a : {0.0, 0.3, 1.0, 4.0})
    {
      const auto t = dem::generate_voronoi_tessellation(parameters(1, 1, a, 8));
      ASSERT_EQ(t.cells.size(), 1u);
      ASSERT_EQ(t.cells[0].size(), 4u) << "a=" << a;
      EXPECT_EQ(t.n_vertices, 1u);
      EXPECT_NEAR(dem::signed_area(t.cells[0]), t.width * t.height, 1e-12 * t.width * t.height);
    }
}

TEST(Voronoi, SmallDisorderGivesCleanPolygons)
{
  // a ≪ ℓ but above the merge tolerance: short edges of length ≈ a survive and the
  // cells stay strictly convex; the identities still hold.
  for (const double a : {1e-7, 1e-4, 1e-2})
    {
      const auto t = dem::generate_voronoi_tessellation(parameters(8, 6, a, 3));
      expect_identities(t, "a=" + std::to_string(a));
    }
  // Below the tolerance the near-duplicate vertices merge: squares again.
  const auto t  = dem::generate_voronoi_tessellation(parameters(8, 6, 1e-11, 3));
  const auto st = dem::voronoi_statistics(t);
  EXPECT_EQ(st.edge_count.size(), 1u);
  EXPECT_EQ(st.edge_count.count(4), 1u);
  EXPECT_GT(t.n_merged_vertices, 0u);
}

TEST(Voronoi, SeedsFollowTheDocumentedFormula)
{
  auto       p = parameters(3, 2, 1.0, 42);
  const auto s = dem::voronoi_seeds(p);
  // Pinned values: std::mt19937_64 and the (x >> 11)·2⁻⁵³ conversion are exact on every
  // platform, so these must never change.
  EXPECT_EQ(s[0].x(), 0x1.eee6132ca104dp-8);
  EXPECT_EQ(s[0].y(), 0x1.a2cbad60924a4p-8);
  EXPECT_EQ(s[5].x(), 0x1.49b57378fd45fp-6);
  EXPECT_EQ(s[5].y(), 0x1.f349b05dec3e5p-7);

  std::mt19937_64 g(42);
  const double    l = p.cell_size;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i)
      {
        const double u = static_cast<double>(g() >> 11) * 0x1.0p-53;
        const double v = static_cast<double>(g() >> 11) * 0x1.0p-53;
        const Vec2   expected((i + 0.5) * l + (u - 0.5) * l, (j + 0.5) * l + (v - 0.5) * l);
        EXPECT_EQ(s[j * 3 + i], expected) << "seed " << j * 3 + i;
      }
}

TEST(Voronoi, Deterministic)
{
  const auto a = dem::generate_voronoi_tessellation(parameters(12, 9, 1.0, 9));
  const auto b = dem::generate_voronoi_tessellation(parameters(12, 9, 1.0, 9));
  const auto c = dem::generate_voronoi_tessellation(parameters(12, 9, 1.0, 10));
  ASSERT_EQ(a.cells.size(), b.cells.size());
  for (std::size_t i = 0; i < a.cells.size(); ++i)
    {
      ASSERT_EQ(a.cells[i].size(), b.cells[i].size()) << "cell " << i;
      EXPECT_EQ(std::memcmp(a.cells[i].data(), b.cells[i].data(), a.cells[i].size() * sizeof(Vec2)),
                0)
          << "same seed, cell " << i << " not bit-identical";
    }
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.cells.size(); ++i)
    differing +=
        a.cells[i].size() != c.cells[i].size() ||
        std::memcmp(a.cells[i].data(), c.cells[i].data(), a.cells[i].size() * sizeof(Vec2));
  EXPECT_EQ(differing, a.cells.size()) << "a different seed changes every cell";
}

TEST(Voronoi, WrappedSeedsGiveTheSameCells)
{
  // The tessellation is a function of the seeds on the torus.
  const auto        t       = dem::generate_voronoi_tessellation(parameters(5, 4, 1.0, 4));
  std::vector<Vec2> shifted = t.seeds;
  for (std::size_t i = 0; i < shifted.size(); ++i)
    shifted[i] +=
        Vec2((static_cast<int>(i % 3) - 1) * t.width, (static_cast<int>(i % 2)) * t.height);
  const auto u = dem::periodic_voronoi(t.width, t.height, shifted, t.cell_size);
  for (std::size_t c = 0; c < t.cells.size(); ++c)
    {
      ASSERT_EQ(u.cells[c].size(), t.cells[c].size());
      for (std::size_t k = 0; k < t.cells[c].size(); ++k)
        EXPECT_NEAR((u.cells[c][k] - t.cells[c][k]).norm(), 0.0, 1e-14) << "cell " << c;
    }
}

TEST(Voronoi, PooledStatisticsEqualStatisticsOfAllCells)
{
  const auto               t1  = dem::generate_voronoi_tessellation(parameters(6, 6, 1.0, 1));
  const auto               t2  = dem::generate_voronoi_tessellation(parameters(9, 4, 2.0, 2));
  dem::VoronoiTessellation all = t1;
  all.cells.insert(all.cells.end(), t2.cells.begin(), t2.cells.end());
  all.seeds.insert(all.seeds.end(), t2.seeds.begin(), t2.seeds.end());
  const auto direct = dem::voronoi_statistics(all);
  const auto pooled =
      dem::pool_statistics({dem::voronoi_statistics(t1), dem::voronoi_statistics(t2)});
  EXPECT_EQ(pooled.n_polygons, direct.n_polygons);
  EXPECT_EQ(pooled.sum_edges, direct.sum_edges);
  EXPECT_EQ(pooled.edge_count, direct.edge_count);
  EXPECT_NEAR(pooled.area_mean, direct.area_mean, 1e-14);
  EXPECT_NEAR(pooled.area_variance, direct.area_variance, 1e-14);
  EXPECT_NEAR(pooled.sum_areas, direct.sum_areas, 1e-16);
  EXPECT_DOUBLE_EQ(pooled.domain_area, t1.width * t1.height + t2.width * t2.height);
  double sum_f = 0;
  for (const auto &e : pooled.edge_frequency)
    sum_f += e.second;
  EXPECT_NEAR(sum_f, 1.0, 1e-14);
}

TEST(Voronoi, BadParametersThrowNamingTheParameter)
{
  const auto expect_rejected = [](dem::VoronoiParameters p, const std::string &name) {
    try
      {
        p.validate();
        ADD_FAILURE() << name << " accepted";
      }
    catch (const dem::ParameterError &e)
      {
        EXPECT_NE(std::string(e.what()).find("'" + name + "'"), std::string::npos) << e.what();
      }
    EXPECT_THROW(dem::generate_voronoi_tessellation(p), dem::ParameterError) << name;
  };
  dem::VoronoiParameters p;
  EXPECT_NO_THROW(p.validate());
  p.cells_x = 0;
  expect_rejected(p, "cells_x");
  p         = {};
  p.cells_y = -3;
  expect_rejected(p, "cells_y");
  p           = {};
  p.cell_size = 0;
  expect_rejected(p, "cell_size");
  p.cell_size = std::nan("");
  expect_rejected(p, "cell_size");
  p          = {};
  p.disorder = -0.1;
  expect_rejected(p, "disorder");
  p.disorder = std::numeric_limits<double>::infinity();
  expect_rejected(p, "disorder");
  p                 = {};
  p.merge_tolerance = 0.1;
  expect_rejected(p, "merge_tolerance");
}

TEST(Voronoi, CoincidentSeedsAreRejected)
{
  const std::vector<Vec2> seeds{{0.2, 0.3}, {0.7, 0.1}, {1.2, 0.3}, {0.4, 0.8}};
  EXPECT_THROW(dem::periodic_voronoi(1.0, 1.0, seeds, 0.5), std::runtime_error);
}
