// 1 vs 2 MPI ranks of the FE × DEM solver (MODEL.md §9, STACK.md): the same 2-element
// problem (8 RVEs of 5×5 grains, one load step) on MPI_COMM_WORLD and on MPI_COMM_SELF (rank 0).
// Bit-identity across rank counts is not the goal: the partition changes the assembly
// order, the displacement differs in the last bits and the RVEs relax from those strains.
// On this problem the direct solver and the 2-cell partition give the same last bits, so
// the final reactions (and the step counts) are asserted equal, as measured; the same with
// per-point seeds (8 different RVEs of 4×4 grains, seeds from the partition-independent
// point keys, 5e-5 axial strain). The increment R − R0 is reported. Run under
// `mpirun -np 2` (ctest label mpi); refused on one rank.
#include "coupling/dem_rve_material.h"
#include "coupling/parameters.h"

#include "dem/sample_preparation.h"
#include "fem/load_programme.h"
#include "fem/solver.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

namespace
{
/// Reaction forces per step of the 2-element problem; `per_point`: each quadrature point
/// prepares its own 4×4 sample (SeedPolicy::per_point), else all copy one 5×5 template.
/// The reactions and the material's summary numbers of a run.
struct RanksRun
{
  std::vector<double>                         reactions;
  std::vector<std::pair<std::string, double>> numbers;
  double                                      number(const std::string &key) const
  {
    for (const auto &[k, x] : numbers)
      if (k == key)
        return x;
    return std::nan("");
  }
};

/// `condensed`: the shared template with DEM RVE/Tangent method = condensed.
RanksRun run_on(MPI_Comm comm, const bool per_point = false, const bool condensed = false)
{
  static const dem::PreparedSample sample = [] {
    dem::VoronoiParameters vp;
    vp.cells_x = 5;
    vp.cells_y = 5;
    vp.seed    = 3;
    return dem::prepare_periodic_sample(dem::generate_voronoi_tessellation(vp),
                                        dem::SimulationParameters(),
                                        dem::PeriodicPreparationParameters());
  }();
  fem::BiaxialSetup b;
  b.width         = 0.1;
  b.height        = 0.05;
  b.cells_x       = 2;
  b.cells_y       = 1;
  b.rough_platens = false;
  b.axial_strain  = per_point ? 5e-5 : 2e-4; // per point: no step cut, ≤ 60 s
  b.axial_steps   = 1;
  fem::SolverSettings s;
  s.degree                    = 1;
  s.linear_solver             = fem::LinearSolverType::direct;
  s.newton_tolerance          = 1e-4;
  s.newton_absolute_tolerance = 1e-6;
  s.threads                   = 1;
  s.verbose                   = false;
  s.progress                  = false;
  // per-point output and corner snapshots gathered from / written by the owning ranks
  const unsigned int n_ranks = dealii::Utilities::MPI::n_mpi_processes(comm);
  s.output_directory         = std::string(per_point   ? "coupling_ranks_per_point_np"
                                   : condensed ? "coupling_ranks_condensed_np"
                                               : "coupling_ranks_np") +
                       std::to_string(n_ranks);
  s.snapshot_corners = !per_point;
  std::shared_ptr<coupling::DemRveMaterial> material;
  if (per_point)
    {
      coupling::RvePreparationParameters prep;
      prep.cells       = 4;
      prep.seed        = 7;
      prep.seed_policy = coupling::SeedPolicy::per_point;
      material = std::make_shared<coupling::DemRveMaterial>(coupling::prepare_rve_template(prep));
      material->set_point_sampler(coupling::point_sampler(prep));
    }
  else if (condensed)
    {
      coupling::DemRveParameters p;
      p.tangent_method = dem::TangentMethod::condensed;
      material         = std::make_shared<coupling::DemRveMaterial>(sample, p);
    }
  else
    material = std::make_shared<coupling::DemRveMaterial>(sample);
  std::ostringstream     log;
  fem::QuasiStaticSolver solver(comm, s, fem::make_biaxial(b), material, log);
  const fem::RunSummary  r = solver.run();
  EXPECT_TRUE(r.ok) << r.status;
  EXPECT_EQ(r.n_quadrature_points, 8u);
  if (!per_point && dealii::Utilities::MPI::this_mpi_process(comm) == 0)
    {
      for (const char *f :
           {"/points_0001.vtu", "/points.h5", "/rve_point0_0001.svg", "/rve_point7_0001.svg"})
        EXPECT_TRUE(std::filesystem::exists(s.output_directory + f)) << s.output_directory << f;
    }
  RanksRun out;
  for (const auto &step : r.steps)
    out.reactions.push_back(step.reaction_force);
  out.numbers = r.material_entries.numbers;
  return out;
}

std::vector<double> reactions(MPI_Comm comm, const bool per_point = false)
{
  return run_on(comm, per_point).reactions;
}

/// The final reactions of 1 and 2 ranks within 5e-4 relative (the step counts may differ
/// when a step is cut on one of them).
void expect_rank_agreement(const bool per_point)
{
  ASSERT_GE(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), 2u)
      << "needs mpirun -np 2 (ctest test_coupling_ranks_np2); on one rank it would compare a run "
         "with itself";
  const std::vector<double> world     = reactions(MPI_COMM_WORLD, per_point);
  const unsigned int        rank      = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  double                    serial[2] = {0., 0.}; // final reaction, accepted steps
  if (rank == 0)
    {
      const std::vector<double> r = reactions(MPI_COMM_SELF, per_point);
      serial[0]                   = r.empty() ? std::nan("") : r.back();
      serial[1]                   = static_cast<double>(r.size());
    }
  MPI_Bcast(serial, 2, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  ASSERT_FALSE(world.empty());
  if (!per_point)
    {
      ASSERT_EQ(world.size(), 1u);
      ASSERT_EQ(serial[1], 1.);
    }
  // The total reaction is dominated by the initial p0 (R0 = −p0 × width = −16 kN/m), so the
  // comparison is of the increment R − R0 (10–100 N/m here).
  const double r0        = -160e3 * 0.1;
  const double increment = serial[0] - r0;
  const double rel       = std::abs(world.back() - serial[0]) / std::abs(increment);
  if (rank == 0)
    std::printf("%s: final reaction %.17g (%u ranks, %zu steps) vs %.17g (1 rank, %.0f steps); "
                "increment R - R0 %.6g N/m, difference %.3g of it\n",
                per_point ? "per-point seeds" : "shared template",
                world.back(),
                dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD),
                world.size(),
                serial[0],
                serial[1],
                increment,
                rel);
  EXPECT_GT(std::abs(increment), 1.0) << "the load step changes the reaction";
  // Measured equal (0) for both problems: the direct solver and the 2-cell partition give the
  // same last bits. That is asserted; a change that legitimately alters the last bits must
  // replace it by a bound on the increment of about 1e-2 (Newton tolerance 1e-4 |f_int| ≈
  // 1.6 N/m plus the RVE noise 16 Pa × 0.1 m per run, against increments of 10–100 N/m:
  // 79 N/m for the shared template).
  EXPECT_EQ(world.back(), serial[0]) << "final reaction, 2 ranks vs 1";
  EXPECT_EQ(static_cast<double>(world.size()), serial[1]) << "accepted steps, 2 ranks vs 1";
}
} // namespace

