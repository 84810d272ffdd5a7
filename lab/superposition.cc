#include "lab/superposition.h"

#include "lab/isotropic_sample.h"

#include "dem/homogenization.h"
#include "dem/stress_path.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

namespace rve
{
namespace
{
/// The periodic sample prepared isotropically at p0 with the probe servo.
dem::PeriodicRveState prepare(const SuperpositionSettings &s)
{
  const dem::PreparedSample ps = prepare_isotropic_sample(s.cells, s.shrink, s.p0, s.seed);
  return dem::rve_state_of(ps);
}

} // namespace

/// Proportional path at constant lateral pressure (axial_path): axial strain ramped at
/// strain_rate, σ2 = p0 and σ_xy = 0 servo-held, recorded every 100 steps until q reaches
/// q_end p0 (failure after 10 s).
SuperpositionPath proportional_path(const SuperpositionSettings &s, double strain_rate)
{
  dem::PeriodicRveState    c = prepare(s);
  dem::AxialPathParameters ap;
  ap.pressure            = s.p0;
  ap.strain_rate         = strain_rate;
  ap.record_interval     = 100;
  ap.max_time            = 10.0;
  const dem::AxialPath a = dem::axial_path(c, ap, [&](const dem::AxialPathRecord &r) {
    return dem::pq_of_stress(r.stress)[1] >= s.q_end * s.p0;
  });
  SuperpositionPath    path;
  path.ok      = a.ok;
  path.message = a.message;
  path.steps   = a.steps;
  for (const dem::AxialPathRecord &r : a.records)
    {
      const dem::Vec2 eg = dem::strain_of_tensor(r.strain);
      path.e.push_back(eg[0]);
      path.gamma.push_back(eg[1]);
      path.q.push_back(dem::pq_of_stress(r.stress)[1]);
    }
  return path;
}

/// Stair path: alternately Δp = Δσ and Δq = Δσ (stress control, ramped at stair_rate and
/// relaxed), recorded after every step, until q = q_end p0.
SuperpositionPath stair_path(const SuperpositionSettings &s, double dsigma)
{
  SuperpositionPath     path;
  dem::PeriodicRveState c = prepare(s);
  path.e.push_back(0);
  path.gamma.push_back(0);
  path.q.push_back(0);
  const int               n = static_cast<int>(std::lround(s.q_end * s.p0 / dsigma));
  dem::RelaxationCriteria crit{dsigma, s.tolerance, 0.01, 1e-3, 50, 2000000};
  double                  pp = s.p0, qq = 0;
  for (int k = 0; k < n; ++k)
    for (int half = 0; half < 2; ++half)
      {
        (half == 0 ? pp : qq) += dsigma;
        const dem::StressRampResult r =
            dem::ramp_stress(c, dem::stress_of_pq(pp, qq), dsigma / s.stair_rate, crit);
        path.steps += r.steps;
        if (!r.ok)
          {
            path.ok      = false;
            path.message = "stair " + std::to_string(k) + ": " + r.message;
            return path;
          }
        const dem::Vec2 eg = dem::strain_of_tensor(c.control.strain());
        path.e.push_back(eg[0]);
        path.gamma.push_back(eg[1]);
        path.q.push_back(qq);
      }
  return path;
}

/// γ0 at e on the first segment of the proportional path that brackets e; NaN outside.
double gamma_at(const SuperpositionPath &p, double e)
{
  for (std::size_t i = 1; i < p.e.size(); ++i)
    {
      const double a = p.e[i - 1], b = p.e[i];
      if ((e - a) * (e - b) <= 0 && a != b)
        return p.gamma[i - 1] + (p.gamma[i] - p.gamma[i - 1]) * (e - a) / (b - a);
    }
  return std::numeric_limits<double>::quiet_NaN();
}

/// Δε = max over the stair points of |γ(e) − γ0(e)|.
double deviation(const SuperpositionPath &stair, const SuperpositionPath &proportional)
{
  double d = 0;
  for (std::size_t i = 0; i < stair.e.size(); ++i)
    {
      const double g0 = gamma_at(proportional, stair.e[i]);
      if (std::isfinite(g0))
        d = std::max(d, std::abs(stair.gamma[i] - g0));
    }
  return d;
}

SuperpositionExperiment run_superposition_experiment(const SuperpositionSettings &settings,
                                                     const std::vector<double>   &steps,
                                                     int                          threads)
{
  SuperpositionExperiment e;
  e.settings                     = settings;
  e.steps                        = steps;
  const SuperpositionSettings &s = settings;
  // Tasks: the proportional path, its half-rate repetition, one stair path per step size.
  const std::size_t n = steps.size() + 2;
  Progress          progress("superposition", n, "paths");
  e.paths = parallel_map<SuperpositionPath>(
      n,
      threads,
      [&](std::size_t i) {
        if (i == 0)
          return proportional_path(s, s.strain_rate);
        if (i == 1)
          return proportional_path(s, 0.5 * s.strain_rate);
        return stair_path(s, steps[i - 2] * s.p0);
      },
      &progress);
  progress.finish();

  const std::vector<SuperpositionPath> &paths = e.paths;
  for (const SuperpositionPath &x : paths)
    if (!x.ok)
      {
        std::cerr << "rve superposition: " << x.message << "\n";
        e.ok = false;
      }
  std::vector<double> &dev = e.deviation;
  for (std::size_t i = 0; i < steps.size(); ++i)
    dev.push_back(paths[i + 2].ok && paths[0].ok ? deviation(paths[i + 2], paths[0])
                                                 : std::numeric_limits<double>::quiet_NaN());
  // Quasi-static check: γ0 of the proportional path at its end e, full vs half rate.
  const double e_end = std::min(paths[0].e.back(), paths[1].e.back());
  e.qs               = quasi_static_check(gamma_at(paths[0], e_end), gamma_at(paths[1], e_end));
  // Line Δε = slope Δσ/p0 + intercept.
  double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (std::isfinite(dev[i]))
      {
        sx += steps[i];
        sy += dev[i];
        sxx += steps[i] * steps[i];
        sxy += steps[i] * dev[i];
        m += 1;
      }
  e.slope     = m >= 2 ? (m * sxy - sx * sy) / (m * sxx - sx * sx) : std::nan("");
  e.intercept = m >= 2 ? (sy - e.slope * sx) / m : std::nan("");

  return e;
}

void write_superposition_table(const SuperpositionExperiment &e, const std::filesystem::path &dir)
{
  const std::vector<SuperpositionPath> &paths = e.paths;
  const std::vector<double>            &steps = e.steps;
  {
    CsvWriter csv(dir / "paths.csv",
                  {"path", "dsigma_over_p0", "e", "gamma", "q_Pa"},
                  "superposition test (MODEL.md §7): e, gamma from the start (compression "
                  "positive);\npath = proportional, proportional_half_rate or stair");
    for (std::size_t i = 0; i < paths.size(); ++i)
      for (std::size_t k = 0; k < paths[i].e.size(); ++k)
        {
          csv.add(i == 0 ? "proportional" : i == 1 ? "proportional_half_rate" : "stair");
          if (i < 2)
            csv.add_empty();
          else
            csv.add(steps[i - 2]);
          csv.add(paths[i].e[k]).add(paths[i].gamma[k]).add(paths[i].q[k]);
          csv.end_row();
        }
  }
}

std::string superposition_summary_json(const SuperpositionExperiment &e)
{
  const SuperpositionSettings &s     = e.settings;
  const std::vector<double>   &steps = e.steps;
  return sample_summary_json({"rve superposition",
                              "compression positive; axis 1 = axial (y); gamma = -(e11 - e22)",
                              s.cells,
                              s.shrink,
                              s.seed},
                             [&](util::JsonWriter &j) {
                               j.field("p0_Pa", s.p0);
                               j.field("q_end_over_p0", s.q_end);
                               j.field("strain_rate_per_s", s.strain_rate);
                               j.field("stair_rate_Pa_per_s", s.stair_rate);
                               j.key("steps");
                               j.begin_array();
                               for (std::size_t i = 0; i < steps.size(); ++i)
                                 {
                                   j.begin_object();
                                   j.field("dsigma_over_p0", steps[i]);
                                   j.field("delta_eps", e.deviation[i]);
                                   j.field("dem_steps", e.paths[i + 2].steps);
                                   j.end_object();
                                 }
                               j.end_array();
                               j.key("fit");
                               j.begin_object();
                               j.field("slope", e.slope);
                               j.field("intercept", e.intercept);
                               j.end_object();
                               write_quasi_static_with_change(j, e.qs);
                               j.field("status", e.ok ? "ok" : "failed");
                             });
}
} // namespace rve
