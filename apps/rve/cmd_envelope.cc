/// `rve envelope`: the incremental response envelope at one stress state (MODEL.md §7) on
/// periodic samples: strain, elastic and plastic envelopes, E, ν, α, the fitted flow rule,
/// the two six-parameter laws, the second-order work and the μ = ∞ elastic cross-check.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/envelope_experiment.h"

#include "util/json_writer.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using namespace rve;

int run_envelope(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve envelope",
      "Incremental response envelope at one stress state (MODEL.md §7) on periodic samples\n"
      "(full stress control of the cell; strains are cell strains). Each sample (a perfect\n"
      "packing by default, --shrink 1; MODEL.md §5) is compressed isotropically to p - q, loaded\n"
      "axially to (p, q), relaxed, cloned, and each clone is loaded by dsigma(theta) and\n"
      "unloaded (the null probe, dsigma = 0, measures the drift and is subtracted). Stresses\n"
      "compressive positive [Pa], axis 1 = axial (y). Writes\n"
      "DIR/summary.json, DIR/envelope.csv, DIR/fits.csv and PNG plots.\n"
      "--quick: 12 directions, 2 directions in the quasi-static check.");
  add_experiment_options(p);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_optional_double("sigma1", "axial stress sigma1, compressive [Pa] (with --sigma2)");
  p.add_optional_double("sigma2", "lateral stress sigma2, compressive [Pa] (with --sigma1)");
  p.add_optional_double("p",
                        "mean pressure p [Pa] (with --q; default sigma1 = 200 kPa, "
                        "sigma2 = 120 kPa)");
  p.add_optional_double("q", "deviator q = (sigma1 - sigma2)/2 [Pa] (with --p)");
  p.add_double("shrink",
               "grain shrink factor of the preparation (1: perfect packing, 0.6: "
               "porous periodic route)",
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

  const std::vector<SampleEnvelope> samples =
      measure_envelopes(st, o.sample_seeds(), o.threads, "envelope");
  // The quasi-static check of the path (**choice**, with --path-check): the first sample
  // again with the axial stage of the path at half the rate, all directions, no μ = ∞ or
  // half-rate probes; the change of the whole envelope (dε and dεᵖ of every direction).
  QuasiStaticCheck path_check{std::numeric_limits<double>::quiet_NaN()};
  if (p.get_flag("path-check") && samples.front().ok)
    {
      EnvelopeSettings slow = st;
      slow.path_ramp_time   = 2 * st.path_ramp_time;
      slow.qs_directions    = 0;
      slow.elastic_check    = false;
      const SampleEnvelope again =
          measure_envelopes(slow, {samples.front().seed}, o.threads, "envelope: path at half rate")
              .front();
      if (again.ok)
        {
          std::vector<double> a, b;
          for (std::size_t k = 0; k < again.probes.size(); ++k)
            for (int c = 0; c < 2; ++c)
              {
                a.push_back(samples.front().probes[k].point.deps[c]);
                a.push_back(samples.front().probes[k].point.deps_plastic[c]);
                b.push_back(again.probes[k].point.deps[c]);
                b.push_back(again.probes[k].point.deps_plastic[c]);
              }
          path_check = quasi_static_check(a, b);
        }
      else
        std::cerr << "rve envelope: path check: " << again.message << "\n";
    }

  std::vector<EnvelopeKeys> keys;
  int                       status = 0;
  for (const SampleEnvelope &s : samples)
    {
      keys.push_back(envelope_keys(s, st));
      if (!s.ok)
        {
          std::cerr << "rve envelope: sample seed " << s.seed << ": " << s.message << "\n";
          status = 1;
        }
    }
  EnvelopeKeys       se;
  const EnvelopeKeys mean = mean_keys(keys, &se);

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", "rve envelope");
  j.field("sign_convention",
          "compression positive; axis 1 = axial (y); p = (s1 + s2)/2, q = (s1 - s2)/2; "
          "de = -(de11 + de22), dgamma = -(de11 - de22); d2W in 1/Pa");
  j.field("strain_measure", "periodic cell strain (full stress control of the cell)");
  j.field("p_Pa", st.p);
  j.field("q_Pa", st.q);
  j.field("sigma1_Pa", st.p + st.q);
  j.field("sigma2_Pa", st.p - st.q);
  j.field("cells", st.cells);
  j.field("shrink_factor", st.shrink_factor);
  j.field("directions", st.directions);
  j.field("probe_ramp_time_s", st.probe_ramp_time);
  j.field("path_ramp_time_s", st.path_ramp_time);
  j.key("quasi_static_directions_deg");
  j.begin_array();
  for (int k : st.qs_indices())
    j.value(360.0 * k / st.directions);
  j.end_array();
  j.field("drift_subtracted", st.subtract_drift);
  j.field("path_quasi_static_change", path_check.relative_change);
  j.field("path_quasi_static_quantity",
          "first sample, path to (p, q) at half the rate: relative change of (de, dgamma, de_p, "
          "dgamma_p) over all directions");
  j.field("samples", static_cast<int>(samples.size()));
  j.field("seed", static_cast<unsigned long long>(o.seed));
  write_envelope_keys(j, mean);
  if (samples.size() > 1)
    {
      j.key("standard_error");
      j.begin_object();
      j.field("E_Pa", se.E_Pa);
      j.field("nu", se.nu);
      j.field("alpha", se.alpha);
      j.field("yield_direction_deg", se.yield_direction_deg);
      j.field("flow_direction_deg", se.flow_direction_deg);
      j.field("plastic_modulus_Pa", se.plastic_modulus_Pa);
      j.field("d2W_min", se.d2w_min);
      j.field("fit_residual_elastoplastic", se.fit_residual_elastoplastic);
      j.field("fit_residual_hypoplastic", se.fit_residual_hypoplastic);
      j.field("quasi_static_change", se.quasi_static_change);
      j.end_object();
    }
  j.key("per_sample");
  j.begin_array();
  for (std::size_t i = 0; i < samples.size(); ++i)
    {
      const SampleEnvelope &s = samples[i];
      j.begin_object();
      j.field("seed", static_cast<unsigned long long>(s.seed));
      j.field("status", s.ok ? "ok" : s.message);
      j.field("n_grains", s.n_grains);
      j.field("void_ratio", s.void_ratio);
      j.field("initial_coordination", s.initial_coordination);
      j.field("p_reached_Pa", s.pq_reached[0]);
      j.field("q_reached_Pa", s.pq_reached[1]);
      j.field("path_steps", s.path_steps);
      j.field("probe_steps", s.probe_steps);
      j.key("drift");
      j.begin_object();
      j.field("de", s.null_probe.point.deps[0]);
      j.field("dgamma", s.null_probe.point.deps[1]);
      j.field("de_p", s.null_probe.point.deps_plastic[0]);
      j.field("dgamma_p", s.null_probe.point.deps_plastic[1]);
      j.end_object();
      write_envelope_keys(j, keys[i]);
      j.end_object();
    }
  j.end_array();
  j.field("status", status == 0 ? "ok" : "failed");
  j.end_object();
  write_summary(o.out, json.str());
  write_envelope_csv(o.out, samples);
  write_fits_csv(o.out, mean);
  if (o.plot)
    run_plot_script("rve envelope", "plot_envelope.py", o.out, o.python);
  std::cerr << "rve envelope: E = " << mean.E_Pa / 1e6 << " MPa, nu = " << mean.nu
            << ", alpha = " << mean.alpha << ", phi = " << mean.yield_direction_deg
            << " deg, psi = " << mean.flow_direction_deg
            << " deg, h = " << mean.plastic_modulus_Pa / 1e6 << " MPa, quasi-static change "
            << mean.quasi_static_change << "\n";
  return status;
}
} // namespace

RVE_COMMAND(envelope,
            "incremental response envelope at one stress state (MODEL.md §7)",
            run_envelope);
