// dem::intersect_convex against CGAL's exact Boolean intersection
// (Exact_predicates_exact_constructions_kernel, STACK.md: a reference for tests only).

#include "dem/polygon.h"
#include "dem/polygon_intersection.h"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <list>
#include <random>

using dem::Vec2;

namespace
{
using Exact        = CGAL::Exact_predicates_exact_constructions_kernel;
using ExactPoint   = Exact::Point_2;
using ExactPolygon = CGAL::Polygon_2<Exact>;
using ExactPwh     = CGAL::Polygon_with_holes_2<Exact>;
using FT           = Exact::FT;

class Random
{
public:
  explicit Random(std::uint64_t seed) : g(seed) {}
  double uniform() { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int    integer(int lo, int hi)
  {
    return lo + static_cast<int>(g() % static_cast<std::uint64_t>(hi - lo + 1));
  }

private:
  std::mt19937_64 g;
};

/// Convex hull of 4–30 random points in the unit disk, accepted with 3–12 vertices.
std::vector<Vec2> random_hull(Random &rnd)
{
  for (;;)
    {
      std::vector<ExactPoint> pts;
      const int               n = rnd.integer(3, 30);
      while (static_cast<int>(pts.size()) < n)
        {
          const double x = rnd.uniform(-1, 1), y = rnd.uniform(-1, 1);
          if (x * x + y * y <= 1)
            pts.emplace_back(x, y);
        }
      std::vector<ExactPoint> hull;
      CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
      std::vector<Vec2> v;
      for (const auto &p : hull)
        v.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()));
      if (v.size() >= 3 && v.size() <= 12 &&
          dem::is_convex_ccw(v.data(), static_cast<int>(v.size())))
        return v;
    }
}

/// Regular n-gon (3 ≤ n ≤ 12) of circumradius 1 with jittered angles and radii.
std::vector<Vec2> random_regular(Random &rnd)
{
  for (;;)
    {
      const int         n = rnd.integer(3, 12);
      std::vector<Vec2> v;
      for (int i = 0; i < n; ++i)
        {
          const double phi = 2 * M_PI * (i + rnd.uniform(-0.2, 0.2)) / n;
          const double r   = rnd.uniform(0.8, 1.0);
          v.emplace_back(r * std::cos(phi), r * std::sin(phi));
        }
      if (dem::is_convex_ccw(v.data(), n))
        return v;
    }
}

/// Rotated by phi, scaled by s and moved by t.
std::vector<Vec2> placed(const std::vector<Vec2> &v, double phi, double s, const Vec2 &t)
{
  const dem::Mat2   r = dem::rotation(phi);
  std::vector<Vec2> w;
  for (const Vec2 &p : v)
    w.push_back(t + s * (r * p));
  return w;
}

ExactPolygon exact_polygon(const std::vector<Vec2> &v)
{
  ExactPolygon p;
  for (const Vec2 &x : v)
    p.push_back(ExactPoint(x.x(), x.y()));
  return p;
}

double radius(const std::vector<Vec2> &v, const Vec2 &c)
{
  double r = 0;
  for (const Vec2 &p : v)
    r = std::max(r, (p - c).norm());
  return r;
}

/// Nearest double of an exact number (to_double of a lazy number only rounds its interval).
double rounded(const FT &x)
{
  return CGAL::to_double(CGAL::exact(x));
}

struct ExactOverlap
{
  FT   area = 0;
  Vec2 centroid{0, 0};
};

/// Exact area and (rounded) centroid of A ∩ B.
ExactOverlap exact_overlap(const ExactPolygon &a, const ExactPolygon &b)
{
  std::list<ExactPwh> parts;
  CGAL::intersection(a, b, std::back_inserter(parts));
  ExactOverlap r;
  FT           cx = 0, cy = 0;
  for (const ExactPwh &part : parts)
    {
      const ExactPolygon &p = part.outer_boundary();
      for (auto e = p.edges_begin(); e != p.edges_end(); ++e)
        {
          const ExactPoint &s = e->source(), &t = e->target();
          const FT          w = s.x() * t.y() - t.x() * s.y();
          r.area += w / 2;
          cx += (s.x() + t.x()) * w;
          cy += (s.y() + t.y()) * w;
        }
      EXPECT_EQ(part.number_of_holes(), 0u);
    }
  if (r.area > 0)
    r.centroid = Vec2(rounded(cx / (6 * r.area)), rounded(cy / (6 * r.area)));
  return r;
}

