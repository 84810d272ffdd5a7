#include "compare_tangents.h"
#include "coupling/parameters.h"
#include "fem/parameters.h"
#include "fem/restart_refused.h"
#include "fem/run_summary.h"
#include "fem/solver.h"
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
  static const fem::MaterialPlugins p = {coupling::dem_rve_material_plugin(root_log())};
  return p;
}

/// p–q path of a biaxial run (MODEL.md §0: 1 = axial = y, compression positive): the mean
/// axial stress is the platen reaction over the width, the lateral stress the applied side
/// traction of the stage at λ (equilibrium of the specimen, exact for any material).
void write_pq_path(const std::string        &filename,
                   const fem::RunParameters &run,
                   const fem::LoadProgramme &programme,
                   const fem::RunSummary    &summary)
{
  const double           width = run.biaxial.width, height = run.biaxial.height;
  const dealii::Point<2> side(width, 0.5 * height);
  const fem::Voigt       sigma0 =
      programme.initial_stress ? programme.initial_stress(side) : fem::Voigt();
  std::ostringstream csv;
  csv << "# biaxial p-q path: sigma_axial = reaction / width, sigma_lateral = side traction "
         "(tension positive, Pa); p = -(s1 + s2)/2, q = -(s1 - s2)/2 with 1 = axial (y), "
         "compression positive; axial_strain = -u_top / H\n"
      << "step,stage,lambda,axial_strain,sigma_axial_Pa,sigma_lateral_Pa,p_Pa,q_Pa\n";
  const auto row =
      [&](unsigned int step, unsigned int stage, double lambda, double u, double s1, double s2) {
        csv << step << ',' << stage << ',' << lambda << ',' << -u / height << ',' << s1 << ',' << s2
            << ',' << -0.5 * (s1 + s2) << ',' << -0.5 * (s1 - s2) << '\n';
      };
  csv.precision(12);
  row(0, 0, 0., 0., sigma0[1], sigma0[0]);
  for (std::size_t k = 0; k < summary.steps.size(); ++k)
    {
      const fem::StepRecord &s  = summary.steps[k];
      double                 s2 = sigma0[0];
      for (const auto &t : programme.stages[s.stage].tractions)
        if (t.boundary_id == 1 && t.traction)
          s2 = t.traction(side, s.lambda)[0];
      row(k + 1, s.stage, s.lambda, s.boundary_displacement, s.reaction_force / width, s2);
    }
  util::write_file_atomically(filename, csv.str());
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
      parameters = fem::read_parameters(args[0], plugins());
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
  // The DEM RVE fixes its own initial stress; the biaxial programme starts from it.
  const fem::LoadProgramme programme =
      parameters.material_factory && parameters.problem == "biaxial"
          ? coupling::make_programme_at_material_stress(parameters, *material)
          : fem::make_programme(parameters);
  fem::QuasiStaticSolver solver(
      MPI_COMM_WORLD, parameters.settings, programme, material, std::cout);
  fem::RunSummary summary;
  try
    {
      summary = solver.run();
    }
  catch (const fem::RestartRefused &e)
    {
      if (root_rank())
        std::cerr << "fedem: error: " << e.what() << '\n';
      return 2;
    }
  if (root_rank())
    {
      std::filesystem::create_directories(parameters.settings.output_directory);
      if (parameters.problem == "biaxial")
        write_pq_path(
            parameters.settings.output_directory + "/pq_path.csv", parameters, programme, summary);
      // last: a summary.json says that every other output of the run is complete
      const std::string json = parameters.settings.output_directory + "/summary.json";
      // biaxial: the peak and the shear band of the shear strain accumulated since the peak
      // (if the material writes it per point)
      std::optional<fem::BiaxialSummary> biaxial;
      if (parameters.problem == "biaxial")
        biaxial = fem::biaxial_summary(parameters.settings.output_directory,
                                       parameters.biaxial.height,
                                       "shear_strain",
                                       summary);
      fem::write_summary_json(json,
                              summary,
                              material->name(),
                              parameters.settings.degree,
                              dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD),
                              {util::read_file(args[0]), {}},
                              biaxial ? &*biaxial : nullptr);
      std::cout << "fedem: " << summary.status << "; " << summary.steps.size() << " steps, "
                << summary.wall_time << " s; wrote " << json << '\n';
    }
  return summary.ok ? 0 : 1;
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
