#pragma once
/// The RVE size by statistical error (issue 15, option 4; coupling/README.md, "RVE size by
/// statistical error"): a measured table of the scatter of the DEM RVE's stress response
/// against its size, and the choice of the grains per RVE from it for the scatter a user asks
/// for (`DEM RVE/Target scatter`, `DEM RVE/Scatter table`).
///
/// At each size (cells × cells grains) the table holds the first `samples` templates of the
/// problem's own template pool (prepare_pool_template(), the seeds a run with that many
/// cells would use), each driven from its prepared state along the same strain path with the
/// problem's own update protocol. Its measure is the scatter of one RVE's stress increment
/// about the samples' mean increment along the path (path_scatter()): the relative error of
/// the stress response that one RVE of that size makes as a draw from the population.

#include "parameters.h"

#include "dem/periodic_rve.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace util
{
class JsonWriter;
}

namespace coupling
{
/// What `fedem size-scatter` measures.
struct SizeScatterSettings
{
  std::vector<int> cells   = {5, 7, 10, 14, 20}; ///< RVE sizes (grains along a side)
  int              samples = 16;                 ///< templates per size, at least 2
  /// Strain increment of each level of the path (Voigt xx, yy, γxy; tension positive): the
  /// peer's increment of issue 13, 1e-3 axial (y) compression and 0.5e-3 lateral extension.
  dem::Voigt3 increment = dem::Voigt3(0.5e-3, -1e-3, 0.);
  int         levels    = 20; ///< levels of the path (20: 2 % axial strain)

  /// Throws dem::ParameterError naming the entry, its value and the allowed range.
  void validate() const;
};

/// One sample along the path.
struct SizeScatterSample
{
  int           template_index = 0; ///< k of prepare_pool_template()
  std::uint64_t seed           = 0; ///< its tessellation seed
  double        void_ratio     = 0; ///< of the prepared sample
  double        coordination   = 0;
  /// σ of the prepared state and after each level reached (Voigt, Pa)
  std::vector<dem::Voigt3> stress;
  long                     dem_steps = 0; ///< DEM steps of all its updates
  std::string              failure;       ///< empty when every level was reached
};

/// One size of the table.
struct SizeScatterRow
{
  int                            cells  = 0;
  int                            grains = 0;
  std::vector<SizeScatterSample> samples;
  int                            failed = 0; ///< samples that did not reach the last level
  /// the path_scatter() of the samples that reached the last level (NaN when fewer than 2)
  double scatter = 0;
  /// its standard error, scatter / √(2 (n − 1)) for n samples (normal approximation) [-]
  double              scatter_standard_error = 0;
  std::vector<double> level_scatter;       ///< level_scatter() of levels 1 … levels [-]
  double              mean_q_over_p   = 0; ///< at the last level (q = −(σyy − σxx)/2) [-]
  double              q_over_p_spread = 0; ///< its sample standard deviation [-]
  double              cpu_s           = 0; ///< CPU of this size's preparations and paths [s]
};

/// The table with the conditions it was measured under.
struct SizeScatterTable
{
  /// size_scatter_conditions() of the problem: the preparation and the update protocol
  std::string                 conditions;
  SizeScatterSettings         settings;
  std::vector<SizeScatterRow> rows;
  double                      wall_time_s = 0;
};

/// Relative scatter of the stress increments at one level: √(Σ_s |Δσ_s − Δσ̄|² / (n − 1)) /
/// |Δσ̄| over the n increments Δσ_s = σ_s(level) − σ_s(0) (Frobenius norms of the symmetric
/// tensors, dem::voigt_stress_norm). NaN for n < 2 or Δσ̄ = 0.
double level_scatter(const std::vector<dem::Voigt3> &start, const std::vector<dem::Voigt3> &end);

/// Relative scatter of the response along a path: √(Σ_l Σ_s |Δσ_s(l) − Δσ̄(l)|² / (n − 1) /
/// Σ_l |Δσ̄(l)|²) over the levels l = 1 … L of `paths` (each σ(0) … σ(L), all of one length
/// L + 1 ≥ 2). NaN for fewer than 2 paths. Throws std::invalid_argument for unequal lengths.
double path_scatter(const std::vector<std::vector<dem::Voigt3>> &paths);

/// The lines of everything but the size that the table's scatter depends on: the template
/// preparation (template_cache_header() without cells, seed, seed policy and pool size) and
/// the update of the material (protocol or legacy relaxation, every number in full
/// precision). A table may serve a problem exactly when these lines are equal.
std::string size_scatter_conditions(const DemRveSetup &setup);

/// Measures the table for the DEM RVE of `setup` on `threads` threads (results do not
/// depend on the thread count); one progress line per size. Throws std::runtime_error when a
/// template cannot be prepared (a sample whose path fails is recorded, not thrown).
SizeScatterTable measure_size_scatter(const DemRveSetup         &setup,
                                      const SizeScatterSettings &settings,
                                      unsigned int               threads,
                                      std::ostream              &progress);

/// Writes DIR/summary.json (`kind` "size_scatter", `conditions`, `settings`, `rows`: cells,
/// grains, samples, failed, scatter, scatter_standard_error, level_scatter, mean_q_over_p,
/// q_over_p_spread, cpu_s, dem_steps_per_update; `scaling_exponent`: b of scatter ∝ grains^−b
/// fitted over the rows with a scatter), DIR/size_scatter.csv (one row per size) and
/// DIR/size_scatter_samples.csv (one row per sample and level, stresses in 17 digits). `more`, when
/// set, writes further members into summary.json's object (the study's machine and provenance).
void write_size_scatter(const SizeScatterTable                        &table,
                        const std::filesystem::path                   &dir,
                        const std::function<void(util::JsonWriter &)> &more = {});

/// The rows and conditions of a summary.json of write_size_scatter() (samples not read).
/// Throws std::runtime_error naming the file and what is wrong with it.
SizeScatterTable read_size_scatter(const std::filesystem::path &summary);

/// The size chosen for a target scatter.
struct SizeChoice
{
  int         cells   = 0;
  double      scatter = 0; ///< the table's scatter at that size
  std::string text;        ///< one line for the log and summary.json
};

/// The smallest size of `table` whose samples all reached the last level and whose scatter
/// is at most `target`. Throws std::runtime_error naming `DEM RVE/Target scatter`, its value
/// and the range the table allows when no size qualifies, and naming the first differing
/// line when the table's conditions differ from `conditions` (the table was measured for
/// another material or protocol).
SizeChoice choose_rve_size(const SizeScatterTable &table,
                           double                  target,
                           const std::string      &conditions,
                           const std::string      &table_name);
} // namespace coupling
