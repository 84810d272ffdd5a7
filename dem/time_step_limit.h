#pragma once
/// The critical time step measured by driving an assembly through it (MODEL.md §4): runs
/// from one state with random grain velocities added, each at a time step dt, judged bounded
/// or not, and a geometric bisection on dt between a bounded and an unbounded run. Shared by
/// `dem_bench` (critical_time_step) and `rve limits` (the dt sweep), so both measure the
/// same thing.
///
/// A run is *bounded* when no step fails (StepResult: excessive overlap or non-finite
/// forces, checked before the correction, so the state stays finite) and the total energy,
/// kinetic + elastic (homogenization.h elastic_energy), never exceeds energy_growth_limit
/// times its initial value (checked after steps 1, 1 + check_interval, … and at the end). An
/// unbounded run is a blow-up: it records the step, the grain (named by the failed step, else the
/// one with the largest kinetic energy at the last finite state) and the cause. Nothing of an
/// unbounded run is NaN.

#include "assembly.h"

#include <cstdint>
#include <string>

namespace dem
{
/// Ramps the target stress of every wall of `a` linearly to `pressure` [Pa, compressive]
/// over `ramp_steps` steps, then holds it for `hold_steps`; stops at the first failed step.
StepResult ramp_wall_stresses(Assembly &a, double pressure, long ramp_steps, long hold_steps);

/// Fixes every wall where it is (velocity control at rest, infinite servo mass).
void fix_walls(Assembly &a);

/// The sample of the critical time step (bench/README.md, critical_time_step): the n×n
/// box perfect packing of `box_voronoi_tessellation` (a = ℓ, Voronoi seed `seed`), its
/// walls ramped to `pressure` over 2000 steps and held 4000 steps, then fixed. Throws
/// std::runtime_error when the compression fails.
Assembly time_step_sample(int                         cells,
                          const SimulationParameters &parameters,
                          double                      pressure,
                          std::uint64_t               seed = 1);

/// How one run at a given time step is set up and judged.
struct TimeStepRunSettings
{
  std::string integrator = "gear"; ///< "gear", "gear-3/20" or "verlet"
  bool        damped     = true;   ///< false: γn = γt = γb = 0 (friction kept)
  double      duration   = 0.01;   ///< simulated time of a run [s]
  /// Kinetic energy given to the grains at the start as a fraction of the elastic energy
  /// (random velocities, normal distribution per DOF, fixed seed), ≥ 0.
  double        kinetic_fraction = 0.2;
  std::uint64_t velocity_seed    = 7;
  /// Unbounded when the total energy exceeds this multiple of its initial value, > 1.
  double energy_growth_limit = 2.0;
  long   check_interval      = 10; ///< steps between energy checks, ≥ 1

  /// Throws ParameterError naming the first entry outside its range.
  void validate() const;
};

/// Outcome of one run.
struct TimeStepRun
{
  double time_step = 0;    ///< [s]
  bool   bounded   = true; ///< see the file comment
  long   steps     = 0;    ///< steps run (the failing one included)
  long   step      = -1;   ///< step of the blow-up counted from the run's start (−1)
  /// Grain of the blow-up: the first one the failed step names, else the one of largest
  /// kinetic energy at the last finite state (−1 when bounded).
  int         grain = -1;
  std::string cause; ///< "excessive_overlap: …", "non_finite: …", "energy_growth: …"
  double      energy_ratio = 1; ///< largest total energy seen / initial (finite)
};

/// One run of `settings` from `base` at time step dt [s] (base is copied).
TimeStepRun
run_at_time_step(const Assembly &base, const TimeStepRunSettings &settings, double time_step);

/// Bracket of the critical time step found by bisection.
struct CriticalTimeStep
{
  double      lower = 0; ///< largest bounded dt found [s] (0: even the lower end blew up)
  double      upper = 0; ///< smallest unbounded dt found [s] (+∞: the upper end was bounded)
  TimeStepRun first_unbounded; ///< the run at `upper` (default when none)
  int         runs = 0;        ///< runs made
};

/// Geometric bisection of dt in [lower, upper] [s] with `iterations` halvings of the
/// bracket (after checking that lower is bounded and upper is not).
CriticalTimeStep bisect_critical_time_step(const Assembly            &base,
                                           const TimeStepRunSettings &settings,
                                           double                     lower,
                                           double                     upper,
                                           int                        iterations);
} // namespace dem
