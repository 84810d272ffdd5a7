#include "lab/limits.h"

#include "dem/biaxial_sample.h"
#include "dem/homogenization.h"
#include "dem/membrane.h"
#include "dem/relaxation.h"
#include "dem/sample_preparation.h"
#include "dem/time_step_limit.h"
#include "dem/voronoi_packing.h"
#include "lab/experiment.h"
#include "lab/isotropic_sample.h"
#include "util/json_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace rve
{
namespace
{
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// ts = √(ρ ℓ²/kn) of MODEL.md §4 for the default parameters and ℓ = the mean equal-area
/// diameter's cell size (1 cm).
double characteristic_time(const dem::SimulationParameters &sp)
{
  const double ell = 0.01;
  return std::sqrt(sp.density * ell * ell / sp.contact.normal_stiffness);
}

std::string number(double x, int precision = 4)
{
  if (!std::isfinite(x))
    return "n/a";
  std::ostringstream s;
  s << std::setprecision(precision) << x;
  return s.str();
}

bool contains(const std::string &text, const std::string &what)
{
  return text.find(what) != std::string::npos;
}

const char *const chatter_phrase = "oscillates with a period of two steps";
} // namespace

void LimitsSettings::validate() const
{
  dem::check_range("pressure", pressure, 0, 1e12, true);
  dem::check_range("time_step_cells", time_step_cells, 3, 100);
  for (double x : dt_over_ts)
    dem::check_range("dt_over_ts", x, 0, 100, true);
  dem::check_range("run_time_over_ts", run_time_over_ts, 1, 1e6);
  dem::check_range("bisections", bisections, 0, 40);
  dem::check_range("rate_cells", rate_cells, 3, 100);
  dem::check_range("rate_increment", rate_increment, 0, 0.1, true);
  dem::check_range("fastest_ramp_ts", fastest_ramp_ts, 0.1, 1e7);
  dem::check_range("rate_halvings", rate_halvings, 1, 30);
  dem::check_range("qs_tolerance", qs_tolerance, 0, 1, true);
  dem::check_range("membrane_cells", membrane_cells, 3, 100);
  for (double x : theta_threshold)
    dem::check_range("theta_threshold", x, 0, M_PI, true);
  dem::check_range(
      "membrane_compression_steps", static_cast<double>(membrane_compression_steps), 1, 1e9);
  dem::check_range("membrane_axial_strain", membrane_axial_strain, 0, 0.5);
  dem::check_range("membrane_strain_rate", membrane_strain_rate, 0, 1e3, true);
  for (long b : relaxation_budget)
    dem::check_range("relaxation_budget", static_cast<double>(b), 1, 1e9);
  dem::check_range("relaxation_increment", relaxation_increment, 0, 0.1, true);
  dem::check_range("relaxation_stress_scale", relaxation_stress_scale, 0, 1e12, true);
  dem::check_range("budget_dt_over_ts", budget_dt_over_ts, 0, 10, true);
  dem::check_range("chatter_budget", static_cast<double>(chatter_budget), 1, 1e9);
  for (double x : chatter_dt_over_ts)
    dem::check_range("chatter_dt_over_ts", x, 0, 10, true);
  if (chatter_dt_over_ts.empty())
    throw dem::ParameterError("chatter_dt_over_ts: empty (at least one dt / ts in (0, 10])");
  dem::check_range("rate_shrink", rate_shrink, 0, 1, true);
  dem::check_range("threads", threads, 1, 256);
}

LimitsSettings limits_settings(bool quick)
{
  LimitsSettings s;
  s.quick = quick;
  if (quick)
    {
      s.time_step_cells            = 6;
      s.dt_over_ts                 = {0.1, 0.18, 0.25, 0.4, 0.6};
      s.run_time_over_ts           = 200;
      s.bisections                 = 5;
      s.rate_cells                 = 5;
      s.rate_halvings              = 10;
      s.membrane_cells             = 6;
      s.theta_threshold            = {0.01 * M_PI, M_PI / 4, 0.9 * M_PI, M_PI};
      s.membrane_compression_steps = 30000;
      s.membrane_axial_strain      = 0.02;
      s.relaxation_budget          = {250, 1000, 4000};
      s.chatter_budget             = 20000;
      s.chatter_dt_over_ts         = {0.12, 0.15};
    }
  else
    {
      s.dt_over_ts       = {0.05, 0.1, 0.15, 0.18, 0.2, 0.22, 0.25, 0.3, 0.4, 0.5, 0.55, 0.6, 0.8};
      s.run_time_over_ts = 400;
      s.bisections       = 8;
      s.rate_halvings    = 13;
      s.theta_threshold  = {0.01 * M_PI,
                            0.03 * M_PI,
                            0.1 * M_PI,
                            M_PI / 4,
                            M_PI / 2,
                            0.75 * M_PI,
                            0.9 * M_PI,
                            0.99 * M_PI,
                            M_PI};
      s.membrane_compression_steps = 100000;
      s.membrane_axial_strain      = 0.02;
      s.relaxation_budget          = {100, 300, 1000, 3000, 10000, 30000};
      s.chatter_budget             = 40000;
      s.chatter_dt_over_ts         = {0.11, 0.12, 0.13, 0.15};
    }
  return s;
}

bool is_limit_status(const std::string &s)
{
  return s == "ok" || s == "blow_up" || s == "not_quasi_static" || s == "membrane_detached" ||
         s == "membrane_flipping" || s == "chatter" || s == "not_relaxed";
}

bool is_limit_parameter(const std::string &p)
{
  return p == "dt_over_ts" || p == "loading_rate" || p == "theta_threshold" ||
         p == "relaxation_budget";
}

// ---------------------------------------------------------------------------------------
// dt through its critical value

namespace
{
struct TimeStepVariant
{
  std::string integrator;
  bool        damped;
  std::string label() const
  {
    const std::string name = integrator == "gear"        ? "gear (c0 = 3/16)"
                             : integrator == "gear-3/20" ? "gear (c0 = 3/20)"
                                                         : integrator;
    return name + (damped ? " damped" : " undamped");
  }
};

std::vector<TimeStepVariant> time_step_variants()
{
  std::vector<TimeStepVariant> v;
  for (bool damped : {true, false})
    for (const char *name : {"gear", "gear-3/20", "verlet"})
      v.push_back({name, damped});
  return v;
}

LimitCase time_step_case(const TimeStepVariant &v, double value, const dem::TimeStepRun &r)
{
  LimitCase c;
  c.sweep     = "time_step";
  c.variant   = v.label();
  c.parameter = "dt_over_ts";
  c.value     = value;
  c.steps     = r.steps;
  c.measure   = r.energy_ratio;
  std::ostringstream d;
  if (r.bounded)
    {
      c.status = "ok";
      d << v.label() << " at dt = " << number(value) << " ts: bounded over " << r.steps
        << " steps (largest total energy " << number(r.energy_ratio) << " x its initial value)";
    }
  else
    {
      c.status = "blow_up";
      c.step   = r.step;
      c.grain  = r.grain;
      c.cause  = r.cause.substr(0, r.cause.find(':'));
      d << v.label() << " at dt = " << number(value) << " ts: blow-up at step " << r.step
        << " at grain " << r.grain << "; " << r.cause;
    }
  c.diagnosis = d.str();
  return c;
}
} // namespace

static void run_time_step_sweep(const LimitsSettings &s, LimitsResult &out)
{
  const dem::SimulationParameters sp;
  const double                    ts = characteristic_time(sp);
  out.time_step_ts                   = ts;
  const dem::Assembly sample = dem::time_step_sample(s.time_step_cells, sp, s.pressure, s.seed);
  out.time_step_grains       = sample.n_grains();
  const std::vector<TimeStepVariant> variants = time_step_variants();
  const std::size_t                  nv = variants.size(), nd = s.dt_over_ts.size();
  auto                               settings_of = [&](const TimeStepVariant &v) {
    dem::TimeStepRunSettings t;
    t.integrator = v.integrator;
    t.damped     = v.damped;
    t.duration   = s.run_time_over_ts * ts;
    return t;
  };
  Progress                            progress("limits: dt sweep", nv * nd, "runs");
  const std::vector<dem::TimeStepRun> runs = parallel_map<dem::TimeStepRun>(
      nv * nd,
      s.threads,
      [&](std::size_t k) {
        return dem::run_at_time_step(
            sample, settings_of(variants[k / nd]), s.dt_over_ts[k % nd] * ts);
      },
      &progress);
  progress.finish();
  for (std::size_t k = 0; k < runs.size(); ++k)
    out.cases.push_back(time_step_case(variants[k / nd], s.dt_over_ts[k % nd], runs[k]));

  // Bisection between the sweep's largest bounded and smallest unbounded dt.
  Progress                               progress_b("limits: critical dt", nv, "bisections");
  const std::vector<CriticalTimeStepRow> rows = parallel_map<CriticalTimeStepRow>(
      nv,
      s.threads,
      [&](std::size_t i) {
        const TimeStepVariant &v  = variants[i];
        double                 lo = 0.01, hi = 4.0;
        for (std::size_t d = 0; d < nd; ++d)
          {
            const dem::TimeStepRun &r = runs[i * nd + d];
            if (r.bounded)
              lo = std::max(lo, s.dt_over_ts[d]);
            else
              hi = std::min(hi, s.dt_over_ts[d]);
          }
        if (!(lo < hi))
          lo = 0.01; // a bounded run above an unbounded one: bisect from the bottom
        const dem::CriticalTimeStep c =
            dem::bisect_critical_time_step(sample, settings_of(v), lo * ts, hi * ts, s.bisections);
        CriticalTimeStepRow row;
        row.integrator             = v.integrator;
        row.damped                 = v.damped;
        row.measured_lower         = c.lower / ts;
        row.measured_upper         = c.upper / ts;
        row.estimate               = dem::critical_time_step(sample, v.integrator) / ts;
        row.verlet_bound           = dem::critical_time_step(sample, "verlet") / ts;
        row.measured_over_estimate = row.measured_lower / row.estimate;
        if (!c.first_unbounded.bounded)
          row.blow_up = "step " + std::to_string(c.first_unbounded.step) + ", grain " +
                        std::to_string(c.first_unbounded.grain) + ", " + c.first_unbounded.cause;
        return row;
      },
      &progress_b);
  progress_b.finish();
  out.critical = rows;
}

// ---------------------------------------------------------------------------------------
// loading rate through the quasi-static limit

namespace
{
struct RampResponse
{
  std::vector<double> increment; ///< σ − σ0, Voigt (xx, yy, xy) [Pa]
  long                steps = 0;
  bool                ok    = true;
  std::string         message;
};

/// Ramps every cell component of a copy of `ps` (strain control): E_yy → −Δε, E_xx → +Δε/2,
/// E_xy → 0 over `ramp_time`; the response is the stress increment at the end of the ramp.
RampResponse ramp_response(const dem::PreparedSample &ps, double increment, double ramp_time)
{
  dem::Assembly            a  = ps.assembly;
  dem::PeriodicCellControl c  = ps.control;
  const dem::Mat2          s0 = dem::cell_stress(a);
  c.set_strain_target(dem::cell_xx, 0.5 * increment, ramp_time);
  c.set_strain_target(dem::cell_yy, -increment, ramp_time);
  c.set_strain_target(dem::cell_xy, 0.0, ramp_time);
  RampResponse r;
  r.steps                  = std::lround(ramp_time / a.parameters().time_step);
  const dem::StepResult st = c.run(a, r.steps);
  if (!st.ok())
    {
      r.ok      = false;
      r.message = st.message;
      return r;
    }
  const dem::Mat2 ds = dem::cell_stress(a) - s0;
  r.increment        = {ds(0, 0), ds(1, 1), ds(0, 1)};
  return r;
}
} // namespace

static void
run_rate_sweep(const LimitsSettings &s, const dem::PreparedSample &ps, LimitsResult &out)
{
  out.rate_grains                    = ps.assembly.n_grains();
  const double                    ts = characteristic_time(ps.assembly.parameters());
  const int                       n  = s.rate_halvings + 1;
  Progress                        progress("limits: loading rate", n, "ramps");
  const std::vector<RampResponse> rr = parallel_map<RampResponse>(
      n,
      s.threads,
      [&](std::size_t k) {
        return ramp_response(ps, s.rate_increment, s.fastest_ramp_ts * ts * std::ldexp(1.0, k));
      },
      &progress);
  progress.finish();
  // Rates fastest first; case k compares rate k with rate k + 1 (half of it).
  std::vector<bool> passes;
  for (int k = 0; k + 1 < n; ++k)
    {
      const double rate = s.rate_increment / (s.fastest_ramp_ts * ts * std::ldexp(1.0, k));
      LimitCase    c;
      c.sweep   = "loading_rate";
      c.variant = "periodic RVE ramp to diag(-" + number(s.rate_increment) + " axial, +" +
                  number(0.5 * s.rate_increment) + " lateral)";
      c.parameter = "loading_rate";
      c.value     = rate;
      c.steps     = rr[k].steps;
      std::ostringstream d;
      if (!rr[k].ok || !rr[k + 1].ok)
        {
          c.status = "blow_up";
          c.cause  = "step_failed";
          d << "ramp at " << number(rate)
            << " /s: " << (rr[k].ok ? rr[k + 1].message : rr[k].message);
          passes.push_back(false);
        }
      else
        {
          const QuasiStaticCheck q =
              quasi_static_check(rr[k].increment, rr[k + 1].increment, s.qs_tolerance);
          c.measure = q.relative_change;
          c.status  = q.ok() ? "ok" : "not_quasi_static";
          d << "ramp of " << number(s.fastest_ramp_ts * std::ldexp(1.0, k)) << " ts ("
            << number(rate) << " /s): halving the rate changes the stress increment |dsigma| = "
            << number(dem::voigt_stress_norm(
                   Eigen::Vector3d(rr[k].increment[0], rr[k].increment[1], rr[k].increment[2])))
            << " Pa by " << number(100 * q.relative_change, 3) << " %"
            << (q.ok() ? " (< " : " (>= ") << number(100 * s.qs_tolerance, 3)
            << " %: " << (q.ok() ? "quasi-static" : "not quasi-static") << ")";
          passes.push_back(q.ok());
        }
      c.diagnosis = d.str();
      out.cases.push_back(c);
    }
  // The fastest rate from which every slower one passes, and the next faster one.
  int k = static_cast<int>(passes.size()) - 1;
  while (k >= 0 && passes[k])
    --k;
  const std::size_t first = out.cases.size() - passes.size();
  if (k + 1 < static_cast<int>(passes.size()))
    out.quasi_static_rate = out.cases[first + k + 1].value;
  if (k >= 0)
    out.first_not_quasi_static_rate = out.cases[first + k].value;
}

// ---------------------------------------------------------------------------------------
// membrane θth at both extremes

namespace
{
LimitCase membrane_case(const LimitsSettings &s, double theta)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = s.membrane_cells;
  vp.seed                 = s.seed;
  dem::BiaxialOptions opt;
  opt.confining_pressure       = s.pressure;
  opt.membrane.threshold_angle = theta;
  const dem::SimulationParameters sim;
  dem::BiaxialSample sample = dem::make_biaxial_sample(dem::box_voronoi_tessellation(vp), sim, opt);
  LimitCase          c;
  c.sweep   = "membrane";
  c.variant = "biaxial sample, " + std::to_string(s.membrane_cells) + "x" +
              std::to_string(s.membrane_cells) + " cells";
  c.parameter = "theta_threshold";
  c.value     = theta;
  c.measure   = 0;
  std::ostringstream d;
  d << "theta_th = " << number(theta / M_PI, 3) << " pi: ";
  auto membrane_verdict = [&](const std::string &stage, long step) {
    const dem::MembraneStatus ms = sample.membrane().status();
    if (ms == dem::MembraneStatus::ok)
      return false;
    c.status = ms == dem::MembraneStatus::flipping ? "membrane_flipping" : "membrane_detached";
    c.cause  = dem::to_string(ms);
    c.step   = step;
    // The grain a detachment names ("… lost contact …: grain 3 (…").
    const std::string &m  = sample.membrane().message();
    const std::size_t  at = m.find(": grain ", m.find("lost contact"));
    if (ms == dem::MembraneStatus::detached && at != std::string::npos)
      c.grain = std::atoi(m.c_str() + at + 8);
    d << "membrane " << dem::to_string(ms) << ", seen after step " << step << " of the " << stage
      << ": " << sample.membrane().message();
    if (ms == dem::MembraneStatus::detached && theta > M_PI / 2)
      d << " (at a theta_th this large the membrane bridges the concave parts of the boundary "
           "and unloads their grains, which rebound and escape: dem/membrane.h)";
    if (ms != dem::MembraneStatus::flipping && ms != dem::MembraneStatus::detached)
      d << " (not a documented mode: reported with the detached ones, the sample has lost its "
           "membrane)";
    return true;
  };
  dem::CompressionOptions co;
  co.max_steps                   = s.membrane_compression_steps;
  const dem::CompressionResult r = dem::compress_isotropically(sample, co);
  c.steps                        = r.steps;
  if (!r.step.ok())
    {
      c.status = "blow_up";
      c.cause  = "step_failed";
      c.step   = r.step.step;
      d << "isotropic compression: " << r.step.message;
      c.diagnosis = d.str();
      return c;
    }
  if (membrane_verdict("isotropic compression", r.steps))
    {
      c.diagnosis = d.str();
      return c;
    }
  if (!r.converged)
    {
      c.status = "not_relaxed";
      c.cause  = "compression_not_settled";
      d << "isotropic compression did not settle within its budget: " << r.message;
      c.diagnosis = d.str();
      return c;
    }
  const double h0 = sample.height();
  dem::start_axial_loading(sample, s.membrane_strain_rate * h0);
  const long n = std::lround(s.membrane_axial_strain / (s.membrane_strain_rate * sim.time_step));
  for (long k = 1; k <= n; ++k)
    {
      const dem::StepResult st = sample.assembly.step();
      ++c.steps;
      c.measure = (h0 - sample.height()) / h0;
      if (!st.ok())
        {
          c.status = "blow_up";
          c.cause  = "step_failed";
          c.step   = c.steps;
          d << "axial loading: " << st.message;
          c.diagnosis = d.str();
          return c;
        }
      if (membrane_verdict("axial loading (eps1 = " + number(c.measure, 3) + ")", c.steps))
        {
          c.diagnosis = d.str();
          return c;
        }
    }
  c.status = "ok";
  d << "compressed in " << r.steps << " steps and loaded to eps1 = " << number(c.measure, 3)
    << " with the membrane intact (" << sample.membrane().points().size() << " points, "
    << sample.membrane().n_changes() << " changes of its point set)";
  c.diagnosis = d.str();
  return c;
}
} // namespace

