#include "linear_elastic.h"

namespace fem
{
VoigtMatrix plane_strain_stiffness(const double youngs_modulus, const double poisson_ratio)
{
  const double lambda =
      youngs_modulus * poisson_ratio / ((1. + poisson_ratio) * (1. - 2. * poisson_ratio));
  const double mu = youngs_modulus / (2. * (1. + poisson_ratio));
  VoigtMatrix  c;
  c[0][0] = c[1][1] = lambda + 2. * mu;
  c[0][1] = c[1][0] = lambda;
  c[2][2]           = mu;
  return c;
}

LinearElastic::LinearElastic(const double youngs_modulus, const double poisson_ratio)
    : stiffness_(plane_strain_stiffness(youngs_modulus, poisson_ratio)),
      lame_lambda_(youngs_modulus * poisson_ratio /
                   ((1. + poisson_ratio) * (1. - 2. * poisson_ratio)))
{
}

std::unique_ptr<Material> LinearElastic::clone() const
{
  return std::make_unique<LinearElastic>(*this);
}

void LinearElastic::set_initial_stress(const Voigt &stress, const double stress_zz)
{
  stress_ = trial_stress_ = stress;
  stress_zz_ = trial_stress_zz_ = stress_zz;
}

MaterialResponse LinearElastic::evaluate(const Voigt &strain_increment, const TangentKind)
{
  MaterialResponse r;
  r.tangent        = stiffness_;
  r.stress         = stress_ + stiffness_ * strain_increment;
  r.stress_zz      = stress_zz_ + lame_lambda_ * (strain_increment[0] + strain_increment[1]);
  trial_stress_    = r.stress;
  trial_stress_zz_ = r.stress_zz;
  return r;
}

void LinearElastic::commit()
{
  stress_    = trial_stress_;
  stress_zz_ = trial_stress_zz_;
}

void LinearElastic::rollback()
{
  trial_stress_    = stress_;
  trial_stress_zz_ = stress_zz_;
}

void LinearElastic::save_committed_state(std::string &out) const
{
  append_voigt(out, stress_);
  append_bytes(out, stress_zz_);
}

void LinearElastic::load_committed_state(const std::string &in)
{
  std::size_t k = 0;
  read_voigt(in, k, stress_);
  read_bytes(in, k, stress_zz_);
  trial_stress_    = stress_;
  trial_stress_zz_ = stress_zz_;
  if (k != in.size())
    throw std::runtime_error("LinearElastic: state of " + std::to_string(in.size()) +
                             " bytes, expected " + std::to_string(k));
}
} // namespace fem
