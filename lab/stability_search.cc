#include "lab/stability_search.h"

#include "dem/homogenization.h"
#include "dem/stress_path.h"
#include "util/json_writer.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>

namespace rve
{
namespace
{
/// The membrane trial: the path of drive_membrane_to_state (p − q applied at once by the
/// membrane on the point set of the unloaded packing, relaxed to the rest criterion without
/// a time limit, then σ1ᶜ to p + q over path_time, the membrane re-detected) and the rest test of
/// the last relaxation within rest_time; the axial strain is the contour strain of all grains from
/// the isotropic state.
void membrane_trial(StabilityTrial &t, const StabilitySearchSettings &s, double p, double ratio)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y    = s.cells;
  vp.seed                    = s.seed;
  dem::MembraneSample     m  = dem::make_membrane_sample(dem::generate_voronoi_tessellation(vp),
                                                    dem::SimulationParameters());
  const double            dt = m.assembly.parameters().time_step;
  dem::RelaxationCriteria crit{s.scale_over_p * p, 0.01, 0.01, 1e-3, 50, 2000000};
  m.membrane().freeze();
  dem::StressRampResult r = dem::ramp_stress(m, dem::Vec2(p * (1 - ratio), 0.0), 0.0, crit);
  m.membrane().unfreeze();
  t.steps = r.steps;
  if (!r.ok)
    return;
  const dem::ContourGauge gauge = dem::whole_sample_gauge(m.assembly);
  crit.max_steps                = static_cast<long>(std::ceil(s.rest_time / dt));
  r                             = dem::ramp_stress(m, dem::Vec2(p, ratio * p), s.path_time, crit);
  t.steps += r.steps;
  t.stable          = r.ok;
  const dem::Vec2 e = dem::gauge_strain(gauge, m.assembly); // (de, dγ), compression +
  t.axial_strain    = -0.5 * (e[0] + e[1]);                 // ε_yy, tension positive
}
} // namespace

StabilityTrial stability_trial(const StabilitySearchSettings &s, double p, double ratio)
{
  StabilityTrial t;
  t.ratio = ratio;
  if (s.boundary == EnvelopeBoundary::membrane)
    {
      membrane_trial(t, s, p, ratio);
      std::cerr << "[stability] membrane, p = " << p << " Pa, q/p = " << ratio << ": "
                << (t.stable ? "at rest" : "not at rest") << " after " << t.steps << " steps\n";
      return t;
    }
  dem::PreparedSample ps =
      s.periodic_sample ? s.periodic_sample(p * (1 - ratio))
                        : prepare_isotropic_sample(s.cells, s.shrink, p * (1 - ratio), s.seed);
  if (s.periodic_sample)
    {
      // as prepare_isotropic_sample() leaves its own sample
      ps.control.set_servo(dem::CellServoParameters());
      ps.control.reset_reference(ps.assembly);
    }
  dem::PeriodicRveState   c  = dem::rve_state_of(ps);
  const double            dt = c.assembly.parameters().time_step;
  dem::RelaxationCriteria crit{
      s.scale_over_p * p, 0.01, 0.01, 1e-3, 50, static_cast<long>(std::ceil(s.rest_time / dt))};
  const dem::StressRampResult r =
      dem::ramp_stress(c, dem::stress_of_pq(p, ratio * p), s.path_time, crit);
  t.stable       = r.ok;
  t.steps        = r.steps + ps.steps;
  t.axial_strain = c.control.strain()(1, 1);
  char line[160];
  std::snprintf(line,
                sizeof line,
                "[stability] p = %.0f Pa, q/p = %.4f: %s after %ld steps\n",
                p,
                ratio,
                t.stable ? "at rest" : "not at rest",
                t.steps);
  std::cerr << line;
  return t;
}

StabilitySearch stability_search(const StabilitySearchSettings &s, double p)
{
  StabilitySearch out;
  double          lo = 0, hi = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; s.start_ratio + k * s.ratio_step <= s.max_ratio + 1e-12; ++k)
    {
      const double r = s.start_ratio + k * s.ratio_step;
      out.trials.push_back(stability_trial(s, p, r));
      if (!out.trials.back().stable)
        {
          hi = r;
          break;
        }
      lo = r;
    }
  if (std::isfinite(hi))
    for (int k = 0; k < s.bisections; ++k)
      {
        const double mid = 0.5 * (lo + hi);
        out.trials.push_back(stability_trial(s, p, mid));
        (out.trials.back().stable ? lo : hi) = mid;
      }
  out.stable_ratio   = lo;
  out.unstable_ratio = hi;
  return out;
}

