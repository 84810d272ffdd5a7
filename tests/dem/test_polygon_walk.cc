// The walk clip (dem::intersect_convex_walk) against the full Sutherland–Hodgman clip
// (intersect_convex_full): analytic overlaps, random pairs, rounding-size shifted copies (a
// shared edge, the walk's fallback) and every candidate pair of a packing over 300 steps.
// Area, centroid and contact line agree within 1e-12 relative to the pair's size
// (area: to the smaller grain's area); the overlap decision agrees except for overlaps of
// rounding size.
#include "dem/assembly.h"
#include "dem/packing.h"
#include "dem/polygon.h"
#include "dem/polygon_intersection.h"
#include "dem/voronoi_packing.h"
#include "dem_test_shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace
{
using dem::ConvexOverlap;
using dem::Vec2;

/// Largest differences seen over a corpus, each relative to the pair's scale.
struct Agreement
{
  long   pairs = 0, overlaps = 0, decided_apart = 0;
  double area = 0, centroid = 0, contact_line = 0;
};

double extent(const Vec2 *p, int n)
{
  double lx = p[0].x(), hx = lx, ly = p[0].y(), hy = ly;
  for (int i = 1; i < n; ++i)
    {
      lx = std::min(lx, p[i].x());
      hx = std::max(hx, p[i].x());
      ly = std::min(ly, p[i].y());
      hy = std::max(hy, p[i].y());
    }
  return std::max(hx - lx, hy - ly);
}

void compare(const Vec2 *a, int na, const Vec2 *b, int nb, Agreement &g)
{
  ConvexOverlap walk, full;
  const bool    hw = dem::intersect_convex_walk(a, na, b, nb, walk);
  const bool    hf = dem::intersect_convex_full(a, na, b, nb, full);
  ++g.pairs;
  const double area_scale = std::min(dem::signed_area(a, na), dem::signed_area(b, nb));
  const double length     = std::max(extent(a, na), extent(b, nb));
  // Coordinates far from the origin carry rounding of their own magnitude, which either
  // clip's arithmetic amplifies: positions and the contact line are compared relative to
  // `position` (the pair's size plus its distance from the origin), the area relative to
  // the smaller grain's area times position / length.
  const double position = length + std::abs(a[0].x()) + std::abs(a[0].y());
  if (hw != hf)
    {
      // Only an overlap of rounding size may be seen by one clip and not the other.
      const double seen = hw ? walk.area : full.area;
      EXPECT_LE(seen, 1e-12 * area_scale * (1 + position * position / (length * length)))
          << "the walk and the full clip disagree on an overlap of area " << seen;
      ++g.decided_apart;
      return;
    }
  if (!hf)
    return;
  ++g.overlaps;
  g.area     = std::max(g.area, std::abs(walk.area - full.area) / (area_scale * position / length));
  g.centroid = std::max(g.centroid, (walk.centroid - full.centroid).norm() / position);
  g.contact_line =
      std::max(g.contact_line, (walk.contact_line - full.contact_line).norm() / position);
}

void expect_agreement(const Agreement &g, bool contact_line = true)
{
  EXPECT_LE(g.area, 1e-12);
  EXPECT_LE(g.centroid, 1e-12);
  if (contact_line)
    {
      EXPECT_LE(g.contact_line, 1e-12);
    }
  std::printf("%ld pairs, %ld overlapping, %ld decided apart (rounding-size overlaps); largest "
              "differences: area %.3g, centroid %.3g, contact line %.3g\n",
              g.pairs,
              g.overlaps,
              g.decided_apart,
              g.area,
              g.centroid,
              g.contact_line);
}

ConvexOverlap walk(const std::vector<Vec2> &a, const std::vector<Vec2> &b)
{
  ConvexOverlap ov;
  dem::intersect_convex_walk(a.data(), int(a.size()), b.data(), int(b.size()), ov);
  return ov;
}
} // namespace

