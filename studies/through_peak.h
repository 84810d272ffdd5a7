#pragma once
/// The DEM RVE's tangent methods at their limits, on the same run (`fedem through-peak`,
/// issue 16): the problem of a .prm file run once per `DEM RVE/Tangent method` (probe,
/// condensed, elastic; MODEL.md §9) through the peak of its load–displacement curve. Per
/// accepted step: the axial strain, the platen force, the Newton iterations and the cuts;
/// per method: the peak, the iterations before and after it, the cuts, where the run failed
/// and why, the cost, and for the condensed tangent its fallbacks to the probe tangent by
/// reason and its sliding contacts (coupling/condensed_tangent_record.h).

#include "onset_comparison.h"
#include "run_problem.h"

#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace studies
{
/// The tangent methods of the study, in their order: probe, condensed, elastic (the values of
/// `DEM RVE/Tangent method`).
std::vector<std::string> through_peak_methods();

/// The .prm text of `fedem through-peak --quick` (appended before each method's entry): RVEs
/// of 5 × 5 grains, 5 steps of 2e-3 axial strain.
std::string through_peak_quick_overrides();

/// One accepted load step of one method.
struct ThroughPeakStep
{
  unsigned int step              = 0;  ///< 1-based
  double       axial_strain      = 0.; ///< platen shortening / H, −u_top / H [-]
  double       force             = 0.; ///< platen reaction [N/m], tension positive
  unsigned int newton_iterations = 0;  ///< of the accepted attempt
  unsigned int cuts              = 0;  ///< rejected attempts before it
  /// The condensed tangent's condensations and fallbacks of the step (its rejected attempts
  /// included) and the fraction of their contacts that slide (NaN for the other methods).
  double condensed_tangents = 0., condensed_fallbacks = 0., sliding_fraction = 0.;
};

/// A rejected attempt, as the solver's log states it.
struct ThroughPeakRejection
{
  unsigned int step = 0; ///< the step being attempted (1-based)
  std::string  reason;
};

/// The measured outcome of one method.
struct ThroughPeakRun
{
  std::string                  method;
  bool                         ok = false;
  std::string                  status; ///< "ok" or the solver's message (step, reason)
  std::vector<ThroughPeakStep> steps;  ///< the accepted steps
  /// The step of the largest |force| (fem::peak_record), 0 without an accepted step.
  unsigned int peak_step  = 0;
  double       peak_force = 0., peak_axial_strain = 0.; ///< [N/m], [-] (NaN: no step)
  double       post_peak_drop    = 0.; ///< 1 − |F_last| / |F_peak| [-] (NaN: no step)
  unsigned int newton_iterations = 0, max_newton_iterations = 0; ///< over the accepted steps
  unsigned int iterations_before_peak = 0; ///< Newton iterations of steps 1 to peak_step
  unsigned int iterations_after_peak  = 0; ///< of the steps after peak_step
  unsigned int cuts                   = 0;
  std::optional<unsigned int>       failed_step; ///< the step not accepted when !ok
  std::vector<ThroughPeakRejection> rejections;
  double                            cpu_seconds = 0., wall_seconds = 0., dem_steps = 0.;
  /// The condensed tangent's record (condensed only; coupling's summary keys condensed_*).
  bool                                             condensed          = false;
  double                                           condensed_tangents = 0., fallbacks = 0.;
  std::vector<std::pair<std::string, double>>      fallbacks_by_reason;
  std::vector<std::pair<std::string, std::string>> fallback_messages; ///< reason, a message
  /// Sliding fraction of the condensed networks in the peak step and its largest over the
  /// steps [-] (NaN: not measured).
  double sliding_fraction_at_peak = 0., max_sliding_fraction = 0.;
  /// Where the run's localisation indicators first fire, and its peak state.
  RunOnset onset;

  /// Mean Newton iterations per step up to the peak and after it (NaN: no such step).
  double mean_iterations_before_peak() const;
  double mean_iterations_after_peak() const;
};

/// What run_through_peak() measured.
struct ThroughPeakResult
{
  std::string                 problem; ///< the .prm file
  bool                        quick = false;
  std::vector<ThroughPeakRun> runs; ///< in the order of through_peak_methods()
  /// The standalone RVE at the pressure of the methods' onsets (the median over the methods
  /// of the first indicator's point pressure; of the peak state's without any onset).
  StandaloneResult standalone;
};

/// The measured outcome of `run` (the problem solved with `method`); `log` is its log, from
/// which the rejected attempts are read ("step K rejected: REASON; cutting ...").
ThroughPeakRun
through_peak_run(const std::string &method, const ProblemRun &run, const std::string &log);

/// Runs the problem of `prm_file` once per method of through_peak_methods() (with
/// through_peak_quick_overrides() when `quick`), each into `out`/runs/METHOD (its .prm and
/// run.log beside it, the templates cached in `out`/templates.h5), then the standalone RVE of
/// the template at the onsets' pressure (standalone_onset()), and writes
/// `out`/through_peak.csv, `out`/standalone_d2w.csv (θ and d2W of each state of the
/// standalone map), `out`/summary.json and `out`/through_peak.md. Throws
/// ProblemInputError (studies/run_problem.h) when the problem cannot be read.
ThroughPeakResult run_through_peak(const std::string &prm_file,
                                   const std::string &out,
                                   bool               quick,
                                   std::ostream      &log);

/// through_peak.csv: one row per accepted step per method (method, step, axial_strain,
/// platen_force_N_per_m, newton_iterations, cuts, the condensed tangent's columns, empty for
/// the other methods, and the method's ok).
std::string through_peak_csv(const ThroughPeakResult &result);
/// standalone_d2w.csv: one row per direction of each state of the standalone d2W map.
std::string standalone_d2w_csv(const ThroughPeakResult &result);
/// summary.json: problem, quick, machine, methods (one object per run; null, never NaN),
/// standalone.
std::string through_peak_json(const ThroughPeakResult &result);
/// through_peak.md: the table of the methods and their statuses, the onsets against the
/// standalone RVE.
std::string through_peak_markdown(const ThroughPeakResult &result);
} // namespace studies