std::vector<StabilityMapState> stability_map(const StabilitySearchSettings                &s,
                                             const std::vector<std::pair<double, double>> &states,
                                             const int                         directions,
                                             const std::vector<std::uint64_t> &seeds,
                                             const int                         threads)
{
  std::vector<EnvelopeSettings> grid;
  for (const auto &[p, r] : states)
    {
      EnvelopeSettings st;
      st.boundary        = s.boundary;
      st.cells           = s.cells;
      st.shrink_factor   = s.shrink;
      st.periodic_sample = s.periodic_sample;
      st.p               = p;
      st.q               = r * p;
      st.directions      = directions;
      st.qs_directions   = 0;
      st.elastic_check   = false;
      st.path_ramp_time  = s.path_time;
      grid.push_back(st);
    }
  const std::vector<std::vector<SampleEnvelope>> measured =
      measure_envelope_grid(grid, seeds, threads, "stability d2W map");
  std::vector<StabilityMapState> map;
  for (std::size_t g = 0; g < grid.size(); ++g)
    {
      const EnvelopeSettings   &st = grid[g];
      std::vector<EnvelopeKeys> keys;
      std::string               message;
      for (const SampleEnvelope &x : measured[g])
        if (x.ok)
          keys.push_back(envelope_keys(x, st));
        else if (message.empty())
          message = x.message;
      map.push_back(
          StabilityMapState{st.p,
                            st.q / st.p,
                            keys.empty() ? envelope_keys(measured[g].front(), st) : mean_keys(keys),
                            !keys.empty(),
                            message});
    }
  return map;
}

StabilityExperiment run_stability_experiment(const StabilityExperimentSettings &settings)
{
  StabilityExperiment e;
  e.settings                                = settings;
  const StabilitySearchSettings &s          = settings.search;
  const std::vector<double>     &pressures  = settings.pressures;
  const std::vector<double>     &map_ratios = settings.map_ratios;
  const bool                     with_qs    = settings.with_qs;
  const double                   p_ref      = settings.p_ref;
  const int                      directions = settings.directions;
  // The searches, one task per pressure, plus the half-rate search at the first pressure.
  const size_t n_tasks = pressures.size() + (with_qs ? 1 : 0);
  Progress     progress("stability", n_tasks, "failure searches");
  e.searches = parallel_map<StabilitySearch>(
      n_tasks,
      settings.threads,
      [&](std::size_t i) {
        if (i < pressures.size())
          return stability_search(s, pressures[i]);
        StabilitySearchSettings half = s;
        half.path_time *= 2;
        return stability_search(half, pressures[0]);
      },
      &progress);
  progress.finish();

  // q = qc (p/p_ref)^β by least squares in log–log over the pressures with a bracketed q_max.
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < pressures.size(); ++i)
    if (std::isfinite(e.searches[i].unstable_ratio) && e.searches[i].stable_ratio > 0)
      {
        lx.push_back(std::log(pressures[i] / p_ref));
        ly.push_back(std::log(e.searches[i].stable_ratio * pressures[i]));
      }
  double &qc = e.qc, &beta = e.beta;
  if (lx.size() >= 2)
    {
      double       sx = 0, sy = 0, sxx = 0, sxy = 0;
      const double n = static_cast<double>(lx.size());
      for (std::size_t i = 0; i < lx.size(); ++i)
        {
          sx += lx[i];
          sy += ly[i];
          sxx += lx[i] * lx[i];
          sxy += lx[i] * ly[i];
        }
      beta = (n * sxy - sx * sy) / (n * sxx - sx * sx);
      qc   = std::exp((sy - beta * sx) / n);
    }
  else if (lx.size() == 1)
    qc = std::exp(ly[0] - lx[0]); // β = 1 assumed for a single pressure
  e.qs = with_qs ? quasi_static_check(e.searches[0].stable_ratio, e.searches.back().stable_ratio)
                 : QuasiStaticCheck{std::numeric_limits<double>::quiet_NaN()};

  // d2W map at the stable states of the grid.
  std::vector<std::pair<double, double>> states;
  for (std::size_t i = 0; i < pressures.size(); ++i)
    for (double r : map_ratios)
      if (r <= e.searches[i].stable_ratio)
        states.emplace_back(pressures[i], r);
  e.map = stability_map(s, states, directions, settings.seeds, settings.threads);
  return e;
}

