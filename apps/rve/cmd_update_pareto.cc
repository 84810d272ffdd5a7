/// `rve update-pareto`: the speed–accuracy chart of one coupling RVE update (issue 13); the
/// experiment is lab/update_pareto.h, this is its command line.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "lab/update_pareto.h"

#include <iostream>

namespace
{
using namespace rve;

int run_update_pareto_command(const std::vector<std::string> &args)
{
  ArgumentParser p("rve update-pareto",
                   "Sweeps the RVE update protocol (integrator, dt as a fraction of the critical "
                   "dt, inertial number\nof the ramp, relaxation scheme, tolerance) on the "
                   "increment diag(-1e-3 axial, +0.5e-3 lateral)\nand measures each update "
                   "against a reference of the same run (slowest ramp, Gear at 0.05 ts,\n"
                   "tightest criterion). Writes DIR/pareto.csv, DIR/summary.json and "
                   "DIR/pareto.png.\nWithout --grains: 25, 100 and 400 grains; --quick: 25 "
                   "grains only.");
  p.add_optional_int("grains", "grains per RVE (a square number)");
  p.add_uint64("seed", "seed of the Voronoi tessellation", 1);
  p.add_double("p0", "preparation pressure [Pa]", 160e3);
  p.add_string("out", "output directory (created if missing)", std::nullopt);
  p.add_int("threads", "worker threads (results other than cpu_s are identical for any count)", 1);
  p.add_flag("quick", "25 grains only");
  p.add_flag("reduced", "an 8-point sweep instead of the full 52-point one");
  p.add_flag("no-legacy", "do not run today's coupling update (legacy) as a point");
  add_plot_options(p, "do not run the plot script");
  if (!p.parse(args))
    return 0;
  UpdateParetoOptions o;
  if (p.has("grains"))
    o.grains = {static_cast<int>(p.get_int("grains"))};
  else if (p.get_flag("quick"))
    o.grains = {25};
  o.reduced             = p.get_flag("reduced");
  o.legacy              = !p.get_flag("no-legacy");
  o.seed                = p.get_uint64("seed");
  o.pressure            = p.get_double("p0");
  o.threads             = read_thread_count(p);
  const std::string out = p.get_string("out");
  if (out.empty())
    throw UsageError("argument --out: empty directory name");
  const UpdateParetoResult r = run_update_pareto(o);
  write_update_pareto(out, o, r);
  for (std::size_t k = 0; k < o.grains.size(); ++k)
    {
      std::cerr << "rve update-pareto: " << o.grains[k] << " grains: reference "
                << r.references[k].steps << " steps (" << r.references[k].status << ")";
      if (r.best_below_half_percent[k] >= 0)
        {
          const UpdateParetoPoint &b =
              r.points[static_cast<std::size_t>(r.best_below_half_percent[k])];
          std::cerr << "; cheapest front point at error <= 0.5 %: " << b.steps << " steps, "
                    << b.error_of_increment << " (" << b.integrator << ", dt " << b.dt_fraction
                    << ", I " << b.inertial_number << ", " << b.scheme << ", tol "
                    << b.stress_tolerance << ")";
        }
      for (const UpdateParetoPoint &d : r.points)
        if (d.grains == o.grains[k] && (d.label == "default" || d.label == "legacy"))
          std::cerr << "; " << d.label << " " << d.steps << " steps, error " << d.error_of_increment
                    << " (" << d.status << ")";
      std::cerr << '\n';
    }
  if (!p.get_flag("no-plot"))
    run_plot_script("rve update-pareto", "plot_update_pareto.py", out, p.get_string("python"));
  return 0;
}
} // namespace

static const rve::CommandRegistration
    update_pareto_registration("update-pareto",
                               "speed-accuracy chart of one coupling RVE update (issue 13)",
                               run_update_pareto_command);
