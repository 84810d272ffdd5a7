// L2 error rates against a manufactured elastic solution: ≈ p + 1 for FE_Q(p).
#include "linear_elastic.h"
#include "load_programme.h"
#include "solver.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace fem;
using dealii::Point;
using dealii::Tensor;

namespace
{
constexpr double A = 1e-3, B = 2e-3, E = 100e6, nu = 0.3;
const double     lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));

/// u = (A, B) sin(πx) sin(πy) on the unit square (zero on the boundary).
Tensor<1, 2> exact(const Point<2> &x)
{
  const double s = std::sin(M_PI * x[0]) * std::sin(M_PI * x[1]);
  Tensor<1, 2> u;
  u[0] = A * s;
  u[1] = B * s;
  return u;
}

/// b = −div σ(u) = −[(λ + μ) ∇(div u) + μ Δu].
Tensor<1, 2> body_force(const Point<2> &x, double)
{
  const double pi2 = M_PI * M_PI;
  const double s   = std::sin(M_PI * x[0]) * std::sin(M_PI * x[1]);
  const double cc  = std::cos(M_PI * x[0]) * std::cos(M_PI * x[1]);
  Tensor<1, 2> b;
  b[0] = -((lambda + mu) * (-A * pi2 * s + B * pi2 * cc) - 2. * mu * A * pi2 * s);
  b[1] = -((lambda + mu) * (A * pi2 * cc - B * pi2 * s) - 2. * mu * B * pi2 * s);
  return b;
}

double error_at(const unsigned int degree, const unsigned int refinements)
{
  LoadProgramme lp;
  lp.name             = "manufactured";
  lp.make_coarse_grid = [](dealii::Triangulation<2, 2> &tria) {
    dealii::GridGenerator::subdivided_hyper_rectangle(
        tria, {2, 2}, Point<2>(0., 0.), Point<2>(1., 1.), true);
  };
  lp.global_refinements = refinements;
  Stage st;
  st.name = "load";
  for (dealii::types::boundary_id id = 0; id < 4; ++id)
    st.dirichlet.push_back(
        {id, std::nullopt, true, true, [](const Point<2> &, double) { return Tensor<1, 2>(); }});
  st.body_force = body_force;
  lp.stages.push_back(st);
  SolverSettings s;
  s.degree  = degree;
  s.verbose = false;
  std::ostringstream log;
  QuasiStaticSolver  solver(MPI_COMM_WORLD, s, lp, std::make_shared<LinearElastic>(E, nu), log);
  const RunSummary   summary = solver.run();
  EXPECT_TRUE(summary.ok) << summary.status;
  return solver.l2_error(exact);
}
} // namespace

class ConvergenceRate : public ::testing::TestWithParam<unsigned int>
{
};

TEST_P(ConvergenceRate, L2ErrorDecaysAtOrderDegreePlusOne)
{
  const unsigned int  p = GetParam();
  std::vector<double> errors;
  for (unsigned int r = 2; r <= 5; ++r)
    errors.push_back(error_at(p, r));
  for (std::size_t k = 1; k < errors.size(); ++k)
    {
      const double rate = std::log2(errors[k - 1] / errors[k]);
      RecordProperty("rate_" + std::to_string(k), std::to_string(rate));
      std::cout << "Q" << p << " h/" << (8u << k) << ": L2 error " << errors[k] << ", rate " << rate
                << '\n';
      if (k + 1 == errors.size())
        EXPECT_NEAR(rate, p + 1., 0.1) << "asymptotic L2 rate of Q" << p;
      else
        EXPECT_GT(rate, p + 0.7) << "pre-asymptotic L2 rate of Q" << p;
    }
}

INSTANTIATE_TEST_SUITE_P(Degrees, ConvergenceRate, ::testing::Values(1u, 2u));