static void run_membrane_sweep(const LimitsSettings &s, LimitsResult &out)
{
  Progress                     progress("limits: membrane", s.theta_threshold.size(), "cases");
  const std::vector<LimitCase> cases = parallel_map<LimitCase>(
      s.theta_threshold.size(),
      s.threads,
      [&](std::size_t k) { return membrane_case(s, s.theta_threshold[k]); },
      &progress);
  progress.finish();
  out.membrane_grains = s.membrane_cells * s.membrane_cells;
  out.cases.insert(out.cases.end(), cases.begin(), cases.end());
}

// ---------------------------------------------------------------------------------------
// relaxation budget and chatter

namespace
{
LimitCase
relaxation_verdict(const std::string &variant, long budget, const dem::RelaxationResult &r)
{
  LimitCase c;
  c.sweep     = "relaxation";
  c.variant   = variant;
  c.parameter = "relaxation_budget";
  c.value     = static_cast<double>(budget);
  c.steps     = r.steps;
  c.measure   = r.kinetic_scale > 0 ? r.kinetic_energy / r.kinetic_scale : nan;
  if (r.converged)
    {
      c.status    = "ok";
      c.diagnosis = variant + ": relaxed in " + std::to_string(r.steps) + " of " +
                    std::to_string(budget) + " steps";
    }
  else if (!r.step.ok())
    {
      c.status    = "blow_up";
      c.cause     = "step_failed";
      c.step      = r.step.step;
      c.diagnosis = variant + ": " + r.message;
    }
  else if (contains(r.message, chatter_phrase))
    {
      c.status             = "chatter";
      c.cause              = "period_two_oscillation";
      c.diagnosis          = variant + ": " + r.message;
      const std::size_t at = r.message.find("grain ", r.message.find("; grain"));
      if (at != std::string::npos)
        c.grain = std::atoi(r.message.c_str() + at + 6);
    }
  else
    {
      c.status    = "not_relaxed";
      c.cause     = "budget";
      c.diagnosis = variant + ": " + r.message;
    }
  return c;
}

/// A short ramp (25 ts) of the axial strain by `increment` under strain control, then the
/// relaxation of MODEL.md §4 with `integrator` at dt = dt_over_ts · ts, the criteria relative
/// to `stress_scale`, within `budget` steps.
LimitCase relaxation_case(const dem::PreparedSample &ps,
                          const LimitsSettings      &s,
                          const std::string         &integrator,
                          double                     dt_over_ts,
                          long                       budget)
{
  dem::Assembly             a  = ps.assembly;
  dem::PeriodicCellControl  c  = ps.control;
  dem::SimulationParameters sp = a.parameters();
  const double              ts = characteristic_time(sp);
  sp.integrator                = integrator;
  sp.time_step                 = dt_over_ts * ts;
  a.set_parameters(sp);
  const double ramp = 25 * ts;
  c.set_strain_target(dem::cell_xx, 0.0, ramp);
  c.set_strain_target(dem::cell_yy, -s.relaxation_increment, ramp);
  c.set_strain_target(dem::cell_xy, 0.0, ramp);
  const dem::StepResult st = c.run(a, std::lround(ramp / sp.time_step));
  dem::RelaxationResult r;
  if (!st.ok())
    {
      r.step    = st;
      r.message = "ramp failed: " + st.message;
    }
  else
    {
      dem::RelaxationCriteria crit;
      crit.stress_scale   = s.relaxation_stress_scale;
      crit.max_steps      = budget;
      crit.check_interval = std::min<long>(50, budget);
      r                   = dem::relax(a, c, crit);
    }
  const std::string name = integrator == "gear"        ? "gear (c0 = 3/16)"
                           : integrator == "gear-3/20" ? "gear (c0 = 3/20)"
                                                       : integrator;
  return relaxation_verdict(name + " at " + number(dt_over_ts) +
                                " ts, relaxation after an axial "
                                "strain increment of " +
                                number(s.relaxation_increment) +
                                " (sigma_ref = " + number(s.relaxation_stress_scale) + " Pa)",
                            budget,
                            r);
}
} // namespace

