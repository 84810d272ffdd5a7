// 1 vs 2 MPI ranks of the FE × DEM solver (MODEL.md §9, STACK.md): the same 2-element
// problem (8 RVEs of 5×5 grains, one load step) on MPI_COMM_WORLD and on MPI_COMM_SELF (rank 0).
// Bit-identity across rank counts is not the goal: the partition changes the assembly
// order, the displacement differs in the last bits and the RVEs relax from those strains.
// The reaction forces must agree within the accuracy of each run: the Newton tolerance
// (1e-4 of |f_int|, each run) plus the RVE noise (relaxation stress scale 16 Pa = 1e-4 p0):
// bound 5e-4 relative. Run under `mpirun -np 2` (ctest label mpi).
#include "coupling/dem_rve_material.h"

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
std::vector<double> reactions(MPI_Comm comm)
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
  b.axial_strain  = 2e-4;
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
  s.output_directory         = "coupling_ranks_np" + std::to_string(n_ranks);
  s.snapshot_corners         = true;
  std::ostringstream     log;
  fem::QuasiStaticSolver solver(
      comm, s, fem::make_biaxial(b), std::make_shared<coupling::DemRveMaterial>(sample), log);
  const fem::RunSummary r = solver.run();
  EXPECT_TRUE(r.ok) << r.status;
  EXPECT_EQ(r.n_quadrature_points, 8u);
  if (dealii::Utilities::MPI::this_mpi_process(comm) == 0)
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
} // namespace

TEST(CouplingRanks, OneAndTwoRanksAgreeWithinTheRveNoise)
{
  const std::vector<double> world = reactions(MPI_COMM_WORLD);
  const unsigned int        rank  = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD);
  std::vector<double>       serial(world.size(), 0.);
  if (rank == 0)
    serial = reactions(MPI_COMM_SELF);
  MPI_Bcast(serial.data(), serial.size(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  ASSERT_EQ(world.size(), 1u);
  ASSERT_EQ(serial.size(), world.size());
  for (std::size_t i = 0; i < world.size(); ++i)
    {
      const double rel = std::abs(world[i] - serial[i]) / std::abs(serial[i]);
      if (rank == 0)
        std::printf("step %zu: reaction %.17g (%u ranks) vs %.17g (1 rank), relative %.3g\n",
                    i + 1,
                    world[i],
                    dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD),
                    serial[i],
                    rel);
      EXPECT_LT(rel, 5e-4) << "step " << i + 1;
    }
}
