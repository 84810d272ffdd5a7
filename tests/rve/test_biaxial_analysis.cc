// Analysis of the biaxial test on synthetic data (lab/biaxial_test.h): the shear-band
// estimator recovers the angle of a planted band, the peak analysis recovers φ, ψ and the
// dilatancy onset of a synthetic curve, the power-law fit its exponent.
#include "lab/biaxial_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace rve;

namespace
{
/// Grains on a jittered 30×30 lattice of spacing 1 cm; slip 1 mm ± noise inside a band of
/// width `width` through the centre at `angle` from the x axis, 0–0.1 mm outside.
void synthetic_field(double angle, double width, std::vector<dem::Vec2> &x, std::vector<double> &xi)
{
  std::mt19937_64                        rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const dem::Vec2 centre(0.15, 0.15), normal(-std::sin(angle), std::cos(angle));
  x.clear();
  xi.clear();
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j)
      {
        const dem::Vec2 p(0.01 * (i + 0.5 + 0.6 * u(rng)), 0.01 * (j + 0.5 + 0.6 * u(rng)));
        x.push_back(p);
        const double d = std::abs((p - centre).dot(normal));
        xi.push_back(d < 0.5 * width ? 1e-3 * (1 + 0.3 * u(rng)) : 1e-4 * (0.5 + u(rng)));
      }
}
} // namespace

TEST(ShearBand, RecoversThePlantedAngle)
{
  for (double deg : {60.0, 57.3, 35.0, 120.0, 145.0})
    {
      std::vector<dem::Vec2> x;
      std::vector<double>    xi;
      synthetic_field(deg * M_PI / 180, 0.02, x, xi);
      const ShearBand b = estimate_shear_band(x, xi, 0.02);
      ASSERT_TRUE(b.found);
      const double expected = deg <= 90 ? deg : 180 - deg;
      // Within 1.5° and within the estimator's own measurement error atan(width/length).
      EXPECT_NEAR(b.angle * 180 / M_PI, expected, 1.5) << "planted " << deg << "°";
      EXPECT_NEAR(b.raw_angle * 180 / M_PI, deg, 1.5);
      EXPECT_LT(std::abs(b.angle * 180 / M_PI - expected), b.error * 180 / M_PI);
      // Width ≈ band width (uniform across it), length ≈ the chord through the square.
      EXPECT_NEAR(b.width, 0.02, 0.006);
      EXPECT_GT(b.length, 0.2);
      EXPECT_NEAR(b.error, std::atan(b.width / b.length), 1e-15);
      EXPECT_LT(b.error * 180 / M_PI, 6.0);
    }
}

TEST(ShearBand, UniformFieldHasNoBand)
{
  std::vector<dem::Vec2> x{dem::Vec2(0, 0), dem::Vec2(1, 0), dem::Vec2(0, 1), dem::Vec2(1, 1)};
  std::vector<double>    xi(4, 1.0);
  EXPECT_FALSE(estimate_shear_band(x, xi, 0.5).found);
}

TEST(BiaxialCurve, PeakFrictionDilatancyAndOnset)
{
  // q(ε1) = qp sin(π ε1/(2 εp)) up to εp, then a linear drop of 30 % to ε1 = 3 εp;
  // εv compacts to ε1 = 0.4 εp, then dilates with dεv/dε1 = s = −0.5 from there on.
  const double               p0 = 160e3, qp = 3 * p0, ep = 0.02, s = -0.5;
  std::vector<BiaxialRecord> c;
  for (int k = 0; k <= 300; ++k)
    {
      BiaxialRecord r;
      r.eps1          = 3 * ep * k / 300;
      r.sigma2        = p0;
      const double q  = r.eps1 <= ep ? qp * std::sin(M_PI * r.eps1 / (2 * ep))
                                     : qp * (1 - 0.15 * (r.eps1 - ep) / ep);
      r.sigma1        = p0 + q;
      const double e0 = 0.4 * ep;
      r.eps_v         = r.eps1 <= e0 ? 0.25 * r.eps1 : 0.25 * e0 + s * (r.eps1 - e0);
      c.push_back(r);
    }
  const BiaxialPeak p = analyse_biaxial_curve(c);
  EXPECT_NEAR(p.eps1_peak, ep, 1e-12);
  EXPECT_NEAR(p.sigma1_peak, p0 + qp, 1e-6);
  EXPECT_NEAR(std::sin(p.friction_angle), qp / (qp + 2 * p0), 1e-12);
  EXPECT_NEAR(std::sin(p.dilatancy_angle), -s / (2 - s), 1e-9);
  EXPECT_NEAR(p.post_peak_drop, 0.30, 1e-9);
  EXPECT_NEAR(p.dilatancy_onset, 0.4 * ep, 1e-12);
  EXPECT_FALSE(p.peak_is_last);
}

