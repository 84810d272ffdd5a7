#pragma once
/// Stress-controlled loading of a periodic cell in the thesis variables of MODEL.md §0 and
/// §7: the path to a stress state (p, q) and the load–unload probes of an envelope.
///
/// Axes and signs (MODEL.md §0): axis 1 = y (axial), axis 2 = x (lateral); p, q, de, dγ
/// compression positive: p = −(σ_yy + σ_xx)/2, q = −(σ_yy − σ_xx)/2,
/// de = −(dε_yy + dε_xx), dγ = −(dε_yy − dε_xx). The shear σ_xy is servo-held at 0.
///
/// **Choice:** the envelopes are measured on a periodic cell with full stress control
/// instead of the thesis's membrane; strains are the cell strain E = sym(H H0⁻¹) − I. The
/// thesis measures the contour strain of §6, which for rigid grains differs from the cell
/// strain by −(1/V) ε S (S/V ≈ 10 % for thesis-size RVEs), so our compliances are larger,
/// and our moduli smaller, by that order.

#include "envelope_analysis.h"

#include "dem/periodic_cell.h"

#include <string>

namespace rve
{
/// Code stress tensor (tension positive) of the thesis state (p, q) [Pa], σ_xy = 0.
dem::Mat2 stress_of_pq(double p, double q);
/// (p, q) of a code stress tensor [Pa] (symmetric part; compression positive).
Vec2 pq_of_stress(const dem::Mat2 &sigma);
/// (de, dγ) of a code strain tensor (compression positive).
Vec2 strain_of_tensor(const dem::Mat2 &eps);
/// Code stress increment of (dp, dq) [Pa]: dσ_yy = −(dp + dq), dσ_xx = −(dp − dq).
dem::Mat2 stress_increment_of_pq(const Vec2 &dpq);

/// A periodic sample with its cell control (copies are exact clones).
struct CellSample
{
  dem::Assembly            assembly;
  dem::PeriodicCellControl control;
};

/// Outcome of a stress ramp with its relaxation.
struct StressRampResult
{
  bool        ok    = false;
  long        steps = 0; ///< ramp and relaxation steps
  dem::RelaxationResult relaxation;
  std::string message;
};

/// Moves all three cell components to stress control and ramps their targets linearly from
/// the current targets (or the current cell stress for a component that was strain
/// controlled) to `target` over `ramp_time` [s], updating the targets every
/// `update_interval` steps, then relaxes under the final target with `criteria`.
StressRampResult ramp_stress(CellSample                    &s,
                             const dem::Mat2               &target,
                             double                         ramp_time,
                             const dem::RelaxationCriteria &criteria,
                             long                           update_interval = 10);

/// Parameters of an envelope probe (MODEL.md §7).
struct ProbeParameters
{
  double dsigma    = 16.0;    ///< |dσ| [Pa]; default 10⁻⁴ p0 at p0 = 160 kPa
  double ramp_time = 2.5e-3;  ///< time of the load ramp and of the unload ramp [s]
  /// Relaxation after each ramp; stress_scale is set to |dσ| by probe_direction().
  dem::RelaxationCriteria relaxation{16.0, 0.01, 0.01, 1e-3, 50, 400000};

  void validate() const;
};

/// One probe with its cost.
struct ProbeResult
{
  EnvelopePoint point;
  bool          ok    = false;
  long          steps = 0;
  std::string   message;
  double        stress_error_load   = 0; ///< |σ − target| after the load relaxation [Pa]
  double        stress_error_unload = 0; ///< after the unload relaxation [Pa]
};

/// Loads a clone of `base` (relaxed under stress control at its target) by (dp, dq) =
/// |dσ|(cos θ, sin θ), relaxes, records dε and the measured dσ; unloads to the base target,
/// relaxes, records dεᵖ (MODEL.md §7 steps 2–3). `theta` in rad. theta = NaN gives the
/// null probe (dσ = 0, same ramps), whose strains are the drift of the base state.
ProbeResult probe_direction(const CellSample &base, double theta, const ProbeParameters &p);

/// The same clone with friction μ = +∞ (MODEL.md §7 cross-check).
CellSample frictionless_clone(const CellSample &base);
} // namespace rve
