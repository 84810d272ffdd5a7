// Floppy membrane of MODEL.md §3 (thesis §3.3): contour and convex hull, monotonicity of the
// insertion rule in θth, equilibrium under membrane pressure (boundary-form and
// branch-vector stresses against the applied stress), freezing, parameter checks, the
// failure statuses, and the biaxial arrangement (box and jagged outlines).
#include "dem/biaxial_sample.h"
#include "dem/homogenization.h"
#include "dem/membrane.h"
#include "dem/packing.h"
#include "dem/polygon.h"
#include "dem/voronoi_packing.h"
#include "dem_test_shapes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <set>

using dem::Assembly;
using dem::Mat2;
using dem::Membrane;
using dem::MembraneParameters;
using dem::MembraneStatus;
using dem::Vec2;
using namespace dem_test;

namespace
{
constexpr double ell = 0.01;
constexpr double p0  = 160e3;

dem::VoronoiTessellation tessellation(int n, std::uint64_t seed)
{
  dem::VoronoiParameters vp;
  vp.cells_x   = n;
  vp.cells_y   = n;
  vp.cell_size = ell;
  vp.seed      = seed;
  return dem::box_voronoi_tessellation(vp);
}

/// Clipped n × n Voronoi packing (no walls) with an all-around membrane.
Assembly membrane_packing(int n, const MembraneParameters &mp)
{
  Assembly a;
  dem::add_clipped_cells(a, tessellation(n, 7));
  a.add_force_field(std::make_unique<Membrane>(mp));
  return a;
}

Membrane &membrane_of(Assembly &a)
{
  return dynamic_cast<Membrane &>(a.force_field(0));
}

/// 8 × 8 packing compressed by the membrane at p0, then relaxed with the membrane frozen.
/// Built once: several tests use the state.
struct Equilibrium
{
  Assembly assembly;
  long     steps_free = 0, steps_frozen = 0;
  double   seconds = 0;
};

const Equilibrium &equilibrium()
{
  static const Equilibrium eq = [] {
    const auto  t0 = std::chrono::steady_clock::now();
    Equilibrium e;
    e.assembly    = membrane_packing(8, MembraneParameters());
    Assembly &a   = e.assembly;
    e.steps_free  = 20000;
    const auto r1 = a.run(e.steps_free);
    EXPECT_TRUE(r1.ok()) << r1.message;
    membrane_of(a).freeze();
    e.steps_frozen = 20000;
    const auto r2  = a.run(e.steps_frozen);
    EXPECT_TRUE(r2.ok()) << r2.message;
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return e;
  }();
  return eq;
}

/// Gift-wrapping hull (independent of the membrane's monotone chain) of all grain
/// vertices; counter-clockwise, collinear points skipped.
std::vector<Vec2> brute_force_hull(const Assembly &a)
{
  std::vector<Vec2> pts;
  for (int i = 0; i < a.n_grains(); ++i)
    for (const Vec2 &v : a.vertices(i))
      pts.push_back(v);
  std::size_t start = 0;
  for (std::size_t k = 1; k < pts.size(); ++k)
    if (pts[k].x() < pts[start].x() ||
        (pts[k].x() == pts[start].x() && pts[k].y() < pts[start].y()))
      start = k;
  std::vector<Vec2> hull;
  std::size_t       cur = start;
  do
    {
      hull.push_back(pts[cur]);
      std::size_t next = (cur + 1) % pts.size();
      for (std::size_t k = 0; k < pts.size(); ++k)
        {
          const double c = dem::cross(pts[next] - pts[cur], pts[k] - pts[cur]);
          if (c < 0 ||
              (c == 0 && (pts[k] - pts[cur]).squaredNorm() > (pts[next] - pts[cur]).squaredNorm()))
            next = k;
        }
      cur = next;
    }
  while (cur != start && hull.size() <= pts.size());
  return hull;
}

double polygon_area(const std::vector<Vec2> &p)
{
  double s = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    s += dem::cross(p[k], p[(k + 1) % p.size()]);
  return 0.5 * s;
}

double distance_to_polygon(const Vec2 &x, const std::vector<Vec2> &p)
{
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p.size(); ++k)
    {
      const Vec2   a = p[k], b = p[(k + 1) % p.size()];
      const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      d              = std::min(d, (a + t * (b - a) - x).norm());
    }
  return d;
}