TEST(PolygonWalk, AnalyticOverlaps)
{
  const std::vector<Vec2> square = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  // A corner cap: the unit square [1, 3]² overlaps [0, 2]² in [1, 2]², two crossings,
  // chord from (2, 1) to (1, 2) walking A = square counter-clockwise inside B.
  const std::vector<Vec2> shifted = {{1, 1}, {3, 1}, {3, 3}, {1, 3}};
  ConvexOverlap           ov      = walk(square, shifted);
  EXPECT_DOUBLE_EQ(ov.area, 1.0);
  EXPECT_DOUBLE_EQ(ov.centroid.x(), 1.5);
  EXPECT_DOUBLE_EQ(ov.centroid.y(), 1.5);
  EXPECT_EQ(ov.n_crossings, 2);
  EXPECT_DOUBLE_EQ(ov.contact_line.x(), -1.0);
  EXPECT_DOUBLE_EQ(ov.contact_line.y(), 1.0);

  // A cross of two strips: four crossings, C = C1C2 + C3C4 cancels by symmetry; area 1.
  const std::vector<Vec2> wide = {{-2, -0.5}, {2, -0.5}, {2, 0.5}, {-2, 0.5}};
  const std::vector<Vec2> tall = {{-0.5, -2}, {0.5, -2}, {0.5, 2}, {-0.5, 2}};
  ov                           = walk(wide, tall);
  EXPECT_DOUBLE_EQ(ov.area, 1.0);
  EXPECT_EQ(ov.n_crossings, 4);
  EXPECT_NEAR(ov.contact_line.norm(), 0.0, 1e-15);
  EXPECT_NEAR(ov.centroid.norm(), 0.0, 1e-15);

  // Nested: B inside A and A inside B give the inner polygon, no crossings.
  const std::vector<Vec2> inner = {{0.5, 0.5}, {1.5, 0.5}, {1, 1.5}};
  for (const ConvexOverlap &o : {walk(square, inner), walk(inner, square)})
    {
      EXPECT_DOUBLE_EQ(o.area, 0.5);
      EXPECT_EQ(o.n_crossings, 0);
      EXPECT_DOUBLE_EQ(o.centroid.x(), 1.0);
      EXPECT_NEAR(o.centroid.y(), 2.5 / 3, 1e-15);
    }

  // Apart, and touching at a vertex (no interior overlap).
  const std::vector<Vec2> far      = {{3, 0}, {4, 0}, {4, 1}};
  const std::vector<Vec2> touching = {{2, 2}, {3, 2}, {3, 3}};
  ConvexOverlap           o;
  EXPECT_FALSE(dem::intersect_convex_walk(square.data(), 4, far.data(), 3, o));
  EXPECT_FALSE(dem::intersect_convex_walk(square.data(), 4, touching.data(), 3, o));
  EXPECT_EQ(o.area, 0.0);

  // One edge of A cut twice (a triangle's tip through a thin slab of B): entry and exit on
  // the same edge, area of the trapezoid between y = 0.25 and y = 0.75 of the triangle
  // (0,0), (2,0), (1,1): widths 1.5 and 0.5, height 0.5.
  const std::vector<Vec2> triangle = {{0, 0}, {2, 0}, {1, 1}};
  const std::vector<Vec2> slab     = {{-1, 0.25}, {3, 0.25}, {3, 0.75}, {-1, 0.75}};
  ov                               = walk(triangle, slab);
  EXPECT_NEAR(ov.area, 0.5, 1e-15);
  EXPECT_EQ(ov.n_crossings, 4);
}

