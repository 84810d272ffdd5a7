// Patch test: a linear displacement field is reproduced exactly by Q1 and Q2
// on a distorted mesh (nodal values to round-off, constant stress).
#include "linear_elastic.h"
#include "load_programme.h"
#include "solver.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <cmath>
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

TEST_P(PatchTest, LinearFieldIsExactOnDistortedMesh)
{
  SolverSettings s;
  s.degree             = GetParam();
  s.verbose            = false;
  s.linear_solver      = LinearSolverType::direct;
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

INSTANTIATE_TEST_SUITE_P(Degrees, PatchTest, ::testing::Values(1u, 2u));
