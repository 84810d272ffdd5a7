// Unit tests of the localisation indicators (acoustic tensor, second-order work).
#include "linear_elastic.h"
#include "localization.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace fem;

TEST(Localization, IsotropicElasticAcousticTensorIsDirectionIndependent)
{
  const double      E = 100e6, nu = 0.3;
  const VoigtMatrix c      = plane_strain_stiffness(E, nu);
  const double      lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  const auto        ind = localization_indicators(c, Voigt(), Voigt());
  EXPECT_NEAR(ind.min_det_acoustic, mu * (lambda + 2 * mu), 1e-9 * mu * (lambda + 2 * mu))
      << "det A = mu (lambda + 2 mu) for every n";
  EXPECT_NEAR(ind.normalized_min_det, 1., 1e-12) << "isotropic: no preferred direction";
}

TEST(Localization, MinimumMatchesBruteForceForANonSymmetricTangent)
{
  VoigtMatrix  c;
  const double v[3][3] = {{80e6, 30e6, 12e6}, {-5e6, 40e6, -9e6}, {7e6, 3e6, -6e6}};
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      c[i][j] = v[i][j];
  double best = 1e300, best_angle = 0.;
  for (unsigned int k = 0; k < 200000; ++k)
    {
      const double angle = M_PI * k / 200000.;
      const auto   a     = acoustic_tensor(c, angle);
      const double d     = a[0] * a[3] - a[1] * a[2];
      if (d < best)
        {
          best       = d;
          best_angle = angle;
        }
    }
  const auto ind = localization_indicators(c, Voigt{{1., 2., 3.}}, Voigt{{-1., 0., 0.}});
  EXPECT_NEAR(ind.min_det_acoustic, best, 1e-9 * std::abs(best)) << "golden-section refinement";
  EXPECT_NEAR(ind.critical_angle, best_angle, 1e-4) << "minimising direction";
  EXPECT_LT(ind.min_det_acoustic, 0.) << "this tangent has lost ellipticity";
  EXPECT_LT(ind.normalized_min_det, 0.) << "normalised indicator has the same sign";
  EXPECT_EQ(ind.second_order_work, -1.) << "d2W = dsigma . deps (Voigt, engineering gamma)";
}

// The stress measures of the onset points (MODEL.md §7): p and q of a biaxial stress
// (compression positive, axis 1 = y), the direction of an increment in the (dp, dq) plane
// and the second-order work with the engineering shear strain.
TEST(Localization, BiaxialStressMeasuresOfAnalyticStates)
{
  const fem::Voigt stress({-100e3, -300e3, 7.});
  EXPECT_DOUBLE_EQ(fem::biaxial_p(stress), 200e3);
  EXPECT_DOUBLE_EQ(fem::biaxial_q(stress), 100e3);
  EXPECT_DOUBLE_EQ(fem::stress_increment_direction_deg(fem::Voigt({-1., -1., 0.})), 0.);
  EXPECT_DOUBLE_EQ(fem::stress_increment_direction_deg(fem::Voigt({1., -1., 0.})), 90.);
  EXPECT_DOUBLE_EQ(fem::stress_increment_direction_deg(fem::Voigt({1., 1., 0.})), 180.);
  EXPECT_DOUBLE_EQ(fem::stress_increment_direction_deg(fem::Voigt({-1., 1., 0.})), 270.);
  EXPECT_DOUBLE_EQ(fem::stress_increment_direction_deg(fem::Voigt({0., 2., 0.})), 225.);
  // σ·ε with γ_xy = 2 ε_xy: a pure shear increment Δσ_xy = 3, Δγ_xy = 2 works 6.
  EXPECT_DOUBLE_EQ(fem::second_order_work(fem::Voigt({0., 0., 3.}), fem::Voigt({0., 0., 2.})), 6.);
  EXPECT_DOUBLE_EQ(fem::second_order_work(fem::Voigt({-2., 1., 0.}), fem::Voigt({1., 3., 5.})), 1.);
}
