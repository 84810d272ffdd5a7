// Volumetric strain (fem/README.md, "Volumetric strain", "One material point per cell"): the
// mean-dilatation (B-bar) element and the one-point element with hourglass stabilisation
// against Lamé's thick cylinder under internal pressure, whose in-plane mean stress is
// uniform (the patch tests of both are in test_patch.cc).
#include "linear_elastic.h"
#include "load_programme.h"
#include "solver.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

using namespace fem;
using dealii::Point;
using dealii::Tensor;

namespace
{
constexpr double inner_radius = 1., outer_radius = 2., pressure = 1e5, youngs_modulus = 100e6;

/// Lamé's plane-strain thick cylinder, inner pressure p, free outside:
/// u_r = (1 + ν) p a² / (E (b² − a²)) ((1 − 2ν) r + b² / r); σ_rr + σ_θθ = 2 p a² / (b² − a²).
Tensor<1, 2> lame_displacement(const Point<2> &x, const double nu)
{
  const double a2 = inner_radius * inner_radius, b2 = outer_radius * outer_radius;
  const double r = x.norm();
  const double ur =
      (1. + nu) * pressure * a2 / (youngs_modulus * (b2 - a2)) * ((1. - 2. * nu) * r + b2 / r);
  return (ur / r) * Tensor<1, 2>(x);
}

double lame_mean_stress()
{
  const double a2 = inner_radius * inner_radius, b2 = outer_radius * outer_radius;
  return pressure * a2 / (b2 - a2); // (σ_rr + σ_θθ) / 2, tension positive
}

/// A quarter of the cylinder on nr × nt cells (vertices on the circles, straight edges):
/// boundary 0 the inner circle (pressure), 1 the outer (free), 2 the x-axis (u_y = 0),
/// 3 the y-axis (u_x = 0).
LoadProgramme quarter_cylinder(const unsigned int nr, const unsigned int nt)
{
  LoadProgramme lp;
  lp.name             = "thick cylinder";
  lp.make_coarse_grid = [nr, nt](dealii::Triangulation<2, 2> &tria) {
    dealii::GridGenerator::subdivided_hyper_rectangle(
        tria, {nr, nt}, Point<2>(inner_radius, 0.), Point<2>(outer_radius, 0.5 * M_PI), true);
    dealii::GridTools::transform(
        [](const Point<2> &p) { return Point<2>(p[0] * std::cos(p[1]), p[0] * std::sin(p[1])); },
        tria);
  };
  Stage st;
  st.name  = "pressure";
  auto nil = [](const Point<2> &, double) { return Tensor<1, 2>(); };
  st.dirichlet.push_back({2, std::nullopt, false, true, nil});
  st.dirichlet.push_back({3, std::nullopt, true, false, nil});
  st.tractions.push_back({0, [](const Point<2> &x, const double l) {
                            return (l * pressure / x.norm()) * Tensor<1, 2>(x); // −p n, n = −x/r
                          }});
  lp.stages.push_back(st);
  return lp;
}

struct CylinderResult
{
  double displacement_error = 0.; ///< |u_h − u|_L2 / |u|_L2 [-]
  double mean_stress_spread = 0.; ///< max over the points |(σxx + σyy)/2 − exact| / exact [-]
};

CylinderResult run_cylinder(const double       nu,
                            const unsigned int degree,
                            const bool         mean_dilatation,
                            const double       hourglass_shear_modulus = 0.)
{
  SolverSettings s;
  s.degree                  = degree;
  s.mean_dilatation         = mean_dilatation;
  s.one_point_per_cell      = hourglass_shear_modulus > 0.;
  s.hourglass_shear_modulus = hourglass_shear_modulus;
  s.verbose                 = false;
  s.progress                = false;
  s.linear_solver           = LinearSolverType::direct;
  std::ostringstream log;
  QuasiStaticSolver  solver(MPI_COMM_WORLD,
                           s,
                           quarter_cylinder(8, 16),
                           std::make_shared<LinearElastic>(youngs_modulus, nu),
                           log);
  const RunSummary   summary = solver.run();
  EXPECT_TRUE(summary.ok) << summary.status;
  EXPECT_EQ(summary.mean_dilatation, mean_dilatation);
  // |u|_L2 of the quarter: (π/2) ∫ u_r² r dr, midpoint rule on 4000 intervals
  double norm2 = 0.;
  for (int k = 0; k < 4000; ++k)
    {
      const double r = inner_radius + (k + 0.5) * (outer_radius - inner_radius) / 4000.;
      norm2 += lame_displacement(Point<2>(r, 0.), nu).norm_square() * r;
    }
  norm2 *= 0.5 * M_PI * (outer_radius - inner_radius) / 4000.;
  CylinderResult res;
  res.displacement_error = solver.l2_error([nu](const Point<2> &x) {
    return lame_displacement(x, nu);
  }) / std::sqrt(norm2);
  for (const Voigt &sigma : solver.committed_stresses())
    res.mean_stress_spread =
        std::max(res.mean_stress_spread,
                 std::abs(0.5 * (sigma[0] + sigma[1]) - lame_mean_stress()) / lame_mean_stress());
  return res;
}
} // namespace