void write_stability_tables(const StabilityExperiment &e, const std::filesystem::path &dir)
{
  const std::vector<double>          &pressures = e.settings.pressures;
  const std::vector<StabilitySearch> &searches  = e.searches;
  {
    CsvWriter csv(dir / "trials.csv",
                  {"p_Pa", "q_over_p", "stable", "steps", "axial_strain", "half_rate"},
                  "stability search (MODEL.md §7): 1 = came to rest within the rest time");
    for (std::size_t i = 0; i < searches.size(); ++i)
      for (const StabilityTrial &t : searches[i].trials)
        {
          csv.add(pressures[i < pressures.size() ? i : 0]).add(t.ratio).add(t.stable ? 1 : 0);
          csv.add(static_cast<long long>(t.steps)).add(t.axial_strain);
          csv.add(i < pressures.size() ? 0 : 1);
          csv.end_row();
        }
  }

  {
    CsvWriter csv(dir / "d2w_map.csv",
                  {"p_Pa", "q_over_p", "theta_deg", "d2W_measured", "d2W_model"},
                  "second-order work dsigma.deps/|dsigma|^2 [1/Pa] (MODEL.md §7)");
    for (const StabilityMapState &m : e.map)
      for (std::size_t k = 0; k < m.keys.d2w_measured.size(); ++k)
        {
          csv.add(m.p).add(m.ratio).add(m.keys.d2w_theta_deg[k]);
          csv.add(m.keys.d2w_measured[k]).add(m.keys.d2w_model[k]);
          csv.end_row();
        }
  }
}

std::string stability_summary_json(const StabilityExperiment &e, std::uint64_t seed)
{
  const StabilitySearchSettings      &s         = e.settings.search;
  const std::vector<double>          &pressures = e.settings.pressures;
  const double                        p_ref     = e.settings.p_ref;
  const double                        qc = e.qc, beta = e.beta;
  const QuasiStaticCheck             &qs       = e.qs;
  const std::vector<StabilitySearch> &searches = e.searches;
  return sample_summary_json(
      {"rve stability",
       "compression positive; axis 1 = axial (y); q = (s1 - s2)/2",
       s.cells,
       s.shrink,
       seed},
      [&](util::JsonWriter &j) {
        j.field("boundary", to_string(s.boundary));
        j.field("path_time_s", s.path_time);
        j.field("rest_time_s", s.rest_time);
        j.field("rest_criterion",
                "relaxation (kinetic energy, unbalanced force, stress within 1 % "
                "of 1e-3 p) met within rest_time_s");
        j.key("failure_line");
        j.begin_object();
        j.field("qc_Pa", qc);
        j.field("beta", beta);
        j.field("p_ref_Pa", p_ref);
        j.end_object();
        j.key("failure_points");
        j.begin_array();
        for (std::size_t i = 0; i < pressures.size(); ++i)
          {
            j.begin_object();
            j.field("p_Pa", pressures[i]);
            j.field("q_max_Pa", searches[i].stable_ratio * pressures[i]);
            j.field("stable_q_over_p", searches[i].stable_ratio);
            j.field("unstable_q_over_p", searches[i].unstable_ratio);
            j.end_object();
          }
        j.end_array();
        write_quasi_static_with_change(j, qs);
        j.key("states");
        j.begin_array();
        for (const StabilityMapState &m : e.map)
          {
            j.begin_object();
            j.field("p_Pa", m.p);
            j.field("q_over_p", m.ratio);
            j.field("status", m.ok ? "ok" : m.message);
            j.field("d2W_min", m.keys.d2w_min);
            j.key("unstable_directions_deg");
            j.begin_array();
            for (double t : m.keys.unstable_directions_deg)
              j.value(t);
            j.end_array();
            j.end_object();
          }
        j.end_array();
        j.field("status", "ok");
      });
}
} // namespace rve
