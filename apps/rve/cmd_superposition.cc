/// `rve superposition`: the superposition test of MODEL.md §7 (thesis §5.2.3): a proportional
/// path at constant lateral pressure against stair paths of alternating Δp = Δσ and Δq = Δσ
/// steps; Δε = max_e |γ(e) − γ0(e)| vs Δσ, fitted by a line.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/envelope_experiment.h"

#include "dem/homogenization.h"
#include "dem/json_writer.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using namespace rve;

struct Settings
{
  int           cells    = 10;
  double        shrink   = 1.0;
  std::uint64_t seed     = 1;
  double        p0       = 640e3;
  double        q_end    = 0.4; ///< final q / p0 of every path
  double        strain_rate = 0.01; ///< axial strain rate of the proportional path [1/s]
  double        stair_rate  = 2.56e6; ///< stress rate of the stair ramps [Pa/s]
  double        tolerance   = 0.01;   ///< stair relaxation: stress within this × Δσ
};

/// The periodic sample prepared isotropically at p0 with the probe servo.
dem::PeriodicRveState prepare(const Settings &s)
{
  const dem::PreparedSample ps = prepare_isotropic_sample(s.cells, s.shrink, s.p0, s.seed);
  return dem::rve_state_of(ps);
}

/// A path in the (e, γ) plane (thesis variables, compression positive, from the start).
struct Path
{
  std::vector<double> e, gamma, q; ///< q [Pa]
  bool                ok = true;
  std::string         message;
  long                steps = 0;
};

/// Proportional path at constant lateral pressure (axial_path): axial strain ramped at
/// strain_rate, σ2 = p0 and σ_xy = 0 servo-held, recorded every 100 steps until q reaches
/// q_end p0 (failure after 10 s).
Path proportional_path(const Settings &s, double strain_rate)
{
  dem::PeriodicRveState          c = prepare(s);
  dem::AxialPathParameters ap;
  ap.pressure        = s.p0;
  ap.strain_rate     = strain_rate;
  ap.record_interval = 100;
  ap.max_time        = 10.0;
  const dem::AxialPath a  = dem::axial_path(c, ap, [&](const dem::AxialPathRecord &r) {
    return dem::pq_of_stress(r.stress)[1] >= s.q_end * s.p0;
  });
  Path path;
  path.ok      = a.ok;
  path.message = a.message;
  path.steps   = a.steps;
  for (const dem::AxialPathRecord &r : a.records)
    {
      const Vec2 eg = dem::strain_of_tensor(r.strain);
      path.e.push_back(eg[0]);
      path.gamma.push_back(eg[1]);
      path.q.push_back(dem::pq_of_stress(r.stress)[1]);
    }
  return path;
}

/// Stair path: alternately Δp = Δσ and Δq = Δσ (stress control, ramped at stair_rate and
/// relaxed), recorded after every step, until q = q_end p0.
Path stair_path(const Settings &s, double dsigma)
{
  Path       path;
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
        const dem::StressRampResult r = dem::ramp_stress(c, dem::stress_of_pq(pp, qq), dsigma / s.stair_rate, crit);
        path.steps += r.steps;
        if (!r.ok)
          {
            path.ok      = false;
            path.message = "stair " + std::to_string(k) + ": " + r.message;
            return path;
          }
        const Vec2 eg = dem::strain_of_tensor(c.control.strain());
        path.e.push_back(eg[0]);
        path.gamma.push_back(eg[1]);
        path.q.push_back(qq);
      }
  return path;
}

/// γ0 at e on the first segment of the proportional path that brackets e; NaN outside.
double gamma_at(const Path &p, double e)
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
double deviation(const Path &stair, const Path &proportional)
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

