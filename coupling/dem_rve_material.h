#pragma once
/// A periodic polygon-DEM RVE as the constitutive law of an FE quadrature point
/// (MODEL.md §9, issue 6): restart from the committed RVE, ramp the cell to the trial
/// strain, relax, return the homogenised stress and a finite-difference (probe) tangent.

#include "condensed_tangent_record.h"

#include "dem/periodic_rve.h"
#include "dem/relaxation.h"
#include "fem/material.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

/// FE × DEM coupling: the DEM RVE behind the fem::Material interface.
namespace coupling
{
using ProbeScheme = dem::ProbeScheme;

/// Parameters of DemRveMaterial: those of the RVE update (dem/periodic_rve.h) and the
/// initial-stress check (plain struct; validate() names the offending entry).
struct DemRveParameters : dem::RveUpdateParameters
{
  /// The coupling's default update is the protocol preset "fast" (dem::protocol_preset;
  /// coupling/README.md); use_protocol = false restores the ramp at strain_rate with the
  /// relaxation criteria of dem::RveUpdateParameters ("legacy").
  DemRveParameters()
  {
    use_protocol = true;
    protocol     = dem::protocol_preset("fast");
  }

  /// set_initial_stress() throws when the prescribed stress differs from the RVE's own by
  /// more than this times the RVE's pressure p [-].
  double initial_stress_tolerance = 1e-2;

  /// evaluate(Δε = 0) returns the committed response without DEM steps; the relaxation
  /// noise |σ(0) − σ_committed| is measured (a relaxation of a copy) at the points whose
  /// hash of (point key, committed step count) is 0 modulo this [-]; 1 = every point and
  /// step, as an evaluate(0) that relaxed every time.
  unsigned int noise_sample_interval = 16;

  /// Throws dem::ParameterError naming the entry, its value and the allowed range.
  void validate() const;
};

/// An imperfection of the boundary-value problem: the RVEs of the quadrature points inside
/// the box [x0, x1] × [y0, y1] [m] have the interparticle friction `friction` in place of the
/// contact law's μ (MODEL.md §2); their samples are those the seed policy gives, prepared at
/// μ_prep. A weaker zone from which a shear band can start.
struct WeakZone
{
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0; ///< the box [m], x0 < x1, y0 < y1
  double friction = 0.1;                 ///< μ of its RVEs [-], in [0, μ]

  /// Whether (x, y) lies in the box, its edges included.
  bool contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
  /// Throws dem::ParameterError naming the value and the allowed range.
  void validate(double contact_friction) const;
};

/**
 * DEM RVE material (MODEL.md §9), an adapter of the RVE update of dem/periodic_rve.h to
 * fem::Material. Each object owns a copy of a prepared periodic sample
 * (its assembly and cell control); the cell strain E measured from the prepared state is
 * the FE strain accumulated since the start (E_xx = ε_xx, E_yy = ε_yy, E_xy = γ_xy/2).
 *
 * evaluate(Δε): a copy of the committed RVE ramps all three cell components linearly to
 * E_committed + ΔE, relaxes under strain control to DemRveParameters::relaxation, and
 * returns σ = sym(cell_stress) in Voigt order (σ_xx, σ_yy, σ_xy), σ_zz = NaN (2D RVE).
 * The relaxed copy is the trial state; commit() adopts it, rollback() drops it.
 *
 * Tangent, TangentKind::consistent: dem::rve_tangent() of parameters.tangent_method at the
 * relaxed trial RVE. With the default TangentMethod::probe: probes of size h on copies of the
 * relaxed trial RVE, each ramped over minimum_ramp_time and relaxed the same way (3 forward or 6
 * central relaxations). It contains contact opening/closing and sliding within the probe and the
 * geometric terms, and the relaxation noise divided by h; it is in general non-symmetric.
 * TangentKind::elastic: the same probes, forward or central, at the *committed* state on a
 * copy with friction μ = +∞ (no sliding: the elastic stiffness of MODEL.md §7's
 * cross-check), computed once per committed state and cached.
 *
 * With TangentMethod::condensed the condensation and its fallback to the probes
 * (dem::condensed_rve_tangent()) are taken here, so that condensed_tangent_record() counts
 * every condensation of a consistent tangent and every fallback, by reason and step (the
 * μ = ∞ condensation of TangentKind::elastic is not counted). The record is shared by the
 * clones and written under its mutex; the responses do not depend on it.
 *
 * evaluate(Δε = 0) (the solver's first pass of every load step) returns the committed
 * response: the committed stress, and the tangent of the committed state (the consistent one
 * of the trial that was committed, or the cached elastic one), with no DEM step; on a
 * deterministic sample of points (noise_sample_interval) a copy is relaxed to measure the
 * noise.
 *
 * Failure is a status: a relaxation (of the trial or of a probe) that does not meet the
 * criteria within relaxation.max_steps gives MaterialStatus::not_converged with the
 * unbalanced-force ratio as residual and the relaxation message; a failed DEM step
 * (non-finite state, excessive overlap) gives MaterialStatus::failed. The trial state is
 * kept in both cases (rollback() drops it).
 *
 * Deterministic: copies of the assembly are exact clones, so the same inputs give
 * bit-identical outputs; objects share nothing mutable.
 */
class DemRveMaterial : public fem::Material
{
public:
  /// Copies the sample's assembly and cell control; the prepared state (relaxed at its
  /// confining stress) is the committed state at zero strain. Validates the parameters.
  DemRveMaterial(const dem::PreparedSample &sample, const DemRveParameters &parameters = {});

