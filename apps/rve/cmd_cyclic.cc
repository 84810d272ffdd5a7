/// `rve cyclic`: the cyclic loading test of MODEL.md §8 (TARGETS.md C1) on dense frame
/// samples; the experiment is lab/cyclic_experiment.h.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/cyclic_experiment.h"

#include <cmath>
#include <iostream>
#include <limits>

namespace
{
using namespace rve;

int run_cyclic(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve cyclic",
      "Cyclic loading (MODEL.md §8, TARGETS.md C1): dense sample in four walls (box route with "
      "short\npreparation cycles), isotropic compression to p0, sigma1 = p0 held, sigma2 = p0 + "
      "dsigma[1 - cos(pi t/t0)]/2.\nStrain of the RVE within --rve-radius grain sizes of the "
      "centre (contour strain). Also runs the\nmu = infinity control (--control-cycles) on every "
      "sample and the quasi-static check (three cycles at 2 t0)\non the first sample. Writes "
      "DIR/summary.json, "
      "cycles.csv, loops.csv, control.csv and PNG plots. Compression\npositive, gamma = eps1 - "
      "eps2, axis 1 = y. --quick: 3 cycles of t0 = 0.02 s, 5 preparation cycles.\nEvery finished "
      "run is kept in DIR/checkpoints/ until the end, and every run's state every\n"
      "--state-interval cycles: a killed run started again with the same arguments reads the\n"
      "finished runs instead of running them again and continues the others from their last\n"
      "state, bit for bit.");
  add_experiment_options(p);
  p.add_int("cells", "Voronoi cells along each side (>= 24 for the RVE of radius 10)", 24);
  p.add_int("cycles", "load cycles (one cycle = 2 t0)", 10);
  p.add_double("amplitude", "dsigma / p0", 0.6);
  p.add_double("t0", "half period t0 [s] (MODEL.md §4 choice)", 0.25);
  p.add_double("p0", "confining pressure [Pa]", 160e3);
  p.add_double("rve-radius", "RVE radius in grain sizes sqrt(mean grain area)", 10);
  p.add_int("records", "points per cycle of the hysteresis loops", 40);
  p.add_int("prep-cycles", "wall-load cycles of the box preparation", 20);
  p.add_double("prep-cycle-time", "period of the preparation cycles [s]", 0.01);
  p.add_double("settle", "hold at p0 before the cycles [s]", 0.05);
  p.add_string("integrator",
               "integrator of the cycles: gear, gear-3/20 or verlet (the preparation runs gear)",
               "gear");
  p.add_double("time-step", "dt of the cycles [s] (the thesis: 2.5e-6 = ts/10)", 2.5e-6);
  p.add_string("clip", "overlap of the cycles: sutherland-hodgman or walk", "sutherland-hodgman");
  p.add_int(
      "control-cycles", "cycles of the mu = infinity control run of every sample (0: none)", 6);
  p.add_int("state-interval",
            "cycles between the saved states of a run (DIR/checkpoints/state_*; 0: none)",
            10);
  p.add_flag("mu-infinite", "run the main cycles with mu = infinity as well");
  p.add_flag("no-rate-check", "skip the quasi-static check (three cycles at 2 t0)");
  if (!p.parse(args))
    return 0;
  const ExperimentOptions  o = read_experiment_options(p);
  CyclicExperimentSettings s;
  CyclicTestParameters    &base = s.base;
  base.cells                    = static_cast<int>(p.get_int("cells"));
  base.cycles                   = static_cast<int>(p.get_int("cycles"));
  base.amplitude                = p.get_double("amplitude");
  base.t0                       = p.get_double("t0");
  base.p0                       = p.get_double("p0");
  base.rve_radius               = p.get_double("rve-radius");
  base.records_per_cycle        = static_cast<int>(p.get_int("records"));
  base.prep_cycles              = static_cast<int>(p.get_int("prep-cycles"));
  base.prep_cycle_time          = p.get_double("prep-cycle-time");
  base.settle_time              = p.get_double("settle");
  base.integrator               = p.get_string("integrator");
  base.time_step                = p.get_double("time-step");
  base.clip                     = p.get_string("clip");
  if (p.get_flag("mu-infinite"))
    base.friction = std::numeric_limits<double>::infinity();
  const long long control_cycles = p.get_int("control-cycles");
  if (control_cycles < 0 || control_cycles > 1000000)
    throw UsageError("argument --control-cycles: " + std::to_string(control_cycles) +
                     " is outside the allowed range [0, 1000000]");
  s.control_cycles               = static_cast<int>(control_cycles);
  const long long state_interval = p.get_int("state-interval");
  if (state_interval < 0 || state_interval > 1000000)
    throw UsageError("argument --state-interval: " + std::to_string(state_interval) +
                     " is outside the allowed range [0, 1000000]");
  s.state_interval = static_cast<int>(state_interval);
  s.rate_check     = !p.get_flag("no-rate-check");
  if (o.quick)
    {
      base.cycles      = 3;
      base.t0          = 0.02;
      base.prep_cycles = 5;
    }
  base.validate();
  s.seeds                = o.sample_seeds();
  s.threads              = o.threads;
  s.checkpoint_directory = o.out / "checkpoints";

  const CyclicExperiment e = run_cyclic_experiment(s);
  write_cyclic_tables(e, o.out);
  write_summary(o.out, cyclic_summary_json(e, o.seed, o.samples));
  int failed = 0;
  for (const CyclicRun &r : e.runs)
    failed += !r.ok;
  const CyclicRun &first = e.runs[0];
  std::cerr << "rve cyclic: " << first.cycles.size() << " cycles, gamma_N = "
            << (first.cycles.empty() ? std::nan("") : first.cycles.back().gamma) << ", rate/cycle "
            << e.rates[0] << ", " << first.cycles_per_hour << " cycles/hour, mu=inf accumulation "
            << e.control[0].late << ", " << failed << " failed runs\n";
  if (o.plot)
    run_plot_script("rve cyclic", "plot_cyclic.py", o.out, o.python);
  // finished: the checkpoints served only to continue a killed run
  std::filesystem::remove_all(s.checkpoint_directory);
  return first.ok ? 0 : 1;
}
} // namespace

RVE_COMMAND(cyclic, "cyclic loading in a wall frame, ratcheting regimes (MODEL.md §8)", run_cyclic);