int run_superposition(const std::vector<std::string> &args)
{
  ArgumentParser p(
    "rve superposition",
    "Superposition test (MODEL.md §7, thesis §5.2.3) on a periodic sample at p0: the\n"
    "proportional path at constant lateral pressure (mixed cell control: axial strain ramped,\n"
    "lateral stress held at p0) against stair paths of alternating dp = ds and dq = ds steps\n"
    "(full stress control), all up to q = --q-end p0. Delta eps = max_e |gamma(e) - gamma0(e)|\n"
    "vs ds, fitted by a line. The quasi-static check repeats the proportional path at half the\n"
    "strain rate. Writes DIR/summary.json, DIR/paths.csv and PNG plots.\n"
    "--quick: steps 0.4, 0.1, 0.02 p0.");
  add_experiment_options(p);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_double("shrink", "grain shrink factor of the preparation (1: perfect packing)", 1.0);
  p.add_double("p0", "confining pressure [Pa]", 640e3);
  p.add_double("q-end", "final q / p0 of the paths", 0.4);
  p.add_string("steps", "comma-separated stair steps ds / p0",
               std::string("0.4,0.2,0.1,0.05,0.02,0.01,0.005,0.002,0.001"));
  p.add_double("strain-rate", "axial strain rate of the proportional path [1/s]", 0.01);
  p.add_double("stair-rate", "stress rate of the stair ramps [Pa/s]", 2.56e6);
  if (!p.parse(args))
    return 0;
  const ExperimentOptions o = read_experiment_options(p);
  Settings                s;
  s.cells       = static_cast<int>(p.get_int("cells"));
  s.shrink      = p.get_double("shrink");
  s.seed        = o.seed;
  s.p0          = p.get_double("p0");
  s.q_end       = p.get_double("q-end");
  s.strain_rate = p.get_double("strain-rate");
  s.stair_rate  = p.get_double("stair-rate");
  std::vector<double> steps = parse_double_list("--steps", p.get_string("steps"));
  if (o.quick)
    steps = {0.4, 0.1, 0.02};
  dem::check_range("cells", s.cells, 3, 100);
  dem::check_range("shrink", s.shrink, 0, 1, true, false);
  dem::check_range("p0", s.p0, 0, 1e12, true);
  dem::check_range("q-end", s.q_end, 0, 1, true, true);
  dem::check_range("strain-rate", s.strain_rate, 0, 10, true);
  dem::check_range("stair-rate", s.stair_rate, 0, 1e12, true);
  for (double x : steps)
    if (!(x > 0 && x <= s.q_end))
      throw UsageError("argument --steps: steps must lie in (0, q-end]");

  // Tasks: the proportional path, its half-rate repetition, one stair path per step size.
  const std::size_t n = steps.size() + 2;
  Progress          progress("superposition", n, "paths");
  const std::vector<Path> paths = parallel_map<Path>(
    n, o.threads,
    [&](std::size_t i) {
      if (i == 0)
        return proportional_path(s, s.strain_rate);
      if (i == 1)
        return proportional_path(s, 0.5 * s.strain_rate);
      return stair_path(s, steps[i - 2] * s.p0);
    },
    &progress);
  progress.finish();

  int status = 0;
  for (const Path &x : paths)
    if (!x.ok)
      {
        std::cerr << "rve superposition: " << x.message << "\n";
        status = 1;
      }
  std::vector<double> dev;
  for (std::size_t i = 0; i < steps.size(); ++i)
    dev.push_back(paths[i + 2].ok && paths[0].ok ? deviation(paths[i + 2], paths[0])
                                                 : std::numeric_limits<double>::quiet_NaN());
  // Quasi-static check: γ0 of the proportional path at its end e, full vs half rate.
  const double e_end = std::min(paths[0].e.back(), paths[1].e.back());
  const QuasiStaticCheck qs = quasi_static_check(gamma_at(paths[0], e_end), gamma_at(paths[1], e_end));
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
  const double slope     = m >= 2 ? (m * sxy - sx * sy) / (m * sxx - sx * sx) : std::nan("");
  const double intercept = m >= 2 ? (sy - slope * sx) / m : std::nan("");

  {
    CsvWriter csv(o.out / "paths.csv", {"path", "dsigma_over_p0", "e", "gamma", "q_Pa"},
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
  std::ostringstream json;
  dem::JsonWriter    j(json);
  j.begin_object();
  j.field("program", "rve superposition");
  j.field("sign_convention", "compression positive; axis 1 = axial (y); gamma = -(e11 - e22)");
  j.field("cells", s.cells);
  j.field("shrink_factor", s.shrink);
  j.field("seed", static_cast<unsigned long long>(o.seed));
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
      j.field("delta_eps", dev[i]);
      j.field("dem_steps", paths[i + 2].steps);
      j.end_object();
    }
  j.end_array();
  j.key("fit");
  j.begin_object();
  j.field("slope", slope);
  j.field("intercept", intercept);
  j.end_object();
  write_quasi_static(j, "quasi_static", qs);
  j.field("quasi_static_change", qs.relative_change);
  j.field("status", status == 0 ? "ok" : "failed");
  j.end_object();
  write_summary(o.out, json.str());
  if (o.plot)
    run_plot_script("rve superposition", "plot_superposition.py", o.out, o.python);
  std::cerr << "rve superposition: delta_eps = " << slope << " dsigma/p0 + " << intercept
            << "; quasi-static change " << qs.relative_change << "\n";
  return status;
}
} // namespace

RVE_COMMAND(superposition, "proportional vs stair stress paths (MODEL.md §7)", run_superposition);
