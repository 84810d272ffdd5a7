#pragma once
/// Control of a deformable periodic cell (MODEL.md §3): strain control (prescribed
/// strain ramp), stress control (first-order servo on the cell stress) and mixed control
/// (each of the components xx, yy, xy either way; the stress-controlled components get a
/// feed-forward of the strained ones through a coupling measured by a pilot ramp on a clone
/// or estimated from a cell stiffness, and adapted online). The cell
/// matrix follows H(t) = (I + E(t)) H0 with E symmetric (no cell rotation), so the cell
/// strain ε = sym(H H0⁻¹) − I is exactly E.

#include "assembly.h"
#include "homogenization.h"

#include <Eigen/Core>

#include <array>
#include <string>

namespace dem
{
/// Independent components of the symmetric cell strain/stress, in the code's x, y axes.
enum CellComponent
{
  cell_xx = 0,
  cell_yy = 1,
  cell_xy = 2
};

enum class CellControlMode
{
  strain, ///< E_c follows a linear ramp to its target over the ramp time
  /// Servo with feed-forward: Ė_c = Σ_k A_ck Ė_k + e_c/(K τ), e_c = σ_target − σ_c, the sum
  /// over the strain-controlled components k, |Ė_c| ≤ max_strain_rate (see CellServoParameters)
  stress
};

/// Stiffness of the cell in its control components: D_ck = ∂σ_c/∂E_k [Pa] (c, k in
/// CellComponent order; E_xy is the tensor shear, so D_c,xy = 2 C_c,xy of a Voigt tangent C).
using CellStiffness = Eigen::Matrix3d;

/// D of a Voigt tangent C (σ_xx, σ_yy, σ_xy against ε_xx, ε_yy, γ_xy): D_c,xy = 2 C_c,xy.
CellStiffness cell_stiffness_from_voigt(const Eigen::Matrix3d &voigt_tangent);

/// Parameters of the stress servo.
struct CellServoParameters
{
  /// K: stiffness scale of the servo [Pa]; a value at or above the sample's modulus avoids
  /// overshoot. Default: kn of MODEL.md's table.
  double stiffness = 160e6;
  /// τ: time constant of the servo [s]. Default 100 ts = 2.5 ms (ts = √(ρℓ²/kn)), long
  /// compared with the wave transit time of RVEs of up to ~20×20 grains.
  double time_constant = 2.5e-3;
  /// Upper bound of the servo strain rate [1/s].
  double max_strain_rate = 2.0;
  /// τ_a/τ: adaptation time of the feed-forward coupling A (Ė_S = A Ė_K), corrected online
  /// while straining as dA_c·/dt = e_c/(K τ τ_a) Ė_Kᵀ/|Ė_K|²; 0 keeps A fixed. A starts from
  /// measure_coupling(), set_stiffness_estimate() or zero. **choice:** 4 (dem/README.md).
  double adaptation_ratio = 4;

  void validate() const;
};

/// Servo for mixed control along a strain path (constant-lateral-pressure paths of
/// MODEL.md §7): K = 32 MPa, τ = 0.1 ms = 4 ts, τ_a = 4 τ; a first ramp starts from
/// PeriodicCellControl::measure_coupling(). **choice:** K ≈ the cell modulus of the prepared
/// 10×10 samples, not kn; the measured servo errors are in dem/README.md.
inline CellServoParameters mixed_control_servo()
{
  return CellServoParameters{32e6, 1e-4, 2.0, 4.0};
}

/// Stop criterion of a relaxation (MODEL.md §4), relative to a stress scale σ_ref (for an
/// envelope probe σ_ref = |dσ|).
struct RelaxationCriteria
{
  double stress_scale = 16.0; ///< σ_ref [Pa]
  /// Stress-controlled components within stress_tolerance·σ_ref of their targets.
  double stress_tolerance = 0.01;
  /// Fluctuation kinetic energy of the grains in contact (rattlers excluded) below
  /// kinetic_tolerance · V σ_ref²/kn (the elastic energy scale of a
  /// stress change σ_ref in a cell of area V).
  double kinetic_tolerance = 0.01;
  /// Unbalanced-force ratio below this.
  double unbalanced_tolerance = 1e-3;
  long   check_interval       = 50;     ///< steps between checks
  long   max_steps            = 400000; ///< give up after this many steps

