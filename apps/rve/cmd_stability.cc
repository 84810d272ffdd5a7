/// `rve stability`: the failure line by the stability search of MODEL.md §7 (for each p the
/// largest q at which the sample comes to rest after the load), its fit q = qc (p/p_ref)^β,
/// and a map of the second-order work d2W over stress ratios below it.
#include "cli.h"
#include "lab/envelope_experiment.h"

#include "dem/homogenization.h"
#include "dem/json_writer.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using namespace rve;

/// Settings of the stability test of one state.
struct SearchSettings
{
  int           cells         = 10;
  double        shrink        = 1.0;
  std::uint64_t seed          = 1;
  double        path_time     = 0.25; ///< axial stage of the path [s]
  double        rest_time     = 1.0;  ///< longest relaxation accepted as coming to rest [s]
  double        scale_over_p  = 1e-3; ///< stress scale of the rest criterion / p
  double        start_ratio   = 0.3;
  double        ratio_step    = 0.1;
  double        max_ratio     = 0.9;
  int           bisections    = 3;
};

/// Outcome of one state: did the sample come to rest at (p, q)?
struct Trial
{
  double ratio  = 0;
  bool   stable = false;
  long   steps  = 0;
  double axial_strain = 0; ///< cell ε_yy at the end [-]
};

/// MODEL.md §7 path to (p, q) and the rest test: the relaxation under the final stress must
/// meet its criteria (kinetic energy, unbalanced force, stress error relative to
/// scale_over_p · p) within rest_time.
Trial trial(const SearchSettings &s, double p, double ratio)
{
  Trial                  t;
  t.ratio = ratio;
  const dem::PreparedSample ps = prepare_isotropic_sample(s.cells, s.shrink, p * (1 - ratio), s.seed);
  CellSample                c{ps.assembly, ps.control};
  const double            dt = c.assembly.parameters().time_step;
  dem::RelaxationCriteria crit{s.scale_over_p * p, 0.01, 0.01, 1e-3, 50,
                               static_cast<long>(std::ceil(s.rest_time / dt))};
  const StressRampResult r = ramp_stress(c, stress_of_pq(p, ratio * p), s.path_time, crit);
  t.stable       = r.ok;
  t.steps        = r.steps + ps.steps;
  t.axial_strain = c.control.strain()(1, 1);
  char line[160];
  std::snprintf(line, sizeof line, "[stability] p = %.0f Pa, q/p = %.4f: %s after %ld steps\n", p,
                ratio, t.stable ? "at rest" : "not at rest", t.steps);
  std::cerr << line;
  return t;
}

/// Scan upwards from start_ratio by ratio_step to the first unstable state, then bisect.
struct Search
{
  std::vector<Trial> trials;
  double             stable_ratio   = 0; ///< largest stable q/p found
  double             unstable_ratio = std::numeric_limits<double>::quiet_NaN();
};

Search search(const SearchSettings &s, double p)
{
  Search out;
  double lo = 0, hi = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; s.start_ratio + k * s.ratio_step <= s.max_ratio + 1e-12; ++k)
    {
      const double r = s.start_ratio + k * s.ratio_step;
      out.trials.push_back(trial(s, p, r));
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
        out.trials.push_back(trial(s, p, mid));
        (out.trials.back().stable ? lo : hi) = mid;
      }
  out.stable_ratio   = lo;
  out.unstable_ratio = hi;
  return out;
}

