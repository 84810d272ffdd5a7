#pragma once

#include "material.h"
#include "response_table.h"

#include <memory>
#include <vector>

namespace fem
{
/// Integration controls of Elastoplastic.
struct ElastoplasticSettings
{
  double       substep_tolerance = 1e-6; ///< local error of a substep relative to |σ| [-]
  double       minimum_substep   = 1e-6; ///< smallest substep as a fraction of the increment [-]
  unsigned int maximum_substeps  = 2000; ///< substeps per evaluation before not_converged
  double       minimum_pressure  = 1.;   ///< p below which the granular law fails [Pa]
  double isotropy_scale = 0.01; ///< ρ0: deviator ratio below which the committed frame is kept [-]
};

/**
 * The thesis elasto-plastic law (MODEL.md §7, T6.14 and the flow rule):
 *   (de, dγ) = D⁻¹ (dp, dq) + ⟨φ̂·(dp, dq)⟩ ψ̂ / h,
 *   D⁻¹ = (2/E) [[1 − ν, −α], [−α, 1 + ν]],  φ̂ = (cos φ, sin φ), ψ̂ = (cos ψ, sin ψ),
 * with E, ν, α, φ, ψ, h from a ResponseTable at the current (p, q/p). Here E
 * and ν are the 2D constants of the thesis envelopes (not 3D ones); the law
 * gives no σ_zz.
 *
 * Extension to the plane-strain tensor by coaxiality (**choice**):
 *  - the law acts in the principal frame of the *current* stress, labelled
 *    by continuity: axis 1 is the principal direction that evolved from the
 *    sample's axial axis y (MODEL.md §0 fixed axes; q = −(σ₁ − σ₂)/2 takes
 *    either sign, e.g. q < 0 under lateral loading). The state carries the
 *    committed frame angle β_c (β_c = 0 in the sample axes, or the frame of
 *    the initial stress); at a stress σ the frame angle is
 *      β = β_c + w(ρ) wrap(β_p(σ) − β_c),   w = ρ²/(ρ² + ρ0²),  ρ = |σ_dev|/p,
 *    with β_p a principal angle of σ, wrap() to (−π/4, π/4] (the principal
 *    branch nearest the committed frame) and ρ0 = isotropy_scale (0.01).
 *    Axis 2 = (cos β, sin β), axis 1 = (−sin β, cos β); on commit β_c ← β.
 *    Why: the thesis's φ(q = 0) ≠ 0 makes the law anisotropic in its frame
 *    (a fabric of the sample axes). Labelling axis 1 as the major compressive
 *    direction makes the response jump when q changes sign, and under an
 *    isotropic strain path the state chatters on q = 0; labelling by the
 *    principal direction nearest y jumps where the axes pass 45°. The
 *    continued frame is continuous along any path; near isotropy (ρ ≲ ρ0),
 *    where principal axes are undefined, it keeps the committed frame. In
 *    that frame p, q come from its normal components; the (small) frame
 *    shear stress is carried along. The table must cover the q/p range of
 *    the problem (negative q/p for lateral loading) or is clamped;
 *  - the shear strain increment dγ₁₂ of that frame, which rotates the
 *    principal axes, is resisted elastically: dσ₁₂ = G dγ₁₂ with the shear
 *    modulus G = E / (2(1 + ν)) of the table at the current state (the
 *    stiffness the law gives dq/dγ when α = 0, so that an isotropic elastic
 *    table is exactly isotropic 2D elasticity in any frame).
 *
 * Strain-driven form: with the elastic predictor (dp, dq)ᵉ = D (de, dγ) the
 * increment loads plastically iff φ̂·(dp, dq)ᵉ > 0, and then
 * (dp, dq) = (D − D ψ̂ φ̂ᵀ D / (h + φ̂ᵀ D ψ̂)) (de, dγ); h + φ̂ᵀDψ̂ ≤ 0 (no unique
 * strain-driven response) or p ≤ minimum_pressure is a failed status.
 *
 * Integration: adaptive substepping over the strain increment, explicit
 * Euler / Heun pair with local error |σ_Heun − σ_Euler| / max(|σ|, p_min) ≤
 * tolerance; frame, table and loading branch are re-evaluated at each stage.
 * A substep at the minimum size is accepted whatever its error (its error is
 * then bounded by that size: the law is non-smooth where the branch or the
 * frame switches, e.g. leaving an isotropic state); MaterialResponse::residual
 * reports the largest accepted local error. More than maximum_substeps is
 * not_converged. Within a load step, an evaluation first replays the
 * substep partition of the previous evaluation and keeps it while every
 * local error stays within 4x the tolerance; otherwise it re-adapts. This
 * keeps σ(Δε) a smooth function during the Newton iterations of a step (a
 * changing partition jumps by O(tolerance |σ|) and puts a floor under the
 * residual); commit() and rollback() drop the partition.
 * The consistent tangent is the exact derivative of that scheme (forward-mode
 * automatic differentiation through all substeps, with the substep sizes and
 * loading branches the values chose held fixed).
 */
class Elastoplastic : public Material
{
public:
  Elastoplastic(std::shared_ptr<const ResponseTable> table,
                const ElastoplasticSettings         &settings = ElastoplasticSettings());

  std::unique_ptr<Material> clone() const override;
  std::string               name() const override { return "elastoplastic"; }
  void                      set_initial_stress(const Voigt &stress, double stress_zz) override;
  Voigt                     committed_stress() const override { return stress_; }
  MaterialResponse          evaluate(const Voigt &strain_increment, TangentKind tangent) override;
  void                      commit() override;
  void                      rollback() override;
  bool                      has_symmetric_tangent() const override { return false; }
  void                      save_committed_state(std::string &out) const override;
  void                      load_committed_state(const std::string &in) override;

  /// Frame angle β [rad] at stress σ continued from the committed frame β_c
  /// (see above): axis 2 = (cos β, sin β), axis 1 = (−sin β, cos β); with
  /// isotropy_scale = 0 the exact principal frame nearest β_c.
  static double principal_frame_angle(const Voigt &stress,
                                      double       committed_frame = 0.,
                                      double       isotropy_scale  = 0.);

  /// Frame angle the law uses at stress σ from its committed frame [rad].
  double frame_angle(const Voigt &stress) const;

  /// Stress increment of one explicit evaluation of the coaxial law at stress σ
  /// (no substepping) for a strain increment dε; for tests of the extension.
  Voigt stress_rate(const Voigt &stress, const Voigt &strain_increment, bool &loading) const;

  /// Number of substeps of the last evaluate().
  unsigned int last_substeps() const { return last_substeps_; }

private:
  std::shared_ptr<const ResponseTable> table_;
  ElastoplasticSettings                settings_;
  Voigt                                stress_;          ///< committed σ [Pa]
  bool                                 loading_ = false; ///< the committed step loaded plastically
  Voigt                                trial_stress_;
  bool                                 trial_loading_ = false;
  double                               frame_         = 0.; ///< committed frame angle β_c [rad]
  double                               trial_frame_   = 0.;
  unsigned int                         last_substeps_ = 0;
  std::vector<double> partition_; ///< substep fractions of the last evaluation of this step
};
} // namespace fem