  void validate() const;
};

struct RelaxationResult
{
  bool       converged        = false;
  long       steps            = 0;
  double     kinetic_energy   = 0; ///< [J/m]
  double     kinetic_scale    = 0; ///< V σ_ref²/kn [J/m]
  double     unbalanced_ratio = 0;
  double     stress_error     = 0; ///< [Pa]
  StepResult step;                 ///< failure of the integration, if any
  /// Not relaxed, and period_two_oscillation() found a grain chattering (its diagnosis is in
  /// the message): an artefact of Gear's time integration, not a property of the packing.
  bool        chatter = false;
  std::string message;
};

/// Drives the periodic cell of an assembly. Copyable: cloning the controller together with
/// its assembly gives an independent, bit-identical continuation.
class PeriodicCellControl
{
public:
  /// Starts from the assembly's current cell as reference H0 (E = 0).
  explicit PeriodicCellControl(const Assembly &a, const CellServoParameters &servo = {});

  /// Strain control of component c: ramp E_c linearly from its current value to `target`
  /// (engineering shear for xy: E_xy = ε_xy, the tensor component) over `ramp_time` [s].
  void set_strain_target(CellComponent c, double target, double ramp_time);
  /// Stress control of component c towards σ_c = target [Pa] (tension positive).
  void set_stress_target(CellComponent c, double target);
  /// All three components stress-controlled to the given tensor.
  void set_stress_target(const Mat2 &sigma);
  /// Estimate of the cell stiffness for the feed-forward of mixed control (e.g.
  /// cell_stiffness_from_voigt() of a probe tangent of periodic_rve.h); the coupling
  /// restarts from it. For the start of a first ramp measure_coupling() is the better start
  /// (figures there).
  void set_stiffness_estimate(const CellStiffness &d);
  /// Current feed-forward coupling A_ck = ∂E_c/∂E_k (stress-controlled c, strained k).
  const CellStiffness &coupling() const { return coupling_; }
  /// Measures the feed-forward coupling of mixed control before a ramp (a pilot ramp): on
  /// clones of `a` and of this control, the running ramps of the strained components K go on
  /// at their own rates for their first `pilot_strain` (of the largest |ΔE_k|; the whole
  /// ramp if that is shorter), then the clone relaxes under the mixed control by `criteria`;
  /// the coupling restarts from the secant A = ΔE_S ΔE_Kᵀ/|ΔE_K|² of that increment (exact
  /// for one strained component; for several, exact along the ramp's direction, which is
  /// all the feed-forward uses) and adapts online from there. `a` and this control's
  /// strains are not changed. Returns the pilot's relaxation; the coupling is unchanged if
  /// it did not converge. Throws std::logic_error without a running ramp or without a
  /// stress-controlled component, ParameterError for pilot_strain ≤ 0.
  ///
  /// What dominates the start of a first ramp is the error ΔA of the starting coupling: it
  /// leaves a servo error of about K τ ΔA Ė_K (K τ = 16 kPa·s with K = kn = 160 MPa, so
  /// 13 Pa for ΔA = 0.4 at 2·10⁻³ /s) that the adaptation removes over a few ms; the jump
  /// of the strain rate at the start is not: a half-cosine rise of the rate over 1 | 3 ms
  /// (plateau raised to end on time) gave, at 2·10⁻³ /s with A from the end of the ramp,
  /// 0.165 | 0.140 Pa instead of 0.139 on seed 1 and 0.115 | 0.090 instead of 0.102 on
  /// seed 3, and with A from zero 4.01 | 2.78 instead of 4.11 Pa on seed 1, so the ramps
  /// stay linear.
  /// **choice:** a pilot on the sample itself, not a tangent: the start needs A of this
  /// loading direction (which contacts slide depends on it), and neither the probe tangent
  /// (probes along +e_j) nor the condensed tangent of condensed_tangent.h (sliding contacts
  /// slide both ways; with μ = ∞ none slides) gives it. Prepared 10×10 samples of seeds 1
  /// and 3, σ_xx = −p0 and σ_xy = 0 held, E_yy ramped by −10⁻⁴ (A_xx,yy, A_xy,yy adapted by
  /// the end of the ramp: −0.381, 0.030 and −0.184, 0.166), servo K = 160 MPa, τ = 0.1 ms;
  /// largest window mean of 400 steps of |σ_S − target| over the whole ramp at
  /// 4·10⁻⁴ /s | 2·10⁻³ /s [Pa], seed 1; seed 3:
  /// - A from zero: 0.839 | 4.109; 0.415 | 2.002
  /// - A from the probe tangent (A = −0.281, −0.061; −0.428, −0.064): 0.254 | 1.190;
  ///   0.636 | 3.247
  /// - A from the condensed tangent (−0.407, 0.008; −0.505, −0.049): 0.066 | 0.316;
  ///   0.822 | 4.171; with μ = ∞ (−0.058, −0.030; −0.164, 0.082): 0.719 | 3.514; 0.138 | 0.728
  /// - A from the end of the same ramp (the best fixed start): 0.038 | 0.139; 0.051 | 0.102
  /// - A from this pilot, pilot_strain = 10⁻⁵ (A = −0.380, 0.034; −0.177, 0.159 at
  ///   4·10⁻⁴ /s): 0.036 | 0.095; 0.039 | 0.102
  /// - the same with K = 32 MPa (mixed_control_servo()): 0.008 | 0.035; 0.010 | 0.026.
  /// The pilot costs 10600 and 10100 steps at 4·10⁻⁴ /s (10 % of the ramp), 2450 and 2200
  /// at 2·10⁻³ /s (12 %). With K = 160 MPa, pilots of 2·10⁻⁶ and 3·10⁻⁵ give 0.036–0.130 Pa;
  /// a second pilot from the first one's A, or a pilot started from the condensed tangent,
  /// gives the same A to 10⁻³; a pilot ramped faster than the ramp (10⁻⁵ over 100 steps)
  /// misses A_xy,yy by 0.13 on seed 1 (dynamic sliding), hence the ramp's own rate.
  RelaxationResult
  measure_coupling(const Assembly &a, double pilot_strain, const RelaxationCriteria &criteria);

