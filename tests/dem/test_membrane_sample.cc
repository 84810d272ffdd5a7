// The thesis's envelope sample (MODEL.md §7): the jagged perfect packing cut from a periodic
// tessellation (area identity, no overlaps, an outline that is not a rectangle), the contour
// strain of the whole sample under rigid motions (MODEL.md §6: sym F sees neither a
// translation nor an infinitesimal rotation), and the stress of a membrane sample at rest.
#include "dem/contour_strain.h"
#include "dem/membrane_sample.h"
#include "dem/packing.h"
#include "dem/polygon.h"
#include "dem/polygon_intersection.h"
#include "dem/voronoi_packing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using dem::Mat2;
using dem::Vec2;

namespace
{
dem::VoronoiTessellation periodic_tessellation(int n, std::uint64_t seed)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = n;
  vp.seed                 = seed;
  return dem::generate_voronoi_tessellation(vp);
}
} // namespace

TEST(JaggedPacking, AreaIdentityNoOverlapsJaggedOutline)
{
  for (std::uint64_t seed : {1u, 2u, 7u})
    {
      const dem::VoronoiTessellation       t     = periodic_tessellation(10, seed);
      const std::vector<std::vector<Vec2>> cells = dem::jagged_cells(t);
      const double                         box   = t.width * t.height;
      ASSERT_EQ(cells.size(), t.cells.size()) << "each cell taken once";
      double area = 0;
      double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
      for (const std::vector<Vec2> &c : cells)
        {
          area += dem::signed_area(c);
          const Vec2 g = dem::centroid(c);
          EXPECT_TRUE(g.x() >= 0 && g.x() < t.width && g.y() >= 0 && g.y() < t.height)
              << "the image whose centroid lies in the box";
          for (const Vec2 &v : c)
            {
              x_lo = std::min(x_lo, v.x()), x_hi = std::max(x_hi, v.x());
              y_lo = std::min(y_lo, v.y()), y_hi = std::max(y_hi, v.y());
            }
        }
      EXPECT_NEAR(area, box, 1e-12 * box) << "a perfect packing of area W H, seed " << seed;
      // No two grains overlap (any overlap is rounding, far below 1e-12 ℓ²).
      double worst = 0;
      for (std::size_t i = 0; i < cells.size(); ++i)
        for (std::size_t j = i + 1; j < cells.size(); ++j)
          {
            dem::ConvexOverlap ov;
            if (dem::intersect_convex(cells[i].data(),
                                      static_cast<int>(cells[i].size()),
                                      cells[j].data(),
                                      static_cast<int>(cells[j].size()),
                                      ov))
              worst =
                  std::max(worst, std::abs(dem::signed_area(ov.vertices.data(), ov.n_vertices)));
          }
      EXPECT_LT(worst, 1e-12 * t.cell_size * t.cell_size) << "seed " << seed;
      // Jagged: cells on the sides reach out of the box (no clipping), so the bounding box
      // is larger than the box while the area is exactly the box's.
      const double bbox = (x_hi - x_lo) * (y_hi - y_lo);
      EXPECT_GT(bbox, 1.05 * box) << "outline is not the rectangle, seed " << seed;
      EXPECT_LT(x_lo, -0.05 * t.cell_size);
      EXPECT_GT(y_hi, t.height + 0.05 * t.cell_size);

      const dem::Assembly a = dem::make_jagged_packing(t, dem::SimulationParameters());
      EXPECT_EQ(a.n_grains(), static_cast<int>(cells.size()));
      EXPECT_FALSE(a.periodic());
      EXPECT_EQ(a.n_walls(), 0);
    }
}

TEST(ContourGauge, RigidMotionOfTheWholeSampleGivesNoStrain)
{
  // Translation: sym F = 0 to rounding. Rotation by ω about any point: F is skew to first
  // order, sym F = −ω²/2 I + O(ω³) (the formula is linear in the increments, MODEL.md §6).
  const dem::Assembly a =
      dem::make_jagged_packing(periodic_tessellation(6, 3), dem::SimulationParameters());
  const dem::ContourGauge gauge = dem::whole_sample_gauge(a);
  ASSERT_EQ(gauge.contour.n_loops, 1) << "one outer loop round the whole sample";
  EXPECT_NEAR(gauge.contour.volume, 36 * 1e-4, 1e-12) << "the gauge encloses W H";
  for (const double omega : {0.0, 1e-5, 1e-3})
    {
      dem::Assembly     b = a;
      dem::MotionState &m = b.grain_motion();
      const Vec2        c(0.013, -0.02), shift(2.5e-4, -1.0e-4);
      const double      co = std::cos(omega), si = std::sin(omega);
      for (int g = 0; g < b.n_grains(); ++g)
        {
          const Vec2 r      = a.position(g) - c;
          const Vec2 x      = c + Vec2(co * r.x() - si * r.y(), si * r.x() + co * r.y()) + shift;
          m.d[0][3 * g]     = x.x();
          m.d[0][3 * g + 1] = x.y();
          m.d[0][3 * g + 2] = a.orientation(g) + omega;
        }
      const Mat2 eps = dem::contour_strain(gauge.contour, gauge.reference, b);
      const Mat2 f   = dem::contour_displacement_gradient(gauge.contour, gauge.reference, b);
      EXPECT_LT(eps.cwiseAbs().maxCoeff(), 0.5 * omega * omega * 1.01 + 1e-12)
          << "omega " << omega << ": rigid motion seen as strain " << eps;
      EXPECT_NEAR(f(1, 0) - f(0, 1), 2 * omega, 1e-3 * omega + 1e-12) << "the spin is skew";
      const Vec2 e = dem::gauge_strain(gauge, b);
      EXPECT_LT(e.norm(), omega * omega + 1e-12);
    }
}

TEST(MembraneSample, StressAtRestIsTheAppliedStress)
{
  // A 4×4 jagged packing in the membrane at σ1ᶜ = 200 kPa, σ2ᶜ = 120 kPa relaxes to its
  // criteria; the branch-vector stress with the membrane share then equals the applied
  // diag(−σ2ᶜ, −σ1ᶜ) within the stress tolerance.
  dem::MembraneSample s =
      dem::make_membrane_sample(periodic_tessellation(4, 5), dem::SimulationParameters());
  s.set_applied_pq(Vec2::Zero());
  const dem::RelaxationCriteria crit{160.0, 0.01, 0.01, 1e-3, 50, 400000};
  const dem::StressRampResult   r = dem::ramp_stress(s, Vec2(160e3, 40e3), 0.02, crit);
  EXPECT_EQ(s.membrane().parameters().axial_stress, 200e3);
  EXPECT_EQ(s.membrane().parameters().lateral_stress, 120e3);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_FALSE(s.membrane().frozen()) << "the ramp unfreezes the point set it froze";
  const Mat2 sigma = dem::membrane_sample_stress(s);
  EXPECT_NEAR(sigma(0, 0), -120e3, 1.6);
  EXPECT_NEAR(sigma(1, 1), -200e3, 1.6);
  EXPECT_NEAR(sigma(0, 1), 0.0, 1.6);
  EXPECT_EQ(s.membrane().status(), dem::MembraneStatus::ok) << s.membrane().message();
}