TEST(BiaxialCurve, PowerLawExponent)
{
  std::vector<double> x, y;
  for (double p : {40e3, 80e3, 160e3, 320e3, 640e3, 1280e3})
    {
      x.push_back(p);
      y.push_back(2.5 * std::pow(p, 0.93));
    }
  const PowerLaw f = fit_power_law(x, y);
  EXPECT_NEAR(f.exponent, 0.93, 1e-12);
  EXPECT_NEAR(f.prefactor, 2.5, 1e-9);
  EXPECT_EQ(fit_power_law({1.0}, {2.0}).exponent, 0.0);
}

/// The curve of a linear elastic 2D continuum under σ2 held (MODEL.md TARGETS B5):
/// ε2 = −ν ε1, εv = ε1 + ε2 = (1 − ν) ε1, up to the strain `elastic_end`; beyond it the
/// volume dilates (slope −0.5); q peaks at ε1 = 0.02.
std::vector<BiaxialRecord> elastic_curve(double nu, double elastic_end)
{
  std::vector<BiaxialRecord> c;
  const double               p0 = 160e3, youngs = 2e8, peak = 0.02;
  for (int k = 0; k <= 400; ++k)
    {
      BiaxialRecord r;
      r.eps1   = 2 * peak * k / 400;
      r.sigma2 = p0;
      r.sigma1 = p0 + youngs * std::min(r.eps1, peak) - (r.eps1 > peak ? 1e5 : 0.0);
      r.eps_v  = r.eps1 <= elastic_end ? (1 - nu) * r.eps1
                                       : (1 - nu) * elastic_end - 0.5 * (r.eps1 - elastic_end);
      c.push_back(r);
    }
  return c;
}

TEST(BiaxialCurve, InitialPoissonRatioOfAnElasticContinuum)
{
  // 2D reading: ν0 = 1 − dεv/dε1 recovers the 2D Poisson ratio exactly (the window
  // ε1 ≤ ε1_peak/10 lies inside the elastic part).
  for (const double nu : {0.0, 0.07, 0.2, 0.33})
    {
      const BiaxialPeak p = analyse_biaxial_curve(elastic_curve(nu, 0.004));
      EXPECT_NEAR(p.initial_slope, 1 - nu, 1e-9) << nu;
      EXPECT_NEAR(p.initial_poisson_ratio, nu, 1e-9) << nu;
    }
  // Plane strain of a 3D isotropic solid with ν3: dε2/dε1 = −ν3/(1 − ν3) at σ2 held, so
  // r = ν3/(1 − ν3) and the plane-strain reading r/(1 + r) gives ν3 back.
  for (const double nu3 : {0.1, 0.25, 0.4})
    {
      const double      r = nu3 / (1 - nu3);
      const BiaxialPeak p = analyse_biaxial_curve(elastic_curve(r, 0.004));
      EXPECT_NEAR(p.initial_poisson_ratio_plane_strain, nu3, 1e-9) << nu3;
    }
  // The window ends at ε1_peak/10 = 0.002: dilation from ε1 = 0.0021 on does not enter it,
  // dilation from 0.001 on does.
  EXPECT_NEAR(analyse_biaxial_curve(elastic_curve(0.1, 0.0021)).initial_poisson_ratio, 0.1, 1e-9);
  EXPECT_GT(analyse_biaxial_curve(elastic_curve(0.1, 0.001)).initial_poisson_ratio, 0.3);
}

TEST(BiaxialParameters, BadValuesAreRejected)
{
  BiaxialTestParameters p;
  p.strain_rate = -1;
  EXPECT_THROW(p.validate(), dem::ParameterError);
  p       = BiaxialTestParameters();
  p.cells = 2;
  EXPECT_THROW(p.validate(), dem::ParameterError);
}

TEST(ShearBand, AFewOutliersDoNotDecide)
{
  std::vector<dem::Vec2> x;
  std::vector<double>    xi;
  synthetic_field(62 * M_PI / 180, 0.02, x, xi);
  // A row of grains along the left side with a hundred times the band's slip.
  for (std::size_t k = 0; k < x.size(); ++k)
    if (x[k].x() < 0.01 && x[k].y() > 0.05 && x[k].y() < 0.12)
      xi[k] = 0.1;
  const ShearBand b = estimate_shear_band(x, xi, 0.02);
  ASSERT_TRUE(b.found);
  EXPECT_NEAR(b.angle * 180 / M_PI, 62, 1.5);
  // Ignored entries (NaN) do not count.
  xi[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NEAR(estimate_shear_band(x, xi, 0.02).angle * 180 / M_PI, 62, 1.5);
}
