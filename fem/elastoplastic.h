#pragma once

#include "material.h"
#include "response_table.h"

#include <memory>

namespace fem
{
  /// Integration controls of Elastoplastic.
  struct ElastoplasticSettings
  {
    double       substep_tolerance = 1e-6; ///< local error of a substep relative to |σ| [-]
    double       minimum_substep   = 1e-6; ///< smallest substep as a fraction of the increment [-]
    unsigned int maximum_substeps  = 2000; ///< substeps per evaluation before not_converged
    double       minimum_pressure  = 1.;   ///< p below which the granular law fails [Pa]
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
   *  - the law acts in the principal frame of the *current* stress. Axis 1 of
   *    that frame is the major compressive principal direction and axis 2 the
   *    other (so q ≥ 0 in the frame; at an isotropic stress, |σ_dev| ≤ 1e-12 p,
   *    the frame is the fixed one, 1 = y); p, q, de, dγ follow MODEL.md §0
   *    with these axes;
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
   * The consistent tangent is the exact derivative of that scheme (forward-mode
   * automatic differentiation through all substeps, with the substep sizes and
   * loading branches the values chose held fixed).
   */
  class Elastoplastic : public Material
  {
  public:
    Elastoplastic(std::shared_ptr<const ResponseTable> table,
                  const ElastoplasticSettings         &settings = ElastoplasticSettings());

    std::unique_ptr<Material>
    clone() const override;
    std::string
    name() const override
    {
      return "elastoplastic";
    }
    void
    set_initial_stress(const Voigt &stress, double stress_zz) override;
    Voigt
    committed_stress() const override
    {
      return stress_;
    }
    MaterialResponse
    evaluate(const Voigt &strain_increment, TangentKind tangent) override;
    void
    commit() override;
    void
    rollback() override;
    bool
    has_symmetric_tangent() const override
    {
      return false;
    }

    /// Angle β [rad] of the principal frame: axis 2 = (cos β, sin β), axis 1 = (−sin β, cos β).
    static double
    principal_frame_angle(const Voigt &stress);

    /// Stress increment of one explicit evaluation of the coaxial law at stress σ
    /// (no substepping) for a strain increment dε; for tests of the extension.
    Voigt
    stress_rate(const Voigt &stress, const Voigt &strain_increment, bool &loading) const;

    /// Number of substeps of the last evaluate().
    unsigned int
    last_substeps() const
    {
      return last_substeps_;
    }

  private:
    std::shared_ptr<const ResponseTable> table_;
    ElastoplasticSettings                settings_;
    Voigt                                stress_;          ///< committed σ [Pa]
    bool                                 loading_ = false; ///< the committed step loaded plastically
    Voigt                                trial_stress_;
    bool                                 trial_loading_ = false;
    unsigned int                         last_substeps_ = 0;
  };
} // namespace fem
