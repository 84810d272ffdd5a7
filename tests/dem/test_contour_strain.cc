// RVE contour and contour strain (MODEL.md §6, thesis Eq. (5.18)): contours of square
// grids and Voronoi packings against hand values, the identity F = G − (1/V) ε S for
// affine centroid motion with rigid grain spin, a brute-force contour integral, and zero
// strain under rigid motions of the whole RVE.
#include "dem/contour_strain.h"
#include "dem/homogenization.h"
#include "dem/polygon.h"
#include "dem/rve_analysis.h"
#include "dem/voronoi_packing.h"
#include "dem_test_shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using dem::Mat2;
using dem::Vec2;
using namespace dem_test;

namespace
{
/// Relative difference |a − b|/|scale| in the max norm.
double rel_diff(const Mat2 &a, const Mat2 &b, double scale)
{
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

/// Grid of nx × ny squares of side s at spacing 1, centres (i, j); `skip` removes one.
struct Grid
{
  std::vector<int>               grains;
  std::vector<std::vector<Vec2>> polygons;
  std::vector<Vec2>              centroids;
};

Grid square_grid(int nx, int ny, double side, int skip = -1)
{
  Grid g;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      {
        const int id = j * nx + i;
        if (id == skip)
          continue;
        g.grains.push_back(id);
        g.centroids.emplace_back(i, j);
        g.polygons.push_back(rectangle(Vec2(i, j), side, side));
      }
  return g;
}

/// Affine centroid motion G x with the spin ω = (G21 − G12)/2 for every grain.
void affine_with_spin(const Mat2            &g,
                      const dem::RveContour &c,
                      int                    n_grains,
                      std::vector<Vec2>     &dx,
                      std::vector<double>   &dphi)
{
  dx.assign(n_grains, Vec2::Zero());
  dphi.assign(n_grains, 0.5 * (g(1, 0) - g(0, 1)));
  for (std::size_t k = 0; k < c.grains.size(); ++k)
    dx[c.grains[k]] = g * c.positions[k];
}

Mat2 identity_prediction(const Mat2 &g, const dem::RveContour &c)
{
  return g - dem::symmetric_part(g) * dem::contour_arm_moment(c) / c.volume;
}

/// ∮ u ⊗ n ds / V with each segment cut into n_sub pieces and u from the rigid motion of
/// the owner: Δx + Δφ × r (linear) or Δx + (R(Δφ) − I) r (finite).
Mat2 brute_force_gradient(const dem::RveContour     &c,
                          const std::vector<Vec2>   &dx,
                          const std::vector<double> &dphi,
                          int                        n_sub,
                          bool                       finite)
{
  std::vector<Vec2> centre(dx.size(), Vec2::Zero());
  for (std::size_t k = 0; k < c.grains.size(); ++k)
    centre[c.grains[k]] = c.positions[k];
  Mat2 f = Mat2::Zero();
  for (const dem::ContourSegment &s : c.segments)
    {
      const Vec2   d      = s.end - s.start;
      const double length = d.norm();
      const Vec2   n      = Vec2(d.y(), -d.x()) / length;
      for (int q = 0; q < n_sub; ++q)
        {
          const Vec2 x = s.start + d * ((q + 0.5) / n_sub);
          const Vec2 r = x - centre[s.owner];
          const Vec2 u =
              dx[s.owner] + (finite ? Vec2((dem::rotation(dphi[s.owner]) - Mat2::Identity()) * r)
                                    : dem::spin_cross(dphi[s.owner], r));
          f += u * n.transpose() * (length / n_sub);
        }
    }
  return f / c.volume;
}

Mat2 sample_gradient()
{
  Mat2 g;
  g << 1.3e-3, -2.1e-3, 0.4e-3, -0.7e-3;
  return g;
}

dem::VoronoiTessellation voronoi(int n, std::uint64_t seed)
{
  dem::VoronoiParameters p;
  p.cells_x   = n;
  p.cells_y   = n;
  p.cell_size = 0.01;
  p.seed      = seed;
  return dem::generate_voronoi_tessellation(p);
}
} // namespace

// 3 × 3 unit squares in contact: the contour is the outer square, 12 unit segments, V = 9,
// and S = Σ ℓ ⊗ N = 3 I (each outer edge has ℓ = N/2).
TEST(RveContour, SquareGridAgainstHandValues)
{
  const Grid g = square_grid(3, 3, 1.0);
  const auto c = dem::build_rve_contour(g.grains, g.polygons, g.centroids);
  EXPECT_EQ(c.n_loops, 1);
  EXPECT_EQ(c.n_holes, 0);
  ASSERT_EQ(c.segments.size(), 12u) << "one outer edge per boundary-grain side";
  EXPECT_NEAR(c.volume, 9.0, 1e-12);
  for (const auto &s : c.segments)
    {
      EXPECT_NEAR(s.normal.norm(), 1.0, 1e-12) << "segment of grain " << s.owner;
      EXPECT_NEAR((s.arm - 0.5 * s.normal).norm(), 0.0, 1e-12) << "ℓ = N/2 for grain " << s.owner;
      EXPECT_NE(s.owner, 4) << "the centre grain has no outer edge";
    }
  EXPECT_LT(rel_diff(dem::contour_arm_moment(c), 3.0 * Mat2::Identity(), 1.0), 1e-12);
  EXPECT_LT(rel_diff(dem::contour_position_moment(c), 9.0 * Mat2::Identity(), 9.0), 1e-14);
}

// Squares of side 1.002 at spacing 1 overlap by 0.002: the contour is the outer boundary
// of their union, a square of side 3.002 with V = 3.002².
TEST(RveContour, OverlappingSquaresGiveTheUnionBoundary)
{
  const double side = 1.002;
  const Grid   g    = square_grid(4, 3, side);
  const auto   c    = dem::build_rve_contour(g.grains, g.polygons, g.centroids);
  EXPECT_EQ(c.n_loops, 1);
  EXPECT_EQ(c.n_holes, 0);
  EXPECT_NEAR(c.volume, (3 + side) * (2 + side), 1e-12);
  EXPECT_EQ(c.segments.size(), 14u);
  EXPECT_LT(rel_diff(dem::contour_position_moment(c), c.volume * Mat2::Identity(), c.volume),
            1e-14);
}

// A ring of 8 squares: the inner loop is a pore and is dropped, V = 9 (pore enclosed).
TEST(RveContour, PoresAreEnclosed)
{
  const Grid g = square_grid(3, 3, 1.0, 4);
  const auto c = dem::build_rve_contour(g.grains, g.polygons, g.centroids);
  EXPECT_EQ(c.n_loops, 1);
  EXPECT_EQ(c.n_holes, 1);
  EXPECT_NEAR(c.volume, 9.0, 1e-12);
  EXPECT_EQ(c.segments.size(), 12u);
}

// The identity of MODEL.md §6 on squares and against the brute-force contour integral.
TEST(ContourStrain, AffineMotionWithSpinOnSquares)
{
  const Grid          g = square_grid(5, 4, 1.0);
  const auto          c = dem::build_rve_contour(g.grains, g.polygons, g.centroids);
  const Mat2          G = sample_gradient();
  std::vector<Vec2>   dx;
  std::vector<double> dphi;
  affine_with_spin(G, c, 20, dx, dphi);
  const Mat2 f = dem::contour_displacement_gradient(c, dx, dphi);
  EXPECT_LT(rel_diff(f, identity_prediction(G, c), G.norm()), 1e-12) << "F =\n" << f;
  EXPECT_GT(rel_diff(f, G, G.norm()), 1e-2) << "rigid grains: F differs from G";
  EXPECT_LT(rel_diff(brute_force_gradient(c, dx, dphi, 64, false), f, G.norm()), 1e-12);
}

// Rigid translation and rigid rotation of the whole RVE: dε = 0, F = ω [[0, −1], [1, 0]].
// With the rotation term of the wrong sign the rotation would give dε ≠ 0.
TEST(ContourStrain, RigidMotionsGiveZeroStrain)
{
  const auto        tess = voronoi(10, 3);
  std::vector<int>  ids(tess.cells.size());
  std::vector<Vec2> cents;
  for (std::size_t i = 0; i < tess.cells.size(); ++i)
    {
      ids[i] = static_cast<int>(i);
      cents.push_back(dem::centroid(tess.cells[i]));
    }
  // Interior cells only: the unwrapped cells tile the plane without gaps.
  std::vector<int>               grains;
  std::vector<std::vector<Vec2>> polys;
  std::vector<Vec2>              centres;
  const Vec2                     mid(0.05, 0.05);
  for (std::size_t i = 0; i < tess.cells.size(); ++i)
    if ((cents[i] - mid).norm() < 0.03)
      {
        grains.push_back(ids[i]);
        polys.push_back(tess.cells[i]);
        centres.push_back(cents[i]);
      }
  const auto c = dem::build_rve_contour(grains, polys, centres);
  ASSERT_EQ(c.n_loops, 1);
  const int n = static_cast<int>(tess.cells.size());

  std::vector<Vec2>   dx(n, Vec2(3e-5, -7e-5));
  std::vector<double> dphi(n, 0.0);
  const Mat2          ft = dem::contour_displacement_gradient(c, dx, dphi);
  EXPECT_LT(ft.cwiseAbs().maxCoeff(), 1e-15) << "translation: F =\n" << ft;

  const double omega = 2.5e-3;
  const Vec2   pivot(0.031, 0.077);
  for (std::size_t k = 0; k < c.grains.size(); ++k)
    {
      dx[c.grains[k]]   = dem::spin_cross(omega, c.positions[k] - pivot);
      dphi[c.grains[k]] = omega;
    }
  const Mat2 fr = dem::contour_displacement_gradient(c, dx, dphi);
  Mat2       spin;
  spin << 0, -omega, omega, 0;
  EXPECT_LT(rel_diff(dem::symmetric_part(fr), Mat2::Zero(), omega), 1e-12) << "rotation: F =\n"
                                                                           << fr;
  EXPECT_LT(rel_diff(fr, spin, omega), 1e-12) << "rotation: F =\n" << fr;

  std::vector<double> wrong_sign(n, -omega);
  const Mat2          fw = dem::contour_displacement_gradient(c, dx, wrong_sign);
  EXPECT_GT(rel_diff(dem::symmetric_part(fw), Mat2::Zero(), omega), 1e-2)
      << "the test must detect a sign error of the rotation term";
}

// A Voronoi RVE in an Assembly (not periodic, then periodic with the RVE straddling the
// cell corner): perfect packing, so V = Σ cell areas; the grains are moved affinely with
// spin through the assembly state and F = G − ε S/V; brute force agrees, also with
// finite grain rotations to O(ω²).
TEST(ContourStrain, VoronoiRveInAssembly)
{
  const auto tess = voronoi(14, 11);
  for (bool periodic : {false, true})
    {
      dem::Assembly a;
      for (const auto &cell : tess.cells)
        a.add_grain(cell);
      const Vec2 center = periodic ? Vec2(0.003, 0.138) : Vec2(0.07, 0.07);
      if (periodic)
        {
          Mat2 h;
          h << tess.width, 0, 0, tess.height;
          a.set_periodic_cell(h);
        }
      const double d   = 0.08;
      const auto   ref = dem::make_rve_reference(a, center, d);
      const auto  &c   = ref.contour;
      SCOPED_TRACE(periodic ? "periodic" : "open");
      ASSERT_EQ(c.n_loops, 1);
      EXPECT_EQ(c.n_holes, 0);
      EXPECT_GT(c.grains.size(), 40u);
      double area = 0;
      for (int g : c.grains)
        area += a.grain(g).area;
      EXPECT_NEAR(c.volume / area, 1.0, 1e-10) << "perfect packing: V = Σ grain areas";
      EXPECT_LT(rel_diff(dem::contour_position_moment(c), c.volume * Mat2::Identity(), c.volume),
                1e-12);
      const Mat2 s = dem::contour_arm_moment(c);
      EXPECT_GT(s.trace() / c.volume, 0.05) << "S/V is O(ℓ/d)";
      EXPECT_LT(s.trace() / c.volume, 0.5);
      // Every segment is on the outer boundary: just inside it lies its owner, just outside
      // no RVE grain.
      const double eps = 1e-7;
      for (const auto &seg : c.segments)
        {
          const Vec2 m = 0.5 * (seg.start + seg.end), n = seg.normal.normalized();
          int        inside_out = 0, inside_in = 0;
          for (int g : c.grains)
            {
              auto       v      = a.vertices(g);
              const Vec2 shift  = dem::nearest_image(a, a.position(g), center) - a.position(g);
              bool       in_out = true, in_in = true;
              for (std::size_t k = 0; k < v.size(); ++k)
                {
                  const Vec2 e = v[(k + 1) % v.size()] - v[k], q = v[k] + shift;
                  in_out = in_out && dem::cross(e, m + eps * n - q) > 0;
                  in_in  = in_in && dem::cross(e, m - eps * n - q) > 0;
                }
              inside_out += in_out;
              if (g == seg.owner)
                inside_in += in_in;
            }
          EXPECT_EQ(inside_out, 0) << "outside segment of grain " << seg.owner;
          EXPECT_EQ(inside_in, 1) << "inside segment of grain " << seg.owner;
        }

      const Mat2   G     = sample_gradient();
      const double omega = 0.5 * (G(1, 0) - G(0, 1));
      auto        &m     = a.grain_motion();
      for (int g = 0; g < a.n_grains(); ++g)
        {
          const Vec2 x  = dem::nearest_image(a, a.position(g), center);
          Vec2       xn = a.position(g) + G * (x - center);
          if (periodic)
            xn = Vec2(std::fmod(xn.x() + tess.width, tess.width),
                      std::fmod(xn.y() + tess.height, tess.height));
          m.d[0][3 * g]     = xn.x();
          m.d[0][3 * g + 1] = xn.y();
          m.d[0][3 * g + 2] += omega;
        }
      const Mat2 f = dem::contour_displacement_gradient(c, ref.configuration, a);
      // F is invariant under a shift of the origin of the affine field (Σ N^β = 0).
      EXPECT_LT(rel_diff(f, identity_prediction(G, c), G.norm()), 1e-12) << "F =\n" << f;
      EXPECT_LT(
          rel_diff(dem::contour_strain(c, ref.configuration, a), dem::symmetric_part(f), G.norm()),
          1e-15);

      std::vector<Vec2>   dx;
      std::vector<double> dphi;
      dem::grain_increments(ref.configuration, a, dx, dphi);
      EXPECT_LT(rel_diff(brute_force_gradient(c, dx, dphi, 32, false), f, G.norm()), 1e-12);
      EXPECT_LT(rel_diff(brute_force_gradient(c, dx, dphi, 32, true), f, G.norm()), 10 * omega)
          << "finite rotations differ at O(ω²)";
    }
}

// Voronoi cells enlarged by 1.5 % about their centroids and turned at random overlap
// their neighbours: the contour still closes and the identity holds.
TEST(ContourStrain, OverlappingVoronoiGrains)
{
  const auto                     tess = voronoi(12, 7);
  std::vector<int>               grains;
  std::vector<std::vector<Vec2>> polys;
  std::vector<Vec2>              centres;
  std::uint64_t                  state   = 12345;
  auto                           uniform = [&state]() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  double area = 0;
  for (std::size_t i = 0; i < tess.cells.size(); ++i)
    {
      const Vec2 c = dem::centroid(tess.cells[i]);
      if ((c - Vec2(0.06, 0.06)).norm() >= 0.035)
        continue;
      const dem::Mat2   r = 1.015 * dem::rotation(0.02 * (uniform() - 0.5));
      std::vector<Vec2> p;
      for (const Vec2 &v : tess.cells[i])
        p.push_back(c + r * (v - c));
      grains.push_back(static_cast<int>(i));
      polys.push_back(p);
      centres.push_back(c);
      area += std::abs(dem::signed_area(p));
    }
  const auto c = dem::build_rve_contour(grains, polys, centres);
  EXPECT_EQ(c.n_loops, 1);
  EXPECT_GT(c.volume, 0.9 * area);
  EXPECT_LT(c.volume, area) << "overlaps make the union smaller than Σ areas";
  // Area of the union by counting the points of a fine grid inside any polygon.
  const int    n_grid = 800;
  const double x0 = 0.06 - 0.05, h = 0.1 / n_grid;
  long         inside = 0;
  for (int ix = 0; ix < n_grid; ++ix)
    for (int iy = 0; iy < n_grid; ++iy)
      {
        const Vec2 x(x0 + (ix + 0.5) * h, x0 + (iy + 0.5) * h);
        for (const auto &p : polys)
          {
            bool in = true;
            for (std::size_t k = 0; k < p.size() && in; ++k)
              in = dem::cross(p[(k + 1) % p.size()] - p[k], x - p[k]) >= 0;
            if (in)
              {
                ++inside;
                break;
              }
          }
      }
  EXPECT_NEAR(c.volume / (inside * h * h), 1.0, 2e-3) << "V = area of the union (no pores)";
  EXPECT_LT(rel_diff(dem::contour_position_moment(c), c.volume * Mat2::Identity(), c.volume),
            1e-12);
  const Mat2          G = sample_gradient();
  std::vector<Vec2>   dx;
  std::vector<double> dphi;
  affine_with_spin(G, c, static_cast<int>(tess.cells.size()), dx, dphi);
  const Mat2 f = dem::contour_displacement_gradient(c, dx, dphi);
  EXPECT_LT(rel_diff(f, identity_prediction(G, c), G.norm()), 1e-12) << "F =\n" << f;
  EXPECT_LT(rel_diff(brute_force_gradient(c, dx, dphi, 16, false), f, G.norm()), 1e-12);
}

// Arbitrary independent rigid motions of the grains: formula and brute-force contour
// integral agree; the translation part alone gives (1/V) Σ Δx^α ⊗ N^β.
TEST(ContourStrain, ArbitraryGrainMotionsMatchBruteForce)
{
  const auto    tess = voronoi(10, 21);
  dem::Assembly a;
  for (const auto &cell : tess.cells)
    a.add_grain(cell);
  const auto                       c = dem::select_rve(a, Vec2(0.05, 0.05), 0.06);
  std::mt19937_64                  rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Vec2>                dx(a.n_grains());
  std::vector<double>              dphi(a.n_grains()), zero(a.n_grains(), 0.0);
  for (int g = 0; g < a.n_grains(); ++g)
    {
      dx[g]   = 1e-5 * Vec2(normal(rng), normal(rng));
      dphi[g] = 1e-3 * normal(rng);
    }
  const Mat2 f = dem::contour_displacement_gradient(c, dx, dphi);
  EXPECT_LT(rel_diff(brute_force_gradient(c, dx, dphi, 40, false), f, f.norm()), 1e-12);
  Mat2 translation = Mat2::Zero();
  for (const auto &s : c.segments)
    translation += dx[s.owner] * s.normal.transpose();
  EXPECT_LT(
      rel_diff(dem::contour_displacement_gradient(c, dx, zero), translation / c.volume, f.norm()),
      1e-14);
}

// RveState of a perfect periodic Voronoi packing: void ratio 0 for the cell and the RVE,
// zero strain against itself, volume equal to the reference contour.
TEST(RveState, PerfectPackingAtRest)
{
  const auto    tess = voronoi(12, 5);
  dem::Assembly a;
  for (const auto &cell : tess.cells)
    a.add_grain(cell);
  Mat2 h;
  h << tess.width, 0, 0, tess.height;
  a.set_periodic_cell(h);
  ASSERT_TRUE(a.step().ok());
  const auto ref = dem::make_rve_reference(a, Vec2(0.06, 0.06), 0.07);
  const auto st  = dem::rve_state(a, ref, 4.0);
  EXPECT_NEAR(st.volume / ref.contour.volume, 1.0, 1e-12);
  EXPECT_LT(st.strain.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(st.void_ratio.void_ratio, 0.0, 1e-9);
  EXPECT_NEAR(dem::cell_void_ratio(a).void_ratio, 0.0, 1e-9);
  EXPECT_NEAR(dem::cell_void_ratio(a).volume_fraction, 1.0, 1e-9);
  const auto e = dem::void_ratio(1.28, 1.0, 0.0);
  EXPECT_NEAR(e.void_ratio, 0.28, 1e-15);
  EXPECT_NEAR(dem::void_ratio(1.0, 1.1, 0.1).void_ratio, 0.0, 1e-15) << "overlaps are subtracted";
  EXPECT_THROW(dem::void_ratio(1.0, 0.1, 0.1), std::invalid_argument);
}

// Voronoi cells enlarged by 1 % overlap all their neighbours: the RVE's void ratio is
// that of the union of its grains (≈ 0, only triple overlaps remain), the coordination is
// close to the mean edge count 6, the fabric nearly isotropic, and the stress is the
// branch-vector sum over the RVE grains divided by the current contour volume.
TEST(RveState, OverlappingPeriodicPacking)
{
  const auto    tess = voronoi(12, 9);
  dem::Assembly a;
  for (const auto &cell : tess.cells)
    {
      const Vec2        c = dem::centroid(cell);
      std::vector<Vec2> v;
      for (const Vec2 &p : cell)
        v.push_back(c + 1.01 * (p - c));
      a.add_grain(v);
    }
  Mat2 h;
  h << tess.width, 0, 0, tess.height;
  a.set_periodic_cell(h);
  ASSERT_TRUE(a.step().ok());
  const auto ref = dem::make_rve_reference(a, Vec2(0.0, 0.06), 0.08);
  ASSERT_EQ(ref.contour.n_loops, 1);
  const auto st = dem::rve_state(a, ref, 6.0);
  EXPECT_GE(st.void_ratio.void_ratio, 0.0);
  EXPECT_LT(st.void_ratio.void_ratio, 1e-3) << "the union of the grains fills the contour";
  EXPECT_GT(st.void_ratio.overlap_area, 0.0);
  const auto cell_e = dem::cell_void_ratio(a);
  EXPECT_NEAR(cell_e.void_ratio, 0.0, 1e-3);
  EXPECT_NEAR(st.coordination, 6.0, 0.5);
  EXPECT_LT(std::abs(st.fabric.a1), 0.2);
  EXPECT_NEAR(st.fabric.a0, st.coordination / 6.0, 1e-15);
  EXPECT_LT(st.strain.cwiseAbs().maxCoeff(), 1e-15);
  const Mat2 s = dem::branch_vector_stress(a, ref.contour.grains, st.volume);
  EXPECT_LT(rel_diff(st.stress, s, s.norm()), 1e-15);
  EXPECT_LT(st.stress.trace(), 0.0) << "overlaps push the grains apart: compression";
}