  /// A material whose committed state is `state` (e.g. a point of a checkpoint, through
  /// read_committed_state()); its strain stays the state's strain since its own prepared
  /// state. **choice:** the fabric output is normalised by the coordination of `state` (the
  /// prepared sample's is not stored). Validates the parameters.
  DemRveMaterial(const dem::PeriodicRveState &state, const DemRveParameters &parameters);

  /// The committed RVE state held by the bytes of save_committed_state() (a checkpoint's
  /// material state), without a template to check the system against. Throws
  /// std::runtime_error when the bytes are not a DEM RVE state or are damaged.
  static dem::PeriodicRveState read_committed_state(const std::string &bytes);

  std::unique_ptr<fem::Material> clone() const override;

  /// Prepares the sample of one point. Must be thread safe and deterministic in the key.
  using PointSampler = std::function<dem::PreparedSample(std::uint64_t point_key)>;

  /// Seed policy 'per point': clone_for_point(key) builds a new material with the same
  /// parameters from sampler(key) instead of copying this one's sample.
  void set_point_sampler(PointSampler sampler) { point_sampler_ = std::move(sampler); }

  /// A weak zone (validated), or none: clone_for_point() then gives the points inside it
  /// the zone's friction.
  void                           set_weak_zone(const std::optional<WeakZone> &zone);
  const std::optional<WeakZone> &weak_zone() const { return weak_zone_; }

  /// clone() without a point sampler; otherwise a fresh material on sampler(point_key)
  /// (same parameters, sampler and weak zone). Inside the weak zone the RVE's contact
  /// friction is the zone's.
  std::unique_ptr<fem::Material> clone_for_point(std::uint64_t           point_key,
                                                 const dealii::Point<2> &position) const override;
  /// Contact friction μ of the committed RVE [-] (the weak zone's inside it).
  double      friction() const { return committed_.assembly.parameters().contact.friction; }
  std::string name() const override { return "dem_rve"; }

  /// The initial stress is the RVE's own prepared stress. The prescribed one is stored and
  /// compared: if any component differs from the RVE's by more than
  /// initial_stress_tolerance · p_RVE, throws std::invalid_argument with both tensors;
  /// otherwise the RVE's stress stays the committed stress and the difference is reported
  /// by initial_stress_mismatch(). stress_zz is ignored (2D RVE).
  void set_initial_stress(const fem::Voigt &stress, double stress_zz) override;

