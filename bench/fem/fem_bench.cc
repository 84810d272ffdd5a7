// Assembly and linear-solve time per Newton iteration versus the number of
// dofs, elastic biaxial problem (rough platens), Q1 and Q2, CG + AMG with the
// rigid-body modes. Prints JSON; not a test. Medians over the load steps.
//   build-fem/bin/fem_bench [max_refinement=4]
//   mpirun --allow-run-as-root --oversubscribe -np 2 build-fem/bin/fem_bench
#include "linear_elastic.h"
#include "load_programme.h"
#include "solver.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <algorithm>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  return v.empty() ? 0. : v[v.size() / 2];
}

std::string cpu_model()
{
  std::ifstream in("/proc/cpuinfo");
  std::string   line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0)
      return line.substr(line.find(':') + 2);
  return "unknown";
}
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const unsigned int                       max_refinement = argc > 1 ? std::stoul(argv[1]) : 4;
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;

  std::ostringstream json;
  const std::time_t  now = std::time(nullptr);
  char               date[32];
  std::strftime(date, sizeof(date), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  json << "{\n  \"benchmark\": \"fem elastic biaxial, time per Newton iteration\",\n"
       << "  \"date\": \"" << date << "\",\n  \"cpu\": \"" << cpu_model() << "\",\n"
       << "  \"n_cores\": " << dealii::MultithreadInfo::n_cores() << ",\n"
       << "  \"n_ranks\": " << dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) << ",\n"
       << "  \"threads_per_rank\": 1,\n  \"results\": [";
  bool first = true;
  for (const unsigned int degree : {1u, 2u})
    for (unsigned int r = 0; r <= max_refinement; ++r)
      {
        fem::BiaxialSetup b;
        b.cells_x            = 8;
        b.cells_y            = 16;
        b.global_refinements = r;
        b.axial_strain       = 0.005;
        b.axial_steps        = 5;
        fem::SolverSettings s;
        s.degree  = degree;
        s.verbose = false;
        std::ostringstream     log;
        fem::QuasiStaticSolver solver(MPI_COMM_WORLD,
                                      s,
                                      fem::make_biaxial(b),
                                      std::make_shared<fem::LinearElastic>(100e6, 0.2),
                                      log);
        const fem::RunSummary  summary = solver.run();
        std::vector<double>    assembly, solve, material;
        unsigned int           iterations = 0, linear = 0, solves = 0;
        for (const auto &step : summary.steps)
          {
            assembly.push_back(step.assembly_time / std::max(1u, step.n_assemblies));
            solve.push_back(step.solve_time / std::max(1u, step.n_solves));
            material.push_back(step.material_time / std::max(1u, step.n_material_passes));
            iterations += step.newton_iterations;
            linear += step.linear_iterations;
            solves += step.n_solves;
          }
        json << (first ? "\n" : ",\n") << "    {\"degree\": " << degree
             << ", \"n_dofs\": " << summary.n_dofs
             << ", \"n_quadrature_points\": " << summary.n_quadrature_points << ", \"status\": \""
             << summary.status << "\", \"newton_iterations\": " << iterations
             << ", \"krylov_iterations_per_solve\": " << double(linear) / std::max(1u, solves)
             << ", \"assembly_s_per_iteration\": " << median(assembly)
             << ", \"solve_s_per_iteration\": " << median(solve)
             << ", \"material_pass_s\": " << median(material) << "}";
        first = false;
      }
  json << "\n  ]\n}\n";
  if (root)
    std::cout << json.str();
  return 0;
}
