#include "stress_path.h"

#include "homogenization.h"
#include "rve_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace dem
{
Mat2 stress_of_pq(double p, double q)
{
  Mat2 s;
  s << -(p - q), 0.0, 0.0, -(p + q);
  return s;
}

Vec2 pq_of_stress(const Mat2 &sigma)
{
  return Vec2(-0.5 * (sigma(1, 1) + sigma(0, 0)), -0.5 * (sigma(1, 1) - sigma(0, 0)));
}

Vec2 strain_of_tensor(const Mat2 &eps)
{
  return Vec2(-(eps(1, 1) + eps(0, 0)), -(eps(1, 1) - eps(0, 0)));
}

Mat2 stress_increment_of_pq(const Vec2 &dpq)
{
  return stress_of_pq(dpq[0], dpq[1]);
}

PeriodicRveState rve_state_of(const PreparedSample &sample)
{
  return PeriodicRveState{sample.assembly, sample.control, Voigt3::Zero(), Voigt3::Zero()};
}

PeriodicRveState frictionless_clone(const PeriodicRveState &base)
{
  PeriodicRveState     s  = base;
  SimulationParameters sp = s.assembly.parameters();
  sp.contact.friction     = std::numeric_limits<double>::infinity();
  s.assembly.set_parameters(sp);
  return s;
}

namespace
{
double component(const Mat2 &m, int c)
{
  return c == 0 ? m(0, 0) : c == 1 ? m(1, 1) : 0.5 * (m(0, 1) + m(1, 0));
}
} // namespace

StressRampResult ramp_stress(PeriodicRveState         &s,
                             const Mat2               &target,
                             double                    ramp_time,
                             const RelaxationCriteria &criteria,
                             long                      update_interval)
{
  StressRampResult out;
  const double     dt    = s.assembly.parameters().time_step;
  const Mat2       sigma = cell_stress(s.assembly);
  double           from[3], to[3];
  for (int c = 0; c < 3; ++c)
    {
      const auto cc = static_cast<CellComponent>(c);
      from[c]       = s.control.mode(cc) == CellControlMode::stress ? s.control.stress_target(cc)
                                                                    : component(sigma, c);
      to[c]         = component(target, c);
    }
  const long n_steps = std::max(0L, std::lround(ramp_time / dt));
  for (long k = 0; k < n_steps; k += update_interval)
    {
      const long   n = std::min(update_interval, n_steps - k);
      const double f = static_cast<double>(k + n) / static_cast<double>(n_steps);
      for (int c = 0; c < 3; ++c)
        s.control.set_stress_target(static_cast<CellComponent>(c), from[c] + f * (to[c] - from[c]));
      const StepResult r = s.control.run(s.assembly, n);
      out.steps += n;
      if (!r.ok())
        {
          out.message = "stress ramp failed: " + r.message;
          return out;
        }
    }
  for (int c = 0; c < 3; ++c)
    s.control.set_stress_target(static_cast<CellComponent>(c), to[c]);
  out.relaxation = relax(s.assembly, s.control, criteria);
  out.steps += out.relaxation.steps;
  out.ok = out.relaxation.converged;
  if (!out.ok)
    out.message = out.relaxation.message;
  return out;
}

double ProbePoint::direction() const
{
  constexpr double two_pi = 2.0 * M_PI;
  double           a      = std::fmod(std::atan2(dsigma.y(), dsigma.x()), two_pi);
  if (a < 0.0)
    a += two_pi;
  return a >= two_pi ? 0.0 : a;
}

void ProbeParameters::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("dsigma", dsigma, 0, inf, true, true);
  check_range("ramp_time", ramp_time, 0, inf, false, true);
  relaxation.validate();
}

