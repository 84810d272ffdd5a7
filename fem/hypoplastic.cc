#include "hypoplastic.h"

#include "linear_elastic.h"

#include <cmath>

namespace fem
{
Hypoplastic::Hypoplastic(const double youngs_modulus,
                         const double poisson_ratio,
                         const double nonlinearity)
    : linear_stiffness_(plane_strain_stiffness(youngs_modulus, poisson_ratio)),
      youngs_modulus_(youngs_modulus), nonlinearity_(nonlinearity)
{
}

std::unique_ptr<Material> Hypoplastic::clone() const
{
  return std::make_unique<Hypoplastic>(*this);
}

void Hypoplastic::set_initial_stress(const Voigt &stress, const double)
{
  stress_ = trial_stress_ = stress;
}

MaterialResponse Hypoplastic::evaluate(const Voigt &de, const TangentKind tangent)
{
  const double stress_norm =
      std::sqrt(stress_[0] * stress_[0] + stress_[1] * stress_[1] + 2. * stress_[2] * stress_[2]);
  Voigt n;
  if (stress_norm > 0.)
    n = (-nonlinearity_ * youngs_modulus_ / stress_norm) * stress_;
  const double strain_norm = std::sqrt(de[0] * de[0] + de[1] * de[1] + 0.5 * de[2] * de[2]);

  MaterialResponse r;
  r.stress    = stress_ + linear_stiffness_ * de + strain_norm * n;
  r.tangent   = linear_stiffness_;
  r.inelastic = strain_norm > 0.;
  if (tangent == TangentKind::consistent && strain_norm > 0.)
    {
      const Voigt g{{de[0] / strain_norm, de[1] / strain_norm, 0.5 * de[2] / strain_norm}};
      r.tangent += outer_product(n, g);
    }
  trial_stress_ = r.stress;
  return r;
}

void Hypoplastic::commit()
{
  stress_ = trial_stress_;
}

void Hypoplastic::rollback()
{
  trial_stress_ = stress_;
}

void Hypoplastic::save_committed_state(std::string &out) const
{
  append_voigt(out, stress_);
}

void Hypoplastic::load_committed_state(const std::string &in)
{
  std::size_t k = 0;
  read_voigt(in, k, stress_);
  trial_stress_ = stress_;
  if (k != in.size())
    throw std::runtime_error("Hypoplastic: state of " + std::to_string(in.size()) +
                             " bytes, expected " + std::to_string(k));
}
} // namespace fem
