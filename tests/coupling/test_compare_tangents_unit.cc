// Pieces of the tangent comparison (studies/compare_tangents.h): the strain response of a
// Voigt tangent in the thesis's (p, q)/(de, dγ) plane (MODEL.md §0, §7) and the reader of
// `rve envelope`'s fits.csv (lab/envelope_experiment.h).
#include "studies/compare_tangents.h"

#include "lab/envelope_analysis.h"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace
{
/// Voigt tangent whose xx/yy block is the inverse of the 2D compliance (1/E)[[1, −ν], [−ν, 1]].
dem::Matrix3 isotropic_2d(double e, double nu)
{
  Eigen::Matrix2d compliance;
  compliance << 1, -nu, -nu, 1;
  compliance /= e;
  dem::Matrix3 c          = dem::Matrix3::Zero();
  c.topLeftCorner<2, 2>() = compliance.inverse();
  c(2, 2)                 = e / (2 * (1 + nu));
  return c;
}
} // namespace

// 2D isotropic elasticity is the thesis's elastic tensor with α = 0:
// (de, dγ) = (2/E)[[1 − ν, 0], [0, 1 + ν]] (dp, dq), for every direction.
TEST(CompareTangents, IsotropicResponseIsTheThesisTensor)
{
  const double          e = 40e6, nu = 0.2;
  rve::ElasticConstants k;
  k.youngs_modulus = e;
  k.poisson_ratio  = nu;
  for (const double theta : rve::uniform_directions(16))
    {
      const Eigen::Vector2d ds(16 * std::cos(theta), 16 * std::sin(theta));
      const Eigen::Vector2d got  = studies::voigt_strain_response(isotropic_2d(e, nu), ds);
      const Eigen::Vector2d want = k.compliance() * ds;
      EXPECT_LT((got - want).norm(), 1e-12 * want.norm()) << theta;
    }
}

// Axis 1 is y: a tangent stiff along x only and soft along y. Axial loading (θ = 45°,
// dσ_yy = −2 dp, dσ_xx = 0) strains y by −2 dp/C_yy: de = dγ = 2 dp/C_yy.
TEST(CompareTangents, AxisOneIsY)
{
  dem::Matrix3 c          = dem::Matrix3::Zero();
  c(0, 0)                 = 100e6;
  c(1, 1)                 = 10e6;
  c(2, 2)                 = 5e6;
  const Eigen::Vector2d r = studies::voigt_strain_response(c, Eigen::Vector2d(10, 10));
  EXPECT_NEAR(r[0], 2 * 10 / 10e6, 1e-18);
  EXPECT_NEAR(r[1], 2 * 10 / 10e6, 1e-18);
  c(1, 1) = 0;
  EXPECT_TRUE(std::isnan(studies::voigt_strain_response(c, Eigen::Vector2d(10, 10))[0]));
}

TEST(CompareTangents, ReadsFitsCsv)
{
  const char *name = "compare_tangents_fits.csv";
  {
    std::ofstream f(name);
    f << "# comment\nresidual,law,M11,M12,M21,M22,m1,m2,E_Pa,nu,alpha,phi_deg,psi_deg,h_Pa\n"
         "0.05,elastoplastic,,,,,,,40e6,0.1,0.05,30,60,20e6\n"
         "0.08,hypoplastic,5e-8,-1e-8,-2e-8,6e-8,1e-8,2e-8,,,,,,\n";
  }
  const rve::EnvelopeFits fits = rve::read_envelope_fits(name);
  ASSERT_TRUE(fits.elastoplastic && fits.hypoplastic);
  EXPECT_EQ(fits.elastoplastic->youngs_modulus, 40e6);
  EXPECT_EQ(fits.elastoplastic->flow_direction_deg, 60);
  EXPECT_EQ(fits.elastoplastic->residual, 0.05);
  EXPECT_TRUE(std::isnan(fits.elastoplastic->linear(0, 0)));
  EXPECT_EQ(fits.hypoplastic->linear(1, 0), -2e-8);
  EXPECT_EQ(fits.hypoplastic->shift[1], 2e-8);
  {
    std::ofstream f(name);
    f << "law,E_Pa\nelastoplastic,1\n";
  }
  EXPECT_THROW(rve::read_envelope_fits(name), std::runtime_error);
  {
    std::ofstream f(name);
    f << "law,E_Pa,nu,alpha,phi_deg,psi_deg,h_Pa,M11,M12,M21,M22,m1,m2,residual\n"
         "elastoplastic,4x,0,0,0,0,1,,,,,,,0\n";
  }
  EXPECT_THROW(rve::read_envelope_fits(name), std::runtime_error);
  std::remove(name);
}