// Nearly incompressible (ν = 0.4999): fully integrated Q1 locks (the displacement far too
// small) and its mean stress oscillates from point to point; the mean-dilatation Q1 gives
// Lamé's displacement to the discretisation error and a nearly uniform mean stress.
TEST(VolumetricStrain, MeanDilatationQ1DoesNotLockOnLamesCylinder)
{
  const CylinderResult full = run_cylinder(0.4999, 1, false);
  const CylinderResult bbar = run_cylinder(0.4999, 1, true);
  std::cout << "[ figures  ] nu 0.4999 Q1: displacement error full " << full.displacement_error
            << ", mean dilatation " << bbar.displacement_error << "; mean-stress spread full "
            << full.mean_stress_spread << ", mean dilatation " << bbar.mean_stress_spread << '\n';
  EXPECT_GT(full.displacement_error, 0.3) << "full Q1 should lock at nu = 0.4999";
  EXPECT_GT(full.mean_stress_spread, 1.) << "full Q1's pressure should oscillate";
  EXPECT_LT(bbar.displacement_error, 0.01);
  EXPECT_LT(bbar.mean_stress_spread, 0.1);
}

// Compressible (ν = 0.3): both elements converge; mean dilatation changes the error little.
TEST(VolumetricStrain, MeanDilatationKeepsTheCompressibleSolution)
{
  const CylinderResult full = run_cylinder(0.3, 1, false);
  const CylinderResult bbar = run_cylinder(0.3, 1, true);
  std::cout << "[ figures  ] nu 0.3 Q1: displacement error full " << full.displacement_error
            << ", mean dilatation " << bbar.displacement_error << '\n';
  EXPECT_LT(full.displacement_error, 0.01);
  EXPECT_LT(bbar.displacement_error, 0.01);
}

// Q2 with mean dilatation (Q2–P0) does not lock either.
TEST(VolumetricStrain, MeanDilatationQ2DoesNotLock)
{
  const CylinderResult bbar = run_cylinder(0.4999, 2, true);
  std::cout << "[ figures  ] nu 0.4999 Q2 mean dilatation: displacement error "
            << bbar.displacement_error << ", mean-stress spread " << bbar.mean_stress_spread
            << '\n';
  EXPECT_LT(bbar.displacement_error, 0.01);
  EXPECT_LT(bbar.mean_stress_spread, 0.1);
}

// One material point per cell (the cell's mean strain) with the hourglass stabilisation: no
// locking at ν = 0.4999, and the answer hardly depends on the stabilisation's modulus over
// two decades (it acts on the hourglass modes only).
TEST(VolumetricStrain, OnePointPerCellDoesNotLockAndBarelyFeelsTheHourglassModulus)
{
  const double g = youngs_modulus / (2. * (1. + 0.4999));
  for (const double f : {1e-3, 1e-2, 1e-1})
    {
      const CylinderResult one = run_cylinder(0.4999, 1, false, f * g);
      std::cout << "[ figures  ] nu 0.4999 Q1 one point, G_hg = " << f << " G: displacement error "
                << one.displacement_error << ", mean-stress spread " << one.mean_stress_spread
                << '\n';
      EXPECT_LT(one.displacement_error, 0.01) << "G_hg = " << f << " G";
      EXPECT_LT(one.mean_stress_spread, 0.1) << "G_hg = " << f << " G";
    }
}

// The one-point element is Q1 only and needs a positive hourglass modulus: refused by name.
TEST(VolumetricStrain, OnePointPerCellRefusesQ2AndAMissingHourglassModulus)
{
  auto construct = [](const unsigned int degree, const double g) {
    SolverSettings s;
    s.degree                  = degree;
    s.one_point_per_cell      = true;
    s.hourglass_shear_modulus = g;
    s.verbose                 = false;
    std::ostringstream log;
    QuasiStaticSolver  solver(MPI_COMM_WORLD,
                             s,
                             quarter_cylinder(2, 2),
                             std::make_shared<LinearElastic>(youngs_modulus, 0.3),
                             log);
  };
  EXPECT_THROW(construct(2, 1e6), std::invalid_argument);
  EXPECT_THROW(construct(1, 0.), std::invalid_argument);
  EXPECT_NO_THROW(construct(1, 1e6));
}
