/// `rve yield-probe`: the yield-surface probe of MODEL.md §7 (thesis §6.3.4): load to (p, q),
/// unload by Δ, reload in many directions in small stress steps and locate the sharp change
/// of slope of the strain response along each direction.
#include "apps/cli/cli.h"
#include "apps/rve/experiment_options.h"
#include "lab/yield_probe.h"

#include <cmath>

namespace
{
using namespace rve;

int run_yield_probe(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve yield-probe",
      "Yield-surface probe (MODEL.md §7, thesis §6.3.4) on a periodic sample: driven to (p, q)\n"
      "by the path of MODEL.md §7, unloaded by --unload (a fraction of p) along\n"
      "--unload-direction, then clones are reloaded in --directions directions by --increments\n"
      "stress steps of unload/--per-unload each; along each direction the first step whose\n"
      "compliance |de|/|ds| exceeds --jump times the mean of the steps before it is the yield\n"
      "point. The quasi-static check repeats direction 0 at half the ramp rate. Writes\n"
      "DIR/summary.json and DIR/reload.csv. --quick: 4 directions.");
  add_experiment_options(p);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_double("shrink", "grain shrink factor of the preparation (1: perfect packing)", 1.0);
  p.add_double("p", "mean pressure p [Pa]", 160e3);
  p.add_double("q", "deviator q [Pa]", 40e3);
  p.add_double("path-time", "time of the axial stage of the path to (p, q) [s]", 0.25);
  p.add_double("unload", "unloading distance / p", 0.1);
  p.add_double("unload-direction", "direction of the unloading in the (p, q) plane [deg]", 225.0);
  p.add_int("directions", "reloading directions", 12);
  p.add_int("per-unload", "stress steps per unloading distance", 5);
  p.add_int("increments", "stress steps along each direction", 10);
  p.add_double("ramp-time", "ramp time of each stress step [s]", 2.5e-3);
  p.add_double("jump", "slope ratio that marks yielding", 1.05);
  if (!p.parse(args))
    return 0;
  const ExperimentOptions o = read_experiment_options(p);
  YieldProbeSettings      x;
  EnvelopeSettings       &st = x.state;
  st.boundary                = EnvelopeBoundary::periodic; // the yield probe's sample
  st.cells                   = static_cast<int>(p.get_int("cells"));
  st.shrink_factor           = p.get_double("shrink");
  st.p                       = p.get_double("p");
  st.q                       = p.get_double("q");
  st.path_ramp_time          = p.get_double("path-time");
  x.unload                   = p.get_double("unload");
  x.unload_direction         = p.get_double("unload-direction") * M_PI / 180.0;
  x.directions               = o.quick ? 4 : static_cast<int>(p.get_int("directions"));
  x.per_unload               = static_cast<int>(p.get_int("per-unload"));
  x.increments               = static_cast<int>(p.get_int("increments"));
  x.ramp_time                = p.get_double("ramp-time");
  x.jump                     = p.get_double("jump");
  x.seed                     = o.seed;
  x.threads                  = o.threads;
  dem::check_range("unload", x.unload, 0, 0.5, true);
  dem::check_range("directions", x.directions, 1, 3600);
  dem::check_range("per-unload", x.per_unload, 1, 1000);
  dem::check_range("increments", x.increments, 2, 10000);
  dem::check_range("ramp-time", x.ramp_time, 0, 10);
  dem::check_range("jump", x.jump, 1, 100, true);
  st.validate();

  const YieldProbeExperiment e = run_yield_probe_experiment(x);
  write_yield_probe_reloads(e, o.out);
  write_summary(o.out, yield_probe_summary_json(e));
  return e.status;
}
} // namespace

static const rve::CommandRegistration yield_probe_registration(
    "yield-probe",
    "load, unload, reload in many directions: the yield surface (MODEL.md §7)",
    run_yield_probe);