int run_stability(const std::vector<std::string> &args)
{
  ArgumentParser p(
    "rve stability",
    "Failure line by the stability search (MODEL.md §7): for each pressure p the largest q at\n"
    "which a periodic sample, driven by the path of MODEL.md §7 (isotropic to p - q, axial to\n"
    "p + q), comes to rest (relaxation criteria met within --rest-time); scan in q/p, then\n"
    "bisection. Fit q = qc (p/p_ref)^beta. Then the second-order work at the --map-ratios below\n"
    "the failure line (envelopes of --directions probes). The quasi-static check repeats the\n"
    "search at the first pressure with half the loading rate. Writes DIR/summary.json,\n"
    "DIR/trials.csv, DIR/d2w_map.csv and PNG plots. --quick: p = 160, 640 kPa, map q/p = 0.2.");
  add_experiment_options(p);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_double("shrink", "grain shrink factor of the preparation (1: perfect packing)", 1.0);
  p.add_string("pressures", "comma-separated pressures p [Pa]", std::string("160e3,320e3,640e3,1280e3"));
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
  const ExperimentOptions o = read_experiment_options(p);
  SearchSettings          s;
  s.cells       = static_cast<int>(p.get_int("cells"));
  s.shrink      = p.get_double("shrink");
  s.seed        = o.seed;
  s.path_time   = p.get_double("path-time");
  s.rest_time   = p.get_double("rest-time");
  s.start_ratio = p.get_double("start-ratio");
  s.ratio_step  = p.get_double("ratio-step");
  s.bisections  = static_cast<int>(p.get_int("bisections"));
  const double p_ref = p.get_double("p-ref");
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

  // The searches, one task per pressure, plus the half-rate search at the first pressure.
  const bool   with_qs = !p.get_flag("no-qs");
  const size_t n_tasks = pressures.size() + (with_qs ? 1 : 0);
  Progress     progress("stability", n_tasks, "failure searches");
  const std::vector<Search> searches = parallel_map<Search>(
    n_tasks, o.threads,
    [&](std::size_t i) {
      if (i < pressures.size())
        return search(s, pressures[i]);
      SearchSettings half = s;
      half.path_time *= 2;
      return search(half, pressures[0]);
    },
    &progress);
  progress.finish();

  // q = qc (p/p_ref)^β by least squares in log–log over the pressures with a bracketed q_max.
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < pressures.size(); ++i)
    if (std::isfinite(searches[i].unstable_ratio) && searches[i].stable_ratio > 0)
      {
        lx.push_back(std::log(pressures[i] / p_ref));
        ly.push_back(std::log(searches[i].stable_ratio * pressures[i]));
      }
  double qc = std::numeric_limits<double>::quiet_NaN(), beta = qc;
  if (lx.size() >= 2)
    {
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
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
  const QuasiStaticCheck qs =
    with_qs ? quasi_static_check(searches[0].stable_ratio, searches.back().stable_ratio)
            : QuasiStaticCheck{std::numeric_limits<double>::quiet_NaN()};

  {
    CsvWriter csv(o.out / "trials.csv", {"p_Pa", "q_over_p", "stable", "steps", "axial_strain", "half_rate"},
                  "stability search (MODEL.md §7): 1 = came to rest within the rest time");
    for (std::size_t i = 0; i < searches.size(); ++i)
      for (const Trial &t : searches[i].trials)
        {
          csv.add(pressures[i < pressures.size() ? i : 0]).add(t.ratio).add(t.stable ? 1 : 0);
          csv.add(static_cast<long long>(t.steps)).add(t.axial_strain);
          csv.add(i < pressures.size() ? 0 : 1);
          csv.end_row();
        }
  }

  // d2W map at the stable states of the grid.
  struct MapState
  {
    double       p, ratio;
    EnvelopeKeys keys;
    bool         ok;
    std::string  message;
  };
  std::vector<EnvelopeSettings> grid;
  for (std::size_t i = 0; i < pressures.size(); ++i)
    for (double r : map_ratios)
      {
        if (r > searches[i].stable_ratio)
          continue;
        EnvelopeSettings st;
        st.cells          = s.cells;
        st.shrink_factor  = s.shrink;
        st.p              = pressures[i];
        st.q              = r * pressures[i];
        st.directions     = directions;
        st.qs_directions  = 0;
        st.elastic_check  = false;
        st.path_ramp_time = s.path_time;
        grid.push_back(st);
      }
  const std::vector<std::vector<SampleEnvelope>> measured =
    measure_envelope_grid(grid, o.sample_seeds(), o.threads, "stability d2W map");
  std::vector<MapState> map;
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
      map.push_back({st.p, st.q / st.p,
                     keys.empty() ? envelope_keys(measured[g].front(), st) : mean_keys(keys),
                     !keys.empty(), message});
    }
  {
    CsvWriter csv(o.out / "d2w_map.csv", {"p_Pa", "q_over_p", "theta_deg", "d2W_measured", "d2W_model"},
                  "second-order work dsigma.deps/|dsigma|^2 [1/Pa] (MODEL.md §7)");
    for (const MapState &m : map)
      for (std::size_t k = 0; k < m.keys.d2w_measured.size(); ++k)
        {
          csv.add(m.p).add(m.ratio).add(m.keys.d2w_theta_deg[k]);
          csv.add(m.keys.d2w_measured[k]).add(m.keys.d2w_model[k]);
          csv.end_row();
        }
  }

  std::ostringstream json;
  dem::JsonWriter    j(json);
  j.begin_object();
  j.field("program", "rve stability");
  j.field("sign_convention", "compression positive; axis 1 = axial (y); q = (s1 - s2)/2");
  j.field("cells", s.cells);
  j.field("shrink_factor", s.shrink);
  j.field("seed", static_cast<unsigned long long>(o.seed));
  j.field("path_time_s", s.path_time);
  j.field("rest_time_s", s.rest_time);
  j.field("rest_criterion", "relaxation (kinetic energy, unbalanced force, stress within 1 % "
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
  write_quasi_static(j, "quasi_static", qs);
  j.field("quasi_static_change", qs.relative_change);
  j.key("states");
  j.begin_array();
  for (const MapState &m : map)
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
  j.end_object();
  write_summary(o.out, json.str());
  if (o.plot)
    run_plot_script("rve stability", "plot_stability.py", o.out);
  std::cerr << "rve stability: q = " << qc << " Pa (p/" << p_ref << ")^" << beta
            << "; quasi-static change " << qs.relative_change << "\n";
  return 0;
}
} // namespace

RVE_COMMAND(stability, "failure line by the stability search and d2W maps (MODEL.md §7)",
            run_stability);
