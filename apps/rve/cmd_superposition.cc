/// `rve superposition`: the superposition test of MODEL.md §7 (thesis §5.2.3): a proportional
/// path at constant lateral pressure against stair paths of alternating Δp = Δσ and Δq = Δσ
/// steps; Δε = max_e |γ(e) − γ0(e)| vs Δσ, fitted by a line.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/superposition.h"

#include "dem/types.h"

#include <iostream>

namespace
{
using namespace rve;

int run_superposition(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve superposition",
      "Superposition test (MODEL.md §7, thesis §5.2.3) on a periodic sample at p0: the\n"
      "proportional path at constant lateral pressure (mixed cell control: axial strain ramped,\n"
      "lateral stress held at p0) against stair paths of alternating dp = ds and dq = ds steps\n"
      "(full stress control), all up to q = --q-end p0. Delta eps = max_e |gamma(e) - gamma0(e)|\n"
      "vs ds, fitted by a line. The quasi-static check repeats the proportional path at half the\n"
      "strain rate. Writes DIR/summary.json, DIR/paths.csv and PNG plots.\n"
      "--quick: steps 0.4, 0.1, 0.02 p0.");
  add_experiment_options(p);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_double("shrink", "grain shrink factor of the preparation (1: perfect packing)", 1.0);
  p.add_double("p0", "confining pressure [Pa]", 640e3);
  p.add_double("q-end", "final q / p0 of the paths", 0.4);
  p.add_string("steps",
               "comma-separated stair steps ds / p0",
               std::string("0.4,0.2,0.1,0.05,0.02,0.01,0.005,0.002,0.001"));
  p.add_double("strain-rate", "axial strain rate of the proportional path [1/s]", 0.01);
  p.add_double("stair-rate", "stress rate of the stair ramps [Pa/s]", 2.56e6);
  if (!p.parse(args))
    return 0;
  const ExperimentOptions o = read_experiment_options(p);
  SuperpositionSettings   s;
  s.cells                   = static_cast<int>(p.get_int("cells"));
  s.shrink                  = p.get_double("shrink");
  s.seed                    = o.seed;
  s.p0                      = p.get_double("p0");
  s.q_end                   = p.get_double("q-end");
  s.strain_rate             = p.get_double("strain-rate");
  s.stair_rate              = p.get_double("stair-rate");
  std::vector<double> steps = parse_double_list("--steps", p.get_string("steps"));
  if (o.quick)
    steps = {0.4, 0.1, 0.02};
  dem::check_range("cells", s.cells, 3, 100);
  dem::check_range("shrink", s.shrink, 0, 1, true, false);
  dem::check_range("p0", s.p0, 0, 1e12, true);
  dem::check_range("q-end", s.q_end, 0, 1, true, true);
  dem::check_range("strain-rate", s.strain_rate, 0, 10, true);
  dem::check_range("stair-rate", s.stair_rate, 0, 1e12, true);
  for (double x : steps)
    if (!(x > 0 && x <= s.q_end))
      throw UsageError("argument --steps: steps must lie in (0, q-end]");

  const SuperpositionExperiment e = run_superposition_experiment(s, steps, o.threads);
  write_superposition_table(e, o.out);
  write_summary(o.out, superposition_summary_json(e));
  if (o.plot)
    run_plot_script("rve superposition", "plot_superposition.py", o.out, o.python);
  std::cerr << "rve superposition: delta_eps = " << e.slope << " dsigma/p0 + " << e.intercept
            << "; quasi-static change " << e.qs.relative_change << "\n";
  return e.ok ? 0 : 1;
}
} // namespace

RVE_COMMAND(superposition, "proportional vs stair stress paths (MODEL.md §7)", run_superposition);