TEST(CouplingRanks, OneAndTwoRanksAgreeWithinTheRveNoise)
{
  expect_rank_agreement(false);
}

TEST(CouplingRanks, PerPointSeedsOneAndTwoRanksAgreeWithinTheRveNoise)
{
  expect_rank_agreement(true);
}

// The condensed tangent's counts are the run's, not rank 0's: 2 ranks report the
// condensations and fallbacks that one rank does for the same points (each point condenses
// once per Newton iteration, and both runs take the same iterations, as measured above).
TEST(CouplingRanks, CondensedTangentCountsAreSummedOverTheRanks)
{
  ASSERT_GE(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), 2u);
  const RanksRun     world     = run_on(MPI_COMM_WORLD, false, true);
  const unsigned int rank      = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  double             serial[3] = {0., 0., 0.};
  if (rank == 0)
    {
      const RanksRun one = run_on(MPI_COMM_SELF, false, true);
      serial[0]          = one.number("condensed_tangents");
      serial[1]          = one.number("condensed_fallbacks");
      serial[2]          = one.number("condensed_sliding_fraction");
    }
  MPI_Bcast(serial, 3, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("condensed tangents %g (2 ranks) vs %g (1 rank), fallbacks %g vs %g\n",
                world.number("condensed_tangents"),
                serial[0],
                world.number("condensed_fallbacks"),
                serial[1]);
  EXPECT_GE(serial[0], 8.) << "every point condensed at least once";
  EXPECT_EQ(world.number("condensed_tangents"), serial[0]);
  EXPECT_EQ(world.number("condensed_fallbacks"), serial[1]);
  EXPECT_EQ(world.number("condensed_sliding_fraction"), serial[2]);
}
