// The DEM step's hot path: the fast clip against the full clip (random pairs and the pairs
// of a packing moved over many steps), bit-identical results for 1, 2 and 3 threads of
// the contact loop, and no heap allocation inside Assembly::step() once the buffers have
// grown.
#include "dem/assembly.h"
#include "dem/packing.h"
#include "dem/polygon.h"
#include "dem/polygon_intersection.h"
#include "dem/voronoi_packing.h"
#include "dem_test_shapes.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <vector>

namespace
{
std::atomic<long> n_allocations{0};
} // namespace

// Counting global allocator: every operator new of the process is counted.
void *operator new(std::size_t size)
{
  ++n_allocations;
  if (void *p = std::malloc(size == 0 ? 1 : size))
    return p;
  throw std::bad_alloc();
}
void *operator new[](std::size_t size)
{
  return operator new(size);
}
void operator delete(void *p) noexcept
{
  std::free(p);
}
void operator delete[](void *p) noexcept
{
  std::free(p);
}
void operator delete(void *p, std::size_t) noexcept
{
  std::free(p);
}
void operator delete[](void *p, std::size_t) noexcept
{
  std::free(p);
}

namespace
{
using dem::Assembly;
using dem::ConvexOverlap;
using dem::Vec2;

bool same_bits(double a, double b)
{
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// bit for bit; an empty vector's data() may be null, which memcmp must not be given (UBSan)
bool same_bits(const std::vector<double> &x, const std::vector<double> &y)
{
  return x.size() == y.size() &&
         (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0);
}

/// Every output of the fast clip equals the full clip's, bit for bit (which implies the
/// 1e-12 relative agreement of area, centroid and contact line asked of a faster clip).
void expect_same_overlap(const Vec2 *a, int na, const Vec2 *b, int nb, long &n_hits)
{
  ConvexOverlap fast, full;
  const bool    hf = dem::intersect_convex(a, na, b, nb, fast);
  const bool    hr = dem::intersect_convex_full(a, na, b, nb, full);
  ASSERT_EQ(hf, hr) << "fast and full clip disagree on overlap";
  n_hits += hr;
  ASSERT_EQ(fast.n_vertices, full.n_vertices);
  ASSERT_EQ(fast.n_crossings, full.n_crossings);
  EXPECT_TRUE(same_bits(fast.area, full.area)) << fast.area << " vs " << full.area;
  for (int c = 0; c < 2; ++c)
    {
      EXPECT_TRUE(same_bits(fast.centroid[c], full.centroid[c])) << "centroid";
      EXPECT_TRUE(same_bits(fast.contact_line[c], full.contact_line[c])) << "contact line";
    }
  for (int k = 0; k < full.n_vertices; ++k)
    {
      EXPECT_EQ(fast.owner[k], full.owner[k]) << "owner of overlap edge " << k;
      EXPECT_TRUE(same_bits(fast.vertices[k].x(), full.vertices[k].x()) &&
                  same_bits(fast.vertices[k].y(), full.vertices[k].y()))
          << "overlap vertex " << k;
    }
  for (int k = 0; k < full.n_crossings; ++k)
    EXPECT_TRUE(same_bits(fast.crossings[k].x(), full.crossings[k].x()) &&
                same_bits(fast.crossings[k].y(), full.crossings[k].y()))
        << "crossing " << k;

  // The separating-edge cache of the contact loop: an edge it accepts (found, or any
  // stale code) proves that the clip finds no overlap.
  const int code = dem::separating_edge(a, na, b, nb);
  if (code != dem::no_separating_edge)
    {
      EXPECT_FALSE(hr) << "separating edge " << code << " found for overlapping polygons";
      EXPECT_TRUE(dem::separated_by(a, na, b, nb, code));
    }
  for (int c = 0; c < na; ++c)
    {
      if (dem::separated_by(a, na, b, nb, c))
        {
          EXPECT_FALSE(hr) << "edge " << c << " of A accepted as separating an overlap";
        }
    }
  for (int c = 0; c < nb; ++c)
    {
      if (dem::separated_by(a, na, b, nb, dem::separating_edge_b + c))
        {
          EXPECT_FALSE(hr) << "edge " << c << " of B accepted as separating an overlap";
        }
    }
  EXPECT_FALSE(dem::separated_by(a, na, b, nb, dem::no_separating_edge));
  EXPECT_FALSE(dem::separated_by(a, na, b, nb, dem::separating_edge_b + nb));
}

TEST(HotPath, FastClipEqualsFullClipOnRandomPairs)
{
  std::mt19937_64                        rng(2024);
  std::uniform_real_distribution<double> u(-1, 1);
  long                                   n_hits = 0, n_pairs = 0;
  for (int k = 0; k < 20000; ++k)
    {
      // Far from the origin as well as near it, and at grain and unit scales.
      std::vector<Vec2> a, b;
      double            scale;
      if (!dem_test::random_pair(rng, u, k, a, b, scale))
        continue;
      ++n_pairs;
      expect_same_overlap(a.data(), int(a.size()), b.data(), int(b.size()), n_hits);
      if (k % 5 == 0)
        {
          // Shared edge and shared vertex: B is A moved by rounding-size amounts.
          std::vector<Vec2> c = a;
          for (Vec2 &v : c)
            v += Vec2(1e-15 * u(rng), 1e-15 * u(rng)) * scale;
          if (dem::is_convex_ccw(c.data(), int(c.size())))
            expect_same_overlap(a.data(), int(a.size()), c.data(), int(c.size()), n_hits);
        }
    }
  EXPECT_GT(n_hits, n_pairs / 4) << "the corpus must hold many overlapping pairs";
}

TEST(HotPath, SeparatingEdgeOfDisjointPolygons)
{
  // A unit square and a triangle right of it: the square's edge 1 (x = 1) and the
  // triangle's edge 2 separate them (B's edges are searched first); the triangle touching
  // the square (gap 0) is not separated within the margin.
  const Vec2 a[4]   = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const Vec2 far[3] = {{1.5, 0}, {2.5, 0}, {2, 1}};
  EXPECT_EQ(dem::separating_edge(a, 4, far, 3), dem::separating_edge_b + 2);
  EXPECT_TRUE(dem::separated_by(a, 4, far, 3, 1));
  EXPECT_FALSE(dem::separated_by(a, 4, far, 3, 0)) << "edge 0 of the square does not separate";
  EXPECT_EQ(dem::separating_edge(far, 3, a, 4), dem::separating_edge_b + 1);
  const Vec2 touching[3] = {{1, 0}, {2, 0}, {1, 1}};
  EXPECT_EQ(dem::separating_edge(a, 4, touching, 3), dem::no_separating_edge);
  const Vec2 close[3] = {{1 + 1e-9, 0}, {2, 0}, {1 + 1e-9, 1}};
  EXPECT_EQ(dem::separating_edge(a, 4, close, 3), dem::separating_edge_b + 2)
      << "a gap far above rounding separates";
  EXPECT_TRUE(dem::separated_by(a, 4, close, 3, 1));
}

/// 10×10 perfect packing in four force-controlled walls, compressed to p0.
Assembly compressed_box(int n, double p0, long steps)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = n;
  dem::BoxOptions bo;
  bo.axial_stress = bo.lateral_stress = 0;
  Assembly a =
      dem::make_box_packing(dem::box_voronoi_tessellation(vp), dem::SimulationParameters(), bo);
  for (long s = 0; s < steps; ++s)
    {
      for (int w = 0; w < a.n_walls(); ++w)
        a.wall(w).target_stress = p0 * std::min(1.0, double(s + 1) / (steps / 2));
      const dem::StepResult r = a.step();
      EXPECT_TRUE(r.ok()) << r.message;
    }
  return a;
}

TEST(HotPath, FastClipEqualsFullClipOnAMovingPacking)
{
  Assembly a      = compressed_box(10, 160e3, 400);
  long     n_hits = 0;
  for (int s = 0; s < 300; ++s)
    {
      ASSERT_TRUE(a.step().ok());
      for (const dem::CandidatePair &p : a.state().neighbor_candidates)
        expect_same_overlap(a.predicted_vertices(p.i),
                            a.n_vertices(p.i),
                            a.predicted_vertices(p.j),
                            a.n_vertices(p.j),
                            n_hits);
    }
  EXPECT_GT(n_hits, 300L * 100) << "the packing must be in contact";
}

void expect_same_state(const Assembly &a, const Assembly &b)
{
  for (int k = 0; k < dem::max_derivatives; ++k)
    {
      const auto &x = a.grain_motion().d[k], &y = b.grain_motion().d[k];
      ASSERT_EQ(x.size(), y.size());
      EXPECT_TRUE(same_bits(x, y)) << "grain derivative " << k;
      EXPECT_TRUE(same_bits(a.wall_motion().d[k], b.wall_motion().d[k])) << "wall derivative " << k;
    }
  EXPECT_TRUE(same_bits(a.grain_forces(), b.grain_forces()));
  EXPECT_TRUE(same_bits(a.accumulated_slip(), b.accumulated_slip()));
  ASSERT_EQ(a.contacts().size(), b.contacts().size());
  for (std::size_t c = 0; c < a.contacts().size(); ++c)
    {
      const dem::Contact &p = a.contacts()[c], &q = b.contacts()[c];
      EXPECT_TRUE(p.key == q.key);
      EXPECT_TRUE(same_bits(p.history.tangential_displacement, q.history.tangential_displacement));
      EXPECT_TRUE(same_bits(p.force.x(), q.force.x()) && same_bits(p.force.y(), q.force.y()));
    }
}

TEST(HotPath, ThreadsGiveBitIdenticalStatesBox)
{
  const Assembly base    = compressed_box(12, 160e3, 200);
  Assembly       runs[3] = {base, base, base};
  for (int t = 0; t < 3; ++t)
    {
      runs[t].set_threads(t + 1);
      for (int s = 0; s < 300; ++s)
        {
          // Shear the sample through the walls so that contacts open, close and slide.
          runs[t].wall(0).target_stress = 160e3 * (1 + 0.5 * std::sin(0.02 * s));
          ASSERT_TRUE(runs[t].step().ok());
        }
    }
  EXPECT_GT(base.contacts().size(), 200u);
  expect_same_state(runs[0], runs[1]);
  expect_same_state(runs[0], runs[2]);
}

TEST(HotPath, ThreadsGiveBitIdenticalStatesPeriodic)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 12;
  Assembly base           = dem::make_periodic_packing(dem::generate_voronoi_tessellation(vp),
                                             dem::SimulationParameters());
  // Shear the cell so that contacts across the boundary see moving images.
  dem::Mat2 l;
  l << 0, 2.0, 0, 0;
  base.set_cell_velocity_gradient(l);
  for (int i = 0; i < base.n_grains(); ++i)
    base.set_grain_velocity(
        i, Vec2(0.01 * std::sin(i), 0.01 * std::cos(3 * i)), 0.5 * std::sin(7 * i));
  Assembly runs[3] = {base, base, base};
  for (int t = 0; t < 3; ++t)
    {
      runs[t].set_threads(t + 1);
      for (int s = 0; s < 300; ++s)
        {
          runs[t].set_cell(runs[t].cell() + 2.5e-6 * l * runs[t].cell());
          ASSERT_TRUE(runs[t].step().ok());
        }
    }
  EXPECT_GT(runs[0].contacts().size(), 200u);
  expect_same_state(runs[0], runs[1]);
  expect_same_state(runs[0], runs[2]);
}

TEST(HotPath, ThreadCountIsValidated)
{
  Assembly a;
  EXPECT_THROW(a.set_threads(0), dem::ParameterError);
  a.set_threads(3);
  EXPECT_EQ(a.threads(), 3);
  const Assembly b = a;
  EXPECT_EQ(b.threads(), 3);
}

TEST(HotPath, StepDoesNotAllocate)
{
  Assembly a = compressed_box(10, 160e3, 400);
  // Grow the buffers, then count over steps that include neighbour-list rebuilds.
  a.run(200);
  {
    const long       probe = n_allocations.load();
    std::vector<int> v(10);
    ASSERT_EQ(n_allocations.load(), probe + 1) << "the counting allocator must be active";
  }
  const long before = n_allocations.load();
  for (int s = 0; s < 200; ++s)
    {
      if (s % 50 == 0)
        a.invalidate_neighbors(); // forces a rebuild of the Verlet list in this step
      const dem::StepResult r = a.step();
      ASSERT_TRUE(r.ok()) << r.message;
    }
  EXPECT_EQ(n_allocations.load() - before, 0) << "heap allocations inside Assembly::step()";
  EXPECT_GT(a.contacts().size(), 100u);
}
} // namespace