/// Three squares of side ℓ in a row, overlapping by ℓ/100; the middle one raised by
/// `lift` ℓ.
Assembly three_squares(double lift)
{
  Assembly a;
  a.add_grain(rectangle(Vec2(0, 0), ell, ell));
  a.add_grain(rectangle(Vec2(0.99 * ell, lift * ell), ell, ell));
  a.add_grain(rectangle(Vec2(1.98 * ell, 0), ell, ell));
  return a;
}

void move_grain(Assembly &a, int g, const Vec2 &x)
{
  a.grain_motion().d[0][3 * g]     = x.x();
  a.grain_motion().d[0][3 * g + 1] = x.y();
}
} // namespace

// The contour of a packing is closed, counter-clockwise, and encloses the union of grains.
TEST(Membrane, ContourOfPerfectPackingIsItsBoundary)
{
  Assembly   a;
  const auto tess = tessellation(6, 3);
  dem::add_clipped_cells(a, tess);
  const auto contour = dem::trace_contour(a, 1e-6);
  ASSERT_GE(contour.size(), 4u);
  std::vector<Vec2> pts;
  for (const auto &c : contour)
    pts.push_back(c.position);
  EXPECT_NEAR(polygon_area(pts), tess.width * tess.height, 1e-6 * tess.width * tess.height)
      << "the contour of a perfect packing in a box is the box";
  for (const Vec2 &x : pts)
    EXPECT_LT(distance_to_polygon(
                  x, {{0, 0}, {tess.width, 0}, {tess.width, tess.height}, {0, tess.height}}),
              1e-6 * ell);
}

// θth = π: the membrane is the convex hull of the sample (MODEL.md §3).
TEST(Membrane, ThresholdPiGivesConvexHull)
{
  const Assembly &a       = equilibrium().assembly;
  const auto      contour = dem::trace_contour(a, 1e-6);
  ASSERT_FALSE(contour.empty());
  const auto              idx  = dem::membrane_indices(contour, M_PI);
  const std::vector<Vec2> hull = brute_force_hull(a);
  std::vector<Vec2>       mem;
  for (int k : idx)
    mem.push_back(contour[k].position);
  ASSERT_GE(mem.size(), 3u);
  EXPECT_NEAR(polygon_area(mem), polygon_area(hull), 1e-12 * polygon_area(hull));
  for (const Vec2 &x : mem)
    EXPECT_LT(distance_to_polygon(x, hull), 1e-12 * ell) << "membrane point off the hull";
  for (const Vec2 &h : hull)
    {
      double d = std::numeric_limits<double>::infinity();
      for (const Vec2 &x : mem)
        d = std::min(d, (x - h).norm());
      EXPECT_LT(d, 1e-12 * ell) << "hull vertex missing from the membrane";
    }
  std::cout << "hull: " << hull.size() << " vertices, membrane at θth = π: " << mem.size()
            << " points, contour: " << contour.size() << " points\n";
}

// Smaller θth inserts more points, and the sets are nested.
TEST(Membrane, InsertionIsMonotoneInThreshold)
{
  const Assembly &a       = equilibrium().assembly;
  const auto      contour = dem::trace_contour(a, 1e-6);
  ASSERT_FALSE(contour.empty());
  std::vector<int> previous;
  for (double theta : {M_PI, 0.9 * M_PI, 0.75 * M_PI, 0.5 * M_PI, 0.25 * M_PI, 0.1 * M_PI})
    {
      const auto idx = dem::membrane_indices(contour, theta);
      EXPECT_TRUE(std::includes(idx.begin(), idx.end(), previous.begin(), previous.end()))
          << "the set at θth = " << theta << " does not contain the set of a larger θth";
      EXPECT_GE(idx.size(), previous.size());
      std::cout << "θth = " << theta << ": " << idx.size() << " of " << contour.size()
                << " contour points\n";
      previous = idx;
    }
  EXPECT_GT(previous.size(), dem::membrane_indices(contour, M_PI).size())
      << "a small θth must follow the contour further than the convex hull";
}

