#pragma once
/// The stability search of `rve stability` (MODEL.md §7): for each p the largest q at which a
/// sample (the membrane sample or the periodic cell, EnvelopeBoundary) comes to rest after the
/// load, the fit q = qc (p/p_ref)^β of the failure
/// line, and a map of the second-order work d2W over stress ratios below it.

#include "lab/envelope_experiment.h"

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace rve
{
/// Settings of the stability test of one state.
struct StabilitySearchSettings
{
  /// Sample and boundary of the trials and of the d2W map (lab/envelope_experiment.h).
  EnvelopeBoundary boundary = EnvelopeBoundary::membrane;
  int              cells    = 10;
  double           shrink   = 1.0;
  std::uint64_t    seed     = 1;
  /// Periodic boundary only: the sample of the trials and of the d2W map prepared by this
  /// factory instead of the lab's periodic route of cells, shrink and seed (envelope_experiment.h).
  PeriodicSampleFactory periodic_sample;
  double                path_time    = 0.25; ///< axial stage of the path [s]
  double                rest_time    = 1.0;  ///< longest relaxation accepted as coming to rest [s]
  double                scale_over_p = 1e-3; ///< stress scale of the rest criterion / p
  double                start_ratio  = 0.3;
  double                ratio_step   = 0.1;
  double                max_ratio    = 0.9;
  int                   bisections   = 3;
};

/// Outcome of one state: did the sample come to rest at (p, q)?
struct StabilityTrial
{
  double ratio        = 0;
  bool   stable       = false;
  long   steps        = 0;
  double axial_strain = 0; ///< cell ε_yy at the end [-]
};

/// MODEL.md §7 path to (p, q) and the rest test: the relaxation under the final stress must
/// meet its criteria (kinetic energy, unbalanced force, stress error relative to
/// scale_over_p · p) within rest_time. Periodic: prepared at p − q, axial stage over
/// path_time. Membrane: p − q applied at once by the membrane (drive_membrane_to_state) and
/// relaxed to the same criteria without the time limit, then the axial stage.
StabilityTrial stability_trial(const StabilitySearchSettings &s, double p, double ratio);

/// Scan upwards from start_ratio by ratio_step to the first unstable state, then bisect.
struct StabilitySearch
{
  std::vector<StabilityTrial> trials;
  double                      stable_ratio   = 0; ///< largest stable q/p found
  double                      unstable_ratio = std::numeric_limits<double>::quiet_NaN();
};

/// The scan and bisection at pressure p.
StabilitySearch stability_search(const StabilitySearchSettings &s, double p);

/// What to run.
struct StabilityExperimentSettings
{
  StabilitySearchSettings    search;
  std::vector<double>        pressures;          ///< p of the searches [Pa]
  std::vector<double>        map_ratios;         ///< q/p of the d2W map
  int                        directions = 12;    ///< probe directions of the d2W map
  double                     p_ref      = 160e3; ///< reference pressure of the fit [Pa]
  bool                       with_qs    = true;  ///< half-rate search at the first pressure
  std::vector<std::uint64_t> seeds;              ///< samples of the d2W map
  int                        threads = 1;
};

/// d2W at a stable state of the map.
struct StabilityMapState
{
  double       p = 0, ratio = 0;
  EnvelopeKeys keys;
  bool         ok = false;
  std::string  message;
};

/// Results: searches[i] at pressures[i], then the half-rate search (with_qs).
struct StabilityExperiment
{
  StabilityExperimentSettings    settings;
  std::vector<StabilitySearch>   searches;
  double                         qc   = std::numeric_limits<double>::quiet_NaN(); ///< [Pa]
  double                         beta = std::numeric_limits<double>::quiet_NaN();
  QuasiStaticCheck               qs;
  std::vector<StabilityMapState> map;
};

/// The d2W map at `states` (p [Pa], q/p): an envelope of `directions` probes of each state on
/// the samples of `seeds` (the sample and path of `s`), their keys averaged over the samples
/// that reached the state (progress on stderr).
std::vector<StabilityMapState> stability_map(const StabilitySearchSettings                &s,
                                             const std::vector<std::pair<double, double>> &states,
                                             int                               directions,
                                             const std::vector<std::uint64_t> &seeds,
                                             int                               threads);

/// Runs the searches, the fit and the d2W map (progress on stderr).
StabilityExperiment run_stability_experiment(const StabilityExperimentSettings &settings);

/// Writes DIR/trials.csv and DIR/d2w_map.csv.
void write_stability_tables(const StabilityExperiment &e, const std::filesystem::path &dir);

/// The summary.json document; `seed` is the command's option.
std::string stability_summary_json(const StabilityExperiment &e, std::uint64_t seed);
} // namespace rve
