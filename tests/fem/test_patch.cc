// Patch test: a linear displacement field is reproduced exactly by Q1 and Q2
// on a distorted mesh (nodal values to round-off, constant stress).
#include "linear_elastic.h"
#include "load_programme.h"
#include "sheared_block.h"
#include "solver.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <sstream>

using namespace fem;
using dealii::Point;
using dealii::Tensor;

namespace
{
Tensor<1, 2> linear_field(const Point<2> &x)
{
  Tensor<1, 2> u;
  u[0] = 1e-3 + 2e-3 * x[0] - 1e-3 * x[1];
  u[1] = -5e-4 + 3e-3 * x[0] + 4e-3 * x[1];
  return u;
}

LoadProgramme patch_problem()
{
  LoadProgramme lp;
  lp.name             = "patch";
  lp.make_coarse_grid = [](dealii::Triangulation<2, 2> &tria) {
    dealii::GridGenerator::subdivided_hyper_rectangle(
        tria, {5, 4}, Point<2>(0., 0.), Point<2>(1.25, 1.), true);
    dealii::GridTools::transform(
        [](const Point<2> &p) {
          const double s = std::sin(M_PI * p[0] / 1.25) * std::sin(M_PI * p[1]);
          return Point<2>(p[0] + 0.09 * s * std::cos(3. * p[1]),
                          p[1] + 0.08 * s * std::sin(4. * p[0]));
        },
        tria);
  };
  Stage st;
  st.name = "patch";
  for (dealii::types::boundary_id id = 0; id < 4; ++id)
    st.dirichlet.push_back({id, std::nullopt, true, true, [](const Point<2> &x, double l) {
                              return l * linear_field(x);
                            }});
  lp.stages.push_back(st);
  return lp;
}
} // namespace

class PatchTest : public ::testing::TestWithParam<unsigned int>
{
};

namespace
{
void expect_patch_exact(const unsigned int degree,
                        const bool         mean_dilatation,
                        const bool         one_point = false)
{
  SolverSettings s;
  s.degree                  = degree;
  s.mean_dilatation         = mean_dilatation;
  s.one_point_per_cell      = one_point;
  s.hourglass_shear_modulus = one_point ? 1e6 : 0.;
  s.verbose                 = false;
  s.linear_solver           = LinearSolverType::direct;
  const double       E = 100e6, nu = 0.3;
  std::ostringstream log;
  QuasiStaticSolver  solver(
      MPI_COMM_WORLD, s, patch_problem(), std::make_shared<LinearElastic>(E, nu), log);
  const RunSummary summary = solver.run();
  ASSERT_TRUE(summary.ok) << summary.status;
  EXPECT_LT(solver.max_nodal_error(linear_field), 1e-13) << "nodal values of Q" << s.degree;
  EXPECT_LT(solver.l2_error(linear_field), 1e-13) << "L2 error of Q" << s.degree;
  const Voigt eps{{2e-3, 4e-3, -1e-3 + 3e-3}};
  const Voigt sigma = plane_strain_stiffness(E, nu) * eps;
  EXPECT_LT(solver.max_stress_error(sigma), 1e-9 * sigma.norm())
      << "constant stress of Q" << s.degree;
}
} // namespace

TEST_P(PatchTest, LinearFieldIsExactOnDistortedMesh)
{
  expect_patch_exact(GetParam(), false);
}

// A uniform strain has θ̄ = θ at every point: the mean-dilatation element passes the patch test.
TEST_P(PatchTest, LinearFieldIsExactWithMeanDilatation)
{
  expect_patch_exact(GetParam(), true);
}

// One material point per cell: the cell's mean strain of a linear field is its strain, and
// the hourglass stabilisation is zero on it (Q1 only).
TEST(PatchTestOnePoint, LinearFieldIsExactWithOnePointPerCell)
{
  expect_patch_exact(1, false, true);
}

INSTANTIATE_TEST_SUITE_P(Degrees, PatchTest, ::testing::Values(1u, 2u));

namespace
{
RunSummary run_block(const LoadProgramme &lp, const unsigned int degree, std::vector<double> *u)
{
  SolverSettings s;
  s.degree        = degree;
  s.verbose       = false;
  s.linear_solver = LinearSolverType::direct;
  std::ostringstream log;
  QuasiStaticSolver solver(MPI_COMM_WORLD, s, lp, std::make_shared<LinearElastic>(100e6, 0.3), log);
  const RunSummary  summary = solver.run();
  if (u)
    *u = solver.owned_solution();
  return summary;
}
} // namespace

// A platen on a sledge (TieCondition): the tied boundary translates as one rigid body with no
// net force along the tie. Its displacement field must equal that of the same problem with
// the sledge's displacement prescribed uniformly, whose reaction along x is then zero; a
// fixed top instead carries part of the body force.
TEST_P(PatchTest, SledgeTranslatesRigidlyWithoutForce)
{
  const unsigned int  degree = GetParam();
  const double        total  = 1e5 * 1. * 1.; // b_x W H [N/m]
  std::vector<double> tied, prescribed;
  const RunSummary    sledge = run_block(sheared_block(true, std::nullopt), degree, &tied);
  ASSERT_TRUE(sledge.ok) << sledge.status;
  const double shift = sledge.steps.back().boundary_displacement;
  EXPECT_GT(shift, 1e-4) << "the sledge did not move";
  EXPECT_LT(std::abs(sledge.steps.back().reaction_force), 1e-9 * total)
      << "net x-force on the sledge";
  const RunSummary uniform = run_block(sheared_block(true, shift), degree, &prescribed);
  ASSERT_TRUE(uniform.ok) << uniform.status;
  ASSERT_EQ(tied.size(), prescribed.size());
  double diff = 0., norm = 0.;
  for (std::size_t i = 0; i < tied.size(); ++i)
    {
      diff = std::max(diff, std::abs(tied[i] - prescribed[i]));
      norm = std::max(norm, std::abs(prescribed[i]));
    }
  EXPECT_LT(diff, 1e-10 * norm) << "the tied field is not the uniformly shifted one";
  EXPECT_LT(std::abs(uniform.steps.back().reaction_force), 1e-8 * total)
      << "the prescribed uniform shift needs a force: the sledge's shift is not force-free";
  const RunSummary fixed = run_block(sheared_block(false, std::nullopt), degree, nullptr);
  ASSERT_TRUE(fixed.ok) << fixed.status;
  EXPECT_LT(fixed.steps.back().reaction_force, -0.1 * total)
      << "a fixed top carries part of the body force";
}