// At equilibrium under an isotropic membrane pressure p0, the boundary-form stress
// (1/V) Σ x_b ⊗ f_b and the branch-vector stress of thesis Eq. (5.9) (contacts plus the
// membrane loads on the boundary grains) both equal −p0 I within 1 % (MODEL.md §6).
TEST(Membrane, EquilibriumStressesEqualAppliedPressure)
{
  const Equilibrium &eq = equilibrium();
  const Assembly    &a  = eq.assembly;
  const Membrane    &m  = dynamic_cast<const Membrane &>(a.force_field(0));
  EXPECT_EQ(m.status(), MembraneStatus::ok) << m.message();
  const double     v = m.enclosed_area();
  std::vector<int> all(a.n_grains());
  std::iota(all.begin(), all.end(), 0);
  const Mat2   contact    = dem::branch_vector_stress(a, all, v) + m.branch_vector_sum(a) / v;
  const Mat2   boundary   = m.boundary_stress();
  const Mat2   applied    = -p0 * Mat2::Identity();
  const double e_contact  = (contact - applied).cwiseAbs().maxCoeff() / p0;
  const double e_boundary = (boundary - applied).cwiseAbs().maxCoeff() / p0;
  EXPECT_LT(e_boundary, 0.01) << "boundary stress\n" << boundary;
  EXPECT_LT(e_contact, 0.01) << "branch-vector stress\n" << contact;
  const double ke_scale =
      a.n_grains() * p0 * p0 * ell * ell / a.parameters().contact.normal_stiffness;
  EXPECT_LT(a.kinetic_energy(), 1e-6 * ke_scale);
  std::cout << "8x8 packing, " << a.n_grains() << " grains, " << m.points().size()
            << " membrane points, " << eq.steps_free << " + " << eq.steps_frozen << " steps in "
            << eq.seconds << " s\nrelative error: boundary " << e_boundary << ", contacts "
            << e_contact << ", kinetic energy / scale " << a.kinetic_energy() / ke_scale
            << ", detections " << m.n_detections() << ", changes " << m.n_changes() << '\n';
}

// Anisotropic applied stresses σ1ᶜ = 1.2 p0 (axis 1 = y), σ2ᶜ = p0 (axis 2 = x).
TEST(Membrane, EquilibriumUnderAnisotropicStress)
{
  Assembly  a = equilibrium().assembly;
  Membrane &m = membrane_of(a);
  m.unfreeze();
  m.set_stresses(1.2 * p0, p0);
  ASSERT_TRUE(a.run(10000).ok());
  m.freeze();
  ASSERT_TRUE(a.run(15000).ok());
  const double     v = m.enclosed_area();
  std::vector<int> all(a.n_grains());
  std::iota(all.begin(), all.end(), 0);
  const Mat2 contact = dem::branch_vector_stress(a, all, v) + m.branch_vector_sum(a) / v;
  Mat2       applied;
  applied << -p0, 0, 0, -1.2 * p0;
  const double e_contact  = (contact - applied).cwiseAbs().maxCoeff() / p0;
  const double e_boundary = (m.boundary_stress() - applied).cwiseAbs().maxCoeff() / p0;
  EXPECT_LT(e_contact, 0.01) << contact;
  EXPECT_LT(e_boundary, 0.01) << m.boundary_stress();
  std::cout << "anisotropic: relative error boundary " << e_boundary << ", contacts " << e_contact
            << '\n';
}

// The convex-hull membrane (θth = π) bridges the fjords of the contour with B-type segments
// (half the load at each end); the equilibrium stresses still match the applied ones.
TEST(Membrane, EquilibriumWithConvexHullMembrane)
{
  Assembly           a  = equilibrium().assembly;
  Membrane          &m  = membrane_of(a);
  MembraneParameters mp = m.parameters();
  mp.threshold_angle    = M_PI;
  m.set_parameters(mp);
  m.unfreeze();
  ASSERT_TRUE(a.run(10000).ok());
  m.freeze();
  ASSERT_TRUE(a.run(15000).ok());
  int n_b = 0;
  for (const auto &seg : m.segments())
    n_b += seg.edge_grain < 0;
  EXPECT_GT(n_b, 0) << "the hull must bridge the contour somewhere";
  const double     v = m.enclosed_area();
  std::vector<int> all(a.n_grains());
  std::iota(all.begin(), all.end(), 0);
  const Mat2   contact   = dem::branch_vector_stress(a, all, v) + m.branch_vector_sum(a) / v;
  const double e_contact = (contact + p0 * Mat2::Identity()).cwiseAbs().maxCoeff() / p0;
  EXPECT_LT(e_contact, 0.01) << contact;
  // Switching an equilibrated sample from θth = π/4 to the hull unloads the grains in the
  // concave parts of the boundary; their contacts rebound and some are expelled, which the
  // membrane must report (they carry no contact force, so the stress is unaffected).
  if (m.status() != MembraneStatus::ok)
    {
      EXPECT_EQ(m.status(), MembraneStatus::detached) << m.message();
      EXPECT_NE(m.message().find("lost contact"), std::string::npos) << m.message();
    }
  std::cout << "status " << dem::to_string(m.status()) << ": " << m.message() << '\n';
  std::cout << "θth = π: " << m.points().size() << " points, " << n_b
            << " B-type segments, relative error contacts " << e_contact << '\n';
}

