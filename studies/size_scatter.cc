#include "size_scatter.h"

#include "run_problem.h"
#include "study_output.h"

#include "util/provenance.h"

#include <algorithm>
#include <thread>

namespace studies
{
coupling::SizeScatterSettings size_scatter_settings(const coupling::DemRveSetup &setup,
                                                    const bool                   quick)
{
  coupling::SizeScatterSettings s;
  if (quick)
    {
      s.cells   = {3, 4, 5};
      s.samples = 3;
      s.levels  = 3;
      return s;
    }
  s.samples = setup.preparation.seed_policy == coupling::SeedPolicy::template_pool
                  ? setup.preparation.template_pool_size
                  : 16;
  return s;
}

coupling::SizeScatterTable run_size_scatter(const std::string &prm_file,
                                            const std::string &out,
                                            const bool         quick,
                                            std::ostream      &log)
{
  coupling::DemRveProblem problem;
  try
    {
      problem = coupling::read_dem_rve_problem(prm_file);
    }
  catch (const std::exception &e)
    {
      throw ProblemInputError(e.what());
    }
  const unsigned int                  threads  = problem.run.settings.threads > 0
                                                     ? problem.run.settings.threads
                                                     : std::max(1u, std::thread::hardware_concurrency());
  const coupling::SizeScatterSettings settings = size_scatter_settings(problem.setup, quick);
  log << "[size scatter] " << prm_file << ": sizes";
  for (const int c : settings.cells)
    log << ' ' << c << 'x' << c;
  log << ", " << settings.samples << " samples each, " << settings.levels << " levels, " << threads
      << " threads\n";
  const coupling::SizeScatterTable table =
      coupling::measure_size_scatter(problem.setup, settings, threads, log);
  util::Provenance provenance;
  provenance.parameters = fem::parameter_file_text(prm_file);
  provenance.seeds      = {{"rve_tessellation_seed", problem.setup.preparation.seed}};
  coupling::write_size_scatter(table, out, [&](util::JsonWriter &j) {
    j.field("threads", threads);
    write_machine(j);
    util::write_provenance(j, provenance);
  });
  return table;
}
} // namespace studies
