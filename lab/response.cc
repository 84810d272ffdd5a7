#include "lab/response.h"

#include "util/json_writer.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

namespace rve
{
int ResponseExperiment::failed_states() const
{
  int failed = 0;
  for (const ResponseState &s : states)
    failed += s.ok ? 0 : 1;
  return failed;
}

ResponseExperiment run_response_experiment(const ResponseSettings &settings)
{
  ResponseExperiment e;
  e.settings = settings;
  std::vector<EnvelopeSettings> grid;
  std::vector<double>           grid_ratio; // exactly as given, so the table is a grid
  for (double pr : settings.pressures)
    for (double r : settings.ratios)
      {
        grid_ratio.push_back(r);
        EnvelopeSettings st = settings.base;
        st.p                = pr;
        st.q                = r * pr;
        st.validate();
        grid.push_back(st);
      }
  std::vector<std::vector<SampleEnvelope>> measured =
      measure_envelope_grid(grid, settings.seeds, settings.threads, "response");
  for (std::size_t index = 0; index < grid.size(); ++index)
    {
      const EnvelopeSettings &st = grid[index];
      ResponseState           s;
      s.p       = st.p;
      s.ratio   = grid_ratio[index];
      s.samples = std::move(measured[index]);
      std::vector<EnvelopeKeys> keys;
      for (const SampleEnvelope &m : s.samples)
        {
          s.per_sample.push_back(envelope_keys(m, st));
          s.sample_status.push_back(m.ok ? "ok" : m.message);
          if (m.ok)
            {
              keys.push_back(envelope_keys(m, st));
              ++s.samples_ok;
            }
          else if (s.message.empty())
            s.message = "seed " + std::to_string(m.seed) + ": " + m.message;
        }
      s.ok   = !keys.empty();
      s.keys = s.ok ? mean_keys(keys) : envelope_keys(s.samples.front(), st);
      if (!s.ok)
        std::cerr << "rve response: state p = " << s.p << ", q/p = " << s.ratio << ": " << s.message
                  << "\n";
      e.states.push_back(std::move(s));
    }

  std::vector<double> x, phi, psi;
  for (const ResponseState &s : e.states)
    if (s.ok && plastic_envelope_resolved(s.keys))
      {
        x.push_back(s.ratio);
        phi.push_back(s.keys.yield_direction_deg);
        psi.push_back(s.keys.flow_direction_deg);
      }
  e.phi_fit     = fit_line(x, phi);
  e.psi_fit     = fit_line(x, psi);
  e.states_used = static_cast<int>(x.size());
  // The same fits per sample, for the pass rule over seeds (mean ± standard error).
  for (std::size_t i = 0; i < settings.seeds.size(); ++i)
    {
      std::vector<double> xs, ph, ps;
      for (const ResponseState &s : e.states)
        if (s.per_sample.size() > i && plastic_envelope_resolved(s.per_sample[i]))
          {
            xs.push_back(s.ratio);
            ph.push_back(s.per_sample[i].yield_direction_deg);
            ps.push_back(s.per_sample[i].flow_direction_deg);
          }
      const auto a = fit_line(xs, ph), b = fit_line(xs, ps);
      e.sample_fits.push_back({a.first, a.second, b.first, b.second});
    }
  return e;
}

void write_response_states(const ResponseExperiment &e, const std::filesystem::path &dir)
{
  for (std::size_t index = 0; index < e.states.size(); ++index)
    {
      const std::filesystem::path d = dir / "states" / std::to_string(index + 1);
      std::filesystem::create_directories(d);
      write_envelope_csv(d, e.states[index].samples);
      write_fits_csv(d, e.states[index].keys);
    }
}

void write_response_table(const ResponseExperiment &e, const std::filesystem::path &dir)
{
  const std::vector<ResponseState> &states = e.states;
  std::string                       filled, from_fit;
  std::vector<EnvelopeKeys>         table;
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
      if (!plastic_envelope_resolved(table.back()) && std::isfinite(e.phi_fit.first) &&
          std::isfinite(e.psi_fit.first))
        {
          table.back().yield_direction_deg = e.phi_fit.first + e.phi_fit.second * states[i].ratio;
          table.back().flow_direction_deg  = e.psi_fit.first + e.psi_fit.second * states[i].ratio;
          std::ostringstream f;
          f << " (p=" << states[i].p << ", q/p=" << states[i].ratio << ")";
          from_fit += f.str();
        }
    }
  std::vector<std::string> header = {"p_Pa", "q_over_p"};
  for (std::size_t c = 1; c <= 6; ++c)
    header.push_back(fits_csv_columns()[c]); // E_Pa, nu, alpha, phi_deg, psi_deg, h_Pa
  for (const char *c : {"d2W_min",
                        "fit_residual_elastoplastic",
                        "fit_residual_hypoplastic",
                        "sliding_fraction",
                        "coulomb_limit_fraction"})
    header.emplace_back(c);
  CsvWriter csv(dir / "table.csv",
                header,
                "parameters of the elasto-plastic law (MODEL.md §7) by `rve response`; format "
                "of fem/response_table.h;\np, q compression positive, axis 1 = axial; " +
                    std::string(to_string(e.settings.base.boundary)) + " boundary, " +
                    strain_measure(e.settings.base.boundary) +
                    "; sliding_fraction (last step) and coulomb_limit_fraction (at the friction "
                    "limit) of the base state" +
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
      csv.add(k.sliding_fraction).add(k.coulomb_limit_fraction);
      csv.end_row();
    }
}

