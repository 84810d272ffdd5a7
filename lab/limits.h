#pragma once
/// `rve limits`: the numerical limits of the DEM, each driven through its edge (issue 16,
/// "Numerical limits of the DEM"). Four sweeps, every point a case with a parameter, its
/// value, a status and a diagnosis in words:
/// - `dt_over_ts`: the time step swept through the critical value for Gear (c0 = 3/16 and
///   3/20, MODEL.md §4) and velocity Verlet, with the damping of MODEL.md §2–3 and without;
///   runs of dem/time_step_limit.h on a box packing between fixed walls, a blow-up reported
///   with its step, grain and cause. The measured critical dt (bisection) is compared with
///   the linear Gershgorin estimate of dem/relaxation.h (critical_time_step()).
/// - `loading_rate`: the strain rate of a periodic RVE's ramp (strain control, the
///   increment diag(−Δε axial, +Δε/2 lateral)) swept by factors of two; the response is
///   the stress increment at the end of the ramp, and the quasi-static check of MODEL.md §4
///   (halving the rate changes it by less than 5 %) is its verdict.
/// - `theta_threshold`: the membrane's θth (MODEL.md §3) from near 0 to π on the biaxial
///   sample (isotropic compression, then axial loading); its failure statuses
///   (dem/membrane.h: detached, flipping) are the verdict.
/// - `relaxation_budget`: the relaxation of MODEL.md §4 given a budget of steps after a
///   strain increment (not relaxed within it), and the period-two chatter of Gear
///   c0 = 3/16 (dem/periodic_cell.h period_two_oscillation()).
///
/// Statuses: ok, blow_up, not_quasi_static, membrane_detached, membrane_flipping, chatter,
/// not_relaxed. Unmeasurable numbers are NaN here and null in summary.json.

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace rve
{
/// What `rve limits` runs; limits_settings() gives the full and the quick run.
struct LimitsSettings
{
  bool          quick    = false;
  std::uint64_t seed     = 1;     ///< Voronoi seed of every sample
  double        pressure = 160e3; ///< p0 of every sample [Pa] (MODEL.md §4)

  // dt sweep
  int                 time_step_cells = 10;   ///< n×n box packing (bench/README.md sample)
  std::vector<double> dt_over_ts;             ///< swept dt / ts, ts = √(ρℓ²/kn)
  double              run_time_over_ts = 400; ///< duration of one run / ts
  int                 bisections       = 8;   ///< halvings of the critical-dt bracket

  // loading-rate sweep
  /// n×n periodic sample of the rate and relaxation sweeps (periodic route of MODEL.md §5,
  /// grains shrunk by `rate_shrink`: the coupling's template sample)
  int    rate_cells      = 10;
  double rate_shrink     = 0.6;
  double rate_increment  = 1e-3; ///< Δε of the ramp [-]
  double fastest_ramp_ts = 1;    ///< ramp time of the fastest rate / ts
  int    rate_halvings   = 10;   ///< rates: fastest, fastest/2, … (halvings + 1 runs)
  double qs_tolerance    = 0.05; ///< the thesis's 5 % (MODEL.md §4)

  // membrane sweep
  int                 membrane_cells = 10;                ///< n×n biaxial sample
  std::vector<double> theta_threshold;                    ///< swept θth [rad], in (0, π]
  long                membrane_compression_steps = 60000; ///< budget of the compression
  double              membrane_axial_strain      = 0.01;  ///< axial loading after it [-]
  double              membrane_strain_rate       = 0.5;   ///< [1/s] (lab/README.md)

  // relaxation sweep
  std::vector<long> relaxation_budget;           ///< budgets of the relaxation [steps]
  double            relaxation_increment = 1e-4; ///< axial strain increment before it [-]
  /// Stress scale of the relaxation criteria [Pa]: |dσ| = 10⁻⁴ p0 of the envelopes
  /// (MODEL.md §4), the tightest the toolkit uses.
  double relaxation_stress_scale = 16;
  double budget_dt_over_ts       = 0.1;   ///< dt of the budget sweep (Gear c0 = 3/16) / ts
  long   chatter_budget          = 20000; ///< budget of the chatter cases [steps]
  /// dt / ts of the chatter cases: Gear c0 = 3/16 at each, and Verlet at the largest as
  /// the control.
  std::vector<double> chatter_dt_over_ts;

  int threads = 1; ///< cases run in parallel (results do not depend on it)

  /// Throws dem::ParameterError naming the first entry outside its range.
  void validate() const;
};

/// The full run (`quick` = false) or the reduced one (small samples, fewer points).
LimitsSettings limits_settings(bool quick);

/// One case of a sweep.
struct LimitCase
{
  std::string sweep;      ///< "time_step", "loading_rate", "membrane", "relaxation"
  std::string variant;    ///< e.g. "gear damped", "verlet undamped", "chatter"
  std::string parameter;  ///< dt_over_ts, loading_rate, theta_threshold, relaxation_budget
  double      value = 0;  ///< [-], [1/s], [rad], [steps]
  std::string status;     ///< ok, blow_up, not_quasi_static, membrane_*, chatter, not_relaxed
  std::string diagnosis;  ///< what happened, in words (never empty)
  long        step  = -1; ///< step of the failure (−1: none)
  int         grain = -1; ///< grain named by the failure (−1: none)
  std::string cause;      ///< blow-up cause or failure class ("" when ok)
  /// The sweep's measure: energy ratio (dt), relative change at half the rate (rate),
  /// axial strain reached (membrane), kinetic energy / tolerance (relaxation); NaN when
  /// not measurable.
  double measure = std::numeric_limits<double>::quiet_NaN();
  long   steps   = 0; ///< DEM steps of the case
};

/// The critical dt of one integrator and damping, measured and estimated.
struct CriticalTimeStepRow
{
  std::string integrator;
  bool        damped                 = true;
  double      measured_lower         = 0; ///< largest bounded dt / ts found
  double      measured_upper         = 0; ///< smallest unbounded dt / ts found (∞ → null)
  double      estimate               = 0; ///< critical_time_step(sample, integrator) / ts
  double      verlet_bound           = 0; ///< the linear bound ω dt < 2 of the same sample / ts
  double      measured_over_estimate = 0;
  std::string blow_up; ///< the run at measured_upper: step, grain, cause
};

struct LimitsResult
{
  std::vector<LimitCase>           cases;
  std::vector<CriticalTimeStepRow> critical;
  double                           time_step_ts     = 0; ///< ts [s]
  int                              time_step_grains = 0;
  int                              rate_grains      = 0;
  int                              membrane_grains  = 0;
  double quasi_static_rate = std::numeric_limits<double>::quiet_NaN(); ///< fastest rate at
  ///< which it and every slower rate pass the 5 % check [1/s]
  double first_not_quasi_static_rate = std::numeric_limits<double>::quiet_NaN(); ///< the next
  ///< faster rate, where the experiment stops being quasi-static [1/s]
  double wall_time_s = 0;
};

/// Runs every sweep.
LimitsResult run_limits(const LimitsSettings &settings);

/// The names the summary uses (exactly the issue's).
bool is_limit_status(const std::string &status);
bool is_limit_parameter(const std::string &parameter);

/// summary.json: settings, the `cases` list (parameter, value, status, diagnosis, …), the
/// critical dt table and the quasi-static rate; NaN written as null.
std::string limits_summary_json(const LimitsSettings &settings, const LimitsResult &result);

/// Writes DIR/limits.csv, DIR/critical_dt.csv and DIR/summary.json.
void write_limits(const std::filesystem::path &dir,
                  const LimitsSettings        &settings,
                  const LimitsResult          &result);

/// DIR/limits.md: the report of the run in words and tables (the DEM part of the stability
/// report, scripts/stability_report.py).
void write_limits_report(const std::filesystem::path &dir,
                         const LimitsSettings        &settings,
                         const LimitsResult          &result);
} // namespace rve
