/// `rve limits`: the numerical limits of the DEM, each driven through its edge (issue 16);
/// the experiment is lab/limits.h, this is its command line.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "lab/limits.h"

#include <iostream>

namespace
{
using namespace rve;

int run_limits_command(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve limits",
      "Drives each numerical limit of the DEM through its edge (MODEL.md §3-4): the time step\n"
      "through the critical value (Gear 3/16, 3/20, Verlet; damped and undamped) against the\n"
      "Gershgorin estimate, the loading rate through the quasi-static limit (5 % at half the\n"
      "rate), the membrane's theta_th at both extremes (detaching, flipping), the relaxation\n"
      "against its budget and the period-two chatter. Every case ends with a status and a\n"
      "diagnosis. Writes DIR/limits.csv, DIR/critical_dt.csv, DIR/summary.json, DIR/limits.md\n"
      "and a PNG per sweep. --quick: small samples and fewer points (a few minutes).");
  p.add_string("out", "output directory (created if missing)", std::nullopt);
  p.add_uint64("seed", "Voronoi seed of the samples", 1);
  p.add_int("threads", "worker threads (results are identical for any count)", 1);
  p.add_flag("quick", "small samples, fewer points");
  add_plot_options(p, "do not run the plot script");
  if (!p.parse(args))
    return 0;
  LimitsSettings s      = limits_settings(p.get_flag("quick"));
  s.seed                = p.get_uint64("seed");
  s.threads             = read_thread_count(p);
  const std::string out = p.get_string("out");
  if (out.empty())
    throw UsageError("argument --out: empty directory name");
  const LimitsResult r = run_limits(s);
  write_limits(out, s, r);
  write_limits_report(out, s, r);
  for (const CriticalTimeStepRow &c : r.critical)
    std::cerr << "rve limits: critical dt " << c.integrator << (c.damped ? " damped" : " undamped")
              << " " << c.measured_lower << " ts (estimate " << c.estimate << " ts)\n";
  std::cerr << "rve limits: " << r.cases.size() << " cases; quasi-static below "
            << r.quasi_static_rate << " /s; " << r.wall_time_s << " s\n";
  if (!p.get_flag("no-plot"))
    run_plot_script("rve limits", "plot_limits.py", out, p.get_string("python"));
  return 0;
}
} // namespace

static const rve::CommandRegistration
    limits_registration("limits",
                        "numerical limits of the DEM, each driven through its edge (issue 16)",
                        run_limits_command);
