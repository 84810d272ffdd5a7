/// `rve critical-state`: TARGETS.md B4, a dense and a loose periodic sample sheared at
/// constant lateral pressure to a large axial strain (critical_state.h); residual void
/// ratios and deviators compared per seed, judged over seeds.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/critical_state.h"
#include "lab/experiment.h"

#include <iostream>

namespace
{
using namespace rve;

int run_critical_state(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve critical-state",
      "Critical state (TARGETS.md B4): per seed a dense sample (the perfect packing) and a loose\n"
      "one (periodic route of MODEL.md §5, grains shrunk by --loose-shrink, mu_prep = mu), both\n"
      "isotropic at p0, sheared on the periodic cell with mixed control (axial strain ramped at\n"
      "--rate, sigma2 = p0 and the shear stress servo-held) to eps1 = --strain. Residual void\n"
      "ratio and sigma1 - sigma2: means over eps1 in [2/3, 1] x strain; dense vs loose relative\n"
      "differences judged over the seeds (bands 10 % and 15 %). The quasi-static check repeats\n"
      "the first seed's runs at half the rate. Writes DIR/summary.json, DIR/curves.csv and\n"
      "DIR/critical_state.png. --quick: 6x6 cells, strain 0.06 at 0.2 /s, one sample.");
  add_experiment_options(p, 1, 5);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_double("p0", "confining pressure [Pa]", 160e3);
  p.add_double("strain", "final axial strain eps1 (compression positive)", 0.3);
  p.add_double("rate", "axial strain rate [1/s]", 0.1);
  p.add_int("record", "DEM steps between records of the curves", 1000);
  p.add_double("loose-shrink", "grain shrink factor of the loose sample's preparation", 0.6);
  p.add_double("loose-friction",
               "mu_prep of the loose sample's compression (restored to mu after it; above mu\n"
               "gives a looser sample, a choice beyond MODEL.md's mu_prep <= mu)",
               0.25);
  if (!p.parse(args))
    return 0;
  ExperimentOptions     o = read_experiment_options(p);
  CriticalStateSettings st;
  st.cells           = static_cast<int>(p.get_int("cells"));
  st.p0              = p.get_double("p0");
  st.max_strain      = p.get_double("strain");
  st.strain_rate     = p.get_double("rate");
  st.record_interval = static_cast<long>(p.get_int("record"));
  st.loose_shrink    = p.get_double("loose-shrink");
  st.loose_friction  = p.get_double("loose-friction");
  st.validate();
  if (o.quick)
    {
      st.cells       = 6;
      st.max_strain  = 0.06;
      st.strain_rate = 0.2;
      o.samples      = 1;
    }
  const CriticalStateExperiment e = run_critical_state_experiment(st, o.sample_seeds(), o.threads);
  write_critical_state_curves(e, o.out);
  write_summary(o.out, critical_state_summary_json(e));
  if (o.plot)
    run_plot_script("rve critical-state", "plot_critical_state.py", o.out, o.python);

  for (std::size_t i = 0; i < e.runs.size(); ++i)
    if (!e.runs[i].ok)
      std::cerr << "rve critical-state: seed " << e.tasks[i].seed << " "
                << sample_kind(e.tasks[i].dense) << " at " << e.tasks[i].rate
                << " /s: " << e.runs[i].message << "\n";
  const MeanSe &de_m = e.void_ratio_difference_mean, &dq_m = e.q_difference_mean;
  std::cerr << "rve critical-state: |de|/e = " << de_m.mean << " +- " << de_m.se
            << ", |dq|/q = " << dq_m.mean << " +- " << dq_m.se << " (" << de_m.n
            << " samples); quasi-static change " << e.quasi_static_change << "; " << e.cpu_s
            << " s CPU\n";
  return e.failed_runs() == 0 ? 0 : 1;
}
} // namespace

// A name with a hyphen cannot go through RVE_COMMAND (it pastes the name into an identifier).
static const rve::CommandRegistration critical_state_registration(
    "critical-state", "dense vs loose sample at large strain (TARGETS.md B4)", run_critical_state);