  /// Replaces the servo parameters (validated), e.g. a preparation servo by a probe servo.
  void set_servo(const CellServoParameters &servo)
  {
    servo.validate();
    servo_ = servo;
  }
  const CellServoParameters &servo() const { return servo_; }

  CellControlMode mode(CellComponent c) const { return mode_[c]; }
  double          stress_target(CellComponent c) const { return stress_target_[c]; }
  /// Current cell strain E = sym(H H0⁻¹) − I (small-strain measure of MODEL.md §3).
  Mat2 strain() const;
  /// Largest |σ_c − target| over the stress-controlled components [Pa] (0 if none).
  double stress_error(const Assembly &a) const;
  /// True while a strain ramp is running.
  bool ramping() const;
  /// Reference cell H0.
  const Mat2 &reference_cell() const { return h0_; }
  /// Resets the reference to the current cell (E = 0) keeping the modes and targets.
  void reset_reference(const Assembly &a);

  /// Updates the cell of `a` to time t + dt and its velocity gradient, adds the change of
  /// the homogeneous velocity field (ΔL x) to the grain velocities, then advances `a` by
  /// one step.
  StepResult step(Assembly &a);
  /// Runs n steps of step(a), stopping at the first failure.
  StepResult run(Assembly &a, long n);

  /// Appends the complete controller state to `out`, field by field (doubles as IEEE
  /// binary64, modes and flags as int32, host byte order), for checkpoints that continue
  /// bit-identically. load_state() reads it back.
  void save_state(std::string &out) const;
  /// Restores a state written by save_state() from `in` at `offset`, which is advanced.
  /// Throws std::runtime_error when the bytes are too short or hold an invalid mode.
  void load_state(const std::string &in, std::size_t &offset);

private:
  CellServoParameters            servo_;
  Mat2                           h0_;
  std::array<double, 3>          strain_{}; ///< E_xx, E_yy, E_xy
  std::array<CellControlMode, 3> mode_{
      {CellControlMode::strain, CellControlMode::strain, CellControlMode::strain}};
  std::array<double, 3> ramp_start_{};                           ///< E_c at the start of the ramp
  std::array<double, 3> ramp_target_{};                          ///< E_c at its end
  std::array<double, 3> ramp_elapsed_{};                         ///< [s]
  std::array<double, 3> ramp_time_{};                            ///< [s], 0 when no ramp
  std::array<double, 3> stress_target_{};                        ///< [Pa]
  CellStiffness         stiffness_      = CellStiffness::Zero(); ///< D estimate [Pa]
  bool                  has_stiffness_  = false;
  CellStiffness         coupling_       = CellStiffness::Zero(); ///< A [-]
  int                   coupling_modes_ = -1; ///< stress-controlled set of A (bits)

  int stress_mask() const;
  /// Recomputes A = −D_SS⁻¹ D_SK for the current modes (zero without an estimate).
  void reset_coupling();
};

/// Mean |net force| on the grains divided by the mean |contact force| (unbalanced-force
/// ratio; 0 for an assembly without contacts).
double unbalanced_force_ratio(const Assembly &a);

/// Diagnosis of a relaxation that does not settle: if the grain with the largest
/// fluctuation kinetic energy oscillates with a period of two time steps (checked over two
/// steps of clones of `a` and `control`), a message naming it and its sliding contacts;
/// empty otherwise.
std::string period_two_oscillation(const Assembly &a, const PeriodicCellControl &control);

/// Relaxes a periodic assembly under its cell control until the criteria hold (checked
/// every check_interval steps, after any running strain ramp has ended). A failure message
/// includes period_two_oscillation() when it finds one.
RelaxationResult
relax(Assembly &a, PeriodicCellControl &control, const RelaxationCriteria &criteria);
} // namespace dem
