#include "time_step_limit.h"

#include "homogenization.h"
#include "packing.h"
#include "voronoi_packing.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

namespace dem
{
StepResult ramp_wall_stresses(Assembly &a, double pressure, long ramp_steps, long hold_steps)
{
  check_range("ramp_steps", static_cast<double>(ramp_steps), 1, 1e12);
  check_range("hold_steps", static_cast<double>(hold_steps), 0, 1e12);
  StepResult r;
  for (long s = 0; s < ramp_steps + hold_steps; ++s)
    {
      const double f = std::min(1.0, double(s + 1) / ramp_steps);
      for (int w = 0; w < a.n_walls(); ++w)
        a.wall(w).target_stress = f * pressure;
      r = a.step();
      if (!r.ok())
        return r;
    }
  return r;
}

void fix_walls(Assembly &a)
{
  for (int w = 0; w < a.n_walls(); ++w)
    {
      a.wall(w).control           = WallControl::velocity;
      a.wall(w).velocity          = 0;
      a.wall_motion().inv_mass[w] = 0;
      for (int k = 1; k < max_derivatives; ++k)
        a.wall_motion().d[k][w] = 0;
    }
}

Assembly time_step_sample(int                         cells,
                          const SimulationParameters &parameters,
                          double                      pressure,
                          std::uint64_t               seed)
{
  check_range("cells", cells, 2, 1000);
  check_range("pressure", pressure, 0, 1e12, true);
  VoronoiParameters vp;
  vp.cells_x = vp.cells_y = cells;
  vp.seed                 = seed;
  BoxOptions bo;
  bo.axial_stress = bo.lateral_stress = 0;
  Assembly         a = make_box_packing(box_voronoi_tessellation(vp), parameters, bo);
  const StepResult r = ramp_wall_stresses(a, pressure, 2000, 4000);
  if (!r.ok())
    throw std::runtime_error("time_step_sample: compression failed: " + r.message);
  fix_walls(a);
  return a;
}

void TimeStepRunSettings::validate() const
{
  if (integrator != "gear" && integrator != "gear-3/20" && integrator != "verlet")
    throw ParameterError("integrator: '" + integrator + "' is not one of gear, gear-3/20, verlet");
  check_range("duration", duration, 0, 1e3, true);
  check_range("kinetic_fraction", kinetic_fraction, 0, 1e3);
  check_range("energy_growth_limit", energy_growth_limit, 1, 1e12, true);
  check_range("check_interval", static_cast<double>(check_interval), 1, 1e9);
}

namespace
{
/// Grain of the largest kinetic energy ½ m |v|² + ½ I ω² (−1 without grains).
int most_energetic_grain(const Assembly &a)
{
  int    top = -1;
  double max = -1;
  for (int i = 0; i < a.n_grains(); ++i)
    {
      const double e = a.grain(i).mass * a.velocity(i).squaredNorm() +
                       a.grain(i).inertia * a.angular_velocity(i) * a.angular_velocity(i);
      if (std::isfinite(e) && e > max)
        {
          max = e;
          top = i;
        }
    }
  return top;
}

/// The first grain a step failure names ("grain 3 penetrates …", "overlap of grains 2 and
/// 5 …"), −1 if none.
int named_grain(const std::string &message)
{
  const std::size_t at = message.find("grain");
  if (at == std::string::npos)
    return -1;
  std::size_t k = at + 5;
  if (k < message.size() && message[k] == 's')
    ++k;
  while (k < message.size() && message[k] == ' ')
    ++k;
  if (k >= message.size() || !std::isdigit(static_cast<unsigned char>(message[k])))
    return -1;
  return std::atoi(message.c_str() + k);
}

const char *status_name(StepStatus s)
{
  switch (s)
    {
    case StepStatus::ok:
      return "ok";
    case StepStatus::non_finite:
      return "non_finite";
    case StepStatus::excessive_overlap:
      return "excessive_overlap";
    }
  return "?";
}
} // namespace

TimeStepRun
run_at_time_step(const Assembly &base, const TimeStepRunSettings &settings, double time_step)
{
  settings.validate();
  check_range("time_step", time_step, 0, 1, true);
  Assembly             a  = base;
  SimulationParameters sp = a.parameters();
  sp.integrator           = settings.integrator;
  sp.time_step            = time_step;
  if (!settings.damped)
    {
      sp.contact.normal_damping     = 0;
      sp.contact.tangential_damping = 0;
      sp.wall_damping               = 0;
    }
  a.set_parameters(sp);
  const double e_el = elastic_energy(a);
  // Random velocities with kinetic energy kinetic_fraction · e_el (fixed seed).
  std::mt19937_64                  rng(settings.velocity_seed);
  std::normal_distribution<double> g(0, 1);
  MotionState                     &m = a.grain_motion();
  for (std::size_t k = 0; k < m.size(); ++k)
    m.d[1][k] = g(rng);
  const double ke = a.kinetic_energy();
  const double f  = ke > 0 ? std::sqrt(settings.kinetic_fraction * e_el / ke) : 0.0;
  for (std::size_t k = 0; k < m.size(); ++k)
    m.d[1][k] *= f;
  const double e0    = e_el + a.kinetic_energy();
  const long   steps = std::max(1L, std::lround(settings.duration / time_step));
  TimeStepRun  run;
  run.time_step = time_step;
  auto energy   = [&]() { return a.kinetic_energy() + elastic_energy(a); };
  auto blow_up  = [&](long s, const std::string &cause) {
    run.bounded = false;
    run.step    = s;
    run.grain   = named_grain(cause);
    if (run.grain < 0)
      run.grain = most_energetic_grain(a);
    run.cause = cause;
  };
  for (long s = 1; s <= steps; ++s)
    {
      const StepResult r = a.step();
      run.steps          = s;
      if (!r.ok())
        {
          blow_up(s, std::string(status_name(r.status)) + ": " + r.message);
          return run;
        }
      if ((s - 1) % settings.check_interval == 0 || s == steps)
        {
          const double e = energy();
          if (e0 > 0 && std::isfinite(e))
            run.energy_ratio = std::max(run.energy_ratio, e / e0);
          if (!std::isfinite(e) || e > settings.energy_growth_limit * e0)
            {
              std::ostringstream msg;
              msg << "energy_growth: kinetic + elastic energy " << e << " J/m, more than "
                  << settings.energy_growth_limit << " times its initial " << e0 << " J/m, at step "
                  << s;
              blow_up(s, msg.str());
              return run;
            }
        }
    }
  return run;
}

CriticalTimeStep bisect_critical_time_step(const Assembly            &base,
                                           const TimeStepRunSettings &settings,
                                           double                     lower,
                                           double                     upper,
                                           int                        iterations)
{
  check_range("lower", lower, 0, 1, true);
  check_range("upper", upper, lower, 1, true);
  check_range("iterations", iterations, 0, 100);
  CriticalTimeStep c;
  c.runs                  = 1;
  const TimeStepRun at_lo = run_at_time_step(base, settings, lower);
  if (!at_lo.bounded)
    {
      c.lower           = 0;
      c.upper           = lower;
      c.first_unbounded = at_lo;
      return c;
    }
  ++c.runs;
  const TimeStepRun at_hi = run_at_time_step(base, settings, upper);
  if (at_hi.bounded)
    {
      c.lower = upper;
      c.upper = std::numeric_limits<double>::infinity();
      return c;
    }
  c.lower           = lower;
  c.upper           = upper;
  c.first_unbounded = at_hi;
  for (int k = 0; k < iterations; ++k)
    {
      const double      mid = std::sqrt(c.lower * c.upper);
      const TimeStepRun r   = run_at_time_step(base, settings, mid);
      ++c.runs;
      if (r.bounded)
        c.lower = mid;
      else
        {
          c.upper           = mid;
          c.first_unbounded = r;
        }
    }
  return c;
}
} // namespace dem
