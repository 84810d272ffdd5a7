#pragma once

#include "material.h"

#include <deal.II/base/tensor.h>

namespace fem
{
/// The fitted hypoplastic envelope law of MODEL.md §7 in the thesis variables of MODEL.md §0:
/// dε = M dσ + m |dσ|, dσ = (dp, dq) [Pa], dε = (de, dγ) [-], compression positive,
/// 1 = axial = y. M [1/Pa] is a general 2×2 matrix, m [1/Pa] a vector (`rve envelope`'s
/// fits.csv columns M11..M22, m1, m2).
struct FittedEnvelopeParameters
{
  dealii::Tensor<2, 2> linear; ///< M [1/Pa]: (dp, dq) → (de, dγ)
  dealii::Tensor<1, 2> shift;  ///< m [1/Pa]

  /// Throws std::invalid_argument (fem does not depend on dem) naming the entry, its value and
  /// the allowed range when the law has no unique inverse: det M = 0 or non-finite entries ("M"),
  /// |M⁻¹ m| ≥ 1 ("m": the response ellipse does not enclose the origin, so some strain directions
  /// are reached twice and others never), or a non-positive shear stiffness (M⁻¹)_22 ("M22").
  void validate() const;
};

/**
 * The fitted hypoplastic law dε = M dσ + m |dσ| (MODEL.md §7) as a plane-strain FE material
 * in the Voigt variables of MODEL.md §0.
 *
 * Strain to thesis variables: de = −(Δε_xx + Δε_yy), dγ = −(Δε_yy − Δε_xx); stress back:
 * Δσ_xx = −(dp − dq), Δσ_yy = −(dp + dq).
 *
 * Inverse (**choice:** closed form, not Newton on the 2×2 system nor a direction search):
 * with w = M⁻¹ dε and n = M⁻¹ m the law reads dσ = w − n ρ with ρ = |dσ| ≥ 0, so ρ is the
 * non-negative root of (1 − |n|²) ρ² + 2 (w·n) ρ − |w|² = 0, unique when |n| < 1 (the
 * response ellipse {M u + m : |u| = 1} encloses the origin); ρ is evaluated in the form free
 * of cancellation. Exact to rounding, no iteration, and the existence condition is explicit.
 *
 * Consistent tangent: the implicit derivative ∂dσ/∂dε = (M + m dσᵀ/|dσ|)⁻¹, mapped to the
 * xx/yy block of the Voigt tangent (never singular: det = det M (1 + n·dσ/|dσ|) and |n| < 1); at dε
 * = 0 (not differentiable there) and for TangentKind::elastic it is M⁻¹ mapped the same way.
 *
 * Shear (**choice**, as fedem::voigt_strain_response, which holds γ_xy = 0 and uses only the
 * xx/yy block): the law has fixed principal axes, so σ_xy is decoupled from (dp, dq):
 * Δσ_xy = G Δγ_xy with G = (M⁻¹)_22, the strain-controlled (de = 0) deviatoric stiffness,
 * which a pure shear γ_xy is in axes turned by 45°; for isotropic elasticity (M of (E, ν),
 * m = 0) this is the shear modulus E/(2(1 + ν)).
 *
 * The operator does not depend on the stress: the state is the committed stress only and
 * an increment is integrated exactly in one evaluation (the law is homogeneous of degree 1).
 * σ_zz is NaN (2D law).
 */
class FittedEnvelopeLaw : public Material
{
public:
  /// Validates the parameters (std::invalid_argument naming the entry).
  explicit FittedEnvelopeLaw(const FittedEnvelopeParameters &parameters);

  std::unique_ptr<Material> clone() const override;
  std::string               name() const override { return "fitted_envelope"; }
  void                      set_initial_stress(const Voigt &stress, double stress_zz) override;
  Voigt                     committed_stress() const override { return stress_; }
  MaterialResponse          evaluate(const Voigt &strain_increment, TangentKind tangent) override;
  void                      commit() override;
  void                      rollback() override;
  bool                      has_symmetric_tangent() const override { return false; }
  void                      save_committed_state(std::string &out) const override;
  void                      load_committed_state(const std::string &in) override;

  /// dσ = (dp, dq) [Pa] of the thesis strain increment dε = (de, dγ) [-] (the inverse law).
  dealii::Tensor<1, 2> stress_increment(const dealii::Tensor<1, 2> &dstrain) const;
  /// dε = M dσ + m |dσ| (the forward law).
  dealii::Tensor<1, 2> strain_increment(const dealii::Tensor<1, 2> &dstress) const;

private:
  FittedEnvelopeParameters parameters_;
  dealii::Tensor<2, 2>     inverse_; ///< M⁻¹ [Pa]
  dealii::Tensor<1, 2>     n_;       ///< M⁻¹ m [-]
  Voigt                    stress_;  ///< committed σ [Pa]
  Voigt                    trial_stress_;
};
} // namespace fem
