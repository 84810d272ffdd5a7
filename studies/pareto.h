#pragma once
/// The speed–accuracy chart of a boundary-value problem (`fedem pareto`, issue 15): the
/// problem of a .prm file run at a sweep of settings (adaptivity off and on at several
/// tolerances and surrogates, fewer grains per RVE), each measured against the in-run
/// reference (the file's own settings with every point in the DEM): load–displacement
/// error, peak load error, band angle error, DEM steps and CPU time; the non-dominated
/// settings form the front.

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace studies
{
/// One setting of the sweep: entries appended to the problem's .prm text.
struct ParetoSetting
{
  std::string name;               ///< its directory under DIR/runs and its row of pareto.csv
  std::string description;        ///< for the table
  std::string overrides;          ///< .prm text appended to the problem's (later entries win)
  bool        reference  = false; ///< the in-run reference (full DEM)
  bool        is_default = false; ///< the toolkit's default adaptive setting
  int         rve_cells  = 0;     ///< grains along the RVE's side, 0: the problem's
};

/// The sweep of `fedem pareto` (`quick`: the 2 × 2-element version of the tests, with its
/// smaller RVEs, pool and load programme).
std::vector<ParetoSetting> pareto_settings(bool quick);

/// The .prm text that makes the problem of a `fedem pareto --quick` run (appended before every
/// setting's overrides): 2 × 2 elements, 5 × 5 grains, a pool of 4, 4 steps of 2e-3.
std::string quick_overrides();

/// The measured outcome of one setting.
struct ParetoPoint
{
  ParetoSetting setting;
  bool          ok = false;
  std::string   status;
  double        cpu_seconds = 0., wall_seconds = 0.;
  double        dem_steps    = 0.; ///< DEM steps of the RVEs (probes included)
  double        dem_fraction = 0.; ///< dem_steps / the reference's
  /// sqrt(Σ (ΔF − ΔF_ref)²) / sqrt(Σ ΔF_ref²) of the platen force increment ΔF = F − F0 at the
  /// reference's displacements (linear interpolation), over the whole curve, up to the
  /// reference's peak, and after it (NaN: no point there) [-]
  double load_displacement_error = 0., pre_peak_error = 0., post_peak_error = 0.;
  double peak_error = 0.; ///< |F_peak − F_peak,ref| / |F_peak,ref| [-]
  double peak_force = 0.; ///< [N/m]
  /// the band's inclination from the x axis folded into 0–90° (a crossing pair: the mean of
  /// its arms; fem::measure_band_arms), when a band was detected [deg]
  std::optional<double> band_angle_deg;
  std::optional<double> band_angle_error_deg;       ///< when both runs detected one
  double                surrogate_point_steps = 0.; ///< Σ over steps of the surrogate points
  double                audits = 0., audit_failures = 0., audit_max_error = 0.;
  bool                  on_front = false;
};

/// What run_pareto() measured.
struct ParetoResult
{
  std::vector<ParetoPoint> points; ///< in the order of the settings; the reference first
};

/// Runs every setting of pareto_settings(quick) on the problem of `prm_file`, each into
/// `out`/runs/NAME (its .prm beside it), and writes `out`/pareto.csv and `out`/summary.json
/// (keys points, front, reference, default, machine). Throws ProblemInputError
/// (studies/run_problem.h) when the problem cannot be read.
ParetoResult
run_pareto(const std::string &prm_file, const std::string &out, bool quick, std::ostream &log);
} // namespace studies
