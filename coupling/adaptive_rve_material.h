#pragma once
/// Per-point model choice with error control (MODEL.md §9; coupling/README.md, "Adaptive model
/// choice"): a quadrature point runs its DEM RVE only where the DEM is needed, and a surrogate
/// elsewhere (its measured secant stiffness, or its own μ = ∞ tangent inside its elastic
/// domain), with an audit of the surrogate against the DEM.

#include "dem_rve_material.h"

#include "fem/material.h"

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace coupling
{
/// The reduced model of a surrogate point (AdaptivityParameters::surrogate).
enum class SurrogateKind
{
  /// σ = σ_c + C_e Δε with the RVE's μ = ∞ tangent at its DEM state (issue 15's option 2):
  /// the elastic domain; a rising stress ratio beyond the point's yield estimate ends it
  elastic,
  /// σ = σ_c + S Δε with the point's measured secant stiffness S: its consistent tangent
  /// corrected (Broyden) by each DEM increment and each audit so that S ΔE = Δσ_DEM for the
  /// last one (issue 15's option 1, tangent reuse, as a law); an increment that turns away
  /// from the last DEM increment ends it
  secant,
  /// σ = σ_c + C_t Δε with the consistent tangent C_t of the point's last DEM run (issue 15's
  /// option 1, tangent reuse); with Correction::surrogate each run's tangent is also the
  /// stiffness of the correction after it, so that repeated runs iterate as the plain
  /// coupling's Newton does, on the points that move
  tangent
};

/// The entry text of a surrogate kind ("elastic", "secant", "tangent").
const char *to_string(SurrogateKind kind);

/// The correction of a converged step (AdaptivityParameters::correction).
enum class Correction
{
  none,      ///< the step commits the surrogate's response
  surrogate, ///< the DEM at the converged strain, the surrogate for Newton's correction
  /// the point runs its DEM for the rest of the step from the converged strain on (each
  /// evaluation one ramp from its DEM state, as a DEM point's); the first audits the surrogate
  dem
};

/// The entry text of a correction ("none", "surrogate", "dem").
const char *to_string(Correction correction);

/// Parameters of AdaptiveRveMaterial (subsection "Adaptivity" of a `fedem run` .prm; plain
/// struct, validate() names the offending entry).
struct AdaptivityParameters
{
  /// The error tolerance ε_a [-]: the largest error of the surrogate accepted by the audit,
  /// and (halved: the hysteresis) the largest elastic-predictor error of a DEM step after
  /// which the point may leave the DEM, as a fraction of the point's own stress change
  /// |Δσ| since its last DEM state (Euclidean norm of the Voigt vector), or of stress_floor
  /// times the pressure p where that is larger.
  double tolerance = 0.1;
  /// The floor of the error's scale |Δσ| as a fraction of p [-], in (0, 1]: a point whose
  /// stress hardly changes is measured against the RVE's own stress scatter, not against a
  /// vanishing increment.
  double stress_floor = 1e-3;
  /// Fraction of the surrogate points also run through the DEM at the start of each load
  /// step (chosen by a hash of the point key and its step count: the same points for any
  /// thread count, partition or restart) [-], in [0, 1].
  double audit_fraction = 0.125;
  /// The stress ratio η = q/p (Mohr radius over pressure) up to which a point whose DEM has
  /// not yet shown its own yield is trusted to respond elastically [-]. A DEM step that
  /// responds elastically raises the point's estimate to its η; an inelastic one sets it to
  /// its η (the current loading surface).
  double yield_stress_ratio = 0.2;
  /// Largest norm of the strain the surrogate may skip before the point returns to the DEM
  /// (Voigt, γ_xy engineering) [-].
  double maximum_skipped_strain = 5e-3;
  /// Consecutive elastic DEM steps (predictor error at most tolerance/2) before a point
  /// leaves the DEM [-], at least 1.
  unsigned int  entry_steps = 1;
  SurrogateKind surrogate   = SurrogateKind::secant;
  /// Secant surrogate: the smallest cosine between Δε and the last DEM increment of the
  /// point for which the surrogate holds [-], in [-1, 1].
  double minimum_direction_cosine = 0.9;
  /// What a surrogate point does once Newton has converged on it (Correction): nothing, or
  /// run its DEM once at the converged strain Δε* (its RVE ramped over the skipped strain and
  /// Δε* in one update) and let Newton iterate on, with σ = σ_DEM + C (Δε − Δε*) (surrogate)
  /// or with its DEM, each evaluation one ramp from its DEM state (dem). The DEM run audits the
  /// surrogate: an error above `tolerance` sends the point to the DEM for the next step.
  Correction correction = Correction::none;
  /// Correction::surrogate: the most DEM runs of a surrogate point per load step [-], at
  /// least 1. After the first, Newton converges on σ_DEM + S' (Δε − Δε*) (S' the secant
  /// corrected by the DEM ramp, S' ΔE* = Δσ_DEM, a quasi-Newton step per point; or the run's
  /// tangent, SurrogateKind::tangent) and the point runs its DEM again, in one ramp from its
  /// DEM state to the new Δε, while that moved Δε by more than `correction_threshold` of the
  /// ramp; the step is accepted when no point moved so far (its residual then is that of the
  /// DEM stresses) or every point that moved has run this many (its correction then stands:
  /// measured on the main job, sending such a point to the DEM for the rest of the step cost
  /// more, coupling/README.md).
  unsigned int maximum_corrections = 1;
  /// The move |Δε − Δε*| / |E_c − E_s + Δε*| after which a corrected point runs its DEM again
  /// [-], in [0, 1e3]; 0: any move.
  double correction_threshold = 0.;
  /// Correction::surrogate: the stiffness C' of σ_DEM + C' (Δε − Δε*) after a DEM run: the
  /// secant corrected by the run (Broyden, C' ΔE* = Δσ_DEM; false), or the run's consistent
  /// tangent (true: the plain coupling's Newton tangent, so that repeated runs iterate as its
  /// Newton does, on the points that move; measured on the main job the secant's per-point
  /// quasi-Newton diverges before the peak, coupling/README.md). Always true with
  /// SurrogateKind::tangent.
  bool correction_tangent = false;
  /// A rejected attempt of a step (a step cut) is retried with every point in the DEM (the
  /// plain coupling for that step; true), or with the model choice as before (false).
  bool retry_in_dem = false;

  /// Throws dem::ParameterError naming the entry, its value and the allowed range.
  void validate() const;
};

/// The model a quadrature point ran for its committed state (the `model` output).
enum class PointModel : std::uint8_t
{
  dem       = 0, ///< the DEM RVE update
  surrogate = 1  ///< σ = σ_c + C Δε with the surrogate's stiffness C (SurrogateKind)
};

/**
 * A DEM RVE material with per-point model choice (MODEL.md §9; coupling/README.md, "Adaptive model
 * choice"). Wraps a DemRveMaterial (the point's RVE, whose committed state is the last *DEM state*,
 * at strain E_s and stress σ_s) and adds the committed stress σ_c, the strain skipped since
 * the DEM state (E_c − E_s) and the model of the committed step.
 *
 * Per load step the model is chosen at the step's first evaluate() (the solver's Δε = 0
 * pass, run in parallel):
 *  - a surrogate point chosen by the audit runs its RVE over the skipped strain in one ramp;
 *    if |σ_DEM − σ_c| > ε_a · max(|σ_DEM − σ_s|, f p) it returns to the DEM for this
 *    step (the response is σ_DEM: the FE re-equilibrates it), its yield estimate drops to
 *    the η of its DEM state and its entry tolerance is halved; otherwise the step's
 *    surrogate starts from σ_DEM (evaluate(Δε = 0) returns it, so the FE re-equilibrates the
 *    surrogate's error within the step) and the audited state becomes its DEM state at
 *    commit;
 *  - a DEM point becomes a surrogate point after `entry_steps` consecutive DEM steps whose
 *    elastic-predictor error |Δσ_DEM − C_e ΔE| / max(|Δσ_DEM|, f p) was at most ε_a/2.
 *
 * A surrogate evaluation returns σ = σ_c + C Δε and tangent C (C_e, or the secant S), with
 * no DEM step, while the indicator holds: the skipped strain stays below
 * maximum_skipped_strain, the pressure stays positive, and (elastic) the stress ratio either
 * does not rise (unloading, inside the point's loading surface) or stays below the point's
 * yield estimate, or (secant) Δε keeps the direction of the last DEM increment within
 * minimum_direction_cosine. When it fails the point runs
 * the DEM for the rest of the step (sticky within the step, so Newton sees one law per
 * point): a copy of its RVE is ramped over the skipped strain in one update (lazy
 * resynchronisation: its RVE state stays consistent with its strain), once per step, and
 * each evaluation of the step ramps that copy by Δε.
 *
 * What the surrogate misses (coupling/README.md): plasticity inside the estimated elastic
 * domain (sliding at η below the estimate, which the audit catches only on the audited
 * points and only after the step), the change of the contact network over the skipped
 * strain (C_e is that of the DEM state), and the RVE's void ratio, fabric and sliding
 * fraction, which stay those of the DEM state.
 *
 * Deterministic: the choice depends on the point's own state and key only.
 */
class AdaptiveRveMaterial : public fem::Material
{
public:
  /// The RVE `rve` (its committed state is the point's DEM state) with adaptivity `p`
  /// (validated); the point starts in the DEM.
  AdaptiveRveMaterial(std::unique_ptr<DemRveMaterial> rve, const AdaptivityParameters &p);

  std::unique_ptr<fem::Material> clone() const override;
  /// The RVE's clone_for_point, wrapped with the same adaptivity.
  std::unique_ptr<fem::Material> clone_for_point(std::uint64_t           point_key,
                                                 const dealii::Point<2> &position) const override;
  std::string                    name() const override { return "dem_rve"; }

  void       set_initial_stress(const fem::Voigt &stress, double stress_zz) override;
  fem::Voigt committed_stress() const override { return stress_; }

  fem::MaterialResponse evaluate(const fem::Voigt &strain_increment,
                                 fem::TangentKind  tangent) override;
  void                  commit() override;
  void                  rollback() override;
  /// With a correction (AdaptivityParameters::correction), a surrogate point not yet corrected
  /// in this step: the next evaluate() runs its DEM at that increment (true).
  bool correct_converged_trial() override;
  bool has_symmetric_tangent() const override { return false; }

  /// The RVE's state bytes, then the model, σ_c, the skipped strain, the yield estimate, the
  /// entry tolerance, the elastic-step count and the step count: the model map is part of
  /// the checkpoint and a restart continues bit-identically.
  void save_committed_state(std::string &out) const override;
  void load_committed_state(const std::string &in) override;

  /// The RVE's outputs with σ, p, q and shear_strain of the committed state (σ_c and the
  /// total strain; void ratio, coordination, sliding fraction and fabric are those of the
  /// DEM state), then `model` (0 DEM, 1 surrogate) and `skipped_strain` (its norm).
  std::vector<std::string> output_names() const override;
  std::vector<double>      output_values() const override;
  std::vector<std::string> write_snapshot(const std::string &prefix) const override;

  /// The RVE's work statistics, with reduced_points = 1 on a surrogate point and the audits.
  fem::MaterialStatistics statistics() const override;
  /// The RVE's keys and the adaptivity's (coupling/README.md): model "adaptive",
  /// adaptivity_tolerance, audit_fraction, dem_steps, surrogate_points (per step), audits,
  /// audit_failures, audit_max_error (null without audits).
  fem::SummaryEntries summary_entries(const fem::MaterialRunTotals &totals) const override;

  const DemRveMaterial       &rve() const { return *rve_; }
  const AdaptivityParameters &adaptivity() const { return parameters_; }
  PointModel                  model() const { return model_; }
  /// Strain skipped by the surrogate since the DEM state, Voigt [-].
  const fem::Voigt &skipped_strain() const { return skipped_; }
  /// The point's yield estimate η_y [-].
  double yield_estimate() const { return yield_ratio_; }
  /// Elastic-predictor error |Δσ_DEM − C_e ΔE| / max(|Δσ_DEM|, f p) of the last committed
  /// DEM step [-] (NaN before the first).
  double predictor_error() const { return predictor_error_; }
  /// The model of the trial state of the last evaluate().
  PointModel trial_model() const { return step_model_; }

private:
  /// Chooses the step's model at its first evaluate() (the audit included).
  void open_step();
  /// The DEM state at the committed strain E_c: the RVE itself when nothing was skipped,
  /// else a copy ramped over the skipped strain (once per step; nullptr with `failure` set
  /// when that update fails).
  DemRveMaterial *synced(fem::MaterialResponse &failure);
  /// The synced copy, if any, becomes the RVE (its ramp feeds the secant).
  void adopt_synced();
  /// Whether σ_c + C Δε stays inside the indicator.
  bool surrogate_holds(const fem::Voigt &strain_increment, const fem::Voigt &stress) const;
  /// The surrogate's stiffness C (C_e of the DEM state, or the secant S); false when there is
  /// none (no secant yet, or C_e's probes failed).
  bool surrogate_stiffness(DemRveMaterial &at, fem::VoigtMatrix &c) const;
  /// Records an audit of the surrogate's `predicted` stress against the DEM's `dem_stress`
  /// (both from the DEM state): its error, and a pass or a failure against the tolerance.
  void record_audit(const fem::Voigt &dem_stress, const fem::Voigt &predicted);
  /// The DEM response to the skipped strain plus Δε from the DEM state.
  fem::MaterialResponse evaluate_dem(const fem::Voigt &strain_increment, fem::TangentKind kind);
  /// The DEM at the converged increment Δε* (correct_converged_trial): the RVE ramped over
  /// the skipped strain and Δε* into base_; its stress is the surrogate's new start.
  fem::MaterialResponse correct(const fem::Voigt &strain_increment);

  AdaptivityParameters            parameters_;
  std::unique_ptr<DemRveMaterial> rve_;

  // committed state
  PointModel   model_ = PointModel::dem;
  fem::Voigt   stress_;              ///< σ_c [Pa]
  fem::Voigt   skipped_;             ///< E_c − E_s [-]
  double       yield_ratio_     = 0; ///< η_y [-]
  double       entry_factor_    = 1; ///< entry tolerance factor, halved by each failed audit
  unsigned int elastic_steps_   = 0;
  double       predictor_error_ = std::numeric_limits<double>::quiet_NaN();
  std::optional<fem::VoigtMatrix> secant_; ///< S of SurrogateKind::secant, C_t of tangent
  fem::Voigt                      last_dem_increment_; ///< ΔE of the last DEM state change
  std::uint64_t                   steps_     = 0;      ///< committed steps (the audit's hash)
  std::uint64_t                   point_key_ = 0;

  // the open step
  bool                            step_open_    = false;
  PointModel                      step_model_   = PointModel::dem;
  bool                            audit_passed_ = false, audit_failed_ = false;
  double                          audit_error_ = 0;
  fem::Voigt                      trial_stress_, trial_increment_;
  fem::Voigt                      step_stress_;        ///< σ the surrogate starts from this step
  std::optional<fem::VoigtMatrix> trial_tangent_;      ///< of the last DEM evaluation
  bool             correction_pending_ = false;        ///< the next evaluate() runs correct()
  bool             corrected_          = false;        ///< base_ is the DEM state at E_c + Δε*
  fem::Voigt       corrected_increment_;               ///< Δε*
  unsigned int     corrections_  = 0;                  ///< DEM runs of the open step's correction
  bool             retry_in_dem_ = false;              ///< rolled back: the retry runs the DEM
  fem::VoigtMatrix corrected_stiffness_;               ///< C of the correction
  fem::VoigtMatrix corrected_secant_;                  ///< the secant corrected by its runs
  std::unique_ptr<DemRveMaterial> base_;               ///< the synced copy of this step
  fem::MaterialResponse           base_response_;      ///< of its ramp
  unsigned long long              discarded_work_ = 0; ///< DEM steps of dropped copies

  // statistics (since construction or restart)
  unsigned long long audits_ = 0, audit_failures_ = 0;
  double             audit_max_error_ = 0;
};
} // namespace coupling