std::string response_summary_json(const ResponseExperiment &e, std::uint64_t seed)
{
  const EnvelopeSettings &base    = e.settings.base;
  const int               samples = static_cast<int>(e.settings.seeds.size());
  auto                    fit_se  = [&](int c) {
    std::vector<double> v;
    for (const auto &f : e.sample_fits)
      v.push_back(f[c]);
    return mean_se(v);
  };
  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", "rve response");
  j.field("sign_convention", "compression positive; axis 1 = axial (y); q = (s1 - s2)/2");
  j.field("boundary", to_string(base.boundary));
  j.field("strain_measure", strain_measure(base.boundary));
  j.field("cells", base.cells);
  j.field("shrink_factor", base.shrink_factor);
  j.field("directions", base.directions);
  j.field("probe_ramp_time_s", base.probe_ramp_time);
  j.field("samples", samples);
  j.field("seed", static_cast<unsigned long long>(seed));
  j.key("states");
  j.begin_array();
  for (const ResponseState &s : e.states)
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
          j.field("seed", static_cast<unsigned long long>(e.settings.seeds[i]));
          j.field("status", s.sample_status[i]);
          j.field("plastic_envelope_resolved", plastic_envelope_resolved(s.per_sample[i]));
          write_envelope_keys(j, s.per_sample[i]);
          j.end_object();
        }
      j.end_array();
      j.end_object();
    }
  j.end_array();
  j.key("flow_rule_fit");
  j.begin_object();
  j.field("phi0_deg", e.phi_fit.first);
  j.field("phi1_deg", e.phi_fit.second);
  j.field("psi0_deg", e.psi_fit.first);
  j.field("psi1_deg", e.psi_fit.second);
  j.field("states_used", e.states_used);
  if (samples > 1)
    {
      write_mean_se(j, "phi0_deg_over_samples", fit_se(0));
      write_mean_se(j, "phi1_deg_over_samples", fit_se(1));
      write_mean_se(j, "psi0_deg_over_samples", fit_se(2));
      write_mean_se(j, "psi1_deg_over_samples", fit_se(3));
    }
  j.field("rule", "least squares over the states with a resolved plastic envelope (h < 10 E)");
  j.field("psi_crosses_90_at_q_over_p",
          std::isfinite(e.psi_fit.second) && e.psi_fit.second != 0
              ? (90.0 - e.psi_fit.first) / e.psi_fit.second
              : std::numeric_limits<double>::quiet_NaN());
  j.end_object();
  // Where the measured ψ first crosses 90° (contractancy → dilatancy), per pressure, by
  // linear interpolation between neighbouring resolved states.
  j.key("psi_crossing_90");
  j.begin_array();
  for (double pr : e.settings.pressures)
    {
      double               crossing = std::numeric_limits<double>::quiet_NaN();
      const ResponseState *prev     = nullptr;
      for (const ResponseState &st : e.states)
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
  // The sliding fraction after the isotropic compression (the q/p = 0 states, MODEL.md §7:
  // many contacts of the thesis's sample already slide there), per pressure.
  j.key("sliding_fraction_q0");
  j.begin_array();
  for (const ResponseState &st : e.states)
    if (st.ratio == 0.0)
      {
        j.begin_object();
        j.field("p_Pa", st.p);
        j.field("sliding_fraction", st.ok ? st.keys.sliding_fraction : std::nan(""));
        j.field("coulomb_limit_fraction", st.ok ? st.keys.coulomb_limit_fraction : std::nan(""));
        j.end_object();
      }
  j.end_array();
  const int failed = e.failed_states();
  j.field("failed_states", failed);
  j.field("status", failed == 0 ? "ok" : "failed");
  j.end_object();
  return json.str();
}
} // namespace rve
