#include "run_problem.h"

#include "coupling/parameters.h"
#include "util/atomic_file.h"
#include "util/resources.h"

#include <deal.II/base/mpi.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace studies
{
namespace
{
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
} // namespace

fem::MaterialPlugins material_plugins(std::ostream &log)
{
  return {coupling::dem_rve_material_plugin(log)};
}

ProblemRun
run_problem(const std::string &prm_file, const std::string &output_directory, std::ostream &log)
{
  ProblemRun                           run;
  std::shared_ptr<const fem::Material> material;
  try
    {
      run.parameters = fem::read_parameters(prm_file, material_plugins(log));
      if (!output_directory.empty())
        run.parameters.settings.output_directory = output_directory;
      material = fem::make_material(run.parameters);
    }
  catch (const std::exception &e)
    {
      throw ProblemInputError(e.what());
    }
  const fem::RunParameters &parameters = run.parameters;
  // The DEM RVE fixes its own initial stress; the programme starts from it.
  const fem::LoadProgramme programme =
      parameters.material_factory
          ? coupling::make_programme_at_material_stress(parameters, *material)
          : fem::make_programme(parameters);
  const double           cpu0 = util::process_cpu_seconds();
  fem::QuasiStaticSolver solver(MPI_COMM_WORLD, parameters.settings, programme, material, log);
  run.summary     = solver.run();
  run.cpu_seconds = util::process_cpu_seconds() - cpu0;
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    {
      const std::string &dir = parameters.settings.output_directory;
      std::filesystem::create_directories(dir);
      if (parameters.problem == "biaxial")
        write_pq_path(dir + "/pq_path.csv", parameters, programme, run.summary);
      // biaxial: the peak and the shear band of the shear strain accumulated since the peak
      // (if the material writes it per point)
      if (parameters.problem == "biaxial")
        run.biaxial = fem::biaxial_summary(
            dir, parameters.biaxial.width, parameters.biaxial.height, "shear_strain", run.summary);
      // last: a summary.json says that every other output of the run is complete
      run.summary_file = dir + "/summary.json";
      fem::write_summary_json(run.summary_file,
                              run.summary,
                              material->name(),
                              parameters.settings.degree,
                              dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD),
                              {fem::parameter_file_text(prm_file), {}},
                              run.biaxial ? &*run.biaxial : nullptr);
    }
  return run;
}

ProblemRun run_with_overrides(const std::string &base,
                              const std::string &label,
                              const std::string &overrides,
                              const std::string &directory,
                              const std::string &cache)
{
  std::filesystem::remove_all(directory);
  const std::string prm_text =
      base + "\n# " + label + "\n" + overrides +
      "subsection DEM RVE\n  set Template cache = " + std::filesystem::absolute(cache).string() +
      "\nend\nsubsection Problem\n  set Output directory = " +
      std::filesystem::absolute(directory).string() + "\nend\n";
  const std::string prm = directory + ".prm";
  util::write_file_atomically(prm, prm_text);
  // the log is written as the run goes (a long study's progress: tail DIRECTORY/run.log), by
  // the first rank only (the solver logs there; another rank opening the file would truncate it)
  std::ofstream run_log;
  if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    {
      std::filesystem::create_directories(directory);
      run_log.open(directory + "/run.log");
      if (!run_log)
        throw std::runtime_error("cannot write '" + directory + "/run.log'");
      run_log << std::unitbuf;
    }
  else
    run_log.setstate(std::ios::badbit); // discards what it is given
  return run_problem(prm, "", run_log);
}

double material_number(const fem::RunSummary &summary, const std::string &key)
{
  for (const auto &[k, x] : summary.material_entries.numbers)
    if (k == key)
      return x;
  return std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> material_list(const fem::RunSummary &summary, const std::string &key)
{
  for (const auto &[k, v] : summary.material_entries.lists)
    if (k == key)
      return v;
  return {};
}
} // namespace studies
