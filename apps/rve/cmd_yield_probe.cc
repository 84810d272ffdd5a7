/// `rve yield-probe`: the yield-surface probe of MODEL.md §7 (thesis §6.3.4): load to (p, q),
/// unload by Δ, reload in many directions in small stress steps and locate the sharp change
/// of slope of the strain response along each direction.
#include "apps/cli/cli.h"
#include "apps/rve/experiment_options.h"
#include "lab/envelope_experiment.h"

#include "dem/homogenization.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using namespace rve;

struct Reload
{
  std::vector<Vec2>   stress; ///< measured (p, q) after each step [Pa]
  std::vector<Vec2>   strain; ///< (e, γ) from the unloaded state
  std::vector<double> slope;  ///< |Δε|/|Δσ| of each step [1/Pa]
  bool                ok = true;
  std::string         message;
  long                steps = 0;
};

/// Reloads a clone of `unloaded` along θ in n steps of δ (stress control, each ramped over
/// ramp_time and relaxed with the stress scale δ).
Reload reload(const dem::PeriodicRveState &unloaded,
              const Vec2                  &pq0,
              double                       theta,
              double                       delta,
              int                          n,
              double                       ramp_time)
{
  Reload                  out;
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

/// The step at which the slope first exceeds `jump` times the mean slope of the steps before
/// it (−1 if none): the sharp change of slope.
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

int run_yield_probe(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve yield-probe",
      "Yield-surface probe (MODEL.md §7, thesis §6.3.4) on a periodic sample: driven to (p, q)\n"
      "by the path of MODEL.md §7, unloaded by --unload (a fraction of p) along\n"
      "--unload-direction, then clones are reloaded in --directions directions by --increments\n"
      "stress steps of unload/--per-unload each; along each direction the first step whose\n"
      "compliance |de|/|ds| exceeds --jump times the mean of the steps before it is the yield\n"
      "point. The quasi-static check repeats direction 0 at half the ramp rate. Writes\n"
      "DIR/summary.json and DIR/reload.csv. --quick: 4 directions.");
  add_experiment_options(p);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_double("shrink", "grain shrink factor of the preparation (1: perfect packing)", 1.0);
  p.add_double("p", "mean pressure p [Pa]", 160e3);
  p.add_double("q", "deviator q [Pa]", 40e3);
  p.add_double("path-time", "time of the axial stage of the path to (p, q) [s]", 0.25);
  p.add_double("unload", "unloading distance / p", 0.1);
  p.add_double("unload-direction", "direction of the unloading in the (p, q) plane [deg]", 225.0);
  p.add_int("directions", "reloading directions", 12);
  p.add_int("per-unload", "stress steps per unloading distance", 5);
  p.add_int("increments", "stress steps along each direction", 10);
  p.add_double("ramp-time", "ramp time of each stress step [s]", 2.5e-3);
  p.add_double("jump", "slope ratio that marks yielding", 1.05);
  if (!p.parse(args))
    return 0;
  const ExperimentOptions o = read_experiment_options(p);
  EnvelopeSettings        st;
  st.cells                = static_cast<int>(p.get_int("cells"));
  st.shrink_factor        = p.get_double("shrink");
  st.p                    = p.get_double("p");
  st.q                    = p.get_double("q");
  st.path_ramp_time       = p.get_double("path-time");
  const double unload     = p.get_double("unload");
  const double unload_dir = p.get_double("unload-direction") * M_PI / 180.0;
  int          directions = static_cast<int>(p.get_int("directions"));
  const int    per        = static_cast<int>(p.get_int("per-unload"));
  const int    increments = static_cast<int>(p.get_int("increments"));
  const double ramp_time  = p.get_double("ramp-time");
  const double jump       = p.get_double("jump");
  if (o.quick)
    directions = 4;
  dem::check_range("unload", unload, 0, 0.5, true);
  dem::check_range("directions", directions, 1, 3600);
  dem::check_range("per-unload", per, 1, 1000);
  dem::check_range("increments", increments, 2, 10000);
  dem::check_range("ramp-time", ramp_time, 0, 10);
  dem::check_range("jump", jump, 1, 100, true);
  st.validate();

  std::cerr << "rve yield-probe: driving the sample to p = " << st.p << " Pa, q = " << st.q
            << " Pa\n";
  long                  path_steps = 0;
  dem::PeriodicRveState base       = drive_to_state(st, o.seed, &path_steps);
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
  const std::size_t         n = static_cast<std::size_t>(directions) + 1;
  Progress                  progress("yield-probe", n, "reloading directions");
  const std::vector<Reload> runs = parallel_map<Reload>(
      n,
      o.threads,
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

  int status = 0;
  for (const Reload &r : runs)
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
  const QuasiStaticCheck qs = a.empty() ? QuasiStaticCheck{std::nan("")} : quasi_static_check(a, b);

  {
    CsvWriter csv(o.out / "reload.csv",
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
  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", "rve yield-probe");
  j.field("sign_convention", "compression positive; axis 1 = axial (y); q = (s1 - s2)/2");
  j.field("cells", st.cells);
  j.field("seed", static_cast<unsigned long long>(o.seed));
  j.field("p_Pa", st.p);
  j.field("q_Pa", st.q);
  j.field("unloaded_p_Pa", pq_unloaded[0]);
  j.field("unloaded_q_Pa", pq_unloaded[1]);
  j.field("stress_step_Pa", delta);
  j.field("jump", jump);
  j.field("path_steps", path_steps);
  j.key("yield_points");
  j.begin_array();
  for (int i = 0; i < directions; ++i)
    {
      const Reload &r = runs[i];
      const int     k = r.ok ? slope_change(r.slope, jump) : -1;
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
  write_quasi_static(j, "quasi_static", qs);
  j.field("quasi_static_change", qs.relative_change);
  j.field("status", status == 0 ? "ok" : "failed");
  j.end_object();
  write_summary(o.out, json.str());
  return status;
}
} // namespace

static const rve::CommandRegistration yield_probe_registration(
    "yield-probe",
    "load, unload, reload in many directions: the yield surface (MODEL.md §7)",
    run_yield_probe);
