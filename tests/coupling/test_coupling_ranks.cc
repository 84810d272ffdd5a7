// 1 vs 2 MPI ranks of the FE × DEM solver (MODEL.md §9, STACK.md): the same 2-element
// problem (8 RVEs of 5×5 grains, one load step) on MPI_COMM_WORLD and on MPI_COMM_SELF (rank 0).
// Bit-identity across rank counts is not the goal: the partition changes the assembly
// order, the displacement differs in the last bits and the RVEs relax from those strains.
// The reaction forces must agree within the accuracy of each run: the Newton tolerance
// (1e-4 of |f_int|, each run) plus the RVE noise (relaxation stress scale 16 Pa = 1e-4 p0):
// bound 5e-4 relative. The same with per-point seeds (8 different RVEs of 4×4 grains, seeds
// from the partition-independent point keys, 5e-5 axial strain): the same bound. Run under `mpirun -np 2` (ctest
// label mpi).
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
std::vector<double> reactions(MPI_Comm comm, const bool per_point = false)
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
  s.output_directory =
      std::string(per_point ? "coupling_ranks_per_point_np" : "coupling_ranks_np") +
      std::to_string(n_ranks);
  s.snapshot_corners = !per_point;
  std::shared_ptr<coupling::DemRveMaterial> material;
  if (per_point)
    {
      coupling::RvePreparationParameters prep;
      prep.cells = 4;
      prep.seed  = 7;
      material   = std::make_shared<coupling::DemRveMaterial>(coupling::prepare_rve_template(prep));
      material->set_point_sampler([prep](const std::uint64_t key) {
        coupling::RvePreparationParameters q = prep;
        q.seed                               = coupling::point_seed(prep.seed, key);
        return coupling::prepare_rve_template(q);
      });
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
  std::vector<double> v;
  for (const auto &step : r.steps)
    v.push_back(step.reaction_force);
  return v;
}

/// The final reactions of 1 and 2 ranks within 5e-4 relative (the step counts may differ
/// when a step is cut on one of them).
void expect_rank_agreement(const bool per_point)
{
  const std::vector<double> world = reactions(MPI_COMM_WORLD, per_point);
  const unsigned int        rank  = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  double                    serial[2] = {0., 0.}; // final reaction, accepted steps
  if (rank == 0)
    {
      const std::vector<double> r = reactions(MPI_COMM_SELF, per_point);
      serial[0] = r.empty() ? std::nan("") : r.back();
      serial[1] = static_cast<double>(r.size());
    }
  MPI_Bcast(serial, 2, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  ASSERT_FALSE(world.empty());
  if (!per_point)
    {
      ASSERT_EQ(world.size(), 1u);
      ASSERT_EQ(serial[1], 1.);
    }
  const double rel = std::abs(world.back() - serial[0]) / std::abs(serial[0]);
  if (rank == 0)
    std::printf("%s: final reaction %.17g (%u ranks, %zu steps) vs %.17g (1 rank, %.0f steps), "
                "relative %.3g\n",
                per_point ? "per-point seeds" : "shared template",
                world.back(),
                dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD),
                world.size(),
                serial[0],
                serial[1],
                rel);
  EXPECT_LT(rel, 5e-4);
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
