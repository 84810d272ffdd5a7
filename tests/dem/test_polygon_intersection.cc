// Convex–convex intersection and contact geometry of MODEL.md §2 against hand values:
// overlap areas, centroids and boundary crossings of squares and triangles, nested and
// disjoint cases, the contact line of a two-crossing lens, and the four-crossing case of
// a thin bar poking through a square, where the contact line C = C1C2 + C3C4 and the
// contact force of an Assembly must stay continuous.
#include "dem/assembly.h"
#include "dem/contact_law.h"
#include "dem/polygon.h"
#include "dem/polygon_intersection.h"
#include "dem_test_shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using dem::ConvexOverlap;
using dem::Vec2;
using namespace dem_test;

namespace
{
ConvexOverlap overlap(const std::vector<Vec2> &a, const std::vector<Vec2> &b, bool *hit = nullptr)
{
  ConvexOverlap o;
  const bool    h = dem::intersect_convex(
      a.data(), static_cast<int>(a.size()), b.data(), static_cast<int>(b.size()), o);
  if (hit)
    *hit = h;
  return o;
}

/// Distance from x to the boundary of the polygon p.
double boundary_distance(const std::vector<Vec2> &p, const Vec2 &x)
{
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p.size(); ++k)
    {
      const Vec2   a = p[k], e = p[(k + 1) % p.size()] - a;
      const double t = std::clamp((x - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
      d              = std::min(d, (a + t * e - x).norm());
    }
  return d;
}

/// Thin bar of length l and width w, its axis at angle theta, centred at c.
std::vector<Vec2> bar(const Vec2 &c, double l, double w, double theta)
{
  std::vector<Vec2> v;
  for (const Vec2 &p : rotated(rectangle(Vec2::Zero(), l, w), theta))
    v.push_back(c + p);
  return v;
}

#define EXPECT_VEC_NEAR(a, b, tol)                                                                 \
  EXPECT_LT(((a) - (b)).norm(), tol)                                                               \
      << #a " = " << (a).transpose() << ", expected " << (b).transpose()
} // namespace

// A = [0, 2]², B = [1, 3] × [0.5, 1.5]: overlap [1, 2] × [0.5, 1.5]; B's bottom and top
// cross A's right edge at (2, 0.5) and (2, 1.5); A's boundary inside B is its right edge
// walked upwards, so C = C2 − C1 = (0, 1).
TEST(PolygonIntersection, SquaresAgainstHandValues)
{
  const auto a = rectangle(Vec2(1, 1), 2, 2);
  const auto b = rectangle(Vec2(2, 1), 2, 1);
  bool       hit;
  const auto o = overlap(a, b, &hit);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(o.area, 1.0, 1e-14);
  EXPECT_VEC_NEAR(o.centroid, Vec2(1.5, 1.0), 1e-14);
  ASSERT_EQ(o.n_crossings, 2);
  EXPECT_VEC_NEAR(o.crossings[0], Vec2(2, 0.5), 1e-14);
  EXPECT_VEC_NEAR(o.crossings[1], Vec2(2, 1.5), 1e-14);
  EXPECT_VEC_NEAR(o.contact_line, Vec2(0, 1), 1e-14);
  EXPECT_NEAR(dem::signed_area(o.vertices.data(), o.n_vertices), o.area, 1e-14)
      << "overlap polygon counter-clockwise";

  const auto r = overlap(b, a);
  EXPECT_NEAR(r.area, 1.0, 1e-14);
  EXPECT_VEC_NEAR(r.centroid, Vec2(1.5, 1.0), 1e-14);
  EXPECT_VEC_NEAR(r.contact_line, Vec2(0, -1), 1e-14) << "B's chain runs the other way";
}

// Unit square against the triangle (0.5, 0.5), (2, 0.5), (0.5, 2): the overlap is
// [0.5, 1]²; crossings (1, 0.5) and (0.5, 1); the square's chain inside the triangle runs
// (1, 0.5) → (1, 1) → (0.5, 1), so C = (−0.5, 0.5).
TEST(PolygonIntersection, SquareAndTriangleAgainstHandValues)
{
  const auto              sq = rectangle(Vec2(0.5, 0.5), 1, 1);
  const std::vector<Vec2> tr{Vec2(0.5, 0.5), Vec2(2, 0.5), Vec2(0.5, 2)};
  const auto              o = overlap(sq, tr);
  EXPECT_NEAR(o.area, 0.25, 1e-14);
  EXPECT_VEC_NEAR(o.centroid, Vec2(0.75, 0.75), 1e-14);
  ASSERT_EQ(o.n_crossings, 2);
  EXPECT_VEC_NEAR(o.crossings[0], Vec2(1, 0.5), 1e-14);
  EXPECT_VEC_NEAR(o.crossings[1], Vec2(0.5, 1), 1e-14);
  EXPECT_VEC_NEAR(o.contact_line, Vec2(-0.5, 0.5), 1e-14);

  const auto r = overlap(tr, sq);
  EXPECT_NEAR(r.area, 0.25, 1e-14);
  EXPECT_VEC_NEAR(r.contact_line, Vec2(0.5, -0.5), 1e-14);

  // A diamond (square turned by 45°, circumradius 1) centred at (1.5, 0) pokes its left
  // corner into [−1, 1]²: overlap triangle (0.5, 0), (1, −0.5), (1, 0.5), area 1/4,
  // centroid (5/6, 0).
  const auto big     = rectangle(Vec2::Zero(), 2, 2);
  const auto diamond = regular_polygon(Vec2(1.5, 0), 1.0, 4);
  const auto d       = overlap(big, diamond);
  EXPECT_NEAR(d.area, 0.25, 1e-14);
  EXPECT_VEC_NEAR(d.centroid, Vec2(5.0 / 6.0, 0), 1e-14);
  ASSERT_EQ(d.n_crossings, 2);
  EXPECT_VEC_NEAR(d.contact_line, Vec2(0, 1), 1e-14);
}

// Two triangles: A = (0, 0), (3, 0), (0, 3) and B = (1, −1), (4, 2), (1, 2), whose corner
// (1, −1) pokes out of A's bottom edge and whose corner (1, 2) lies on A's hypotenuse.
TEST(PolygonIntersection, TrianglesAgainstHandValues)
{
  const std::vector<Vec2> a{Vec2(0, 0), Vec2(3, 0), Vec2(0, 3)};
  const std::vector<Vec2> b{Vec2(1, -1), Vec2(4, 2), Vec2(1, 2)};
  const auto              o = overlap(a, b);
  // Overlap: x ≥ 1, y ≥ 0, x + y ≤ 3, y ≥ x − 2: vertices (1, 0), (2, 0), (2.5, 0.5), (1, 2).
  const std::vector<Vec2> expected{Vec2(1, 0), Vec2(2, 0), Vec2(2.5, 0.5), Vec2(1, 2)};
  EXPECT_NEAR(o.area, dem::signed_area(expected), 1e-14);
  EXPECT_VEC_NEAR(o.centroid, dem::centroid(expected), 1e-14);
  ASSERT_EQ(o.n_crossings, 4) << "B's corner (1, −1) pokes out of A's bottom edge";
  for (int k = 0; k < o.n_crossings; ++k)
    {
      EXPECT_LT(boundary_distance(a, o.crossings[k]), 1e-14) << "crossing " << k;
      EXPECT_LT(boundary_distance(b, o.crossings[k]), 1e-14) << "crossing " << k;
    }
  // A's chains inside B: bottom edge (1, 0) → (2, 0) and hypotenuse (2.5, 0.5) → (1, 2).
  EXPECT_VEC_NEAR(o.contact_line, Vec2(1, 0) + Vec2(-1.5, 1.5), 1e-14);
  EXPECT_VEC_NEAR(
      o.contact_line, (o.crossings[1] - o.crossings[0]) + (o.crossings[3] - o.crossings[2]), 1e-14)
      << "C = C1C2 + C3C4";
}

// Nested polygons: the overlap is the inner polygon, no crossings, C = 0.
TEST(PolygonIntersection, NestedPolygons)
{
  const auto outer = rectangle(Vec2::Zero(), 4, 4);
  const auto inner = regular_polygon(Vec2(0.3, -0.2), 1.0, 6, 0.1);
  for (bool swap : {false, true})
    {
      bool       hit;
      const auto o = swap ? overlap(inner, outer, &hit) : overlap(outer, inner, &hit);
      ASSERT_TRUE(hit);
      EXPECT_NEAR(o.area, dem::signed_area(inner), 1e-14);
      EXPECT_VEC_NEAR(o.centroid, dem::centroid(inner), 1e-14);
      EXPECT_EQ(o.n_crossings, 0);
      EXPECT_EQ(o.contact_line.norm(), 0.0);
    }
}

// Disjoint and edge-touching polygons do not overlap.
TEST(PolygonIntersection, DisjointAndTouching)
{
  const auto a = rectangle(Vec2::Zero(), 1, 1);
  for (const Vec2 &c : {Vec2(1.5, 0), Vec2(0, -3), Vec2(1.2, 1.2), Vec2(1, 0), Vec2(1, 1)})
    {
      bool       hit = true;
      const auto o   = overlap(a, rectangle(c, 1, 1), &hit);
      EXPECT_FALSE(hit) << "square at " << c.transpose();
      EXPECT_EQ(o.area, 0.0);
      EXPECT_EQ(o.n_vertices, 0);
    }
  bool hit = true;
  overlap(a, regular_polygon(Vec2(1.2, 0.0), 0.2, 3, M_PI), &hit);
  EXPECT_FALSE(hit) << "triangle whose corner touches the right edge";
}

// Lens of two overlapping hexagons (two crossings): C = C2 − C1, both crossings on both
// boundaries, and the contact normal of contact_frame is ⟂ C and points from A to B.
TEST(PolygonIntersection, LensContactLine)
{
  for (int k = 0; k < 12; ++k)
    {
      const double phi = 2 * M_PI * k / 12 + 0.1;
      const auto   a   = regular_polygon(Vec2::Zero(), 1.0, 6, 0.05 * k);
      const Vec2   xb  = 1.5 * Vec2(std::cos(phi), std::sin(phi));
      const auto   b   = regular_polygon(xb, 0.9, 5, 0.3 * k);
      const auto   o   = overlap(a, b);
      SCOPED_TRACE("case " + std::to_string(k));
      ASSERT_EQ(o.n_crossings, 2);
      EXPECT_VEC_NEAR(o.contact_line, o.crossings[1] - o.crossings[0], 1e-14);
      for (int c = 0; c < 2; ++c)
        {
          EXPECT_LT(boundary_distance(a, o.crossings[c]), 1e-13);
          EXPECT_LT(boundary_distance(b, o.crossings[c]), 1e-13);
        }
      EXPECT_NEAR(overlap(b, a).area, o.area, 1e-13);
      Vec2 n, t;
      dem::contact_frame(o.contact_line, xb, Vec2::Zero(), 1.0, n, t);
      EXPECT_NEAR(n.dot(o.contact_line), 0.0, 1e-14);
      EXPECT_GT(n.dot(xb), 0.0);
    }
}

namespace
{
/// The four-crossing geometry: a bar of length 3 cm and width 2 mm, tilted by 0.2 rad,
/// moving along its axis through a 2 cm square; its left end is outside the square from
/// the start and its right end leaves through the square's right edge.
struct BarThroughSquare
{
  double            theta = 0.2, length = 0.03, width = 0.002, side = 0.02;
  Vec2              dir = Vec2(std::cos(0.2), std::sin(0.2));
  std::vector<Vec2> square() const { return rectangle(Vec2::Zero(), side, side); }
  std::vector<Vec2> bar_at(double s) const { return bar(s * dir, length, width, theta); }
};
} // namespace

// Geometry of the 2 → 4 transition: C = C1C2 + C3C4 (the chains of the bar's boundary
// inside the square) changes by at most a few times the displacement per position, while
// the first chord alone jumps when the bar's corner pokes out.
TEST(FourCrossingContact, ContactLineIsContinuousThroughTheTransition)
{
  const BarThroughSquare g;
  const double           ds = 1e-6;
  ConvexOverlap          prev;
  int                    n_transitions = 0;
  double                 max_jump = 0, max_first_chord_jump = 0;
  bool                   first = true;
  for (double s = -0.0052; s < -0.0046; s += ds)
    {
      const ConvexOverlap o = overlap(g.bar_at(s), g.square());
      ASSERT_TRUE(o.n_crossings == 2 || o.n_crossings == 4) << "s = " << s;
      Vec2 chords = Vec2::Zero();
      for (int k = 0; k + 1 < o.n_crossings; k += 2)
        chords += o.crossings[k + 1] - o.crossings[k];
      EXPECT_LT((o.contact_line - chords).norm(), 1e-15) << "C = C1C2 + C3C4 at s = " << s;
      if (!first)
        {
          n_transitions += o.n_crossings != prev.n_crossings;
          max_jump             = std::max(max_jump, (o.contact_line - prev.contact_line).norm());
          max_first_chord_jump = std::max(
              max_first_chord_jump,
              ((o.crossings[1] - o.crossings[0]) - (prev.crossings[1] - prev.crossings[0])).norm());
        }
      prev  = o;
      first = false;
    }
  EXPECT_EQ(n_transitions, 1) << "one 2 → 4 transition in the window";
  EXPECT_EQ(prev.n_crossings, 4);
  EXPECT_LT(max_jump, 10 * ds) << "C jumps through the transition";
  EXPECT_GT(max_first_chord_jump, 100 * ds) << "the first chord alone must jump (test sensitivity)";
}

// The same motion in an Assembly: the square is fixed and the bar, also fixed, is moved
// kinematically by its velocity. Through the 2 → 4 transition, up to where |C| has fallen
// to 5 % of the chord, the contact force changes by no more than 3 times the median
// per-step change.
TEST(FourCrossingContact, ForceIsContinuousThroughTheTransition)
{
  const BarThroughSquare    g;
  dem::SimulationParameters p;
  p.max_overlap_fraction = 1.0; // the overlap is a large part of the thin bar
  dem::Assembly a(p);
  const int     ib = a.add_grain(g.bar_at(-0.0060));
  const int     is = a.add_grain(g.square());
  a.set_grain_fixed(ib, true);
  a.set_grain_fixed(is, true);
  const double step_length = 1e-6;
  a.set_grain_velocity(ib, (step_length / p.time_step) * g.dir, 0);

  std::vector<double> df;
  Vec2                f_prev = Vec2::Zero(), c_prev = Vec2::Zero();
  double              c0 = 0, max_dc = 0;
  int                 n_prev = 0, n_transitions = 0;
  for (int k = 0; k < 3000; ++k)
    {
      const auto r = a.step();
      ASSERT_TRUE(r.ok()) << r.message;
      ASSERT_EQ(a.contacts().size(), 1u);
      const dem::Contact &c = a.contacts()[0];
      if (k == 0)
        c0 = c.contact_line.norm();
      else
        {
          df.push_back((c.force - f_prev).norm());
          max_dc = std::max(max_dc, (c.contact_line - c_prev).norm());
          n_transitions += c.n_crossings != n_prev;
        }
      ASSERT_GT(c.contact_line.dot(Vec2(0, 1)), 0.0) << "C keeps its direction, step " << k;
      f_prev = c.force;
      c_prev = c.contact_line;
      n_prev = c.n_crossings;
      if (c.contact_line.norm() < 0.05 * c0)
        break;
    }
  ASSERT_EQ(n_prev, 4) << "the window must reach four crossings";
  EXPECT_EQ(n_transitions, 1);
  EXPECT_LT(max_dc, 10 * step_length);
  std::vector<double> sorted = df;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double max_df = *std::max_element(df.begin(), df.end());
  EXPECT_GT(median, 0.0);
  EXPECT_LT(max_df, 3 * median) << "force jump " << max_df << " N/m, median step change " << median;
}

// Further on, the bar's end has left the square completely: the two chains of the bar's
// boundary inside the square are opposite and equal, C = C1C2 + C3C4 cancels to rounding
// (|C| ~ 1e-18 m) and the contact frame must not follow the direction of that noise.
TEST(FourCrossingContact, FrameOfACancelledContactLineIsNotRoundingNoise)
{
  const BarThroughSquare    g;
  dem::SimulationParameters p;
  p.max_overlap_fraction = 1.0;
  dem::Assembly a(p);
  const int     ib = a.add_grain(g.bar_at(-0.0046));
  const int     is = a.add_grain(g.square());
  a.set_grain_fixed(ib, true);
  a.set_grain_fixed(is, true);
  const double step_length = 1e-6;
  a.set_grain_velocity(ib, (step_length / p.time_step) * g.dir, 0);
  double max_df = 0, max_c = 0, f_mag = 0;
  Vec2   f_prev = Vec2::Zero();
  for (int k = 0; k < 400; ++k)
    {
      ASSERT_TRUE(a.step().ok());
      const dem::Contact &c = a.contacts()[0];
      ASSERT_EQ(c.n_crossings, 4);
      if (k >= 200)
        {
          max_df = std::max(max_df, (c.force - f_prev).norm());
          max_c  = std::max(max_c, c.contact_line.norm());
        }
      f_prev = c.force;
      f_mag  = c.force.norm();
    }
  EXPECT_LT(max_c, 1e-15) << "the chains cancel: C is rounding noise";
  EXPECT_LT(max_df, 1e-3 * f_mag)
      << "CORE BUG (dem/contact_law.cc, contact_frame: `if (len > 0)`): a contact line of " << max_c
      << " m (rounding noise of a cancelled C1C2 + C3C4) sets the contact frame, so "
      << "the force of " << f_mag << " N/m turns by up to " << max_df
      << " N/m from one step to the next while the geometry changes by 1 µm";
}