static void
run_relaxation_sweep(const LimitsSettings &s, const dem::PreparedSample &ps, LimitsResult &out)
{
  // The budget sweep, then the chatter cases (Gear c0 = 3/16 above its default dt) and
  // their control (Verlet at the largest of those dt).
  const std::size_t nb = s.relaxation_budget.size(), nc = s.chatter_dt_over_ts.size();
  const std::size_t n = nb + nc + 1;
  const double      verlet_dt =
      *std::max_element(s.chatter_dt_over_ts.begin(), s.chatter_dt_over_ts.end());
  Progress                     progress("limits: relaxation", n, "cases");
  const std::vector<LimitCase> cases = parallel_map<LimitCase>(
      n,
      s.threads,
      [&](std::size_t k) {
        if (k < nb)
          return relaxation_case(ps, s, "gear", s.budget_dt_over_ts, s.relaxation_budget[k]);
        if (k < nb + nc)
          return relaxation_case(ps, s, "gear", s.chatter_dt_over_ts[k - nb], s.chatter_budget);
        return relaxation_case(ps, s, "verlet", verlet_dt, s.chatter_budget);
      },
      &progress);
  progress.finish();
  out.cases.insert(out.cases.end(), cases.begin(), cases.end());
}

LimitsResult run_limits(const LimitsSettings &s)
{
  s.validate();
  const auto   t0 = std::chrono::steady_clock::now();
  LimitsResult out;
  run_time_step_sweep(s, out);
  const dem::PreparedSample ps =
      prepare_isotropic_sample(s.rate_cells, s.rate_shrink, s.pressure, s.seed);
  run_rate_sweep(s, ps, out);
  run_membrane_sweep(s, out);
  run_relaxation_sweep(s, ps, out);
  for (const LimitCase &c : out.cases)
    if (!is_limit_status(c.status) || !is_limit_parameter(c.parameter) || c.diagnosis.empty())
      throw std::logic_error("limits: case '" + c.variant + "' has status '" + c.status +
                             "', parameter '" + c.parameter + "'");
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// ---------------------------------------------------------------------------------------
// output

std::string limits_summary_json(const LimitsSettings &s, const LimitsResult &r)
{
  std::ostringstream text;
  util::JsonWriter   j(text);
  j.begin_object();
  j.field("program", "rve limits");
  j.field("quick", s.quick);
  j.field("seed", static_cast<unsigned long long>(s.seed));
  j.field("pressure_Pa", s.pressure);
  j.field("ts_s", r.time_step_ts);
  j.field("time_step_grains", r.time_step_grains);
  j.field("rate_grains", r.rate_grains);
  j.field("membrane_grains", r.membrane_grains);
  j.field("run_time_over_ts", s.run_time_over_ts);
  j.field("qs_tolerance", s.qs_tolerance);
  j.field("quasi_static_rate_per_s", r.quasi_static_rate);
  j.field("first_not_quasi_static_rate_per_s", r.first_not_quasi_static_rate);
  j.key("critical_time_step");
  j.begin_array();
  for (const CriticalTimeStepRow &c : r.critical)
    {
      j.begin_object();
      j.field("integrator", c.integrator);
      j.field("damped", c.damped);
      j.field("measured_dt_over_ts", c.measured_lower);
      j.field("measured_upper_dt_over_ts", c.measured_upper);
      j.field("estimate_dt_over_ts", c.estimate);
      j.field("verlet_bound_dt_over_ts", c.verlet_bound);
      j.field("measured_over_estimate", c.measured_over_estimate);
      j.field("blow_up_above", c.blow_up);
      j.end_object();
    }
  j.end_array();
  j.key("cases");
  j.begin_array();
  for (const LimitCase &c : r.cases)
    {
      j.begin_object();
      j.field("parameter", c.parameter);
      j.field("value", c.value);
      j.field("status", c.status);
      j.field("diagnosis", c.diagnosis);
      j.field("sweep", c.sweep);
      j.field("variant", c.variant);
      j.key("step");
      if (c.step >= 0)
        j.value(c.step);
      else
        j.null();
      j.key("grain");
      if (c.grain >= 0)
        j.value(c.grain);
      else
        j.null();
      j.key("cause");
      if (c.cause.empty())
        j.null();
      else
        j.value(c.cause);
      j.field("measure", c.measure);
      j.field("steps", c.steps);
      j.end_object();
    }
  j.end_array();
  j.field("wall_time_s", r.wall_time_s);
  j.end_object();
  return text.str();
}

void write_limits(const std::filesystem::path &dir, const LimitsSettings &s, const LimitsResult &r)
{
  std::filesystem::create_directories(dir);
  {
    CsvWriter csv(dir / "limits.csv",
                  {"sweep",
                   "variant",
                   "parameter",
                   "value",
                   "status",
                   "step",
                   "grain",
                   "cause",
                   "measure",
                   "steps",
                   "diagnosis"},
                  "measure: energy ratio (dt_over_ts), relative change at half the rate "
                  "(loading_rate), axial strain reached (theta_threshold), kinetic energy / its "
                  "scale (relaxation_budget); empty = not measurable");
    for (const LimitCase &c : r.cases)
      {
        csv.add(c.sweep).add(c.variant).add(c.parameter).add(c.value).add(c.status);
        if (c.step >= 0)
          csv.add(static_cast<long long>(c.step));
        else
          csv.add_empty();
        if (c.grain >= 0)
          csv.add(c.grain);
        else
          csv.add_empty();
        csv.add(c.cause).add(c.measure).add(static_cast<long long>(c.steps)).add(c.diagnosis);
        csv.end_row();
      }
  }
  {
    CsvWriter csv(dir / "critical_dt.csv",
                  {"integrator",
                   "damped",
                   "measured_dt_over_ts",
                   "measured_upper_dt_over_ts",
                   "estimate_dt_over_ts",
                   "verlet_bound_dt_over_ts",
                   "measured_over_estimate"});
    for (const CriticalTimeStepRow &c : r.critical)
      {
        csv.add(c.integrator).add(c.damped ? 1 : 0).add(c.measured_lower);
        if (std::isfinite(c.measured_upper))
          csv.add(c.measured_upper);
        else
          csv.add_empty();
        csv.add(c.estimate).add(c.verlet_bound).add(c.measured_over_estimate);
        csv.end_row();
      }
  }
  write_summary(dir, limits_summary_json(s, r));
}

namespace
{
std::string status_counts(const LimitsResult &r, const std::string &sweep)
{
  std::vector<std::pair<std::string, int>> counts;
  for (const LimitCase &c : r.cases)
    if (c.sweep == sweep)
      {
        auto it = std::find_if(
            counts.begin(), counts.end(), [&](const auto &p) { return p.first == c.status; });
        if (it == counts.end())
          counts.push_back({c.status, 1});
        else
          ++it->second;
      }
  std::ostringstream s;
  for (std::size_t k = 0; k < counts.size(); ++k)
    s << (k ? ", " : "") << counts[k].second << " " << counts[k].first;
  return s.str();
}

/// Markdown table cell: '|' and newlines would break the table.
std::string cell(std::string text)
{
  for (char &ch : text)
    if (ch == '|' || ch == '\n')
      ch = '/';
  return text;
}

void case_table(std::ostream       &md,
                const LimitsResult &r,
                const std::string  &sweep,
                double              scale,
                const std::string  &unit)
{
  md << "| variant | " << unit << " | status | diagnosis |\n|---|---|---|---|\n";
  for (const LimitCase &c : r.cases)
    if (c.sweep == sweep)
      md << "| " << cell(c.variant) << " | " << number(c.value / scale) << " | " << c.status
         << " | " << cell(c.diagnosis) << " |\n";
  md << "\n";
}
} // namespace

void write_limits_report(const std::filesystem::path &dir,
                         const LimitsSettings        &s,
                         const LimitsResult          &r)
{
  std::filesystem::create_directories(dir);
  std::ofstream md(dir / "limits.md");
  if (!md)
    throw std::runtime_error("rve limits: cannot write '" + (dir / "limits.md").string() + "'");
  md << "# Numerical limits of the DEM\n\n"
     << "Written by `rve limits" << (s.quick ? " --quick" : "") << "` (lab/limits.h), "
     << (s.quick ? "the quick run (small samples, fewer points)" : "the full run") << ", seed "
     << s.seed << ", p0 = " << number(s.pressure) << " Pa, in " << number(r.wall_time_s, 3)
     << " s. Every case is a row of `limits.csv` and of `cases` in `summary.json` (parameter, "
        "value, status, diagnosis); the plots are `limits_*.png`.\n\n";

  // Findings, from the cases themselves.
  md << "## Findings\n\n";
  {
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    md << "- Critical dt / ts (largest bounded):";
    for (const CriticalTimeStepRow &c : r.critical)
      {
        md << " " << c.integrator << (c.damped ? "" : " undamped") << " "
           << number(c.measured_lower, 3) << ";";
        lo = std::min(lo, c.measured_over_estimate);
        hi = std::max(hi, c.measured_over_estimate);
      }
    md << " the linear estimate is below the measured limit by a factor " << number(lo, 3) << "–"
       << number(hi, 3) << ".\n";
  }
  md << "- Quasi-static (< " << number(100 * s.qs_tolerance) << " % at half the rate) at "
     << number(r.quasi_static_rate) << " /s and slower; not at "
     << number(r.first_not_quasi_static_rate) << " /s.\n";
  md << "- Membrane:";
  for (const LimitCase &c : r.cases)
    if (c.sweep == "membrane")
      md << " θth = " << number(c.value / M_PI, 3) << " π " << c.status
         << (c.status == "ok" ? ""
             : c.measure > 0  ? " (axial loading, eps1 = " + number(c.measure, 3) + ")"
                              : " (isotropic compression)")
         << ";";
  md << "\n- Relaxation:";
  for (const LimitCase &c : r.cases)
    if (c.sweep == "relaxation")
      md << " " << c.variant.substr(0, c.variant.find(',')) << ", budget "
         << static_cast<long>(c.value) << ": " << c.status
         << (c.status == "ok" ? " in " + std::to_string(c.steps) + " steps" : "") << ";";
  md << "\n\n";

  md << "## Time step through its critical value (MODEL.md §4)\n\n"
     << r.time_step_grains << "-grain box packing compressed to p0 between walls, then the walls "
     << "fixed; each run adds random grain velocities of kinetic energy 0.2 x the elastic energy "
     << "and lasts " << number(s.run_time_over_ts) << " ts (ts = " << number(r.time_step_ts)
     << " s). Blow-up: a failed step (overlap beyond 20 % of a grain, non-finite force) or the "
        "total energy above twice its start (dem/time_step_limit.h). Measured critical dt = "
        "the largest bounded dt of a bisection ("
     << s.bisections << " halvings) from the sweep's bracket; estimate = the Gershgorin bound of "
     << "dem/relaxation.h critical_time_step() on the same sample (Verlet: ω dt < 2 with "
        "k = 2 Σ(kn |C|/Lc + kt) per grain; Gear: that times 0.197/0.530). Sweep: "
     << status_counts(r, "time_step") << ".\n\n"
     << "| integrator | damping | measured dt/ts | first unbounded dt/ts | estimate dt/ts | "
        "measured / estimate |\n|---|---|---|---|---|---|\n";
  for (const CriticalTimeStepRow &c : r.critical)
    md << "| " << c.integrator << " | " << (c.damped ? "default" : "none") << " | "
       << number(c.measured_lower) << " | " << number(c.measured_upper) << " | "
       << number(c.estimate) << " | " << number(c.measured_over_estimate, 3) << " |\n";
  md << "\n";
  case_table(md, r, "time_step", 1.0, "dt/ts");

  md << "## Loading rate through the quasi-static limit (MODEL.md §4)\n\n"
     << r.rate_grains << "-grain periodic sample at p0 (grains shrunk by " << number(s.rate_shrink)
     << ", the periodic route of MODEL.md §5), strain-controlled ramp of "
     << "diag(-" << number(s.rate_increment) << " axial, +" << number(0.5 * s.rate_increment)
     << " lateral), ramp times " << number(s.fastest_ramp_ts) << " ts x 2^k; response = the stress "
     << "increment at the end of the ramp; check: halving the rate changes it by less than "
     << number(100 * s.qs_tolerance) << " %. Sweep: " << status_counts(r, "loading_rate") << ".\n\n"
     << "Quasi-static from " << number(r.quasi_static_rate) << " /s down; it stops being "
     << "quasi-static at " << number(r.first_not_quasi_static_rate) << " /s.\n\n";
  case_table(md, r, "loading_rate", 1.0, "rate [1/s]");

  md << "## Membrane threshold θth at both extremes (MODEL.md §3)\n\n"
     << s.membrane_cells << "x" << s.membrane_cells << " biaxial sample (floppy membrane on the "
     << "sides), isotropic compression to p0 (budget " << s.membrane_compression_steps
     << " steps), then axial loading at " << number(s.membrane_strain_rate)
     << " /s to eps1 = " << number(s.membrane_axial_strain)
     << "; the first failure status of dem/membrane.h is the "
     << "verdict. Sweep: " << status_counts(r, "membrane") << ".\n\n";
  case_table(md, r, "membrane", M_PI, "θth / π");

  md << "## Relaxation at its limits (MODEL.md §4)\n\n"
     << "The " << r.rate_grains << "-grain periodic sample ramped by an axial strain of "
     << number(s.relaxation_increment) << " over 25 ts, then relaxed with the criteria of "
     << "MODEL.md §4 relative to sigma_ref = " << number(s.relaxation_stress_scale)
     << " Pa (|dsigma| of the envelopes): budgets of steps with Gear c0 = 3/16 at "
     << number(s.budget_dt_over_ts) << " ts, then Gear c0 = 3/16 at slightly larger dt and "
     << "Verlet at the largest of them, with " << s.chatter_budget
     << " steps (the period-two chatter, diagnosed by period_two_oscillation() of "
        "dem/periodic_cell.h). Sweep: "
     << status_counts(r, "relaxation") << ".\n\n";
  case_table(md, r, "relaxation", 1.0, "budget [steps]");
  if (!md)
    throw std::runtime_error("rve limits: cannot write '" + (dir / "limits.md").string() + "'");
}
} // namespace rve
