/// `rve envelope`: the incremental response envelope at one stress state (MODEL.md §7) on the
/// thesis's membrane sample (default) or the periodic cell: strain, elastic and plastic
/// envelopes, E, ν, α, the fitted flow rule, the two six-parameter laws, the second-order
/// work and the μ = ∞ elastic cross-check.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/envelope_experiment.h"

#include <cmath>
#include <iostream>

namespace
{
using namespace rve;

int run_envelope(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve envelope",
      "Incremental response envelope at one stress state (MODEL.md §7). --boundary membrane\n"
      "(default, the thesis's): a perfect packing cut from a periodic tessellation (jagged\n"
      "outline) in the floppy membrane on all sides, the increments applied membrane pressures,\n"
      "contour strains of all grains. --boundary periodic: the periodic cell under full stress\n"
      "control, cell strains (--shrink for its porous route). Each sample is compressed\n"
      "isotropically to p - q, loaded axially to (p, q), relaxed, cloned, and each clone is\n"
      "loaded by dsigma(theta) and unloaded (the null probe, dsigma = 0, measures the drift and\n"
      "is subtracted). Stresses compressive positive [Pa], axis 1 = axial (y). Writes\n"
      "DIR/summary.json, DIR/envelope.csv, DIR/fits.csv, DIR/samples.csv and PNG plots.\n"
      "--quick: 12 directions, 2 directions in the quasi-static check.");
  add_experiment_options(p);
  p.add_string("boundary",
               "sample and boundary: membrane (the thesis's) or periodic",
               std::string("membrane"));
  p.add_int("cells", "cells along each side of the tessellation", 10);
  p.add_optional_double("sigma1", "axial stress sigma1, compressive [Pa] (with --sigma2)");
  p.add_optional_double("sigma2", "lateral stress sigma2, compressive [Pa] (with --sigma1)");
  p.add_optional_double("p",
                        "mean pressure p [Pa] (with --q; default sigma1 = 200 kPa, "
                        "sigma2 = 120 kPa)");
  p.add_optional_double("q", "deviator q = (sigma1 - sigma2)/2 [Pa] (with --p)");
  p.add_double("shrink",
               "grain shrink factor of the preparation (1: perfect packing, 0.6: "
               "porous periodic route; periodic boundary only)",
               1.0);
  p.add_int("directions", "number of probe directions", 36);
  p.add_double("dsigma", "|dsigma| / p", 1e-4);
  p.add_double("ramp-time", "time of each load and unload ramp of a probe [s]", 2.5e-3);
  p.add_double("path-time", "time of the axial loading stage of the path to (p, q) [s]", 0.25);
  p.add_int("qs-directions", "directions repeated at half the ramp rate (0: no check)", 4);
  p.add_flag("no-elastic-check", "skip the mu = infinity cross-check");
  p.add_flag("keep-drift", "do not subtract the null probe (creep of the base state)");
  p.add_flag("path-check",
             "also repeat the first sample with the path to (p, q) at half the "
             "rate and report the change of its envelope");
  if (!p.parse(args))
    return 0;
  const ExperimentOptions o = read_experiment_options(p);

  EnvelopeSettings st;
  st.boundary         = parse_envelope_boundary("--boundary", p.get_string("boundary"));
  st.cells            = static_cast<int>(p.get_int("cells"));
  const bool by_sigma = p.has("sigma1") || p.has("sigma2");
  const bool by_pq    = p.has("p") || p.has("q");
  if (by_sigma && by_pq)
    throw UsageError("argument --p/--q: give either --sigma1 --sigma2 or --p --q");
  if (by_sigma)
    {
      if (!p.has("sigma1") || !p.has("sigma2"))
        throw UsageError(std::string("argument ") + (p.has("sigma1") ? "--sigma2" : "--sigma1") +
                         ": --sigma1 and --sigma2 go together");
      const double s1 = p.get_double("sigma1"), s2 = p.get_double("sigma2");
      if (!(s1 > 0) || !(s2 > 0))
        throw UsageError("argument --sigma1/--sigma2: stresses must be compressive (> 0)");
      st.p = 0.5 * (s1 + s2);
      st.q = 0.5 * (s1 - s2);
    }
  else if (by_pq)
    {
      if (!p.has("p") || !p.has("q"))
        throw UsageError(std::string("argument ") + (p.has("p") ? "--q" : "--p") +
                         ": --p and --q go together");
      st.p = p.get_double("p");
      st.q = p.get_double("q");
      if (!(st.p > 0) || !(std::abs(st.q) < st.p))
        throw UsageError("argument --p/--q: need p > 0 and |q| < p");
    }
  else
    {
      st.p = 160e3;
      st.q = 40e3;
    }
  st.shrink_factor   = p.get_double("shrink");
  st.directions      = static_cast<int>(p.get_int("directions"));
  st.dsigma_over_p   = p.get_double("dsigma");
  st.probe_ramp_time = p.get_double("ramp-time");
  st.path_ramp_time  = p.get_double("path-time");
  st.qs_directions   = static_cast<int>(p.get_int("qs-directions"));
  st.elastic_check   = !p.get_flag("no-elastic-check");
  st.subtract_drift  = !p.get_flag("keep-drift");
  if (o.quick)
    {
      st.directions    = 12;
      st.qs_directions = std::min(st.qs_directions, 2);
    }
  st.validate();

  const EnvelopeExperiment e =
      run_envelope_experiment(st, o.sample_seeds(), o.threads, p.get_flag("path-check"));
  write_summary(o.out, envelope_summary_json(e, o.seed));
  write_envelope_csv(o.out, e.samples);
  write_fits_csv(o.out, e.mean);
  write_samples_csv(o.out, e.samples, e.keys, st.boundary);
  if (o.plot)
    run_plot_script("rve envelope", "plot_envelope.py", o.out, o.python);
  const EnvelopeKeys &mean = e.mean;
  std::cerr << "rve envelope: E = " << mean.E_Pa / 1e6 << " MPa, nu = " << mean.nu
            << ", alpha = " << mean.alpha << ", phi = " << mean.yield_direction_deg
            << " deg, psi = " << mean.flow_direction_deg
            << " deg, h = " << mean.plastic_modulus_Pa / 1e6
            << " MPa, sliding fraction = " << mean.sliding_fraction << " ("
            << to_string(st.boundary) << "), quasi-static change " << mean.quasi_static_change
            << "\n";
  return e.status;
}
} // namespace

RVE_COMMAND(envelope,
            "incremental response envelope at one stress state (MODEL.md §7)",
            run_envelope);
