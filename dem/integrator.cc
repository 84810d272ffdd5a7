#include "integrator.h"

#include "types.h"

namespace dem
{
GearIntegrator::GearIntegrator(double c0)
    : coeff_{c0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0}
{
  check_range("gear_c0", c0, 0, 1, true, false);
}

// The predictor is the Taylor expansion of every derivative:
// d_k(t+dt) = Σ_{j≥k} d_j dt^{j−k}/(j−k)! (Pascal triangle on scaled derivatives).
void GearIntegrator::predict(MotionState &s, double dt) const
{
  const std::size_t n  = s.size();
  const double      h1 = dt, h2 = dt * dt / 2, h3 = h2 * dt / 3, h4 = h3 * dt / 4, h5 = h4 * dt / 5;
  double *x0 = s.d[0].data(), *x1 = s.d[1].data(), *x2 = s.d[2].data(), *x3 = s.d[3].data(),
         *x4 = s.d[4].data(), *x5 = s.d[5].data();
  for (std::size_t i = 0; i < n; ++i)
    {
      x0[i] += h1 * x1[i] + h2 * x2[i] + h3 * x3[i] + h4 * x4[i] + h5 * x5[i];
      x1[i] += h1 * x2[i] + h2 * x3[i] + h3 * x4[i] + h4 * x5[i];
      x2[i] += h1 * x3[i] + h2 * x4[i] + h3 * x5[i];
      x3[i] += h1 * x4[i] + h2 * x5[i];
      x4[i] += h1 * x5[i];
    }
}

// Correction of the scaled derivatives r_k = dt^k/k! d_k by c_k Δ, Δ = (a − a_pred) dt²/2;
// in unscaled form d_k += c_k k!/dt^k · Δ.
void GearIntegrator::correct(MotionState &s, const std::vector<double> &force, double dt) const
{
  const std::size_t n   = s.size();
  const double      h2  = dt * dt / 2;
  const double      g[] = {coeff_[0] * h2,
                           coeff_[1] * h2 / dt,
                           coeff_[2],
                           coeff_[3] * 3 / dt,
                           coeff_[4] * 12 / (dt * dt),
                           coeff_[5] * 60 / (dt * dt * dt)};
  for (std::size_t i = 0; i < n; ++i)
    {
      if (s.inv_mass[i] == 0)
        continue;
      const double delta = force[i] * s.inv_mass[i] - s.d[2][i];
      for (int k = 0; k < max_derivatives; ++k)
        s.d[k][i] += g[k] * delta;
    }
}

void VerletIntegrator::predict(MotionState &s, double dt) const
{
  const std::size_t n  = s.size();
  const double      h2 = dt * dt / 2;
  for (std::size_t i = 0; i < n; ++i)
    {
      s.d[0][i] += dt * s.d[1][i] + h2 * s.d[2][i];
      s.d[1][i] += dt * s.d[2][i];
    }
}

void VerletIntegrator::correct(MotionState &s, const std::vector<double> &force, double dt) const
{
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i)
    {
      if (s.inv_mass[i] == 0)
        continue;
      const double a_new = force[i] * s.inv_mass[i];
      s.d[1][i] += 0.5 * dt * (a_new - s.d[2][i]);
      s.d[2][i] = a_new;
    }
}

std::unique_ptr<Integrator> make_integrator(const std::string &name)
{
  if (name == "gear")
    return std::make_unique<GearIntegrator>(3.0 / 16.0);
  if (name == "gear-3/20")
    return std::make_unique<GearIntegrator>(3.0 / 20.0);
  if (name == "verlet")
    return std::make_unique<VerletIntegrator>();
  throw ParameterError("parameter 'integrator' = '" + name +
                       "' is not one of: gear, gear-3/20, verlet");
}
} // namespace dem
