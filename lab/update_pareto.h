#pragma once
/// `rve update-pareto`: the speed–accuracy chart of one RVE update of the coupling (issue 13).
/// A knob sweep of the update protocol (dem/relaxation.h) on the peer's increment
/// Δε = diag(−1e-3 axial, +0.5e-3 lateral), each point's error against a reference computed
/// in the same run (slowest ramp, Gear at 0.05 ts, tightest criterion), and the front of
/// the (steps, error) pairs.

#include "dem/periodic_rve.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rve
{
struct UpdateParetoOptions
{
  std::vector<int> grains{25, 100, 400}; ///< grains per RVE (squares: 25, 100, 400 …)
  bool             reduced  = false;     ///< a 12-point sweep instead of the full one
  std::uint64_t    seed     = 1;         ///< Voronoi seed of the samples
  double           pressure = 160e3;     ///< preparation pressure p0 [Pa]
  int              threads  = 1;         ///< points run in parallel (results do not depend on it)
  bool             legacy   = true;      ///< also run today's coupling update ("legacy")

  void validate() const;
};

/// One update of the sweep.
struct UpdateParetoPoint
{
  int         grains = 0;
  std::string label; ///< "sweep", "default", "legacy" or "reference"
  std::string integrator;
  double      dt_fraction     = 0; ///< of the critical dt (0: the sample's dt)
  double      time_step       = 0; ///< [s]
  double      inertial_number = 0;
  std::string scheme;
  double      stress_tolerance   = 0;
  double      force_tolerance    = 0;
  long        steps              = 0; ///< ramp + relaxation
  long        ramp_steps         = 0;
  double      cpu_s              = 0; ///< thread CPU time of the update
  double      error_of_increment = 0; ///< |σ − σ_ref| / |σ_ref − σ0| (Frobenius)
  std::string status;
  bool        on_front = false;
};

/// Indices of the points on the front of (cost, error), by increasing cost: a point is on it
/// when no other point has cost ≤ and error < (or cost < and error ≤). Non-finite errors are
/// never on it.
std::vector<std::size_t> pareto_front(const std::vector<double> &cost,
                                      const std::vector<double> &error);

/// Of the front indices, the one with the least cost whose error ≤ max_error; −1 if none.
long cheapest_below(const std::vector<std::size_t> &front,
                    const std::vector<double>      &cost,
                    const std::vector<double>      &error,
                    double                          max_error);

/// Everything of one run.
struct UpdateParetoResult
{
  std::vector<UpdateParetoPoint> points;            ///< sweep, default and legacy points, all sizes
  std::vector<UpdateParetoPoint> references;        ///< one per grain count
  std::vector<double>            start_stress_norm; ///< |σ0| per grain count [Pa]
  std::vector<double>            increment_norm;    ///< |σ_ref − σ0| per grain count [Pa]
  std::vector<double>            critical_dt_over_ts; ///< Verlet estimate per grain count
  /// Per grain count: the index in `points` of the cheapest front point (by steps) at
  /// error ≤ 0.5 %, −1 if none.
  std::vector<long> best_below_half_percent;
};

/// Runs the sweep (prepares each sample, its reference, then the points).
UpdateParetoResult run_update_pareto(const UpdateParetoOptions &options);

/// Writes DIR/pareto.csv and DIR/summary.json.
void write_update_pareto(const std::filesystem::path &dir,
                         const UpdateParetoOptions   &options,
                         const UpdateParetoResult    &result);
} // namespace rve