// A U-shaped cluster: at θth = π one B-type segment spans the notch, loaded half at each
// end; at θth = 0.7 the membrane enters the notch (A-type only) and encloses the U.
TEST(Membrane, NotchIsBridgedOrFollowedDependingOnThreshold)
{
  Assembly     a;
  const double o = 0.01 * ell; // overlap
  for (int k = 0; k < 3; ++k)
    a.add_grain(rectangle(Vec2((k + 0.5) * (ell - o), 0.5 * ell), ell, ell));
  a.add_grain(rectangle(Vec2(0.5 * (ell - o), 1.5 * ell - o), ell, ell));
  a.add_grain(rectangle(Vec2(2.5 * (ell - o), 1.5 * ell - o), ell, ell));
  for (double theta : {M_PI, 0.7})
    {
      MembraneParameters mp;
      mp.threshold_angle = theta;
      Membrane m(mp);
      Assembly b = a;
      b.add_force_field(std::make_unique<Membrane>(mp));
      ASSERT_TRUE(b.run(1).ok());
      const Membrane &mb  = dynamic_cast<const Membrane &>(b.force_field(0));
      int             n_b = 0;
      for (const auto &seg : mb.segments())
        if (seg.edge_grain < 0 && seg.loaded)
          ++n_b;
      Vec2 total = Vec2::Zero();
      for (const auto &f : mb.boundary_forces())
        total += f.force;
      EXPECT_LT(total.norm(), 1e-9 * p0 * ell);
      const double width = 3 * ell - 2 * o, height = 2 * ell - o;
      if (theta == M_PI)
        {
          EXPECT_GE(n_b, 1);
          EXPECT_NEAR(mb.enclosed_area(), width * height, 1e-9 * ell * ell);
        }
      else
        {
          EXPECT_EQ(n_b, 0);
          EXPECT_NEAR(
              mb.enclosed_area(), width * height - (ell - 2 * o) * (ell - o), 1e-5 * ell * ell);
        }
    }
}

// A frozen membrane keeps its material points; unfreezing resumes the re-detection.
TEST(Membrane, FrozenMembraneKeepsItsPointSet)
{
  MembraneParameters mp;
  mp.detection_interval = 1;
  Assembly  a           = equilibrium().assembly;
  Membrane &m           = membrane_of(a);
  m.set_parameters(mp);
  m.unfreeze();
  ASSERT_TRUE(a.run(1).ok());
  m.freeze();
  const auto before     = m.points();
  const long detections = m.n_detections();
  m.set_stresses(1.5 * p0, 0.5 * p0);
  ASSERT_TRUE(a.run(2000).ok());
  ASSERT_EQ(m.points().size(), before.size());
  for (std::size_t k = 0; k < before.size(); ++k)
    {
      EXPECT_EQ(m.points()[k].grain, before[k].grain);
      EXPECT_EQ(m.points()[k].body, before[k].body);
    }
  EXPECT_EQ(m.n_detections(), detections);
  m.unfreeze();
  ASSERT_TRUE(a.run(3).ok());
  EXPECT_EQ(m.n_detections(), detections + 3);
}