ProbeResult probe_direction(const PeriodicRveState &base, double theta, const ProbeParameters &p)
{
  ProbeResult        out;
  PeriodicRveState   s    = base;
  RelaxationCriteria crit = p.relaxation;
  crit.stress_scale       = p.dsigma;
  Mat2 target0;
  for (int c = 0; c < 3; ++c)
    {
      const auto   cc = static_cast<CellComponent>(c);
      const double t  = s.control.stress_target(cc);
      if (c == 0)
        target0(0, 0) = t;
      else if (c == 1)
        target0(1, 1) = t;
      else
        target0(0, 1) = target0(1, 0) = t;
    }
  const bool null_probe = std::isnan(theta);
  const Vec2 dpq =
      null_probe ? Vec2(0.0, 0.0) : Vec2(p.dsigma * std::cos(theta), p.dsigma * std::sin(theta));
  out.point.theta = null_probe ? 0.0 : theta;

  const Vec2       pq0  = pq_of_stress(symmetric_part(cell_stress(s.assembly)));
  const Mat2       e0   = s.control.strain();
  StressRampResult load = ramp_stress(s, target0 + stress_increment_of_pq(dpq), p.ramp_time, crit);
  out.steps += load.steps;
  if (!load.ok)
    {
      out.message = "load: " + load.message;
      return out;
    }
  out.stress_error_load   = load.relaxation.stress_error;
  const Vec2       pq1    = pq_of_stress(symmetric_part(cell_stress(s.assembly)));
  const Mat2       e1     = s.control.strain();
  StressRampResult unload = ramp_stress(s, target0, p.ramp_time, crit);
  out.steps += unload.steps;
  if (!unload.ok)
    {
      out.message = "unload: " + unload.message;
      return out;
    }
  out.stress_error_unload = unload.relaxation.stress_error;
  const Mat2 e2           = s.control.strain();
  out.point.dsigma        = pq1 - pq0;
  out.point.deps          = strain_of_tensor(e1 - e0);
  out.point.deps_plastic  = strain_of_tensor(e2 - e0);
  out.ok                  = true;
  return out;
}

void AxialPathParameters::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("pressure", pressure, 0, inf, true, true);
  check_range("strain_rate", strain_rate, 0, 10, true, false);
  check_range("record_interval", static_cast<double>(record_interval), 1, 1e9);
  check_range("max_time", max_time, 0, inf, true, true);
}

namespace
{
AxialPathRecord record_of(const PeriodicRveState &c, const Mat2 &strain0, long steps)
{
  AxialPathRecord r;
  r.steps            = steps;
  r.strain           = c.control.strain() - strain0;
  r.stress           = symmetric_part(cell_stress(c.assembly));
  r.void_ratio       = cell_void_ratio(c.assembly).void_ratio;
  r.coordination     = coordination_number(c.assembly);
  r.sliding_fraction = sliding_fraction(c.assembly);
  return r;
}
} // namespace

AxialPath axial_path(PeriodicRveState                                   &c,
                     const AxialPathParameters                          &p,
                     const std::function<bool(const AxialPathRecord &)> &done)
{
  p.validate();
  AxialPath path;
  c.control.set_stress_target(cell_xx, -p.pressure);
  c.control.set_stress_target(cell_xy, 0.0);
  const double dt        = c.assembly.parameters().time_step;
  const long   chunk     = p.record_interval;
  const long   max_steps = static_cast<long>(p.max_time / dt);
  const Mat2   strain0   = c.control.strain();
  path.records.push_back(record_of(c, strain0, 0));
  while (!done(path.records.back()))
    {
      const double target = c.control.strain()(1, 1) - p.strain_rate * chunk * dt;
      c.control.set_strain_target(cell_yy, target, chunk * dt);
      const StepResult r = c.control.run(c.assembly, chunk);
      path.steps += chunk;
      if (!r.ok() || path.steps > max_steps)
        {
          path.ok = false;
          std::ostringstream m;
          m << "the path did not end within " << p.max_time << " s";
          path.message = r.ok() ? m.str() : r.message;
          return path;
        }
      path.records.push_back(record_of(c, strain0, path.steps));
    }
  return path;
}
} // namespace dem
