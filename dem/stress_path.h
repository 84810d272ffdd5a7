#pragma once
/// Stress paths of a periodic RVE in the thesis variables of MODEL.md §0 and §7: stress
/// ramps under full stress control, the load–unload probe of an envelope, and the axial
/// strain path at constant lateral pressure (mixed control, MODEL.md §3).
///
/// Axes and signs (MODEL.md §0): axis 1 = y (axial), axis 2 = x (lateral); p, q, de, dγ
/// compression positive: p = −(σ_yy + σ_xx)/2, q = −(σ_yy − σ_xx)/2,
/// de = −(dε_yy + dε_xx), dγ = −(dε_yy − dε_xx). The shear σ_xy is servo-held at 0.

#include "periodic_rve.h"
#include "sample_preparation.h"
#include "types.h"

#include <functional>
#include <string>
#include <vector>

namespace dem
{
/// Code stress tensor (tension positive) of the thesis state (p, q) [Pa], σ_xy = 0.
Mat2 stress_of_pq(double p, double q);
/// (p, q) of a code stress tensor [Pa] (symmetric part; compression positive).
Vec2 pq_of_stress(const Mat2 &sigma);
/// (de, dγ) of a code strain tensor (compression positive).
Vec2 strain_of_tensor(const Mat2 &eps);
/// Code stress increment of (dp, dq) [Pa]: dσ_yy = −(dp + dq), dσ_xx = −(dp − dq).
Mat2 stress_increment_of_pq(const Vec2 &dpq);

/// The sample's assembly and cell control as they are (no reference reset, controls
/// unchanged), strain and stress zero.
PeriodicRveState rve_state_of(const PreparedSample &sample);

/// The same state with friction μ = +∞ (MODEL.md §7 cross-check).
PeriodicRveState frictionless_clone(const PeriodicRveState &base);

/// Outcome of a stress ramp with its relaxation.
struct StressRampResult
{
  bool             ok    = false;
  long             steps = 0; ///< ramp and relaxation steps
  RelaxationResult relaxation;
  std::string      message;
};

/// Moves all three cell components to stress control and ramps their targets linearly from
/// the current targets (or the current cell stress for a component that was strain
/// controlled) to `target` over `ramp_time` [s], updating the targets every
/// `update_interval` steps, then relaxes under the final target with `criteria`.
StressRampResult ramp_stress(PeriodicRveState         &s,
                             const Mat2               &target,
                             double                    ramp_time,
                             const RelaxationCriteria &criteria,
                             long                      update_interval = 10);

/// One probe of an envelope: the load from σ to σ + dσ(θ) and back to σ (MODEL.md §7).
struct ProbePoint
{
  double theta = 0.0;  ///< nominal direction of (dp, dq), rad (labels and plots)
  Vec2   dsigma;       ///< measured (dp, dq), Pa
  Vec2   deps;         ///< total (de, dγ) at σ + dσ
  Vec2   deps_plastic; ///< (de, dγ) left after unloading back to σ

  /// Elastic part dεᵉ = dε − dεᵖ (MODEL.md §7, step 3).
  Vec2 deps_elastic() const { return deps - deps_plastic; }
  /// Direction of the measured dsigma in [0, 2π), rad.
  double direction() const;
};

/// Parameters of an envelope probe (MODEL.md §7).
struct ProbeParameters
{
  double dsigma    = 16.0;   ///< |dσ| [Pa]; default 10⁻⁴ p0 at p0 = 160 kPa
  double ramp_time = 2.5e-3; ///< time of the load ramp and of the unload ramp [s]
  /// Relaxation after each ramp; stress_scale is set to |dσ| by probe_direction().
  RelaxationCriteria relaxation{16.0, 0.01, 0.01, 1e-3, 50, 400000};

  void validate() const;
};

/// One probe with its cost.
struct ProbeResult
{
  ProbePoint  point;
  bool        ok    = false;
  long        steps = 0;
  std::string message;
  double      stress_error_load   = 0; ///< |σ − target| after the load relaxation [Pa]
  double      stress_error_unload = 0; ///< after the unload relaxation [Pa]
};

/// Loads a clone of `base` (relaxed under stress control at its target) by (dp, dq) =
/// |dσ|(cos θ, sin θ), relaxes, records dε and the measured dσ; unloads to the base target,
/// relaxes, records dεᵖ (MODEL.md §7 steps 2–3). `theta` in rad. theta = NaN gives the
/// null probe (dσ = 0, same ramps), whose strains are the drift of the base state.
ProbeResult probe_direction(const PeriodicRveState &base, double theta, const ProbeParameters &p);

/// Axial compression at constant lateral pressure (MODEL.md §3 mixed control): the axial
/// cell strain E_yy ramped at a constant rate, σ_xx servo-held at −pressure and σ_xy at 0.
struct AxialPathParameters
{
  double pressure        = 160e3; ///< lateral stress σ2, compressive [Pa]
  double strain_rate     = 0.01;  ///< axial compression rate −dE_yy/dt [1/s]
  long   record_interval = 100;   ///< steps between records (and between ramp updates)
  double max_time        = 10.0;  ///< the path fails when it has not ended after this [s]

  void validate() const;
};

/// One record of an axial path, at the end of a record interval (or at the start).
struct AxialPathRecord
{
  long   steps            = 0;            ///< DEM steps since the start of the path
  Mat2   strain           = Mat2::Zero(); ///< cell strain E from the start of the path
  Mat2   stress           = Mat2::Zero(); ///< symmetric cell stress [Pa] (tension positive)
  double void_ratio       = 0;            ///< e of the cell (MODEL.md §5)
  double coordination     = 0;            ///< mean coordination number
  double sliding_fraction = 0;            ///< n_s of the last step
};

/// An axial path: its records and whether it ended as asked.
struct AxialPath
{
  std::vector<AxialPathRecord> records;
  bool                         ok = true;
  std::string                  message; ///< why the path failed
  long                         steps = 0;
};

/// Runs the axial path of `p` on `state` (which it changes) from its current state, the
/// strain measured from there: records the start, then every record_interval steps, until
/// `done(record)` holds. A failed integration step or max_time ends it with ok = false.
AxialPath axial_path(PeriodicRveState                                   &state,
                     const AxialPathParameters                          &p,
                     const std::function<bool(const AxialPathRecord &)> &done);
} // namespace dem