// Bad parameters are rejected with their name.
TEST(Membrane, BadParametersThrowNamingTheParameter)
{
  auto expect_throw = [](MembraneParameters p, const std::string &name) {
    try
      {
        Membrane m(p);
        ADD_FAILURE() << "no exception for " << name;
      }
    catch (const dem::ParameterError &e)
      {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      }
  };
  MembraneParameters p;
  p.threshold_angle = 0;
  expect_throw(p, "threshold_angle");
  p.threshold_angle = 3.2;
  expect_throw(p, "threshold_angle");
  p              = MembraneParameters();
  p.axial_stress = -1;
  expect_throw(p, "axial_stress");
  p                = MembraneParameters();
  p.lateral_stress = -1;
  expect_throw(p, "lateral_stress");
  p                    = MembraneParameters();
  p.detection_interval = 0;
  expect_throw(p, "detection_interval");
  p                = MembraneParameters();
  p.unloaded_walls = {-1};
  expect_throw(p, "unloaded_walls");
  EXPECT_NO_THROW(Membrane{MembraneParameters()});
  p                 = MembraneParameters();
  p.threshold_angle = M_PI;
  EXPECT_NO_THROW(Membrane{p});
  Membrane m;
  EXPECT_THROW(m.set_stresses(-1, 0), dem::ParameterError);
}

// A grain that was on the membrane and loses contact with the others is reported.
TEST(Membrane, DetachedGrainIsReported)
{
  Assembly a = three_squares(0.5 / 100);
  Membrane m;
  m.detect(a);
  ASSERT_EQ(m.status(), MembraneStatus::ok) << m.message();
  EXPECT_EQ(m.loaded_grains().size(), 0u) << "no loads before the first evaluation";
  move_grain(a, 2, Vec2(10 * ell, 0));
  m.detect(a);
  EXPECT_EQ(m.status(), MembraneStatus::detached);
  EXPECT_NE(m.message().find("lost contact"), std::string::npos) << m.message();
  EXPECT_NE(m.message().find("grain 2"), std::string::npos) << m.message();
  std::cout << "message: " << m.message() << '\n';
}

// A point set that alternates between two configurations is reported as flipping; a
// steady one is not.
TEST(Membrane, FlippingConfigurationIsReported)
{
  MembraneParameters mp;
  mp.threshold_angle = M_PI - 0.01;
  mp.flip_window     = 6;
  Assembly a         = three_squares(0.005);
  Membrane steady(mp);
  for (int k = 0; k < 10; ++k)
    steady.detect(a);
  EXPECT_EQ(steady.status(), MembraneStatus::ok) << steady.message();

  Membrane m(mp);
  m.detect(a);
  move_grain(a, 1, Vec2(0.99 * ell, -0.06 * ell));
  m.detect(a);
  EXPECT_EQ(m.n_changes(), 1) << "the two configurations must differ";
  for (int k = 0; k < 6 && m.status() == MembraneStatus::ok; ++k)
    {
      move_grain(a, 1, Vec2(0.99 * ell, (k % 2 == 0 ? 0.005 : -0.06) * ell));
      m.detect(a);
    }
  EXPECT_EQ(m.status(), MembraneStatus::flipping);
  EXPECT_NE(m.message().find("flipping"), std::string::npos) << m.message();
  std::cout << "message: " << m.message() << '\n';
}

// Membrane loads on a cluster of squares: equal and opposite lateral pressure on the end
// faces and zero net force of a closed membrane.
// A single rotated square: four A-type segments, each loaded at its midpoint with −p N,
// N = (Δy, −Δx); anisotropic stresses act on the x and y components separately.
TEST(Membrane, ATypeLoadsOfASingleSquare)
{
  Assembly a;
  a.add_grain(rotated(rectangle(Vec2(0, 0), ell, ell), 0.3));
  MembraneParameters mp;
  mp.axial_stress   = 2 * p0;
  mp.lateral_stress = p0;
  a.add_force_field(std::make_unique<Membrane>(mp));
  ASSERT_TRUE(a.run(1).ok());
  const Membrane &m = dynamic_cast<const Membrane &>(a.force_field(0));
  ASSERT_EQ(m.points().size(), 4u);
  ASSERT_EQ(m.boundary_forces().size(), 4u);
  for (std::size_t k = 0; k < 4; ++k)
    {
      const auto &seg = m.segments()[k];
      EXPECT_EQ(seg.edge_grain, 0) << "segment " << k << " must be A-type";
      const Vec2  p = m.points()[seg.first].position, q = m.points()[seg.second].position;
      const Vec2  n(q.y() - p.y(), p.x() - q.x());
      const auto &b = m.boundary_forces()[k];
      EXPECT_LT((b.point - 0.5 * (p + q)).norm(), 1e-15) << "A-type load at the midpoint";
      EXPECT_NEAR(b.force.x(), -p0 * n.x(), 1e-9 * p0 * ell);
      EXPECT_NEAR(b.force.y(), -2 * p0 * n.y(), 1e-9 * p0 * ell);
    }
  Mat2 expected;
  expected << -p0, 0, 0, -2 * p0;
  EXPECT_LT((m.boundary_stress() - expected).cwiseAbs().maxCoeff(), 1e-9 * p0);
  EXPECT_NEAR(m.enclosed_area(), ell * ell, 1e-12 * ell * ell);
}

