#pragma once
/// The onset of localisation in an FE × DEM run against the standalone RVE (issue 16,
/// MODEL.md §7): the stress state of the point where the run's indicators first fire (loss of
/// ellipticity of the acoustic tensor, negative second-order work) against the failure line
/// and the d2W < 0 cone that `rve stability` measures on the same RVE template at the same
/// pressure. The standalone side is the lab's stability search and d2W map
/// (lab/stability_search.h) on the periodic cell, its sample prepared by the coupling's own
/// route (coupling::prepare_rve_template at the trial's pressure), so that it is the run's
/// material point, not the lab's perfect packing.

#include "coupling/parameters.h"
#include "fem/solver.h"
#include "lab/stability_search.h"

#include <optional>
#include <string>
#include <vector>

namespace studies
{
/// A point's stress state in one accepted step: p = −(σxx + σyy)/2, q = −(σyy − σxx)/2
/// (compression positive, axis 1 = y, MODEL.md §7's (p, q) of the biaxial test).
struct PointState
{
  unsigned int step  = 0; ///< 1-based
  unsigned int index = 0; ///< the point's global index (fem::StepRecord)
  double       x = 0., y = 0., p = 0., q = 0.;
  /// Direction θ of the point's last stress increment in the (dp, dq) plane, (dp, dq) =
  /// |dσ|(cos θ, sin θ), in [0°, 360°) (negative second-order work only; NaN otherwise).
  double theta_deg = 0.;
  double q_over_p() const { return q / p; }
};

/// Where the indicators of a run first fire (fem::StepRecord's points of the step), and the
/// state of its peak step (the point of smallest det A of that step).
struct RunOnset
{
  std::optional<PointState> loss_of_ellipticity;   ///< first step with min det A ≤ 0
  std::optional<PointState> negative_second_order; ///< first step with some d²W < 0
  std::optional<PointState> peak;                  ///< the step of fem::peak_record()
  /// The earlier of the two indicators (loss of ellipticity on a tie); none if neither fired.
  const PointState *first() const;
};

/// The onsets of a solved run.
RunOnset run_onset(const fem::RunSummary &summary);

/// What the standalone RVE is asked.
struct StandaloneSettings
{
  double pressure = 0.; ///< p of the search and the map [Pa]
  /// States of the d2W map as fractions of the search's largest stable q/p, and q/p values
  /// of the run's onsets (kept when they are below the failure line).
  std::vector<double> map_fractions{0.25, 0.5, 0.75, 0.9, 1.0};
  std::vector<double> onset_ratios;
  int                 directions = 12;
  /// The search (its sample factory is set by standalone_onset); boundary periodic.
  rve::StabilitySearchSettings search;
  int                          threads = 1;
};

/// The standalone RVE at that pressure.
struct StandaloneResult
{
  bool                                ran = false;
  std::string                         status; ///< "ok" or why it was not run
  StandaloneSettings                  settings;
  rve::StabilitySearch                search;
  std::vector<rve::StabilityMapState> map;
  double                              cpu_seconds = 0.;
};

/// The settings of `fedem through-peak` (quick: shorter rest time, one bisection, 8
/// directions, two map states).
StandaloneSettings standalone_settings(double pressure, bool quick);

/// Runs the lab's stability search and d2W map on the template of `preparation` (its
/// pressure replaced by each trial's; SeedPolicy::shared_template only: other policies give
/// a result with ran = false and the reason).
StandaloneResult standalone_onset(const coupling::RvePreparationParameters &preparation,
                                  StandaloneSettings                        settings);

/// Whether direction θ [°] lies within half a probe spacing of one of the map state's
/// unstable directions.
bool inside_unstable_cone(const rve::StabilityMapState &state, double theta_deg, int directions);
} // namespace studies
