// Newton convergence with the elasto-plastic law on a rough-platen biaxial
// test: asymptotically quadratic with the consistent tangent once the pattern
// of plastically loading quadrature points stops changing; the elastic tangent
// converges linearly and needs more iterations (the measured slowdown is printed).
#include "elastoplastic.h"
#include "load_programme.h"
#include "response_table.h"
#include "solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <sstream>

using namespace fem;

namespace
{
std::shared_ptr<const Material> material()
{
  const auto table = std::make_shared<const ResponseTable>(
      ResponseTable::read(FEM_EXAMPLES_DIR "/elastoplastic_table.csv"));
  ElastoplasticSettings s;
  s.substep_tolerance = 1e-7;
  s.maximum_substeps  = 100000;
  return std::make_shared<Elastoplastic>(table, s);
}

RunSummary run(const TangentKind tangent, std::string &log_text)
{
  BiaxialSetup b;
  b.cells_x      = 4;
  b.cells_y      = 8;
  b.axial_strain = 0.006;
  b.axial_steps  = 3;
  SolverSettings s;
  s.degree                = 2;
  s.tangent               = tangent;
  s.linear_solver         = LinearSolverType::direct;
  s.newton_max_iterations = 200;
  s.newton_tolerance      = 1e-10;
  s.line_search           = false;
  std::ostringstream log;
  QuasiStaticSolver  solver(MPI_COMM_WORLD, s, make_biaxial(b), material(), log);
  const RunSummary   summary = solver.run();
  log_text                   = log.str();
  return summary;
}

unsigned int total_iterations(const RunSummary &s)
{
  unsigned int n = 0;
  for (const auto &r : s.steps)
    n += r.newton_iterations;
  return n;
}
} // namespace

TEST(NewtonElastoplastic, ConsistentTangentConvergesQuadratically)
{
  std::string      log;
  const RunSummary consistent = run(TangentKind::consistent, log);
  ASSERT_TRUE(consistent.ok) << consistent.status << '\n' << log;
  ASSERT_EQ(consistent.steps.size(), 3u) << "no step cuts expected\n" << log;
  unsigned int checked = 0;
  for (const StepRecord &step : consistent.steps)
    {
      const auto &r = step.residual_norms;
      std::cout << "step residuals:";
      for (const double x : r)
        std::cout << ' ' << x;
      std::cout << '\n';
      // iterations k ≥ 2 whose residual was evaluated with an unchanged pattern
      for (std::size_t k = 2; k + 1 < r.size(); ++k)
        {
          if (step.pattern_changes[k] != 0 || step.pattern_changes[k + 1] != 0)
            continue;
          if (r[k + 1] < 1e-6 || r[k] > 1e-1 * r[1])
            continue; // below the round-off floor or not yet asymptotic
          const double order = std::log(r[k + 1] / r[k]) / std::log(r[k] / r[k - 1]);
          std::cout << "  observed order at iteration " << k << ": " << order << '\n';
          EXPECT_GT(order, 1.7) << "quadratic convergence at iteration " << k;
          ++checked;
        }
      EXPECT_LE(step.newton_iterations, 8u) << "consistent tangent iterations per step";
    }
  EXPECT_GE(checked, 1u) << "at least one asymptotic pair was measured";

  const RunSummary elastic = run(TangentKind::elastic, log);
  ASSERT_TRUE(elastic.ok) << elastic.status << '\n' << log;
  const unsigned int nc = total_iterations(consistent), ne = total_iterations(elastic);
  std::cout << "Newton iterations over 3 steps: consistent " << nc << ", elastic tangent " << ne
            << " (slowdown " << double(ne) / nc << "x)\n";
  RecordProperty("iterations_consistent", std::to_string(nc));
  RecordProperty("iterations_elastic", std::to_string(ne));
  EXPECT_GT(ne, 2 * nc) << "the elastic tangent converges only linearly";
  EXPECT_NEAR(elastic.steps.back().reaction_force,
              consistent.steps.back().reaction_force,
              1e-7 * std::abs(consistent.steps.back().reaction_force))
      << "both tangents converge to the same solution";
}