TEST(Membrane, LoadsOfASquareClusterBalance)
{
  Assembly a = three_squares(0);
  a.add_force_field(std::make_unique<Membrane>());
  a.grain_motion().d[0][4] = 0.001 * ell;
  ASSERT_TRUE(a.run(1).ok());
  const Membrane &m      = dynamic_cast<const Membrane &>(a.force_field(0));
  Vec2            total  = Vec2::Zero();
  double          torque = 0;
  for (const auto &b : m.boundary_forces())
    {
      total += b.force;
      torque += dem::cross(b.point, b.force);
    }
  const double scale = p0 * 3 * ell;
  EXPECT_LT(total.norm(), 1e-12 * scale);
  EXPECT_LT(std::abs(torque), 1e-12 * scale * ell);
  EXPECT_NEAR(m.enclosed_area(), 2.98 * ell * ell * 1.001, 0.01 * ell * ell);
}

// The biaxial arrangement: isotropic compression to p0 with walls on top and bottom and
// the side membrane, then axial loading at constant wall speed raises the axial stress.
TEST(BiaxialSample, IsotropicCompressionThenAxialLoading)
{
  const auto          t0 = std::chrono::steady_clock::now();
  dem::BiaxialOptions opt;
  dem::BiaxialSample  s =
      dem::make_biaxial_sample(tessellation(6, 5), dem::SimulationParameters(), opt);
  EXPECT_EQ(s.assembly.n_walls(), 2);
  dem::CompressionOptions co;
  co.max_steps = 100000;
  const auto r = dem::compress_isotropically(s, co);
  ASSERT_TRUE(r.converged) << r.message << " after " << r.steps << " steps";
  EXPECT_NEAR(s.axial_stress(), p0, 2e-3 * p0);
  EXPECT_EQ(s.membrane().status(), MembraneStatus::ok) << s.membrane().message();
  for (const auto &seg : s.membrane().segments())
    if (!seg.loaded)
      {
        const double y = s.membrane().points()[seg.first].position.y();
        EXPECT_TRUE(y < 0.02 * ell || y > s.height() - 0.02 * ell)
            << "an unloaded segment away from the walls at y = " << y;
      }
  // Lateral stress from the membrane: (1/V) Σ x f_x over its loads.
  const auto &m   = s.membrane();
  double      sxx = 0;
  for (const auto &b : m.boundary_forces())
    sxx += b.point.x() * b.force.x();
  sxx /= m.enclosed_area();
  EXPECT_NEAR(-sxx, p0, 0.01 * p0);
  const double h0 = s.height();
  // Axial strain control to ε1 = 2.5 % (wall speed 0.04 m/s, 15000 steps): the side
  // membrane keeps σ2 = p0 and its status stays ok while the sample shears.
  const double speed = 0.04;
  dem::start_axial_loading(s, speed);
  double peak = 0, worst_lateral = 0;
  for (int k = 0; k < 15; ++k)
    {
      const auto run = s.assembly.run(1000);
      ASSERT_TRUE(run.ok()) << run.message;
      ASSERT_EQ(s.membrane().status(), MembraneStatus::ok) << s.membrane().message();
      double lateral = 0;
      for (const auto &b : s.membrane().boundary_forces())
        lateral -= b.point.x() * b.force.x();
      lateral /= s.membrane().enclosed_area();
      worst_lateral = std::max(worst_lateral, std::abs(lateral - p0) / p0);
      peak          = std::max(peak, s.axial_stress());
    }
  EXPECT_NEAR(s.height(), h0 - speed * 15000 * 2.5e-6, 1e-9);
  EXPECT_GT(peak, 2 * p0) << "axial loading must raise the axial stress";
  EXPECT_LT(worst_lateral, 0.01) << "lateral stress of the membrane";
  std::cout << "biaxial 6x6: " << s.assembly.n_grains() << " grains, compression " << r.steps
            << " steps, lateral " << -sxx / p0 << " p0; axial loading to 2.5 %: peak " << peak / p0
            << " p0, lateral within " << worst_lateral << ", " << s.membrane().n_changes()
            << " changes of the point set, "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
            << " s\n";
}

