#pragma once
/// The superposition test of `rve superposition` (MODEL.md §7, thesis §5.2.3): a
/// proportional path at constant lateral pressure against stair paths of alternating
/// Δp = Δσ and Δq = Δσ steps; Δε = max_e |γ(e) − γ0(e)| vs Δσ, fitted by a line.

#include "lab/experiment.h"

#include <cstdint>
#include <string>
#include <vector>

namespace rve
{
/// Sample and paths.
struct SuperpositionSettings
{
  int           cells       = 10;
  double        shrink      = 1.0;
  std::uint64_t seed        = 1;
  double        p0          = 640e3;
  double        q_end       = 0.4;    ///< final q / p0 of every path
  double        strain_rate = 0.01;   ///< axial strain rate of the proportional path [1/s]
  double        stair_rate  = 2.56e6; ///< stress rate of the stair ramps [Pa/s]
  double        tolerance   = 0.01;   ///< stair relaxation: stress within this × Δσ
};

/// A path in the (e, γ) plane (thesis variables, compression positive, from the start).
struct SuperpositionPath
{
  std::vector<double> e, gamma, q; ///< q [Pa]
  bool                ok = true;
  std::string         message;
  long                steps = 0;
};

/// Proportional path at constant lateral pressure (axial_path): axial strain ramped at
/// strain_rate, σ2 = p0 and σ_xy = 0 servo-held, recorded every 100 steps until q reaches
/// q_end p0 (failure after 10 s).
SuperpositionPath proportional_path(const SuperpositionSettings &s, double strain_rate);

/// Stair path: alternately Δp = Δσ and Δq = Δσ (stress control, ramped at stair_rate and
/// relaxed), recorded after every step, until q = q_end p0.
SuperpositionPath stair_path(const SuperpositionSettings &s, double dsigma);

/// γ0 at e on the first segment of the proportional path that brackets e; NaN outside.
double gamma_at(const SuperpositionPath &p, double e);

/// Δε = max over the stair points of |γ(e) − γ0(e)|.
double deviation(const SuperpositionPath &stair, const SuperpositionPath &proportional);

/// Results: paths[0] proportional, paths[1] the same at half the strain rate, paths[2 + i]
/// the stair path of steps[i].
struct SuperpositionExperiment
{
  SuperpositionSettings          settings;
  std::vector<double>            steps; ///< Δσ/p0 of the stair paths
  std::vector<SuperpositionPath> paths;
  std::vector<double>            deviation; ///< Δε per step (NaN when a path failed)
  double                         slope = 0, intercept = 0; ///< Δε = slope Δσ/p0 + intercept
  QuasiStaticCheck               qs;
  bool                           ok = true; ///< every path ended as asked
};

/// Runs the paths on `threads` threads (progress on stderr) and the analysis; failed paths
/// are reported on stderr.
SuperpositionExperiment run_superposition_experiment(const SuperpositionSettings &settings,
                                                     const std::vector<double>   &steps,
                                                     int                          threads);

/// Writes DIR/paths.csv.
void write_superposition_table(const SuperpositionExperiment &e, const std::filesystem::path &dir);

/// The summary.json document.
std::string superposition_summary_json(const SuperpositionExperiment &e);
} // namespace rve
