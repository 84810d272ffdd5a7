/// `rve response`: the envelope experiment of `rve envelope` swept over pressures and stress
/// ratios (MODEL.md §7, TARGETS.md E2–E5): E, ν, α, φ, ψ, h vs q/p, the linear fits of φ and
/// ψ vs q/p, and the parameter table of the FE elasto-plastic law (fem/response_table.h).
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/response.h"

#include <iostream>

namespace
{
using namespace rve;

int run_response(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve response",
      "The envelope of `rve envelope` (--boundary membrane, the default, or periodic) at every\n"
      "state of a grid of pressures p and stress ratios q/p (MODEL.md §7): E, nu, alpha, phi,\n"
      "psi, h and the sliding fraction vs q/p, linear fits of phi and psi vs q/p,\n"
      "and DIR/table.csv, the parameter table of the FE elasto-plastic law "
      "(fem/response_table.h).\n"
      "Writes DIR/summary.json, DIR/table.csv, DIR/states/<i>/ (envelope.csv, fits.csv) and PNG\n"
      "plots. --quick: p = 160 kPa, q/p = 0, 0.25, 0.5, 12 directions.");
  add_experiment_options(p);
  p.add_string("boundary",
               "sample and boundary: membrane (the thesis's) or periodic",
               std::string("membrane"));
  p.add_int("cells", "cells along each side of the tessellation", 10);
  p.add_double("shrink",
               "grain shrink factor of the preparation (1: perfect packing; periodic boundary "
               "only)",
               1.0);
  p.add_string(
      "pressures", "comma-separated pressures p [Pa]", std::string("160e3,320e3,640e3,1280e3"));
  p.add_string(
      "ratios", "comma-separated stress ratios q/p", std::string("0,0.1,0.2,0.3,0.4,0.5,0.6,0.7"));
  p.add_int("directions", "number of probe directions", 36);
  p.add_double("dsigma", "|dsigma| / p", 1e-4);
  p.add_double("ramp-time", "time of each load and unload ramp of a probe [s]", 2.5e-3);
  p.add_double("path-time", "time of the axial loading stage of the path [s]", 0.25);
  p.add_int("qs-directions", "directions repeated at half the ramp rate per state", 2);
  p.add_flag("elastic-check", "also run the mu = infinity cross-check at every state");
  if (!p.parse(args))
    return 0;
  const ExperimentOptions o = read_experiment_options(p);
  EnvelopeSettings        base;
  base.boundary                 = parse_envelope_boundary("--boundary", p.get_string("boundary"));
  base.cells                    = static_cast<int>(p.get_int("cells"));
  base.shrink_factor            = p.get_double("shrink");
  base.directions               = static_cast<int>(p.get_int("directions"));
  base.dsigma_over_p            = p.get_double("dsigma");
  base.probe_ramp_time          = p.get_double("ramp-time");
  base.path_ramp_time           = p.get_double("path-time");
  base.qs_directions            = static_cast<int>(p.get_int("qs-directions"));
  base.elastic_check            = p.get_flag("elastic-check");
  std::vector<double> pressures = parse_double_list("--pressures", p.get_string("pressures"));
  std::vector<double> ratios    = parse_double_list("--ratios", p.get_string("ratios"));
  if (o.quick)
    {
      pressures          = {160e3};
      ratios             = {0.0, 0.25, 0.5};
      base.directions    = 12;
      base.qs_directions = std::min(base.qs_directions, 1);
    }
  for (double x : pressures)
    if (!(x > 0))
      throw UsageError("argument --pressures: pressures must be > 0");
  for (double r : ratios)
    if (!(r >= 0 && r < 1))
      throw UsageError("argument --ratios: ratios must lie in [0, 1)");
  base.validate();

  ResponseSettings settings;
  settings.base              = base;
  settings.pressures         = pressures;
  settings.ratios            = ratios;
  settings.seeds             = o.sample_seeds();
  settings.threads           = o.threads;
  const ResponseExperiment e = run_response_experiment(settings);
  write_response_states(e, o.out);
  write_response_table(e, o.out);
  write_summary(o.out, response_summary_json(e, o.seed));
  if (o.plot)
    run_plot_script("rve response", "plot_response.py", o.out, o.python);
  const int failed = e.failed_states();
  std::cerr << "rve response: phi = " << e.phi_fit.first << " + " << e.phi_fit.second
            << " q/p, psi = " << e.psi_fit.first << " + " << e.psi_fit.second << " q/p; " << failed
            << " failed states\n";
  return failed == 0 ? 0 : 1;
}
} // namespace

RVE_COMMAND(response,
            "envelopes over a grid of pressures and stress ratios (MODEL.md §7)",
            run_response);