// A notch between two contacts with an unloaded wall: three squares, the middle one lowered
// by ℓ/5, between a top wall on the outer two and a bottom wall under the middle one. The
// membrane follows the notch (θth = π/4); with unload_between_wall_contacts it ends at the
// outermost contacts with the top wall and the notch carries no load, without it the
// notch's floor carries σ1ᶜ times its length downwards.
TEST(Membrane, NotchBetweenWallContactsIsFreeWhenAsked)
{
  auto loads = [](bool free_notches) {
    Assembly  a = three_squares(-0.2);
    dem::Wall bottom, top;
    bottom.normal   = Vec2(0, -1);
    bottom.position = 0.7 * ell; // y = −0.7 ℓ (the squares are centred at y = 0, −ℓ/5, 0)
    top.normal      = Vec2(0, 1);
    top.position    = 0.5 * ell;
    a.add_wall(bottom);
    a.add_wall(top);
    MembraneParameters mp;
    mp.axial_stress                 = 2 * p0;
    mp.lateral_stress               = p0;
    mp.unloaded_walls               = {0, 1};
    mp.unload_between_wall_contacts = free_notches;
    a.add_force_field(std::make_unique<Membrane>(mp));
    const dem::StepResult r = a.run(1);
    EXPECT_TRUE(r.ok()) << r.message;
    for (const auto &b : dynamic_cast<const Membrane &>(a.force_field(0)).boundary_forces())
      std::cout << free_notches << " " << b.grain << " " << b.point.transpose() / ell << " "
                << b.force.transpose() << "\n";
    return dynamic_cast<const Membrane &>(a.force_field(0)).boundary_forces();
  };
  const std::vector<dem::BoundaryForce> with = loads(true), without = loads(false);
  auto                                  in_notch = [](const dem::BoundaryForce &b) {
    return b.point.y() > 0.2 * ell && b.point.x() > 0.51 * ell && b.point.x() < 1.47 * ell;
  };
  auto vertical = [](const std::vector<dem::BoundaryForce> &f) {
    double s = 0;
    for (const auto &b : f)
      s += b.force.y();
    return s;
  };
  EXPECT_EQ(std::count_if(with.begin(), with.end(), in_notch), 0)
      << "no load between the outermost contacts with the top wall";
  EXPECT_GT(std::count_if(without.begin(), without.end(), in_notch), 0)
      << "the membrane must follow the notch for this test to mean anything";
  // The notch floor runs from x = 1.48 ℓ to 0.5 ℓ (the squares overlap by ℓ/100).
  EXPECT_NEAR(vertical(with) - vertical(without), 2 * p0 * 0.98 * ell, 1e-9 * p0 * ell);
}