  /// Committed RVE stress (σ_xx, σ_yy, σ_xy) [Pa].
  fem::Voigt committed_stress() const override;

  fem::MaterialResponse evaluate(const fem::Voigt &strain_increment,
                                 fem::TangentKind  tangent) override;
  void                  commit() override;
  void                  rollback() override;
  bool                  has_symmetric_tangent() const override { return false; }

  /// Committed state for checkpoints: strain and stress (Voigt), the complete assembly as the
  /// bytes of a dem/state_io.h file (dem::save_state_bytes, Verlet list included) and the
  /// cell control, so a restored object continues bit-identically.
  /// load_committed_state() checks that the stored assembly is the system of this object
  /// (dem::load_state_bytes with `expected`).
  void save_committed_state(std::string &out) const override;
  void load_committed_state(const std::string &in) override;

  /// sigma_xx, sigma_yy, sigma_xy [Pa]; p, q [Pa] (pressure(), deviator()); void_ratio,
  /// coordination, sliding_fraction [-]; fabric a0, a1, a2 of the branch vectors,
  /// normalised by the prepared sample's coordination (dem/fabric.h, MODEL.md §6).
  std::vector<std::string> output_names() const override;
  std::vector<double>      output_values() const override;

  /// SVG of the committed RVE, grains coloured by accumulated slip ξ, force chains
  /// (dem/snapshot.h): `prefix` + ".svg", and its data (write_snapshot_csv)
  /// `prefix` + "_grains.csv" and `prefix` + "_contacts.csv".
  std::vector<std::string> write_snapshot(const std::string &prefix) const override;

  /// evaluate() count, DEM steps (probes included), time, and as noise level the largest
  /// |σ(Δε = 0) − σ_committed| component seen [Pa] on the sampled points
  /// (noise_sample_interval) at the start of each load step.
  fem::MaterialStatistics statistics() const override;

  /// The RVE keys of summary.json (coupling/README.md): tangent_method, n_rves,
  /// grains_per_rve, rve_updates, rve_updates_per_s, rve_dem_steps, rve_noise_Pa,
  /// slowest_rve_update_s, the template (rve_void_ratio, rve_coordination,
  /// rve_initial_stress_*_Pa, rve_relaxation_stress_scale_Pa), rve_dem_steps_per_step, and
  /// the tessellation seed when set_seed() gave one, the size choice when set_size_choice()
  /// gave one. With TangentMethod::condensed also the
  /// counts of condensed_tangent_record(): condensed_tangents, condensed_fallbacks,
  /// condensed_fallbacks_REASON (FallbackReason), condensed_sliding_fraction, the lists
  /// condensed_tangents_per_step, condensed_fallbacks_per_step,
  /// condensed_sliding_fraction_per_step (per accepted step) and the text
  /// condensed_fallback_REASON of each reason that occurred (a message of its earliest step).
  fem::SummaryEntries summary_entries(const fem::MaterialRunTotals &totals) const override;

  /// Records the tessellation seed and its policy ("shared template", "per point") of the
  /// template, for the provenance of summary.json.
  void set_seed(std::uint64_t seed, const std::string &policy);

  /// Records how the RVE size was chosen from a size scatter table (coupling/size_scatter.h):
  /// summary.json's text rve_size_choice and numbers rve_target_scatter, rve_size_scatter.
  void set_size_choice(const std::string &text, double target, double scatter);

  /// The log of the condensed tangent's fallbacks (CondensedTangentRecord; nullptr: none),
  /// for this material and every clone made from it afterwards.
  void set_fallback_log(std::ostream *log) { condensed_record_->set_log(log); }
  /// The condensations and fallbacks of this material and of its clones (shared by them).
  const CondensedTangentRecord &condensed_tangent_record() const { return *condensed_record_; }

