#pragma once
/// The yield-surface probe of `rve yield-probe` (MODEL.md §7, thesis §6.3.4): a periodic
/// sample driven to (p, q), unloaded by Δ, and clones reloaded in many directions in small
/// stress steps; along each direction the sharp change of slope of the strain response is
/// the yield point.

#include "lab/envelope_experiment.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rve
{
/// What to run.
struct YieldProbeSettings
{
  /// cells, shrink, (p, q) and the path to it; the sample is the periodic cell whatever
  /// state.boundary says (drive_to_state)
  EnvelopeSettings state;
  double           unload           = 0.1;                  ///< unloading distance / p
  double           unload_direction = 225.0 * M_PI / 180.0; ///< in the (p, q) plane [rad]
  int              directions       = 12;                   ///< reloading directions
  int              per_unload       = 5;                    ///< stress steps per unloading distance
  int              increments       = 10;                   ///< stress steps along each direction
  double           ramp_time        = 2.5e-3;               ///< ramp time of each stress step [s]
  double           jump             = 1.05;                 ///< slope ratio that marks yielding
  std::uint64_t    seed             = 1;
  int              threads          = 1;
};

/// The reloading along one direction.
struct YieldProbeReload
{
  std::vector<Vec2>   stress; ///< measured (p, q) after each step [Pa]
  std::vector<Vec2>   strain; ///< (e, γ) from the unloaded state
  std::vector<double> slope;  ///< |Δε|/|Δσ| of each step [1/Pa]
  bool                ok = true;
  std::string         message;
  long                steps = 0;
};

/// The step at which the slope first exceeds `jump` times the mean slope of the steps before
/// it (−1 if none): the sharp change of slope.
int slope_change(const std::vector<double> &slope, double jump);

/// Results: runs[i] along direction i, then direction 0 at half the ramp rate (the
/// quasi-static check).
struct YieldProbeExperiment
{
  YieldProbeSettings            settings;
  long                          path_steps = 0;
  double                        delta      = 0; ///< stress step [Pa]
  Vec2                          pq_unloaded;    ///< [Pa]
  std::vector<YieldProbeReload> runs;
  QuasiStaticCheck              qs;
  int                           status = 0; ///< 1 when a direction failed (named on stderr)
};

/// Drives, unloads and reloads (parallel over the directions; progress on stderr); throws
/// std::runtime_error when the unloading fails.
YieldProbeExperiment run_yield_probe_experiment(const YieldProbeSettings &settings);

/// Writes DIR/reload.csv.
void write_yield_probe_reloads(const YieldProbeExperiment &e, const std::filesystem::path &dir);

/// The summary.json document.
std::string yield_probe_summary_json(const YieldProbeExperiment &e);
} // namespace rve
