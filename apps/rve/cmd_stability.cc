/// `rve stability`: the failure line by the stability search of MODEL.md §7 (for each p the
/// largest q at which the sample comes to rest after the load), its fit q = qc (p/p_ref)^β,
/// and a map of the second-order work d2W over stress ratios below it.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/stability_search.h"

#include <iostream>

namespace
{
using namespace rve;

int run_stability(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve stability",
      "Failure line by the stability search (MODEL.md §7): for each pressure p the largest q at\n"
      "which a sample (--boundary membrane, the default, or periodic), driven by the path of "
      "MODEL.md §7 (isotropic to p - q, axial to\n"
      "p + q), comes to rest (relaxation criteria met within --rest-time); scan in q/p, then\n"
      "bisection. Fit q = qc (p/p_ref)^beta. Then the second-order work at the --map-ratios below\n"
      "the failure line (envelopes of --directions probes). The quasi-static check repeats the\n"
      "search at the first pressure with half the loading rate. Writes DIR/summary.json,\n"
      "DIR/trials.csv, DIR/d2w_map.csv and PNG plots. --quick: p = 160, 640 kPa, map q/p = 0.2.");
  add_experiment_options(p);
  p.add_string("boundary",
               "sample and boundary: membrane (the thesis's) or periodic",
               std::string("membrane"));
  p.add_int("cells", "cells along each side of the tessellation", 10);
  p.add_double("shrink", "grain shrink factor of the preparation (1: perfect packing)", 1.0);
  p.add_string(
      "pressures", "comma-separated pressures p [Pa]", std::string("160e3,320e3,640e3,1280e3"));
  p.add_double("p-ref", "reference pressure of the fit [Pa]", 160e3);
  p.add_double("path-time", "time of the axial stage of the path [s]", 0.25);
  p.add_double("rest-time", "longest relaxation counted as coming to rest [s]", 1.0);
  p.add_double("start-ratio", "first q/p of the scan", 0.3);
  p.add_double("ratio-step", "q/p step of the scan", 0.1);
  p.add_int("bisections", "bisection steps after the scan", 3);
  p.add_string("map-ratios", "comma-separated q/p of the d2W map", std::string("0.1,0.3,0.5"));
  p.add_int("directions", "probe directions of the d2W map", 12);
  p.add_flag("no-qs", "skip the quasi-static check of the search");
  if (!p.parse(args))
    return 0;
  const ExperimentOptions     o = read_experiment_options(p);
  StabilityExperimentSettings x;
  StabilitySearchSettings    &s  = x.search;
  s.boundary                     = parse_envelope_boundary("--boundary", p.get_string("boundary"));
  s.cells                        = static_cast<int>(p.get_int("cells"));
  s.shrink                       = p.get_double("shrink");
  s.seed                         = o.seed;
  s.path_time                    = p.get_double("path-time");
  s.rest_time                    = p.get_double("rest-time");
  s.start_ratio                  = p.get_double("start-ratio");
  s.ratio_step                   = p.get_double("ratio-step");
  s.bisections                   = static_cast<int>(p.get_int("bisections"));
  const double        p_ref      = p.get_double("p-ref");
  std::vector<double> pressures  = parse_double_list("--pressures", p.get_string("pressures"));
  std::vector<double> map_ratios = parse_double_list("--map-ratios", p.get_string("map-ratios"));
  const int           directions = static_cast<int>(p.get_int("directions"));
  if (o.quick)
    {
      pressures  = {160e3, 640e3};
      map_ratios = {0.2};
    }
  dem::check_range("cells", s.cells, 3, 100);
  dem::check_range("shrink", s.shrink, 0, 1, true, false);
  if (s.boundary == EnvelopeBoundary::membrane && s.shrink != 1.0)
    throw UsageError("argument --shrink: " + std::to_string(s.shrink) +
                     " is not allowed with --boundary membrane (allowed: 1)");
  dem::check_range("path-time", s.path_time, 0, 100);
  dem::check_range("rest-time", s.rest_time, 0, 100, true);
  dem::check_range("start-ratio", s.start_ratio, 0, 1, true, true);
  dem::check_range("ratio-step", s.ratio_step, 0, 1, true);
  dem::check_range("bisections", s.bisections, 0, 20);
  dem::check_range("p-ref", p_ref, 0, 1e12, true);
  dem::check_range("directions", directions, 4, 3600);
  for (double x : pressures)
    if (!(x > 0))
      throw UsageError("argument --pressures: pressures must be > 0");
  for (double r : map_ratios)
    if (!(r >= 0 && r < 1))
      throw UsageError("argument --map-ratios: ratios must lie in [0, 1)");

  x.pressures  = pressures;
  x.map_ratios = map_ratios;
  x.directions = directions;
  x.p_ref      = p_ref;
  x.with_qs    = !p.get_flag("no-qs");
  x.seeds      = o.sample_seeds();
  x.threads    = o.threads;

  const StabilityExperiment e = run_stability_experiment(x);
  write_stability_tables(e, o.out);
  write_summary(o.out, stability_summary_json(e, o.seed));
  if (o.plot)
    run_plot_script("rve stability", "plot_stability.py", o.out, o.python);
  std::cerr << "rve stability: q = " << e.qc << " Pa (p/" << p_ref << ")^" << e.beta
            << "; quasi-static change " << e.qs.relative_change << "\n";
  return 0;
}
} // namespace

RVE_COMMAND(stability,
            "failure line by the stability search and d2W maps (MODEL.md §7)",
            run_stability);
