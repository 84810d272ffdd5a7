// 1 vs N ranks: the same problem on MPI_COMM_WORLD and on MPI_COMM_SELF (rank 0)
// agrees within 1e-8 relative (reaction force history and |u|; the minimum normalised
// determinant of the acoustic tensor per step within 1e-8), elastic and
// elasto-plastic; run under `mpirun -np 2` by the mpi-labelled ctest, and refused on one
// rank (the unit-labelled ctest filters it out). Repeated runs and 1 vs 2 threads are
// bit-identical (see fem/README.md).
#include "elastoplastic.h"
#include "linear_elastic.h"
#include "load_programme.h"
#include "response_table.h"
#include "restart_refused.h"
#include "sheared_block.h"
#include "solver.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

using namespace fem;

namespace
{
std::vector<double> signature(MPI_Comm                               comm,
                              const std::shared_ptr<const Material> &m,
                              const bool                             rough,
                              const bool                             confine)
{
  BiaxialSetup b;
  b.cells_x           = 4;
  b.cells_y           = 8;
  b.rough_platens     = rough;
  b.initial_pressure  = confine ? 100e3 : 160e3;
  b.confinement_steps = confine ? 2 : 0;
  b.axial_strain      = 0.006;
  b.axial_steps       = 4;
  SolverSettings s;
  s.degree  = 2;
  s.verbose = false;
  std::ostringstream log;
  QuasiStaticSolver  solver(comm, s, make_biaxial(b), m, log);
  const RunSummary   summary = solver.run();
  EXPECT_TRUE(summary.ok) << summary.status;
  std::vector<double> v;
  for (const auto &r : summary.steps)
    v.push_back(r.reaction_force);
  v.push_back(summary.solution_l2_norm);
  // the localisation indicator of every step, the minimum over all points (in [-1, 1])
  for (const auto &r : summary.steps)
    v.push_back(r.min_normalized_det_acoustic);
  return v;
}

void compare(const std::shared_ptr<const Material> &m,
             const bool                             rough,
             const bool                             confine,
             const std::string                     &what)
{
  ASSERT_GE(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), 2u)
      << what
      << ": RankAgreement needs mpirun -np 2 (ctest fem_test_rank_agreement_np2); on one "
         "rank it would compare a run with itself";
  const std::vector<double> world = signature(MPI_COMM_WORLD, m, rough, confine);
  std::vector<double>       serial(world.size(), 0.);
  const unsigned int        rank = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  if (rank == 0)
    serial = signature(MPI_COMM_SELF, m, rough, confine);
  MPI_Bcast(serial.data(), serial.size(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  ASSERT_EQ(world.size(), serial.size()) << what;
  for (std::size_t i = 0; i < world.size(); ++i)
    EXPECT_NEAR(world[i], serial[i], 1e-8 * std::max(1., std::abs(serial[i])))
        << what << ": entry " << i
        << " (reaction forces per step, |u|, min normalised det A per step) with "
        << dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) << " ranks vs 1";
}
} // namespace

TEST(RankAgreement, LinearElastic)
{
  compare(std::make_shared<LinearElastic>(100e6, 0.2), true, true, "linear elastic, rough platens");
}

