#pragma once

#include "material.h"

namespace fem
{
/**
 * A simple hypoplastic law dσ = L dε + N |dε| (the "one shifted ellipse" form
 * of MODEL.md §7, written in stiffness form on the full plane-strain tensor):
 *  - L = isotropic plane-strain stiffness of (E, ν) (linear_elastic.h);
 *  - N = −c_N E σ/|σ| with the committed stress, so that loading towards
 *    compression is softer than unloading (c_N ∈ [0, 1));
 *  - |dε| = (ε_xx² + ε_yy² + γ_xy²/2)^{1/2}, the tensor norm, and
 *    |σ| = (σ_xx² + σ_yy² + 2σ_xy²)^{1/2}.
 * The increment is integrated in one forward-Euler step from the committed
 * stress (N frozen at the start of the step); its exact derivative
 * C = L + N ⊗ ∂|dε|/∂dε is non-symmetric, so the solver uses GMRES. At
 * dε = 0 the tangent is L.
 */
class Hypoplastic : public Material
{
public:
  /// @param youngs_modulus E [Pa]; @param poisson_ratio ν [-]; @param nonlinearity c_N [-].
  Hypoplastic(double youngs_modulus, double poisson_ratio, double nonlinearity);

  std::unique_ptr<Material> clone() const override;
  std::string               name() const override { return "hypoplastic"; }
  void                      set_initial_stress(const Voigt &stress, double stress_zz) override;
  Voigt                     committed_stress() const override { return stress_; }
  MaterialResponse          evaluate(const Voigt &strain_increment, TangentKind tangent) override;
  void                      commit() override;
  void                      rollback() override;
  bool                      has_symmetric_tangent() const override { return false; }
  void                      save_committed_state(std::string &out) const override;
  void                      load_committed_state(const std::string &in) override;

private:
  VoigtMatrix linear_stiffness_; ///< L [Pa]
  double      youngs_modulus_;   ///< E [Pa]
  double      nonlinearity_;     ///< c_N [-]
  Voigt       stress_;           ///< committed σ [Pa]
  Voigt       trial_stress_;
};
} // namespace fem
