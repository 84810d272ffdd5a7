#include "pareto.h"

#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "fem/restart_refused.h"
#include "studies/pareto.h"
#include "studies/run_problem.h"

#include <filesystem>
#include <iostream>

namespace fedem
{
namespace
{
using rve::UsageError;
const char *const program = "fedem pareto";
} // namespace

int pareto_command(const std::vector<std::string> &args)
{
  try
    {
      rve::ArgumentParser p(
          program,
          "Runs the boundary-value problem of PARAMS.prm (the first argument) at a sweep of\n"
          "settings: the reference (the file's own settings, every point in the DEM),\n"
          "adaptive model choice with the secant surrogate at tolerances 0.4 and 0.8 (audit\n"
          "1/8; 0.2 and 0.4 with --quick), the staggered setting (the default: every point's\n"
          "DEM once per step on the last step's strain, the surrogate in the Newton\n"
          "iterations), the corrected setting (the surrogate until Newton converges, then\n"
          "every point's DEM once at the converged strain and Newton on), the elastic surrogate,\n"
          "and fewer grains per RVE without and with adaptivity. Each is measured against\n"
          "the reference: the\n"
          "load-displacement error (L2 of the platen force increment over the curve, before\n"
          "and after the reference's peak), the peak load error, the band angle error, the\n"
          "DEM steps (dem_fraction) and the CPU time. Writes OUT/pareto.csv,\n"
          "OUT/summary.json (points, front, reference, default, machine), OUT/runs/NAME/ (each\n"
          "run's outputs, .prm and log) and, with matplotlib, OUT/pareto.png. --quick runs\n"
          "the problem at 2 x 2 elements with RVEs of 5 x 5 grains, a pool of 4 templates and\n"
          "4 steps of 2e-3, and a shorter sweep (the tests).");
      p.add_string("out", "output directory (created if missing)", std::string("pareto"));
      p.add_flag("quick", "the 2 x 2-element version and a shorter sweep");
      rve::add_plot_options(p, "do not run the plot script plot_pareto.py");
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
      const std::string     out = p.get_string("out");
      studies::ParetoResult r;
      try
        {
          r = studies::run_pareto(prm, out, p.get_flag("quick"), std::cerr);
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
      std::cerr << program << ": wrote " << out << "/pareto.csv and " << out << "/summary.json\n";
      if (!p.get_flag("no-plot"))
        rve::run_plot_script(program, "plot_pareto.py", out, p.get_string("python"));
      for (const studies::ParetoPoint &q : r.points)
        if (!q.ok)
          {
            std::cerr << program << ": setting '" << q.setting.name << "': " << q.status << '\n';
            return 1;
          }
      return 0;
    }
  catch (const UsageError &e)
    {
      std::cerr << program << ": " << e.what() << '\n';
      return rve::exit_usage;
    }
}
} // namespace fedem