// The sledge's tie (TieCondition) on 2 ranks: its master dof is found on the ranks that hold
// the top-left corner and shared with the others; the sheared block (sheared_block.h) gives
// the same reaction-free shift and solution norm as on one rank.
TEST(RankAgreement, SledgeTie)
{
  ASSERT_GE(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), 2u)
      << "RankAgreement needs mpirun -np 2";
  const auto run = [](MPI_Comm comm) {
    SolverSettings s;
    s.degree  = 2;
    s.verbose = false;
    std::ostringstream log;
    QuasiStaticSolver  solver(comm,
                             s,
                             sheared_block(true, std::nullopt),
                             std::make_shared<LinearElastic>(100e6, 0.3),
                             log);
    const RunSummary   summary = solver.run();
    EXPECT_TRUE(summary.ok) << summary.status;
    return std::vector<double>{summary.steps.back().boundary_displacement,
                               summary.steps.back().reaction_force,
                               summary.solution_l2_norm};
  };
  const std::vector<double> world = run(MPI_COMM_WORLD);
  std::vector<double>       serial(world.size(), 0.);
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    serial = run(MPI_COMM_SELF);
  MPI_Bcast(serial.data(), serial.size(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  EXPECT_GT(serial[0], 1e-4) << "the sledge moves";
  EXPECT_NEAR(world[0], serial[0], 1e-10 * serial[0]) << "the sledge's shift";
  EXPECT_NEAR(world[1], 0., 1e-8 * 1e5) << "no x-force on the sledge on 2 ranks";
  EXPECT_NEAR(world[2], serial[2], 1e-10 * serial[2]) << "|u|";
}

TEST(RankAgreement, Elastoplastic)
{
  const auto table = std::make_shared<const ResponseTable>(
      ResponseTable::read(FEM_EXAMPLES_DIR "/elastoplastic_table.csv"));
  compare(std::make_shared<Elastoplastic>(table), true, false, "elastoplastic, rough platens");
  compare(std::make_shared<Elastoplastic>(table), false, false, "elastoplastic, smooth platens");
}

TEST(ThreadDeterminism, RepeatableAndBitIdenticalForAnyThreadCount)
{
  const auto table = std::make_shared<const ResponseTable>(
      ResponseTable::read(FEM_EXAMPLES_DIR "/elastoplastic_table.csv"));
  auto run = [&table](const unsigned int threads, const bool elastic) {
    BiaxialSetup b;
    b.cells_x       = 4;
    b.cells_y       = 8;
    b.rough_platens = true;
    b.axial_strain  = 0.006;
    b.axial_steps   = 3;
    SolverSettings s;
    s.degree   = 2;
    s.threads  = threads;
    s.verbose  = false;
    s.progress = false;
    std::ostringstream              log;
    std::shared_ptr<const Material> m;
    if (elastic)
      m = std::make_shared<LinearElastic>(100e6, 0.2);
    else
      m = std::make_shared<Elastoplastic>(table);
    QuasiStaticSolver solver(MPI_COMM_WORLD, s, make_biaxial(b), m, log);
    return std::make_pair(solver.run(), solver.owned_solution());
  };
  for (const bool elastic : {false, true})
    {
      const auto  a = run(2, elastic), b = run(2, elastic), one = run(1, elastic);
      const char *what = elastic ? "linear elastic" : "elasto-plastic";
      ASSERT_TRUE(a.first.ok && b.first.ok && one.first.ok)
          << what << ": " << a.first.status << " / " << b.first.status << " / " << one.first.status;
      ASSERT_EQ(a.first.steps.size(), b.first.steps.size()) << what << ": same step sequence";
      ASSERT_EQ(a.first.steps.size(), one.first.steps.size()) << what << ": same with one thread";
      for (std::size_t i = 0; i < a.first.steps.size(); ++i)
        {
          EXPECT_EQ(a.first.steps[i].residual_norms, b.first.steps[i].residual_norms)
              << what << ": repeated run, residual history of step " << i;
          EXPECT_EQ(a.first.steps[i].residual_norms, one.first.steps[i].residual_norms)
              << what << ": 1 vs 2 threads, residual history of step " << i;
          EXPECT_EQ(a.first.steps[i].reaction_force, one.first.steps[i].reaction_force)
              << what << ": 1 vs 2 threads, reaction force of step " << i;
        }
      EXPECT_EQ(a.second, b.second) << what << ": repeated run, displacement dofs";
      EXPECT_EQ(a.second, one.second) << what << ": 1 vs 2 threads, displacement dofs";
    }
}

// Checkpoint after every step, stop after step 3, restart, finish: bit-identical to the
// uninterrupted run on the same ranks (under mpirun -np 2 the gather/scatter of the
// per-rank blocks is exercised).
TEST(Checkpoint, RestartBitIdenticalOnTheSameRanks)
{
  const auto table = std::make_shared<const ResponseTable>(
      ResponseTable::read(FEM_EXAMPLES_DIR "/elastoplastic_table.csv"));
  const std::string dir =
      "fem_checkpoint_np" + std::to_string(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD));
  auto run = [&](const unsigned int stop, const std::string &restart, const bool bbar = false) {
    BiaxialSetup b;
    b.cells_x       = 4;
    b.cells_y       = 8;
    b.rough_platens = true;
    b.axial_strain  = 0.024; // past the peak of the table's law: d²W < 0 from 1.2 %
    b.axial_steps   = 4;
    SolverSettings s;
    s.degree              = 2;
    s.mean_dilatation     = bbar;
    s.verbose             = false;
    s.progress            = false;
    s.output_directory    = dir;
    s.checkpoint_interval = stop > 0 ? 1 : 0;
    s.stop_after_steps    = stop;
    s.restart_file        = restart;
    std::ostringstream log;
    QuasiStaticSolver  solver(
        MPI_COMM_WORLD, s, make_biaxial(b), std::make_shared<Elastoplastic>(table), log);
    const RunSummary r = solver.run();
    return std::make_pair(r, solver.owned_solution());
  };
  const auto full    = run(0, "");
  const auto stopped = run(3, "");
  ASSERT_EQ(stopped.first.status, "stopped after step 3");
  // a checkpoint of the full volumetric strain refuses a mean-dilatation restart, by name
  try
    {
      run(0, dir + "/checkpoint.h5", true);
      ADD_FAILURE() << "a mean-dilatation run restarted from a full-strain checkpoint";
    }
  catch (const fem::RestartRefused &e)
    {
      EXPECT_NE(std::string(e.what()).find("volumetric_strain mean dilatation"), std::string::npos)
          << e.what();
    }
  const auto resumed = run(0, dir + "/checkpoint.h5");
  ASSERT_TRUE(full.first.ok && resumed.first.ok)
      << full.first.status << " / " << resumed.first.status;
  EXPECT_EQ(resumed.first.first_step, 3u);
  ASSERT_EQ(full.first.steps.size(), resumed.first.steps.size());
  for (std::size_t i = 0; i < full.first.steps.size(); ++i)
    {
      EXPECT_EQ(full.first.steps[i].residual_norms, resumed.first.steps[i].residual_norms)
          << "residual history of step " << i;
      EXPECT_EQ(full.first.steps[i].reaction_force, resumed.first.steps[i].reaction_force)
          << "reaction force of step " << i;
      const StepRecord &a = full.first.steps[i], &b = resumed.first.steps[i];
      EXPECT_EQ(a.negative_second_order_work_qps, b.negative_second_order_work_qps) << "step " << i;
      EXPECT_EQ(a.min_normalized_det_acoustic, b.min_normalized_det_acoustic) << "step " << i;
      EXPECT_EQ(a.min_det_point, b.min_det_point) << "step " << i;
      EXPECT_EQ(a.min_det_x, b.min_det_x) << "step " << i;
      EXPECT_EQ(a.min_det_y, b.min_det_y) << "step " << i;
      EXPECT_EQ(a.min_det_angle, b.min_det_angle) << "step " << i;
    }
  for (const StepRecord &r : full.first.steps)
    std::printf("step: %u points with d2W < 0, min normalised det A %.3g\n",
                r.negative_second_order_work_qps,
                r.min_normalized_det_acoustic);
  // the localisation indicators of the steps before the checkpoint are restored from it, so
  // the restart is tested on them: ellipticity is lost from step 2, d²W < 0 from step 3
  EXPECT_LT(full.first.steps[1].min_normalized_det_acoustic, 0.);
  EXPECT_GT(full.first.steps[2].negative_second_order_work_qps, 0u);
  EXPECT_EQ(full.second, resumed.second) << "displacement dofs of this rank";
}
