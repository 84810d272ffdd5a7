#pragma once
/// The update protocol of a coupling RVE update (MODEL.md §4 "faster relaxation scheme",
/// §9): integrator and dt as a fraction of the sample's critical dt, a ramp at a target
/// inertial number, the affine start of the ramp, relaxation by viscous damping, Cundall's
/// local non-viscous damping or FIRE, and a stop criterion relative to the update's own
/// stress increment. Only the relaxed end state of an update is used, so the route there is
/// free; the thesis experiments keep their Gear integrator and dt.

#include "periodic_cell.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dem
{
/// Relaxation of the protocol.
enum class RelaxationScheme
{
  viscous, ///< the contact damping of MODEL.md §2 alone
  local,   ///< plus Cundall's local non-viscous damping, F_k −= α |F_k| sign(v_k) per DOF
  fire     ///< FIRE (Bitzek et al. 2006) after the ramp; the ramp as `viscous`
};

/// "viscous", "local", "fire".
const char *to_string(RelaxationScheme scheme);
/// Inverse of to_string(); throws ParameterError naming `entry` for other text.
RelaxationScheme parse_relaxation_scheme(const std::string &entry, const std::string &text);

/// FIRE parameters (Bitzek et al. 2006, their defaults). The time step starts at the
/// protocol's dt and is bounded by dt_max_factor times it.
struct FireParameters
{
  double alpha_start   = 0.1;
  double f_alpha       = 0.99;
  double f_increase    = 1.1;
  double f_decrease    = 0.5;
  long   n_min         = 5;
  double dt_max_factor = 1.0;

  void validate() const;
};

/// Status of a protocol update.
enum class ProtocolStatus
{
  converged,     ///< stress window and unbalanced-force ratio both met
  stagnated,     ///< the stress window met for stagnation_checks checks, the force ratio not
  not_converged, ///< max_steps reached
  failed         ///< a DEM step failed
};

/// Parameters of the update protocol (plain struct; validate() names the offending entry).
struct UpdateProtocol
{
  /// "gear", "gear-3/20" or "verlet"; empty keeps the sample's integrator.
  std::string integrator = "verlet";
  /// Overlap computation of the update ("walk" or "sutherland-hodgman", SimulationParameters::
  /// clip); empty keeps the sample's. The walk gives the same overlaps within 1e-12 in ≈ 0.7
  /// of the clip's time (bench/README.md, "The walk clip").
  std::string clip = "walk";
  /// dt as a fraction of critical_time_step() of the sample at the start of the update;
  /// 0 keeps the sample's dt.
  double dt_fraction = 0.8;
  /// Inertial number of the ramp, I = γ̇ d √(ρ/p) (inertial_strain_rate()).
  double inertial_number = 3e-4;
  /// Shortest ramp [steps].
  long             minimum_ramp_steps = 20;
  RelaxationScheme scheme             = RelaxationScheme::fire;
  /// α of the local damping [-], in [0, 1).
  double         local_damping = 0.7;
  FireParameters fire;
  /// Stop: |σ − σ one check earlier| ≤ stress_tolerance · max(|Δσ|, stress_floor · p)
  /// (Frobenius norms; Δσ = σ − σ at the start of this update, p = the start pressure) …
  double stress_tolerance = 1e-2;
  double stress_floor     = 1e-4;
  /// … and the unbalanced-force ratio of the non-rattlers (unbalanced_force_ratio_no_rattlers)
  /// ≤ force_tolerance.
  double force_tolerance = 1e-2;
  /// Stagnated: the stress window met at this many consecutive checks, the force ratio not.
  long stagnation_checks = 4;
  long check_interval    = 25;    ///< steps between checks
  long max_steps         = 20000; ///< ramp and relaxation steps of one (sub-)ramp's update
  /// A ramp that alone would take max_steps or more (a large increment, a low pressure) is
  /// run as n = ⌈ramp steps / (max_steps / 2)⌉ equal sub-ramps along the same straight
  /// strain path, each relaxed by the criterion above before the next, within its own
  /// max_steps; n > max_sub_ramps is not_converged at once (no step run). 1 (the presets'):
  /// no sub-ramps, the ramp runs into the budget (coupling/README.md, "Protocol": what they
  /// cost and where they are needed).
  long max_sub_ramps = 1;

  void validate() const;
};

/// Named presets (measured in bench/README.md, "update protocol"): "fast" = the defaults
/// above, the cheapest point at ≤ 0.5 % error of the 400-grain front; "accurate" = Verlet
/// at 0.8, I = 3e-5, viscous, stress tolerance 1e-3 (the front's point at ≤ 0.05 %);
/// "reference" = the reference of `rve update-pareto` (Gear at the sample's dt, I = 2.5e-5,
/// viscous, tolerances 1e-5 and 1e-4). "legacy" is not a protocol (the coupling's ramp at a
/// fixed strain rate with the relaxation of RelaxationCriteria).
UpdateProtocol protocol_preset(const std::string &name);

/// Outcome of one protocol update.
struct ProtocolResult
{
  ProtocolStatus status           = ProtocolStatus::converged;
  long           steps            = 0; ///< ramp + relaxation
  long           ramp_steps       = 0;
  double         stress_change    = 0; ///< last |σ − σ one check earlier| [Pa]
  double         stress_increment = 0; ///< |Δσ| of the update [Pa]
  double         force_ratio      = 0; ///< unbalanced-force ratio of the non-rattlers
  double         time_step        = 0; ///< dt of the update [s]
  std::string    message;
};

/// Strain rate γ̇ = I / (d √(ρ/p)) of an inertial number I for grains of mean diameter d
/// [m], density ρ [kg/m³] at pressure p [Pa] (GDR MiDi 2004).
double
inertial_strain_rate(double inertial_number, double diameter, double density, double pressure);

/// Mean equal-area diameter of the grains [m].
double mean_grain_diameter(const Assembly &a);

/// Critical time step of an integrator for a system of stiffness k and mass m per DOF: the
/// undamped oscillator ω = √(k/m) is stable for ω dt < 2 with velocity Verlet; for Gear the
/// limit is that times 0.197/0.530, the ratio of the limits measured by dem_bench on a
/// packing (bench/README.md).
double critical_time_step(const std::string &integrator, double stiffness, double mass);

/// Critical time step of the assembly (the stiffest contacts against the lightest grain):
/// per grain k_i = Σ (kn |C|/Lc + kt) over its contacts, doubled (Gershgorin bound of the
/// two-body mode), and critical_time_step(integrator, 2 k_i, m_i) minimised over the grains.
/// Infinite without contacts.
double critical_time_step(const Assembly &a, const std::string &integrator);

/// Unbalanced-force ratio without rattlers: mean |net force| over the grains with at least
/// two contacts, divided by the mean |contact force| (0 without such grains).
double unbalanced_force_ratio_no_rattlers(const Assembly &a);

/// Frobenius norm of the symmetric stress of Voigt (σ_xx, σ_yy, σ_xy).
double voigt_stress_norm(const Eigen::Vector3d &sigma);

/// Cundall's local non-viscous damping as a force field (MODEL.md §4): F_k −= α |F_k|
/// sign(v_k) for the x, y and rotation DOFs of every grain, v the fluctuation velocity
/// (v − L (x − x̄), ω − spin of L). Must be the assembly's last force field.
class LocalDamping final : public ForceField
{
public:
  explicit LocalDamping(double alpha);
  std::unique_ptr<ForceField> clone() const override
  {
    return std::make_unique<LocalDamping>(*this);
  }
  std::string     name() const override { return "local_damping"; }
  void            add_forces(const Assembly &assembly, std::vector<double> &force) override;
  ForceFieldState state() const override;
  void            restore(const ForceFieldState &state) override;

private:
  double alpha_;
};

/// FIRE velocity update after a step (Bitzek et al. 2006), on the grains' velocities in
/// units (v_x, v_y, ω R) and forces (F_x, F_y, T/R), R the equal-area radius: P = F·v; if
/// P > 0, v ← (1 − α) v + α |v| F̂ and, after n_min such steps, dt ← min(f_inc dt, dt_max),
/// α ← f_α α; otherwise v ← 0 (with the higher derivatives of the integrator), dt ← f_dec dt,
/// α ← α_start. For a cell at rest (L = 0).
class FireRelaxation
{
public:
  FireRelaxation(const FireParameters &p, double dt);
  /// Applies the update to the state of `a` after a step and sets its next dt.
  void   apply(Assembly &a);
  double time_step() const { return dt_; }

private:
  FireParameters p_;
  double         dt0_, dt_, alpha_;
  long           positive_ = 0;
};

/// Ramps the cell of `state` to the strain `target_cell` (cell components E_xx, E_yy, E_xy)
/// and relaxes it by the protocol (in sub-ramps when the ramp would not fit its budget:
/// UpdateProtocol::max_sub_ramps; steps and ramp_steps are then the sums over them).
/// `start_stress` is the Voigt stress of the update's start (Δσ of the criterion). The
/// assembly keeps the protocol's integrator and dt; its higher derivatives (k ≥ 3) are
/// cleared when the integrator changes.
ProtocolResult run_protocol(const UpdateProtocol  &protocol,
                            Assembly              &a,
                            PeriodicCellControl   &control,
                            const Eigen::Vector3d &target_cell,
                            const Eigen::Vector3d &start_stress);
} // namespace dem
