#include "compare_tangents.h"
#include "fem/parameters.h"
#include "fem/restart_refused.h"
#include "fem/run_summary.h"
#include "fem/solver.h"
#include "mesh_study.h"
#include "pareto.h"
#include "size_scatter.h"
#include "studies/run_problem.h"
#include "through_peak.h"
#include "util/atomic_file.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using Command = std::function<int(const std::vector<std::string> &)>;

struct Subcommand
{
  std::string usage;
  std::string help;
  Command     run;
};

bool root_rank()
{
  return dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
}

/// Log stream of rank 0 (other ranks: discarded).
std::ostream &root_log()
{
  static std::ofstream null;
  return root_rank() ? std::cout : null;
}

/// The material types linked from outside fem (coupling/parameters.h).
const fem::MaterialPlugins &plugins()
{
  static const fem::MaterialPlugins p = studies::material_plugins(root_log());
  return p;
}

int run_command(const std::vector<std::string> &args)
{
  const bool redirect = args.size() == 3 && args[1] == "--output-directory";
  if (args.size() != 1 && !redirect)
    {
      if (root_rank())
        std::cerr << "fedem run: expected PARAMS.prm [--output-directory DIR]\n";
      return 2;
    }
  studies::ProblemRun run;
  try
    {
      run = studies::run_problem(args[0], redirect ? args[2] : std::string(), root_log());
    }
  catch (const fem::RestartRefused &e)
    {
      if (root_rank())
        std::cerr << "fedem: error: " << e.what() << '\n';
      return 2;
    }
  catch (const studies::ProblemInputError &e)
    {
      if (root_rank())
        std::cerr << "fedem: error: " << e.what() << '\n';
      return 2;
    }
  if (root_rank())
    std::cout << "fedem: " << run.summary.status << "; " << run.summary.steps.size() << " steps, "
              << run.summary.wall_time << " s; wrote " << run.summary_file << '\n';
  return run.summary.ok ? 0 : 1;
}

int print_parameters_command(const std::vector<std::string> &)
{
  if (root_rank())
    std::cout << fem::default_parameters(plugins());
  return 0;
}

const std::map<std::string, Subcommand> &subcommands()
{
  static const std::map<std::string, Subcommand> commands = {
      {"run",
       {"run PARAMS.prm [--output-directory DIR]",
        "solve the boundary-value problem of a .prm file; writes VTU/PVD, "
        "load_displacement.csv, summary.json (biaxial: pq_path.csv) "
        "to its output directory (or DIR)",
        run_command}},
      {"compare-tangents",
       {"compare-tangents [options] (--help for the list)",
        "probe, condensed and elastic RVE tangents at one RVE state vs the fitted envelope "
        "laws, and their Newton iterations in one FE element; writes summary.json and a PNG",
        fedem::compare_tangents_command}},
      {"pareto",
       {"pareto PARAMS.prm --out DIR [--quick] (--help for the list)",
        "the speed-accuracy chart: the problem at a sweep of adaptivity and RVE settings "
        "against its full-DEM reference; writes pareto.csv, summary.json and pareto.png",
        fedem::pareto_command}},
      {"size-scatter",
       {"size-scatter PARAMS.prm --out DIR [--quick] (--help for the list)",
        "the scatter of the DEM RVE's stress response against its size for the problem's "
        "material: the table that DEM RVE/Target scatter chooses the grains per RVE from; "
        "writes summary.json, size_scatter.csv and size_scatter.png",
        fedem::size_scatter_command}},
      {"mesh-study",
       {"mesh-study PARAMS.prm --out DIR [--quick] (--help for the list)",
        "the mesh dependence of a biaxial problem: h, h/sqrt(2), h/2, the band's inclination "
        "and width against h, the largest shear strain; writes mesh_study.csv, .md, "
        "summary.json and mesh_study.png",
        fedem::mesh_study_command}},
      {"through-peak",
       {"through-peak PARAMS.prm --out DIR [--quick] (--help for the list)",
        "the DEM RVE's probe, condensed and elastic tangents on the same run through the "
        "peak: Newton iterations and cuts per step, failures, the condensed tangent's "
        "fallbacks; writes through_peak.csv, summary.json, through_peak.md and "
        "through_peak.png",
        fedem::through_peak_command}},
      {"print-parameters",
       {"print-parameters",
        "print every parameter with its default, range and documentation",
        print_parameters_command}}};
  return commands;
}

void print_help(std::ostream &out)
{
  out << "usage: fedem <subcommand> [arguments]\n"
      << "       mpirun -np N fedem run PARAMS.prm\n\n"
      << "subcommands:\n";
  for (const auto &[name, c] : subcommands())
    out << "  " << c.usage << "\n      " << c.help << '\n';
  out << "  --help\n      this text\n";
}
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv);
  const std::vector<std::string>           args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help")
    {
      if (root_rank())
        print_help(args.empty() ? std::cerr : std::cout);
      return args.empty() ? 2 : 0;
    }
  const auto it = subcommands().find(args[0]);
  if (it == subcommands().end())
    {
      if (root_rank())
        {
          std::cerr << "fedem: unknown subcommand '" << args[0] << "'\n";
          print_help(std::cerr);
        }
      return 2;
    }
  try
    {
      return it->second.run(std::vector<std::string>(args.begin() + 1, args.end()));
    }
  catch (const std::exception &e)
    {
      std::cerr << "fedem: error: " << e.what() << '\n';
      return 3;
    }
}