// The jagged biaxial sample (the thesis's outline): the grains are the jagged cells of the
// periodic tessellation, the walls rest on the outermost vertices, the box sample of the
// same cells and seed is another grain set; isotropic compression seats the top and bottom
// grains on the walls with the side membrane at p0.
TEST(BiaxialSample, JaggedOutlineIsThePeriodicPackingBetweenWallsOnItsExtremes)
{
  const auto             t0 = std::chrono::steady_clock::now();
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y                    = 6;
  vp.cell_size                               = ell;
  vp.seed                                    = 5;
  const dem::VoronoiTessellation       t     = dem::generate_voronoi_tessellation(vp);
  const std::vector<std::vector<Vec2>> cells = dem::jagged_cells(t);
  dem::BiaxialSample                   s     = dem::make_biaxial_sample(
      dem::BiaxialOutline::jagged, vp, dem::SimulationParameters(), dem::BiaxialOptions());
  const dem::Assembly &a = s.assembly;
  ASSERT_EQ(a.n_grains(), static_cast<int>(cells.size()));
  double area = 0, y_lo = 1e300, y_hi = -1e300;
  for (int i = 0; i < a.n_grains(); ++i)
    {
      area += a.grain(i).area;
      EXPECT_LT((a.position(i) - dem::centroid(cells[i])).norm(), 1e-12 * ell) << "grain " << i;
      EXPECT_NEAR(a.grain(i).area, dem::signed_area(cells[i]), 1e-12 * ell * ell);
      for (const Vec2 &v : a.vertices(i))
        y_lo = std::min(y_lo, v.y()), y_hi = std::max(y_hi, v.y());
    }
  EXPECT_NEAR(area, t.width * t.height, 1e-12 * t.width * t.height) << "perfect packing, W H";
  ASSERT_EQ(a.n_walls(), 2);
  EXPECT_NEAR(a.wall_position(dem::biaxial_bottom), -y_lo, 1e-15) << "on the lowest vertex";
  EXPECT_NEAR(a.wall_position(dem::biaxial_top), y_hi, 1e-15) << "on the highest vertex";
  EXPECT_GT(s.height(), t.height + 0.1 * ell) << "the outline reaches out of the box";
  EXPECT_TRUE(s.membrane().parameters().unload_between_wall_contacts);

  // The box outline of the same cells and seed: whole cells with flat sides in [0, H].
  const dem::BiaxialSample b = dem::make_biaxial_sample(
      dem::BiaxialOutline::box, vp, dem::SimulationParameters(), dem::BiaxialOptions());
  EXPECT_NEAR(b.height(), t.height, 1e-15);
  EXPECT_FALSE(b.membrane().parameters().unload_between_wall_contacts);
  double moved = 0;
  for (int i = 0; i < std::min(a.n_grains(), b.assembly.n_grains()); ++i)
    moved = std::max(moved, (a.position(i) - b.assembly.position(i)).norm());
  EXPECT_GT(moved, 0.05 * ell) << "the two outlines must be different grain sets";

  EXPECT_EQ(dem::to_string(dem::BiaxialOutline::jagged), std::string("jagged"));
  EXPECT_EQ(dem::parse_biaxial_outline("--outline", "box"), dem::BiaxialOutline::box);
  try
    {
      dem::parse_biaxial_outline("--outline", "round");
      ADD_FAILURE() << "an unknown outline must be rejected";
    }
  catch (const dem::ParameterError &e)
    {
      const std::string m = e.what();
      EXPECT_NE(m.find("--outline"), std::string::npos) << m;
      EXPECT_NE(m.find("round"), std::string::npos) << m;
      EXPECT_NE(m.find("jagged, box"), std::string::npos) << m;
    }

  dem::CompressionOptions co;
  co.max_steps = 200000;
  const auto r = dem::compress_isotropically(s, co);
  ASSERT_TRUE(r.converged) << r.message << " after " << r.steps << " steps";
  EXPECT_NEAR(s.axial_stress(), p0, 2e-3 * p0);
  // The side membrane: its lateral loads balance (the walls are frictionless), and
  // (1/V) Σ x f_x is near p0 (not equal: the free notches along the walls leave out their
  // share of ∮ x dy, a few per cent on a 6×6 sample).
  double sxx = 0, fx = 0;
  int    top_contacts = 0, bottom_contacts = 0;
  for (const auto &f : s.membrane().boundary_forces())
    {
      sxx += f.point.x() * f.force.x();
      fx += f.force.x();
    }
  sxx /= s.membrane().enclosed_area();
  EXPECT_LT(std::abs(fx), 1e-3 * p0 * s.height()) << "net lateral load of the membrane";
  EXPECT_NEAR(-sxx, p0, 0.1 * p0);
  for (const auto &c : s.assembly.wall_contacts())
    (c.wall == dem::biaxial_top ? top_contacts : bottom_contacts) += 1;
  EXPECT_GE(top_contacts, 2) << "the top wall rests on the top grains";
  EXPECT_GE(bottom_contacts, 2) << "the bottom wall carries the bottom grains";
  std::cout << "jagged biaxial 6x6: height " << s.height() / ell << " l (box " << t.height / ell
            << " l), compression " << r.steps << " steps, wall contacts " << top_contacts
            << " top, " << bottom_contacts << " bottom, lateral " << -sxx / p0 << " p0, "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
            << " s\n";
}