  const DemRveParameters &parameters() const { return parameters_; }
  /// A copy of this material, committed state included, whose updates and tangents use
  /// `parameters` (validated), e.g. a reference protocol to measure an update's error;
  /// time_step > 0 also sets the RVE's dt [s] (a protocol with dt_fraction = 0 keeps it).
  std::unique_ptr<DemRveMaterial> with_parameters(const DemRveParameters &parameters,
                                                  double                  time_step = 0) const;
  /// Committed total strain since the prepared state, Voigt [-].
  fem::Voigt committed_strain() const;
  /// Largest |σ_prescribed − σ_RVE| component at set_initial_stress() [Pa] (0 before).
  double initial_stress_mismatch() const { return initial_stress_mismatch_; }

  /// Committed-state output (MODEL.md §0, §5, §6).
  double void_ratio() const;       ///< e of the periodic cell [-]
  double coordination() const;     ///< mean coordination number [-]
  double sliding_fraction() const; ///< fraction of sliding contacts in the last step [-]
  double pressure() const;         ///< p = −(σ_xx + σ_yy)/2, compression positive [Pa]
  double deviator() const;         ///< q = −(σ_yy − σ_xx)/2 (1 = axial = y) [Pa]
  const dem::Assembly &committed_assembly() const { return committed_.assembly; }

  /// The μ = ∞ tangent of the committed state in `response.tangent` (cached per committed
  /// state; no DEM step with the condensed tangent method, probes otherwise, counted in
  /// statistics()); false with the status, residual and message of `response` set when a
  /// probe fails.
  bool elastic_tangent(fem::MaterialResponse &response);

  /// Ramp and relaxation steps of the trial state of the last evaluate() (probes excluded).
  long last_relaxation_steps() const { return last_relaxation_steps_; }
  /// All DEM steps of the last evaluate(), probes included.
  long last_total_steps() const { return last_total_steps_; }

private:
  /// evaluate() without the statistics.
  fem::MaterialResponse evaluate_trial(const fem::Voigt &strain_increment, fem::TangentKind kind);
  /// evaluate(Δε = 0): the committed response, and the noise on the sampled points.
  fem::MaterialResponse evaluate_committed(fem::TangentKind kind);
  /// The tangent of `kind` at the committed state (cached); false with `response` set on
  /// a failed probe.
  bool committed_tangent(fem::TangentKind kind, fem::MaterialResponse &response);
  /// dem::rve_tangent() at `state`; the condensed method's condensation and its fallback to
  /// the probes (dem::condensed_rve_tangent()) recorded in condensed_record_.
  dem::RveUpdateResult consistent_tangent(const dem::PeriodicRveState &state,
                                          dem::Matrix3                &tangent) const;

  DemRveParameters                     parameters_;
  dem::PeriodicRveState                committed_;
  std::optional<dem::PeriodicRveState> trial_;
  std::optional<fem::VoigtMatrix>      elastic_tangent_; ///< of the committed state, μ = ∞
  std::optional<fem::VoigtMatrix> consistent_tangent_;   ///< of the committed state (its trial's)
  std::optional<fem::VoigtMatrix> trial_tangent_;        ///< consistent tangent of the trial state
  std::uint64_t                   point_key_ = 0;        ///< clone_for_point's key (noise sample)
  double                          initial_stress_mismatch_ = 0;
  long                            last_relaxation_steps_   = 0;
  long                            last_total_steps_        = 0;
  double                          initial_coordination_    = 0; ///< N0 of the fabric
  fem::MaterialStatistics         statistics_;
  PointSampler                    point_sampler_; ///< empty: shared template
  std::optional<WeakZone>         weak_zone_;
  std::optional<std::uint64_t>    seed_; ///< tessellation seed (set_seed)
  std::string                     seed_policy_;
  std::string                     size_choice_; ///< set_size_choice(); empty: the entry Cells
  double                          target_scatter_ = 0, size_scatter_ = 0;
  unsigned int                    commits_ = 0; ///< commit() calls: the load step is commits_ + 1
  /// Shared by the clones (clone(), clone_for_point(), with_parameters()).
  std::shared_ptr<CondensedTangentRecord> condensed_record_ =
      std::make_shared<CondensedTangentRecord>();
};
} // namespace coupling
