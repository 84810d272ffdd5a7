#include "fitted_envelope_law.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fem
{
namespace
{
using Vector2 = dealii::Tensor<1, 2>;
using Matrix2 = dealii::Tensor<2, 2>;

/// (ε_xx, ε_yy) → (de, dγ) of MODEL.md §0.
Matrix2 strain_to_thesis()
{
  Matrix2 a;
  a[0][0] = -1., a[0][1] = -1.;
  a[1][0] = 1., a[1][1] = -1.;
  return a;
}

/// (dp, dq) → (σ_xx, σ_yy) of MODEL.md §0.
Matrix2 thesis_to_stress()
{
  Matrix2 b;
  b[0][0] = -1., b[0][1] = 1.;
  b[1][0] = -1., b[1][1] = -1.;
  return b;
}

/// Voigt tangent with the xx/yy block B T A and the decoupled shear stiffness g.
VoigtMatrix voigt_tangent(const Matrix2 &thesis_tangent, const double g)
{
  const Matrix2 block = thesis_to_stress() * thesis_tangent * strain_to_thesis();
  VoigtMatrix   c;
  for (unsigned int i = 0; i < 2; ++i)
    for (unsigned int j = 0; j < 2; ++j)
      c[i][j] = block[i][j];
  c[2][2] = g;
  return c;
}

std::string number(const double x)
{
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}
} // namespace

void FittedEnvelopeParameters::validate() const
{
  const Matrix2 &m      = linear;
  bool           finite = std::isfinite(shift[0]) && std::isfinite(shift[1]);
  for (unsigned int i = 0; i < 2; ++i)
    for (unsigned int j = 0; j < 2; ++j)
      finite = finite && std::isfinite(m[i][j]);
  if (!finite)
    throw std::invalid_argument("fitted envelope law: M and m must be finite");
  const double det   = dealii::determinant(m);
  const double scale = m.norm() * m.norm();
  if (!(std::abs(det) > 1e-12 * scale))
    throw std::invalid_argument("fitted envelope law: M = [[" + number(m[0][0]) + ", " +
                                number(m[0][1]) + "], [" + number(m[1][0]) + ", " +
                                number(m[1][1]) + "]] 1/Pa is singular (det M = " + number(det) +
                                "); allowed: |det M| > 1e-12 |M|²");
  const Matrix2 inverse = dealii::invert(m);
  const double  n       = (inverse * shift).norm();
  if (!(n < 1.))
    throw std::invalid_argument("fitted envelope law: m = (" + number(shift[0]) + ", " +
                                number(shift[1]) + ") 1/Pa gives |M⁻¹ m| = " + number(n) +
                                "; allowed: |M⁻¹ m| < 1 (the response ellipse must enclose the "
                                "origin for a unique inverse)");
  if (!(inverse[1][1] > 0.))
    throw std::invalid_argument("fitted envelope law: M22 gives the shear stiffness (M⁻¹)_22 = " +
                                number(inverse[1][1]) + " Pa; allowed: > 0");
}

FittedEnvelopeLaw::FittedEnvelopeLaw(const FittedEnvelopeParameters &parameters)
    : parameters_(parameters)
{
  parameters_.validate();
  inverse_ = dealii::invert(parameters_.linear);
  n_       = inverse_ * parameters_.shift;
}

std::unique_ptr<Material> FittedEnvelopeLaw::clone() const
{
  return std::make_unique<FittedEnvelopeLaw>(*this);
}

void FittedEnvelopeLaw::set_initial_stress(const Voigt &stress, const double)
{
  stress_ = trial_stress_ = stress;
}

Vector2 FittedEnvelopeLaw::strain_increment(const Vector2 &dstress) const
{
  return parameters_.linear * dstress + dstress.norm() * parameters_.shift;
}

Vector2 FittedEnvelopeLaw::stress_increment(const Vector2 &dstrain) const
{
  const Vector2 w  = inverse_ * dstrain;
  const double  wn = w * n_;
  const double  ww = w * w;
  const double  a  = 1. - n_ * n_;
  const double  d  = std::sqrt(wn * wn + a * ww);
  // the non-negative root of a ρ² + 2 (w·n) ρ − |w|² = 0, without cancellation
  const double rho = wn >= 0. ? (ww > 0. ? ww / (wn + d) : 0.) : (d - wn) / a;
  return w - rho * n_;
}

MaterialResponse FittedEnvelopeLaw::evaluate(const Voigt &de, const TangentKind tangent)
{
  Vector2 strain_xy;
  strain_xy[0]        = de[0];
  strain_xy[1]        = de[1];
  const Vector2 ds    = stress_increment(strain_to_thesis() * strain_xy);
  const Vector2 dsxy  = thesis_to_stress() * ds;
  const double  shear = inverse_[1][1];

  MaterialResponse r;
  r.stress = stress_;
  r.stress[0] += dsxy[0];
  r.stress[1] += dsxy[1];
  r.stress[2] += shear * de[2];
  r.inelastic      = ds.norm() > 0. && parameters_.shift.norm() > 0.;
  const double rho = ds.norm();
  if (tangent == TangentKind::consistent && rho > 0.)
    {
      // ∂dσ/∂dε = (M + m dσᵀ/|dσ|)⁻¹; det = det M (1 + n·dσ/|dσ|) ≠ 0 because |n| < 1
      const Matrix2 jacobian = parameters_.linear + outer_product(parameters_.shift, ds / rho);
      r.tangent              = voigt_tangent(dealii::invert(jacobian), shear);
    }
  else
    r.tangent = voigt_tangent(inverse_, shear);
  trial_stress_ = r.stress;
  return r;
}

void FittedEnvelopeLaw::commit()
{
  stress_ = trial_stress_;
}

void FittedEnvelopeLaw::rollback()
{
  trial_stress_ = stress_;
}

void FittedEnvelopeLaw::save_committed_state(std::string &out) const
{
  append_voigt(out, stress_);
}

void FittedEnvelopeLaw::load_committed_state(const std::string &in)
{
  std::size_t k = 0;
  read_voigt(in, k, stress_);
  trial_stress_ = stress_;
  if (k != in.size())
    throw std::runtime_error("FittedEnvelopeLaw: state of " + std::to_string(in.size()) +
                             " bytes, expected " + std::to_string(k));
}
} // namespace fem
