#pragma once
/// The critical-state test of TARGETS.md B4 (thesis §4.4): a dense and a loose periodic
/// sample, both isotropic at p0, sheared by axial compression at constant lateral pressure
/// to a large strain; at the critical state both should have the same void ratio and the
/// same deviator σ1 − σ2.
///
/// **Choice:** the test runs on the periodic deformable cell with mixed control (the axial
/// strain ramped at a constant rate, σ2 = p0 and σ_xy = 0 servo-held: dem::axial_path() of
/// stress_probe.h), not in the thesis's walls and membrane. Signs of MODEL.md §0,
/// compression positive: ε1 = −E_yy, εv = −(E_xx + E_yy), σ1 = −σ_yy, σ2 = −σ_xx; the
/// deviator q here is σ1 − σ2 (twice MODEL.md §0's q), as in `rve biaxial`.

#include "dem/stress_path.h"
#include "lab/experiment.h"
#include "lab/isotropic_sample.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rve
{
/// Mean of y over x in [lo, hi]: the trapezoidal integral of the piecewise-linear curve
/// (x_k, y_k), interpolated at lo and hi, divided by hi − lo (exact for a linear y). x must
/// be strictly increasing. NaN when the curve does not cover [lo, hi], when lo ≥ hi, or
/// when y is not finite inside the window. Throws std::invalid_argument for lengths that
/// differ or an x that does not increase.
double
residual_mean(const std::vector<double> &x, const std::vector<double> &y, double lo, double hi);

/// Standard error of residual_mean(x, y, lo, hi) by batch means: the window is cut into
/// `batches` equal sub-windows, and the error is the standard deviation of their means over
/// √batches (the records are correlated along the strain, so the spread of single records
/// would understate it). NaN when a batch mean is NaN; throws std::invalid_argument for
/// batches < 2 and as residual_mean.
double residual_mean_error(const std::vector<double> &x,
                           const std::vector<double> &y,
                           double                     lo,
                           double                     hi,
                           int                        batches = 5);

/// What a critical-state run does.
struct CriticalStateSettings
{
  int    cells      = 10;    ///< grains along each side of the periodic sample
  double p0         = 160e3; ///< confining pressure, isotropic and then lateral [Pa]
  double max_strain = 0.3;   ///< final axial strain ε1 (compression positive)
  /// Axial strain rate [1/s]. **Choice:** 0.1 /s (inertial number ≈ 8·10⁻⁵), the largest
  /// that keeps the default run near 10 CPU-minutes; the halving check is limited by the
  /// noise of a 100-grain cell (lab/README.md gives the measured change).
  double strain_rate     = 0.1;
  long   record_interval = 1000; ///< DEM steps between records of the curves
  /// Linear grain shrink of the loose sample's periodic route (MODEL.md §5).
  double loose_shrink = 0.6;
  /// μ_prep of the loose sample's compression, restored to μ afterwards. **Choice** beyond
  /// MODEL.md §5's μ_prep ≤ μ (lower gives denser): a higher friction during the
  /// compression holds the grains in a looser network (lab/README.md gives the measured e0).
  double loose_friction = 0.25;
  /// **Choice:** the residual values are means over the last third of the strain,
  /// ε1 in [window_start · max_strain, max_strain] ([0.2, 0.3] by default).
  double window_start = 2.0 / 3.0;

  double window_lo() const { return window_start * max_strain; }
  double window_hi() const { return max_strain; }
  /// Throws dem::ParameterError naming the entry.
  void validate() const;
};

/// One record of a curve (compression positive, from the start of the shear).
struct CriticalStateRecord
{
  double eps1   = 0;             ///< axial strain
  double eps_v  = 0;             ///< volumetric strain (small-strain measure, > 0 compaction)
  double sigma1 = 0, sigma2 = 0; ///< axial and lateral stress [Pa]
  double q                = 0;   ///< σ1 − σ2 [Pa]
  double void_ratio       = 0;   ///< e of the cell
  double coordination     = 0;
  double sliding_fraction = 0;
};

/// One shear run of one sample.
struct CriticalStateRun
{
  double                           initial_void_ratio = 0; ///< after the preparation at p0
  std::vector<CriticalStateRecord> curve;
  double      residual_void_ratio = 0; ///< mean e over the residual window (NaN if not reached)
  double      residual_q          = 0; ///< mean σ1 − σ2 over the window [Pa]
  double      residual_void_ratio_error = 0; ///< batch-means standard error of residual_void_ratio
  double      residual_q_error          = 0; ///< batch-means standard error of residual_q [Pa]
  double      peak_q                    = 0; ///< largest σ1 − σ2 of the curve [Pa]
  double      lateral_stress_error      = 0; ///< largest |σ2 − p0| of the records [Pa]
  double      mean_lateral_stress_error = 0; ///< mean |σ2 − p0| over the records [Pa]
  long        steps                     = 0; ///< DEM steps of the shear
  bool        ok                        = false;
  std::string message;
};

/// Shears a copy of `sample` (isotropic at settings.p0, void ratio `initial_void_ratio`)
/// at `strain_rate` [1/s] to settings.max_strain, records the curve every
/// settings.record_interval steps and evaluates it. A failed path is a run with ok = false
/// and its message (its curve so far is kept).
CriticalStateRun shear_to_critical_state(const dem::PeriodicRveState &sample,
                                         double                       initial_void_ratio,
                                         const CriticalStateSettings &settings,
                                         double                       strain_rate);

/// |a − b| / ((a + b)/2): the relative difference of the dense and loose values.
double relative_difference(double a, double b);

/// One shear task of the experiment: a sample of one seed, dense or loose, at one rate.
struct CriticalStateTask
{
  std::uint64_t seed  = 0;
  bool          dense = true;
  double        rate  = 0; ///< [1/s]
};

/// The experiment of `rve critical-state`: per seed a dense and a loose run, and the first
/// seed's runs at half the rate (the quasi-static check).
struct CriticalStateExperiment
{
  CriticalStateSettings          settings;
  std::vector<std::uint64_t>     seeds;
  std::vector<CriticalStateTask> tasks; ///< 0, 1: half rate (dense, loose); then per seed
  std::vector<CriticalStateRun>  runs;  ///< by task
  std::vector<double>            void_ratio_difference, q_difference; ///< per seed
  MeanSe                         void_ratio_difference_mean, q_difference_mean;
  /// The largest relative change of the residual e and q of the first seed (rate vs half
  /// rate), the name of that quantity and its statistical error √(se_r² + se_r/2²)/|x(r/2)|.
  double      quasi_static_change = 0, quasi_static_noise = 0;
  std::string quasi_static_quantity;
  double      cpu_s = 0, wall_s = 0;

  const CriticalStateRun &run(std::size_t sample, bool dense) const
  {
    return runs[2 + 2 * sample + (dense ? 0 : 1)];
  }
  int failed_runs() const;
};

/// Prepares and shears every sample (parallel over `threads`, progress on stderr).
/// **Choice:** a loose preparation that does not relax (e.g. the period-two chatter of a
/// grain at a sliding contact) is retried once with the grains turned by another seed,
/// seed + 1000, on the same tessellation (said in the run's message); a second failure is a
/// failed run.
CriticalStateExperiment run_critical_state_experiment(const CriticalStateSettings      &settings,
                                                      const std::vector<std::uint64_t> &seeds,
                                                      int                               threads);

/// "dense" or "loose".
const char *sample_kind(bool dense);

/// Writes DIR/curves.csv (the runs at the rate by seed, then the half-rate runs).
void write_critical_state_curves(const CriticalStateExperiment &e,
                                 const std::filesystem::path   &dir);

/// The summary.json document (B4 verdicts over the seeds).
std::string critical_state_summary_json(const CriticalStateExperiment &e);
} // namespace rve