TEST(PolygonWalk, AgreesWithTheFullClipOnRandomPairs)
{
  std::mt19937_64                        rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Agreement                              g, shared;
  for (int k = 0; k < 40000; ++k)
    {
      // Far from the origin as well as near it, and at grain and unit scales.
      std::vector<Vec2> a, b;
      double            scale;
      if (!dem_test::random_pair(rng, u, k, a, b, scale))
        continue;
      compare(a.data(), int(a.size()), b.data(), int(b.size()), g);
      if (k % 5 == 0)
        {
          // Shared edges and vertices: B is A moved by rounding-size amounts.
          std::vector<Vec2> c = a;
          for (Vec2 &v : c)
            v += Vec2(1e-15 * u(rng), 1e-15 * u(rng)) * scale;
          if (dem::is_convex_ccw(c.data(), int(c.size())))
            compare(a.data(), int(a.size()), c.data(), int(c.size()), shared);
        }
    }
  EXPECT_GT(g.overlaps, g.pairs / 4) << "the corpus must hold many overlapping pairs";
  expect_agreement(g);
  // Two copies of one polygon a rounding apart cross each other anywhere along their
  // shared edges, so their contact line is arbitrary for both clips (grains never
  // coincide: the contact frame of a |C| near 0 falls back to the centre offset); their
  // area and centroid are compared.
  expect_agreement(shared, false);
}

TEST(PolygonWalk, AgreesWithTheFullClipOnAMovingPacking)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 10;
  dem::BoxOptions bo;
  bo.axial_stress = bo.lateral_stress = 0;
  dem::Assembly a =
      dem::make_box_packing(dem::box_voronoi_tessellation(vp), dem::SimulationParameters(), bo);
  Agreement  g;
  const long steps = 700;
  for (long s = 0; s < steps; ++s)
    {
      for (int w = 0; w < a.n_walls(); ++w)
        a.wall(w).target_stress = 160e3 * std::min(1.0, double(s + 1) / 200);
      ASSERT_TRUE(a.step().ok());
      if (s >= 400)
        for (const dem::CandidatePair &p : a.state().neighbor_candidates)
          compare(a.predicted_vertices(p.i),
                  a.n_vertices(p.i),
                  a.predicted_vertices(p.j),
                  a.n_vertices(p.j),
                  g);
    }
  EXPECT_GT(g.overlaps, 300L * 100) << "the packing must be in contact";
  expect_agreement(g);
}

// The assembly's clip: the walk follows the Sutherland–Hodgman trajectory of a compressed
// packing to rounding for a few hundred steps (the last bits differ, so the trajectories
// part slowly), gives the same bits for 1 and 2 threads of the contact loop, and a bad name
// is refused by name.
TEST(PolygonWalk, AssemblyWithTheWalkClip)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 8;
  dem::BoxOptions bo;
  bo.axial_stress = bo.lateral_stress = 0;
  const dem::Assembly start =
      dem::make_box_packing(dem::box_voronoi_tessellation(vp), dem::SimulationParameters(), bo);
  auto run = [&](const std::string &clip, int threads) {
    dem::Assembly             a = start;
    dem::SimulationParameters p = a.parameters();
    p.clip                      = clip;
    a.set_parameters(p);
    a.set_threads(threads);
    for (long s = 0; s < 300; ++s)
      {
        for (int w = 0; w < a.n_walls(); ++w)
          a.wall(w).target_stress = 160e3 * std::min(1.0, double(s + 1) / 150);
        EXPECT_TRUE(a.step().ok());
      }
    return a;
  };
  const dem::Assembly sh = run("sutherland-hodgman", 1), walk = run("walk", 1),
                      walk2 = run("walk", 2);
  ASSERT_GT(walk.contacts().size(), 100u);
  double largest = 0, scale = 0;
  for (int i = 0; i < walk.n_grains(); ++i)
    {
      largest = std::max(largest, (walk.position(i) - sh.position(i)).norm());
      scale   = std::max(scale, walk.grain(i).radius);
      EXPECT_EQ(walk.position(i).x(), walk2.position(i).x());
      EXPECT_EQ(walk.position(i).y(), walk2.position(i).y());
    }
  EXPECT_LT(largest, 1e-9 * scale) << "the walk's trajectory left the clip's";
  std::printf("largest position difference after 300 steps: %.3g of a grain radius\n",
              largest / scale);

  dem::SimulationParameters bad;
  bad.clip = "o'rourke";
  try
    {
      bad.validate();
      FAIL() << "clip = o'rourke accepted";
    }
  catch (const dem::ParameterError &e)
    {
      EXPECT_NE(std::string(e.what()).find("o'rourke"), std::string::npos) << e.what();
    }
}
