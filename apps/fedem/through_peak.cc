#include "through_peak.h"

#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "fem/restart_refused.h"
#include "studies/run_problem.h"
#include "studies/through_peak.h"

#include <filesystem>
#include <iostream>

namespace fedem
{
namespace
{
using rve::UsageError;
const char *const program = "fedem through-peak";
} // namespace

int through_peak_command(const std::vector<std::string> &args)
{
  try
    {
      rve::ArgumentParser p(
          program,
          "Runs the boundary-value problem of PARAMS.prm (the first argument; a DEM RVE\n"
          "material) once per DEM RVE tangent method: probe, condensed and elastic\n"
          "(`DEM RVE/Tangent method`, MODEL.md 9), the same templates for all three. Per\n"
          "accepted step it records the axial strain, the platen force, the Newton\n"
          "iterations and the cuts; per method the peak (the step of the largest platen\n"
          "force), the iterations before and after it, the cuts and rejected attempts,\n"
          "where the run failed and why, CPU and DEM steps, and for the condensed tangent\n"
          "its fallbacks to the probe tangent by reason and the sliding contacts of its\n"
          "networks. Writes OUT/through_peak.csv, OUT/summary.json, OUT/through_peak.md (the\n"
          "table), OUT/runs/METHOD/ (each run's outputs, .prm and log) and, with matplotlib,\n"
          "OUT/through_peak.png. --quick runs RVEs of 5 x 5 grains and 5 steps of 2e-3 (the\n"
          "tests).");
      p.add_string("out", "output directory (created if missing)", std::string("through_peak"));
      p.add_flag("quick", "RVEs of 5 x 5 grains and 5 steps of 2e-3");
      rve::add_plot_options(p, "do not run the plot script plot_through_peak.py");
      if (args.empty() || args[0].rfind("--", 0) == 0)
        {
          if (!args.empty() && (args[0] == "--help" || args[0] == "-h"))
            {
              p.parse(args);
              return 0;
            }
          throw UsageError("argument PARAMS.prm: expected the problem's .prm file first");
        }
      if (!p.parse(std::vector<std::string>(args.begin() + 1, args.end())))
        return 0;
      const std::string prm = args[0];
      if (!std::filesystem::is_regular_file(prm))
        throw UsageError("argument PARAMS.prm = '" + prm + "': no such file");
      const std::string          out = p.get_string("out");
      studies::ThroughPeakResult r;
      try
        {
          r = studies::run_through_peak(prm, out, p.get_flag("quick"), std::cerr);
        }
      catch (const studies::ProblemInputError &e)
        {
          std::cerr << program << ": error: " << e.what() << '\n';
          return 2;
        }
      catch (const fem::RestartRefused &e)
        {
          std::cerr << program << ": error: " << e.what() << '\n';
          return 2;
        }
      std::cerr << program << ": wrote " << out << "/through_peak.csv, " << out
                << "/summary.json and " << out << "/through_peak.md\n";
      if (!p.get_flag("no-plot"))
        rve::run_plot_script(program, "plot_through_peak.py", out, p.get_string("python"));
      int status = 0;
      for (const studies::ThroughPeakRun &q : r.runs)
        if (!q.ok)
          {
            std::cerr << program << ": method '" << q.method << "': " << q.status << '\n';
            status = 1;
          }
      return status;
    }
  catch (const UsageError &e)
    {
      std::cerr << program << ": " << e.what() << '\n';
      return rve::exit_usage;
    }
}
} // namespace fedem