/// Exact intersection points of the two boundaries (distinct, rounded).
std::vector<Vec2> exact_crossings(const ExactPolygon &a, const ExactPolygon &b)
{
  std::vector<ExactPoint> pts;
  for (auto ea = a.edges_begin(); ea != a.edges_end(); ++ea)
    for (auto eb = b.edges_begin(); eb != b.edges_end(); ++eb)
      if (CGAL::do_intersect(*ea, *eb))
        {
          const auto x = CGAL::intersection(*ea, *eb);
          if (const ExactPoint *p = boost::get<ExactPoint>(&*x))
            if (std::find(pts.begin(), pts.end(), *p) == pts.end())
              pts.push_back(*p);
        }
  std::vector<Vec2> r;
  for (const auto &p : pts)
    r.emplace_back(rounded(p.x()), rounded(p.y()));
  return r;
}
} // namespace

TEST(PolygonIntersectionCgal, RandomConvexPairsMatchExactIntersection)
{
  Random rnd(20261214);
#ifdef FEDEM_SANITIZED_BUILD
  const int n_pairs = 1200; // CGAL's exact kernel runs ~50 times slower under ASan + UBSan
#else
  const int n_pairs = 12000;
#endif
  const Vec2   far(0.37, -0.21); // grain-sized polygons away from the origin [m]
  const double unit       = 0.01;
  int          n_compared = 0, n_disjoint = 0, n_tiny = 0, n_nested = 0, n_two = 0, n_more = 0;
  double       worst_area = 0, worst_floor_ratio = 0, worst_centroid = 0, worst_chord = 0;

  for (int pair = 0; pair < n_pairs; ++pair)
    {
      const std::vector<Vec2> ua = rnd.uniform() < 0.5 ? random_hull(rnd) : random_regular(rnd);
      const std::vector<Vec2> ub = rnd.uniform() < 0.5 ? random_hull(rnd) : random_regular(rnd);
      const double            sa = unit * rnd.uniform(0.5, 2.0);
      double                  sb = unit * rnd.uniform(0.5, 2.0);
      const int               placement = pair % 10;
      double                  d;
      if (placement < 6)
        d = rnd.uniform(0, 1.0) * (sa + sb); // mostly overlapping
      else if (placement < 8)
        d = rnd.uniform(1.0, 1.6) * (sa + sb); // mostly disjoint, some grazing
      else
        {
          sb = sa * rnd.uniform(0.05, 0.4); // B small and (mostly) inside A
          d  = rnd.uniform(0, 0.4) * sa;
        }
      const double      phi = rnd.uniform(0, 2 * M_PI);
      const Vec2        ca  = far + Vec2(rnd.uniform(-0.1, 0.1), rnd.uniform(-0.1, 0.1));
      const Vec2        cb  = ca + d * Vec2(std::cos(phi), std::sin(phi));
      std::vector<Vec2> a   = placed(ua, rnd.uniform(0, 2 * M_PI), sa, ca);
      std::vector<Vec2> b   = placed(ub, rnd.uniform(0, 2 * M_PI), sb, cb);
      if (placement == 9)
        std::swap(a, b); // the small one first
      if (!dem::is_convex_ccw(a.data(), static_cast<int>(a.size())) ||
          !dem::is_convex_ccw(b.data(), static_cast<int>(b.size())))
        continue;

      const ExactPolygon pa = exact_polygon(a), pb = exact_polygon(b);
      const ExactOverlap ref    = exact_overlap(pa, pb);
      const double       area_a = dem::signed_area(a), area_b = dem::signed_area(b);
      const double       min_area = std::min(area_a, area_b);
      const double       size = std::min(radius(a, dem::centroid(a)), radius(b, dem::centroid(b)));
      const double       ref_area = rounded(ref.area);

      dem::ConvexOverlap out;
      const bool         ok = dem::intersect_convex(
          a.data(), static_cast<int>(a.size()), b.data(), static_cast<int>(b.size()), out);
      const std::string what = "pair " + std::to_string(pair);

      if (ref.area == 0)
        {
          ++n_disjoint;
          EXPECT_TRUE(!ok || out.area == 0) << what << ": disjoint, area " << out.area;
          continue;
        }
      if (ref_area <= 1e-9 * min_area)
        {
          ++n_tiny;
          EXPECT_LE(std::abs(out.area - ref_area), 1e-12 * min_area) << what << ": tiny overlap";
          continue;
        }

      ++n_compared;
      ASSERT_TRUE(ok) << what << ": overlap of area " << ref_area << " missed";
      // Area: 1e-12 relative, with a floor from rounding the crossing points: each carries
      // an error ≈ ε|x| (|x| ≈ 0.4 m here), which moves the boundary of the overlap and
      // alone exceeds 1e-12 of overlaps smaller than ≈ 1e-4 of a grain (measured: up to
      // 1.2e-11 relative). Floor: 4 ε |x|max × perimeter of the overlap.
      double x_max = 0, perimeter = 0;
      for (int i = 0; i < out.n_vertices; ++i)
        {
          x_max = std::max(x_max, out.vertices[i].cwiseAbs().maxCoeff());
          perimeter += (out.vertices[(i + 1) % out.n_vertices] - out.vertices[i]).norm();
        }
      const double rounding_floor = 4 * std::numeric_limits<double>::epsilon() * x_max * perimeter;
      const double area_error     = std::abs(out.area - ref_area);
      const double centroid_error = (out.centroid - ref.centroid).norm() / size;
      worst_area                  = std::max(worst_area, area_error / ref_area);
      worst_centroid              = std::max(worst_centroid, centroid_error);
      worst_floor_ratio           = std::max(worst_floor_ratio, area_error / rounding_floor);
      EXPECT_LE(area_error, 1e-12 * ref_area + rounding_floor)
          << what << ": area " << out.area << " vs " << ref_area;
      EXPECT_LE(centroid_error, 1e-12) << what << ": centroid";

      EXPECT_EQ(out.n_crossings % 2, 0) << what << ": odd number of crossings";
      const std::vector<Vec2> cross_ref = exact_crossings(pa, pb);
      for (int k = 0; k < out.n_crossings; ++k)
        {
          double nearest = std::numeric_limits<double>::infinity();
          for (const Vec2 &c : cross_ref)
            nearest = std::min(nearest, (out.crossings[k] - c).norm());
          EXPECT_LE(nearest, 1e-12 * size) << what << ": crossing " << k << " off the boundaries";
        }
      if (cross_ref.empty())
        {
          ++n_nested;
          EXPECT_EQ(out.n_crossings, 0) << what << ": nested polygons";
          EXPECT_EQ(out.contact_line.norm(), 0.0) << what;
          EXPECT_TRUE(ref.area == pa.area() || ref.area == pb.area())
              << what << ": the overlap of nested polygons is the inner one";
        }
      else if (cross_ref.size() == 2)
        {
          ++n_two;
          EXPECT_EQ(out.n_crossings, 2) << what;
          if (out.n_crossings != 2)
            continue;
          const Vec2   chord = cross_ref[1] - cross_ref[0];
          const double e =
              std::min((out.contact_line - chord).norm(), (out.contact_line + chord).norm()) / size;
          const double e12 =
              std::min((out.contact_line - (out.crossings[1] - out.crossings[0])).norm(),
                       (out.contact_line + (out.crossings[1] - out.crossings[0])).norm()) /
              size;
          worst_chord = std::max(worst_chord, e);
          EXPECT_LE(e, 1e-12) << what << ": contact line vs exact crossings";
          EXPECT_LE(e12, 1e-15) << what << ": contact line vs C2 - C1";
        }
      else
        {
          ++n_more;
          EXPECT_EQ(static_cast<std::size_t>(out.n_crossings), cross_ref.size()) << what;
        }
    }

  std::printf(
      "pairs %d: compared %d (nested %d, two crossings %d, more %d), tiny %d, disjoint %d\n",
      n_pairs,
      n_compared,
      n_nested,
      n_two,
      n_more,
      n_tiny,
      n_disjoint);
  std::printf("worst errors: area %.3g of the overlap (%.3g of the rounding floor); "
              "centroid %.3g and contact line %.3g of the smaller radius\n",
              worst_area,
              worst_floor_ratio,
              worst_centroid,
              worst_chord);
  // the minimal counts of each kind, for 12000 pairs, scale with the number of pairs
  const int per = 12000 / n_pairs;
  EXPECT_GE(n_compared + n_disjoint + n_tiny, 10000 / per);
  EXPECT_GE(n_disjoint, 500 / per);
  EXPECT_GE(n_nested, 300 / per);
  EXPECT_GE(n_more, 50 / per) << "pairs with four or more crossings";
}
