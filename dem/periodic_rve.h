#pragma once
/// One RVE update of MODEL.md §9 without FE types: a periodic sample restarted from its
/// committed state, its cell ramped to a target strain, relaxed, and its homogenised stress
/// and probe tangent. Shared by the standalone driver (`rve strain-path`) and the FE
/// coupling (coupling/dem_rve_material.h), so both give the same numbers.

#include "periodic_cell.h"
#include "relaxation.h"
#include "sample_preparation.h"

#include <Eigen/Core>

#include <string>

namespace dem
{
struct CondensedTangentResult; // condensed_tangent.h

/// Voigt vectors (ε_xx, ε_yy, γ_xy = 2ε_xy) and (σ_xx, σ_yy, σ_xy), MODEL.md §0.
using Voigt3  = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

/// Finite-difference scheme of the probe tangent.
enum class ProbeScheme
{
  forward, ///< 3 probes: C_ij = (σ_i(ε + h e_j) − σ_i(ε))/h
  central  ///< 6 probes: C_ij = (σ_i(ε + h e_j) − σ_i(ε − h e_j))/(2h)
};

/// Method of the incremental stiffness C = ∂σ/∂ε of an RVE (MODEL.md §9, issue 6).
enum class TangentMethod
{
  probe,     ///< finite strain probes on clones (probe_rve_tangent)
  condensed, ///< static condensation of the linearised contact network (condensed_rve_tangent)
  elastic    ///< the probes with friction disabled, μ = ∞ (elastic_rve_tangent)
};

/// "probe", "condensed", "elastic".
const char *to_string(TangentMethod method);
/// Inverse of to_string(); throws ParameterError naming `entry` for other text.
TangentMethod parse_tangent_method(const std::string &entry, const std::string &text);

enum class RveStatus
{
  ok,
  not_converged, ///< the relaxation did not meet its criteria within max_steps
  /// (update protocol only) the stress no longer changes but the unbalanced-force ratio is
  /// not met: the stress is relaxed to the protocol's tolerance, the force ratio is not
  stagnated,
  failed ///< a DEM step failed (non-finite state, excessive overlap)
};

/// Parameters of an RVE update (plain struct; validate() names the offending entry).
struct RveUpdateParameters
{
  /// Rate of the cell strain ramp [1/s]: a ramp lasts max|ΔE_c|/strain_rate, at least
  /// minimum_ramp_time (ΔE in tensor components, MODEL.md §3). The default gives 400 steps
  /// of dt = 2.5 µs per 10⁻³ of strain.
  double strain_rate = 1.0;
  /// Shortest ramp [s]; default 100 dt = 10 ts (MODEL.md §4), also the ramp of the probes.
  double minimum_ramp_time = 2.5e-4;
  /// Relaxation after each ramp (MODEL.md §4); all cell components are strain-controlled,
  /// so only the kinetic-energy and unbalanced-force criteria act. stress_scale default
  /// 16 Pa = 10⁻⁴ p0 at MODEL.md's p0 = 160 kPa (the |dσ| of the envelopes); set it to
  /// 10⁻⁴ of the RVE's pressure for other confinements. max_steps counts ramp and
  /// relaxation steps of one update (and of each probe).
  RelaxationCriteria relaxation{16.0, 0.01, 0.01, 1e-3, 50, 200000};
  ProbeScheme        probe_scheme = ProbeScheme::forward;
  /// Probe size h of the tangent [-], in Voigt components (γ_xy probed by h, E_xy by h/2).
  double probe_size = 1e-5;
  /// Tangent of rve_tangent() (the consistent tangent asked for by the FE solver).
  TangentMethod tangent_method = TangentMethod::probe;
  /// When true, every update (and probe) runs the update protocol of relaxation.h instead of
  /// the ramp at strain_rate and the relaxation above (the "legacy" behaviour).
  bool           use_protocol = false;
  UpdateProtocol protocol;

  /// Throws ParameterError naming the entry, its value and the allowed range.
  void validate() const;
};

/// An RVE with its cell control, its total strain since the prepared state and its relaxed
/// stress (Voigt). Copies are exact clones.
struct PeriodicRveState
{
  Assembly            assembly;
  PeriodicCellControl control;
  Voigt3              strain = Voigt3::Zero();
  Voigt3              stress = Voigt3::Zero();
};

/// Outcome of ramping a state to a new strain and relaxing it.
struct RveUpdateResult
{
  RveStatus   status     = RveStatus::ok;
  double      residual   = 0; ///< unbalanced-force ratio after the relaxation
  long        steps      = 0; ///< DEM steps (ramp and relaxation)
  long        ramp_steps = 0; ///< of which ramp (protocol only)
  std::string message;
};

/// The committed state of a prepared sample: cell reference reset (E = 0), all three
/// components strain-controlled, stress = sym(cell stress).
PeriodicRveState initial_rve_state(const PreparedSample &sample);

/// Voigt stress of the symmetric part of the cell stress [Pa].
Voigt3 voigt_cell_stress(const Assembly &a);

/// Ramp time for a strain increment (Voigt) [s].
double rve_ramp_time(const RveUpdateParameters &p, const Voigt3 &increment);

/// Ramps the cell of `state` linearly from its strain to `target` (Voigt; E_xy = γ_xy/2) over
/// `ramp_time`, relaxes, and updates state.strain and state.stress. With p.use_protocol the
/// ramp and relaxation are run_protocol()'s (its ramp at the inertial number; `ramp_time`
/// unused).
RveUpdateResult deform_rve(const RveUpdateParameters &p,
                           PeriodicRveState          &state,
                           const Voigt3              &target,
                           double                     ramp_time);

/// Probe tangent C = ∂σ/∂ε (Voigt) at `base`: 3 or 6 probes of size h on clones, each ramped
/// over minimum_ramp_time and relaxed the same way; in general non-symmetric. On failure
/// returns the failed probe's result.
RveUpdateResult
probe_rve_tangent(const RveUpdateParameters &p, const PeriodicRveState &base, Matrix3 &tangent);

/// Condensed tangent of MODEL.md §9 at `base` (no relaxation): the linearised contact
/// network statically condensed onto the cell strain. Falls back to probe_rve_tangent()
/// with the reason in the message when the grain stiffness is singular. With
/// `condensation`, the condensation's own result (its counts, and why it failed) is copied
/// there.
RveUpdateResult condensed_rve_tangent(const RveUpdateParameters &p,
                                      const PeriodicRveState    &base,
                                      Matrix3                   &tangent,
                                      CondensedTangentResult    *condensation = nullptr);

/// The tangent of p.tangent_method at `base`.
RveUpdateResult
rve_tangent(const RveUpdateParameters &p, const PeriodicRveState &base, Matrix3 &tangent);

/// The stiffness of a clone of `base` with friction μ = +∞ (no sliding): the elastic
/// stiffness of MODEL.md §7's cross-check. With p.tangent_method = condensed it is the
/// condensation of the all-sticking contact network (no DEM step; the probes when the
/// condensation fails), otherwise the probes.
RveUpdateResult
elastic_rve_tangent(const RveUpdateParameters &p, const PeriodicRveState &base, Matrix3 &tangent);
} // namespace dem
