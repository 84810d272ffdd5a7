#pragma once

#include "material.h"

namespace fem
{
/// Plane-strain stiffness of an isotropic linear elastic solid with the 3D
/// constants E [Pa] and ν [-]: λ+2μ on the normal diagonal, λ off it, μ for γ_xy.
VoigtMatrix plane_strain_stiffness(double youngs_modulus, double poisson_ratio);

/// Isotropic linear elasticity in plane strain (ε_zz = 0, σ_zz = ν(σ_xx + σ_yy)
/// for a stress-free start; an initial σ_zz is carried along).
class LinearElastic : public Material
{
public:
  /// @param youngs_modulus 3D Young's modulus E [Pa]; @param poisson_ratio 3D ν [-].
  LinearElastic(double youngs_modulus, double poisson_ratio);

  std::unique_ptr<Material> clone() const override;
  std::string               name() const override { return "linear_elastic"; }
  void                      set_initial_stress(const Voigt &stress, double stress_zz) override;
  Voigt                     committed_stress() const override { return stress_; }
  MaterialResponse          evaluate(const Voigt &strain_increment, TangentKind tangent) override;
  void                      commit() override;
  void                      rollback() override;
  bool                      has_symmetric_tangent() const override { return true; }
  void                      save_committed_state(std::string &out) const override;
  void                      load_committed_state(const std::string &in) override;

private:
  VoigtMatrix stiffness_;      ///< plane-strain stiffness [Pa]
  double      lame_lambda_;    ///< λ [Pa]
  Voigt       stress_;         ///< committed σ [Pa]
  double      stress_zz_ = 0.; ///< committed σ_zz [Pa]
  Voigt       trial_stress_;
  double      trial_stress_zz_ = 0.;
};
} // namespace fem
