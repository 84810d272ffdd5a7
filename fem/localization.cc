#include "localization.h"

#include <cmath>

namespace fem
{
std::array<double, 4> acoustic_tensor(const VoigtMatrix &c, const double angle)
{
  const double nx = std::cos(angle), ny = std::sin(angle);
  // N = [[nx, 0], [0, ny], [ny, nx]] maps a jump g to the Voigt strain of g ⊗ n.
  const double          n[3][2] = {{nx, 0.}, {0., ny}, {ny, nx}};
  std::array<double, 4> a{};
  for (unsigned int i = 0; i < 2; ++i)
    for (unsigned int k = 0; k < 2; ++k)
      {
        double sum = 0.;
        for (unsigned int p = 0; p < 3; ++p)
          for (unsigned int q = 0; q < 3; ++q)
            sum += n[p][i] * c[p][q] * n[q][k];
        a[2 * i + k] = sum;
      }
  return a;
}

namespace
{
double det_at(const VoigtMatrix &c, const double angle)
{
  const auto a = acoustic_tensor(c, angle);
  return a[0] * a[3] - a[1] * a[2];
}
} // namespace

LocalizationIndicators
localization_indicators(const VoigtMatrix &c, const Voigt &ds, const Voigt &de)
{
  constexpr unsigned int n_samples  = 180;
  double                 best_angle = 0., best = det_at(c, 0.), largest = best;
  for (unsigned int k = 1; k < n_samples; ++k)
    {
      const double angle = M_PI * k / n_samples;
      const double d     = det_at(c, angle);
      if (d < best)
        {
          best       = d;
          best_angle = angle;
        }
      largest = std::max(largest, d);
    }
  const double golden = 0.5 * (std::sqrt(5.) - 1.);
  double       a = best_angle - M_PI / n_samples, b = best_angle + M_PI / n_samples;
  for (unsigned int it = 0; it < 40; ++it)
    {
      const double x1 = b - golden * (b - a), x2 = a + golden * (b - a);
      if (det_at(c, x1) < det_at(c, x2))
        b = x2;
      else
        a = x1;
    }
  const double refined = 0.5 * (a + b);
  if (det_at(c, refined) < best)
    {
      best       = det_at(c, refined);
      best_angle = refined;
    }
  LocalizationIndicators r;
  r.min_det_acoustic   = best;
  r.normalized_min_det = largest > 0. ? best / largest : best;
  r.critical_angle     = std::fmod(best_angle + M_PI, M_PI);
  r.second_order_work  = second_order_work(ds, de);
  return r;
}

double second_order_work(const Voigt &stress_increment, const Voigt &strain_increment)
{
  return stress_increment * strain_increment;
}

double biaxial_p(const Voigt &stress)
{
  return -(stress[0] + stress[1]) / 2.;
}

double biaxial_q(const Voigt &stress)
{
  return -(stress[1] - stress[0]) / 2.;
}

double stress_increment_direction_deg(const Voigt &stress_increment)
{
  const double theta =
      std::atan2(biaxial_q(stress_increment), biaxial_p(stress_increment)) * 180. / M_PI;
  return theta < 0. ? theta + 360. : theta;
}
} // namespace fem
