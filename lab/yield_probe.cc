#include "lab/yield_probe.h"

#include "dem/homogenization.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace rve
{
namespace
{
/// Reloads a clone of `unloaded` along θ in n steps of δ (stress control, each ramped over
/// ramp_time and relaxed with the stress scale δ).
YieldProbeReload reload(const dem::PeriodicRveState &unloaded,
                        const Vec2                  &pq0,
                        double                       theta,
                        double                       delta,
                        int                          n,
                        double                       ramp_time)
{
  YieldProbeReload        out;
  dem::PeriodicRveState   c = unloaded;
  const Vec2              dir(std::cos(theta), std::sin(theta));
  const dem::Mat2         e0 = c.control.strain();
  dem::RelaxationCriteria crit{delta, 0.01, 0.01, 1e-3, 50, 1000000};
  Vec2 prev_stress = dem::pq_of_stress(dem::symmetric_part(dem::cell_stress(c.assembly)));
  Vec2 prev_strain = Vec2::Zero();
  for (int k = 1; k <= n; ++k)
    {
      const Vec2                  target = pq0 + (k * delta) * dir;
      const dem::StressRampResult r =
          dem::ramp_stress(c, dem::stress_of_pq(target[0], target[1]), ramp_time, crit);
      out.steps += r.steps;
      if (!r.ok)
        {
          out.ok      = false;
          out.message = "reload step " + std::to_string(k) + ": " + r.message;
          return out;
        }
      const Vec2 s = dem::pq_of_stress(dem::symmetric_part(dem::cell_stress(c.assembly)));
      const Vec2 e = dem::strain_of_tensor(c.control.strain() - e0);
      out.stress.push_back(s);
      out.strain.push_back(e);
      out.slope.push_back((e - prev_strain).norm() / (s - prev_stress).norm());
      prev_stress = s;
      prev_strain = e;
    }
  return out;
}

} // namespace

int slope_change(const std::vector<double> &slope, double jump)
{
  double sum = 0;
  for (std::size_t k = 0; k < slope.size(); ++k)
    {
      if (k >= 1 && slope[k] > jump * sum / static_cast<double>(k))
        return static_cast<int>(k);
      sum += slope[k];
    }
  return -1;
}

YieldProbeExperiment run_yield_probe_experiment(const YieldProbeSettings &x)
{
  YieldProbeExperiment e;
  e.settings                         = x;
  const EnvelopeSettings &st         = x.state;
  const double            unload     = x.unload;
  const double            unload_dir = x.unload_direction;
  const int               directions = x.directions;
  const int               per        = x.per_unload;
  const int               increments = x.increments;
  const double            ramp_time  = x.ramp_time;
  std::cerr << "rve yield-probe: driving the sample to p = " << st.p << " Pa, q = " << st.q
            << " Pa\n";
  long                  path_steps = 0;
  dem::PeriodicRveState base       = drive_to_state(st, x.seed, &path_steps);
  const double          delta      = unload * st.p / per;
  const Vec2            pq_top(st.p, st.q);
  const Vec2            pq_unloaded =
      pq_top + unload * st.p * Vec2(std::cos(unload_dir), std::sin(unload_dir));
  {
    dem::RelaxationCriteria     crit{delta, 0.01, 0.01, 1e-3, 50, 2000000};
    const dem::StressRampResult r = dem::ramp_stress(
        base, dem::stress_of_pq(pq_unloaded[0], pq_unloaded[1]), ramp_time * per, crit);
    if (!r.ok)
      throw std::runtime_error("unloading: " + r.message);
  }

  // Tasks: the directions, then direction 0 at half the ramp rate.
  const std::size_t n = static_cast<std::size_t>(directions) + 1;
  Progress          progress("yield-probe", n, "reloading directions");
  e.runs = parallel_map<YieldProbeReload>(
      n,
      x.threads,
      [&](std::size_t i) {
        const double theta = 2.0 * M_PI * static_cast<double>(i % directions) / directions;
        return reload(base,
                      pq_unloaded,
                      theta,
                      delta,
                      increments,
                      i < static_cast<std::size_t>(directions) ? ramp_time : 2 * ramp_time);
      },
      &progress);
  progress.finish();

  int                                  status = 0;
  const std::vector<YieldProbeReload> &runs   = e.runs;
  for (const YieldProbeReload &r : runs)
    if (!r.ok)
      {
        std::cerr << "rve yield-probe: " << r.message << "\n";
        status = 1;
      }
  std::vector<double> a, b;
  if (runs[0].ok && runs.back().ok)
    for (std::size_t k = 0; k < runs[0].strain.size(); ++k)
      for (int c = 0; c < 2; ++c)
        {
          a.push_back(runs[0].strain[k][c]);
          b.push_back(runs.back().strain[k][c]);
        }
  e.qs          = a.empty() ? QuasiStaticCheck{std::nan("")} : quasi_static_check(a, b);
  e.status      = status;
  e.path_steps  = path_steps;
  e.delta       = delta;
  e.pq_unloaded = pq_unloaded;
  return e;
}

void write_yield_probe_reloads(const YieldProbeExperiment &e, const std::filesystem::path &dir)
{
  const int                            directions = e.settings.directions;
  const std::vector<YieldProbeReload> &runs       = e.runs;
  {
    CsvWriter csv(dir / "reload.csv",
                  {"theta_deg", "step", "p_Pa", "q_Pa", "e", "gamma", "compliance_per_Pa"},
                  "yield-surface probe (MODEL.md §7): reloading from the unloaded state, "
                  "compression positive");
    for (int i = 0; i < directions; ++i)
      for (std::size_t k = 0; k < runs[i].stress.size(); ++k)
        {
          csv.add(360.0 * i / directions).add(static_cast<int>(k + 1));
          csv.add(runs[i].stress[k][0]).add(runs[i].stress[k][1]);
          csv.add(runs[i].strain[k][0]).add(runs[i].strain[k][1]).add(runs[i].slope[k]);
          csv.end_row();
        }
  }
}

std::string yield_probe_summary_json(const YieldProbeExperiment &e)
{
  const EnvelopeSettings              &st          = e.settings.state;
  const int                            directions  = e.settings.directions;
  const double                         jump        = e.settings.jump;
  const std::vector<YieldProbeReload> &runs        = e.runs;
  const Vec2                          &pq_unloaded = e.pq_unloaded;
  const QuasiStaticCheck              &qs          = e.qs;
  std::ostringstream                   json;
  util::JsonWriter                     j(json);
  j.begin_object();
  j.field("program", "rve yield-probe");
  j.field("sign_convention", "compression positive; axis 1 = axial (y); q = (s1 - s2)/2");
  j.field("cells", st.cells);
  j.field("seed", static_cast<unsigned long long>(e.settings.seed));
  j.field("p_Pa", st.p);
  j.field("q_Pa", st.q);
  j.field("unloaded_p_Pa", pq_unloaded[0]);
  j.field("unloaded_q_Pa", pq_unloaded[1]);
  j.field("stress_step_Pa", e.delta);
  j.field("jump", jump);
  j.field("path_steps", e.path_steps);
  j.key("yield_points");
  j.begin_array();
  for (int i = 0; i < directions; ++i)
    {
      const YieldProbeReload &r = runs[i];
      const int               k = r.ok ? slope_change(r.slope, jump) : -1;
      j.begin_object();
      j.field("theta_deg", 360.0 * i / directions);
      j.field("yielded", k >= 0);
      // The yield point lies in step k: its start is the last point of elastic response.
      const Vec2 y = k > 0    ? r.stress[k - 1]
                     : k == 0 ? pq_unloaded
                              : Vec2(std::nan(""), std::nan(""));
      j.field("yield_p_Pa", y[0]);
      j.field("yield_q_Pa", y[1]);
      j.field("initial_compliance_per_Pa", r.ok ? r.slope[0] : std::nan(""));
      j.field("max_compliance_per_Pa",
              r.ok ? *std::max_element(r.slope.begin(), r.slope.end()) : std::nan(""));
      j.end_object();
    }
  j.end_array();
  write_quasi_static_with_change(j, qs);
  j.field("status", e.status == 0 ? "ok" : "failed");
  j.end_object();
  return json.str();
}
} // namespace rve
