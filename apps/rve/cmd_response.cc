/// `rve response`: the envelope experiment of `rve envelope` swept over pressures and stress
/// ratios (MODEL.md §7, TARGETS.md E2–E5): E, ν, α, φ, ψ, h vs q/p, the linear fits of φ and
/// ψ vs q/p, and the parameter table of the FE elasto-plastic law (fem/response_table.h).
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/envelope_experiment.h"

#include "util/json_writer.h"

#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using namespace rve;

struct StateResult
{
  double                    p = 0, ratio = 0;
  EnvelopeKeys              keys;
  bool                      ok = false;
  std::string               message;
  int                       samples_ok = 0;
  std::vector<EnvelopeKeys> per_sample;    ///< by sample index (NaN keys for a failed sample)
  std::vector<std::string>  sample_status; ///< "ok" or the failure message, by sample index
};

int run_response(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve response",
      "The envelope of `rve envelope` at every state of a grid of pressures p and stress ratios\n"
      "q/p (MODEL.md §7): E, nu, alpha, phi, psi, h vs q/p, linear fits of phi and psi vs q/p,\n"
      "and DIR/table.csv, the parameter table of the FE elasto-plastic law "
      "(fem/response_table.h).\n"
      "Writes DIR/summary.json, DIR/table.csv, DIR/states/<i>/ (envelope.csv, fits.csv) and PNG\n"
      "plots. --quick: p = 160 kPa, q/p = 0, 0.25, 0.5, 12 directions.");
  add_experiment_options(p);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_double("shrink", "grain shrink factor of the preparation (1: perfect packing)", 1.0);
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

  std::vector<EnvelopeSettings> grid;
  std::vector<double>           grid_ratio; // exactly as given, so the table is a grid
  for (double pr : pressures)
    for (double r : ratios)
      {
        grid_ratio.push_back(r);
        EnvelopeSettings st = base;
        st.p                = pr;
        st.q                = r * pr;
        st.validate();
        grid.push_back(st);
      }
  const std::vector<std::vector<SampleEnvelope>> measured =
      measure_envelope_grid(grid, o.sample_seeds(), o.threads, "response");
  std::vector<StateResult> states;
  for (std::size_t index = 0; index < grid.size(); ++index)
    {
      const EnvelopeSettings            &st      = grid[index];
      const std::vector<SampleEnvelope> &samples = measured[index];
      StateResult                        s;
      s.p     = st.p;
      s.ratio = grid_ratio[index];
      std::vector<EnvelopeKeys> keys;
      for (const SampleEnvelope &e : samples)
        {
          s.per_sample.push_back(envelope_keys(e, st));
          s.sample_status.push_back(e.ok ? "ok" : e.message);
          if (e.ok)
            {
              keys.push_back(envelope_keys(e, st));
              ++s.samples_ok;
            }
          else if (s.message.empty())
            s.message = "seed " + std::to_string(e.seed) + ": " + e.message;
        }
      s.ok   = !keys.empty();
      s.keys = s.ok ? mean_keys(keys) : envelope_keys(samples.front(), st);
      if (!s.ok)
        std::cerr << "rve response: state p = " << s.p << ", q/p = " << s.ratio << ": " << s.message
                  << "\n";
      const std::filesystem::path dir = o.out / "states" / std::to_string(index + 1);
      std::filesystem::create_directories(dir);
      write_envelope_csv(dir, samples);
      write_fits_csv(dir, s.keys);
      states.push_back(s);
    }

  std::vector<double> x, phi, psi;
  for (const StateResult &s : states)
    if (s.ok && plastic_envelope_resolved(s.keys))
      {
        x.push_back(s.ratio);
        phi.push_back(s.keys.yield_direction_deg);
        psi.push_back(s.keys.flow_direction_deg);
      }
  const auto phi_fit = fit_line(x, phi), psi_fit = fit_line(x, psi);
  // The same fits per sample, for the pass rule over seeds (mean ± standard error).
  std::vector<std::array<double, 4>> sample_fits;
  for (int i = 0; i < o.samples; ++i)
    {
      std::vector<double> xs, ph, ps;
      for (const StateResult &s : states)
        if (static_cast<int>(s.per_sample.size()) > i && plastic_envelope_resolved(s.per_sample[i]))
          {
            xs.push_back(s.ratio);
            ph.push_back(s.per_sample[i].yield_direction_deg);
            ps.push_back(s.per_sample[i].flow_direction_deg);
          }
      const auto a = fit_line(xs, ph), b = fit_line(xs, ps);
      sample_fits.push_back({a.first, a.second, b.first, b.second});
    }
  auto fit_se = [&](int c) {
    std::vector<double> v;
    for (const auto &f : sample_fits)
      v.push_back(f[c]);
    return mean_se(v);
  };

  // The table needs the full grid: a failed state takes the values of the nearest successful
  // state at the same pressure (listed in a comment line).
  std::string filled, from_fit;
  {
    std::vector<EnvelopeKeys> table;
    for (std::size_t i = 0; i < states.size(); ++i)
      {
        std::size_t best = i;
        if (!states[i].ok)
          {
            double dist = std::numeric_limits<double>::infinity();
            for (std::size_t j = 0; j < states.size(); ++j)
              if (states[j].ok && states[j].p == states[i].p &&
                  std::abs(states[j].ratio - states[i].ratio) < dist)
                {
                  dist = std::abs(states[j].ratio - states[i].ratio);
                  best = j;
                }
            std::ostringstream f;
            f << " (p=" << states[i].p << ", q/p=" << states[i].ratio << ")";
            filled += f.str();
          }
        table.push_back(states[best].keys);
        // **choice:** an unresolved plastic envelope (h ≥ 10 E) has directions that are noise;
        // the table, which the FE law interpolates in degrees, takes φ and ψ of the linear fits.
        if (!plastic_envelope_resolved(table.back()) && std::isfinite(phi_fit.first) &&
            std::isfinite(psi_fit.first))
          {
            table.back().yield_direction_deg = phi_fit.first + phi_fit.second * states[i].ratio;
            table.back().flow_direction_deg  = psi_fit.first + psi_fit.second * states[i].ratio;
            std::ostringstream f;
            f << " (p=" << states[i].p << ", q/p=" << states[i].ratio << ")";
            from_fit += f.str();
          }
      }
    CsvWriter csv(o.out / "table.csv",
                  {"p_Pa",
                   "q_over_p",
                   "E_Pa",
                   "nu",
                   "alpha",
                   "phi_deg",
                   "psi_deg",
                   "h_Pa",
                   "d2W_min",
                   "fit_residual_elastoplastic",
                   "fit_residual_hypoplastic"},
                  "parameters of the elasto-plastic law (MODEL.md §7) by `rve response`; format "
                  "of fem/response_table.h;\np, q compression positive, axis 1 = axial; periodic "
                  "cell strains" +
                      (filled.empty() ? std::string()
                                      : "\nfailed states filled from the nearest ratio:" + filled) +
                      (from_fit.empty()
                           ? std::string()
                           : "\nunresolved plastic envelopes (h >= 10 E), phi and psi from the "
                             "linear fits:" +
                                 from_fit));
    for (std::size_t i = 0; i < states.size(); ++i)
      {
        const EnvelopeKeys &k = table[i];
        csv.add(states[i].p).add(states[i].ratio).add(k.E_Pa).add(k.nu).add(k.alpha);
        csv.add(k.yield_direction_deg).add(k.flow_direction_deg).add(k.plastic_modulus_Pa);
        csv.add(k.d2w_min).add(k.fit_residual_elastoplastic).add(k.fit_residual_hypoplastic);
        csv.end_row();
      }
  }

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", "rve response");
  j.field("sign_convention", "compression positive; axis 1 = axial (y); q = (s1 - s2)/2");
  j.field("strain_measure", "periodic cell strain (full stress control of the cell)");
  j.field("cells", base.cells);
  j.field("shrink_factor", base.shrink_factor);
  j.field("directions", base.directions);
  j.field("probe_ramp_time_s", base.probe_ramp_time);
  j.field("samples", o.samples);
  j.field("seed", static_cast<unsigned long long>(o.seed));
  j.key("states");
  j.begin_array();
  int failed = 0;
  for (const StateResult &s : states)
    {
      j.begin_object();
      j.field("p_Pa", s.p);
      j.field("q_over_p", s.ratio);
      j.field("status", s.ok ? "ok" : s.message);
      j.field("samples_ok", s.samples_ok);
      j.field("plastic_envelope_resolved", s.ok && plastic_envelope_resolved(s.keys));
      write_envelope_keys(j, s.keys);
      j.key("per_sample");
      j.begin_array();
      for (std::size_t i = 0; i < s.per_sample.size(); ++i)
        {
          j.begin_object();
          j.field("seed", static_cast<unsigned long long>(o.sample_seeds()[i]));
          j.field("status", s.sample_status[i]);
          j.field("plastic_envelope_resolved", plastic_envelope_resolved(s.per_sample[i]));
          write_envelope_keys(j, s.per_sample[i]);
          j.end_object();
        }
      j.end_array();
      j.end_object();
      failed += s.ok ? 0 : 1;
    }
  j.end_array();
  j.key("flow_rule_fit");
  j.begin_object();
  j.field("phi0_deg", phi_fit.first);
  j.field("phi1_deg", phi_fit.second);
  j.field("psi0_deg", psi_fit.first);
  j.field("psi1_deg", psi_fit.second);
  j.field("states_used", static_cast<int>(x.size()));
  if (o.samples > 1)
    {
      write_mean_se(j, "phi0_deg_over_samples", fit_se(0));
      write_mean_se(j, "phi1_deg_over_samples", fit_se(1));
      write_mean_se(j, "psi0_deg_over_samples", fit_se(2));
      write_mean_se(j, "psi1_deg_over_samples", fit_se(3));
    }
  j.field("rule", "least squares over the states with a resolved plastic envelope (h < 10 E)");
  j.field("psi_crosses_90_at_q_over_p",
          std::isfinite(psi_fit.second) && psi_fit.second != 0
              ? (90.0 - psi_fit.first) / psi_fit.second
              : std::numeric_limits<double>::quiet_NaN());
  j.end_object();
  // Where the measured ψ first crosses 90° (contractancy → dilatancy), per pressure, by
  // linear interpolation between neighbouring resolved states.
  j.key("psi_crossing_90");
  j.begin_array();
  for (double pr : pressures)
    {
      double             crossing = std::numeric_limits<double>::quiet_NaN();
      const StateResult *prev     = nullptr;
      for (const StateResult &st : states)
        {
          if (st.p != pr || !st.ok || !plastic_envelope_resolved(st.keys))
            continue;
          if (prev && prev->keys.flow_direction_deg < 90.0 && st.keys.flow_direction_deg >= 90.0)
            {
              const double a = prev->keys.flow_direction_deg, b = st.keys.flow_direction_deg;
              crossing = prev->ratio + (st.ratio - prev->ratio) * (90.0 - a) / (b - a);
              break;
            }
          prev = &st;
        }
      j.begin_object();
      j.field("p_Pa", pr);
      j.field("q_over_p", crossing);
      j.end_object();
    }
  j.end_array();
  j.field("failed_states", failed);
  j.field("status", failed == 0 ? "ok" : "failed");
  j.end_object();
  write_summary(o.out, json.str());
  if (o.plot)
    run_plot_script("rve response", "plot_response.py", o.out, o.python);
  std::cerr << "rve response: phi = " << phi_fit.first << " + " << phi_fit.second
            << " q/p, psi = " << psi_fit.first << " + " << psi_fit.second << " q/p; " << failed
            << " failed states\n";
  return failed == 0 ? 0 : 1;
}
} // namespace

RVE_COMMAND(response,
            "envelopes over a grid of pressures and stress ratios (MODEL.md §7)",
            run_response);
