#include "compare_tangents.h"
#include "parameters.h"
#include "solver.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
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

int run_command(const std::vector<std::string> &args)
{
  const bool redirect = args.size() == 3 && args[1] == "--output-directory";
  if (args.size() != 1 && !redirect)
    {
      if (root_rank())
        std::cerr << "fedem run: expected PARAMS.prm [--output-directory DIR]\n";
      return 2;
    }
  fem::RunParameters                   parameters;
  std::shared_ptr<const fem::Material> material;
  try
    {
      parameters = fem::read_parameters(args[0]);
      if (redirect)
        parameters.settings.output_directory = args[2];
      material = fem::make_material(parameters);
    }
  catch (const std::exception &e)
    {
      if (root_rank())
        std::cerr << "fedem: error: " << e.what() << '\n';
      return 2;
    }
  const fem::LoadProgramme programme = fem::make_programme(parameters);
  fem::QuasiStaticSolver   solver(
      MPI_COMM_WORLD, parameters.settings, programme, material, std::cout);
  const fem::RunSummary summary = solver.run();
  if (root_rank())
    {
      std::filesystem::create_directories(parameters.settings.output_directory);
      const std::string json = parameters.settings.output_directory + "/summary.json";
      fem::write_summary_json(json,
                              summary,
                              material->name(),
                              parameters.settings.degree,
                              dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD));
      std::cout << "fedem: " << summary.status << "; " << summary.steps.size() << " steps, "
                << summary.wall_time << " s; wrote " << json << '\n';
    }
  return summary.ok ? 0 : 1;
}

int print_parameters_command(const std::vector<std::string> &)
{
  if (root_rank())
    std::cout << fem::default_parameters();
  return 0;
}

const std::map<std::string, Subcommand> &subcommands()
{
  static const std::map<std::string, Subcommand> commands = {
      {"run",
       {"run PARAMS.prm [--output-directory DIR]",
        "solve the boundary-value problem of a .prm file; writes VTU/PVD, "
        "load_displacement.csv and summary.json to its output directory (or DIR)",
        run_command}},
      {"compare-tangents",
       {"compare-tangents [options] (--help for the list)",
        "probe, condensed and elastic RVE tangents at one RVE state vs the fitted envelope "
        "laws, and their Newton iterations in one FE element; writes summary.json and a PNG",
        fedem::compare_tangents_command}},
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
        print_help(std::cout);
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
