// Contact fabric (MODEL.md §6, thesis Eqs. (6.10), (6.31)): Fourier coefficients of
// synthetic contact sets against hand values and against densities sampled by their
// inverse distribution function, the normalisation (1/2π)∫Ω dϕ = N, the axis convention
// (ϕ from axis 1 = y) and the fabric of the contacts of an assembly.
#include "dem/fabric.h"
#include "dem_test_shapes.h"

#include <gtest/gtest.h>

#include <cmath>

using dem::Vec2;
using namespace dem_test;

namespace
{
/// Unit vector at angle phi counter-clockwise from the y axis.
Vec2 from_axis1(double phi)
{
  return Vec2(-std::sin(phi), std::cos(phi));
}

/// Contacts with n_y branch vectors along y, n_x along x and n_d along each diagonal.
std::vector<Vec2> cross_set(int n_y, int n_x, int n_d)
{
  std::vector<Vec2> b;
  for (int k = 0; k < n_y; ++k)
    b.push_back(k % 2 ? Vec2(0, 1) : Vec2(0, -2));
  for (int k = 0; k < n_x; ++k)
    b.push_back(Vec2(1.5, 0));
  for (int k = 0; k < n_d; ++k)
    {
      b.push_back(Vec2(1, 1));
      b.push_back(Vec2(-1, 1));
    }
  return b;
}

/// Orientations in [0, π) at the quantiles (k + ½)/m of the density a0 + a1 cos 2ϕ + a2 cos 4ϕ.
std::vector<double> quantile_orientations(double a0, double a1, double a2, int m)
{
  auto cdf = [&](double p) {
    return (a0 * p + a1 * std::sin(2 * p) / 2 + a2 * std::sin(4 * p) / 4) / (a0 * M_PI);
  };
  std::vector<double> phi(m);
  for (int k = 0; k < m; ++k)
    {
      const double target = (k + 0.5) / m;
      double       lo = 0, hi = M_PI;
      for (int it = 0; it < 80; ++it)
        {
          const double mid              = 0.5 * (lo + hi);
          (cdf(mid) < target ? lo : hi) = mid;
        }
      phi[k] = 0.5 * (lo + hi);
    }
  return phi;
}
} // namespace

// Along y: cos 2ϕ = cos 4ϕ = 1; along x: cos 2ϕ = −1, cos 4ϕ = 1; diagonals: 0, −1.
// a_k = (2/(N0 N_g)) Σ_ends cos 2kϕ with two ends per contact.
TEST(Fabric, HandValuesOfAxisAndDiagonalContacts)
{
  const int         n_y = 30, n_x = 10, n_d = 5, n_grains = 40;
  const double      n0 = 4.0;
  const auto        b  = cross_set(n_y, n_x, n_d);
  std::vector<bool> sliding(b.size(), false);
  for (int k = 0; k < n_y; k += 3)
    sliding[k] = true;          // 10 sliding contacts along y
  sliding[n_y]          = true; // one along x
  const dem::Fabric f   = dem::fabric(b, sliding, n_grains, n0);
  const int         n_c = n_y + n_x + 2 * n_d;
  EXPECT_EQ(f.n_ends, 2 * n_c);
  EXPECT_DOUBLE_EQ(f.coordination, 2.0 * n_c / n_grains);
  EXPECT_DOUBLE_EQ(f.a0, f.coordination / n0);
  const double w = 2.0 / (n0 * n_grains);
  EXPECT_NEAR(f.a1, w * 2 * (n_y - n_x), 1e-14);
  EXPECT_NEAR(f.a2, w * 2 * (n_y + n_x - 2 * n_d), 1e-14);
  EXPECT_NEAR(f.b1, 0.0, 1e-14) << "set symmetric about the y axis";
  EXPECT_NEAR(f.b2, 0.0, 1e-14);
  EXPECT_EQ(f.n_sliding_ends, 22);
  EXPECT_NEAR(f.c0, 22.0 / (n0 * n_grains), 1e-14);
  EXPECT_NEAR(f.c1, w * 2 * (10 - 1), 1e-14);
  EXPECT_NEAR(f.c2, w * 2 * (10 + 1), 1e-14);
  EXPECT_NEAR(f.anisotropy, (n0 - f.coordination) / f.coordination, 1e-14);
  EXPECT_GT(f.a1, 0) << "more contacts along axis 1 (y) must give a1 > 0";
}

// The axis convention: branch vectors along y give a1 = +2a0, along x a1 = −2a0; a
// uniaxial fabric turned by θ counter-clockwise gives a1 = 2a0 cos 2θ, b1 = 2a0 sin 2θ.
TEST(Fabric, AxisConvention)
{
  const double n0 = 3.0;
  const auto   fy = dem::fabric({Vec2(0, 1), Vec2(0, -0.5)}, {}, 2, n0);
  EXPECT_NEAR(fy.a1, 2 * fy.a0, 1e-15);
  const auto fx = dem::fabric({Vec2(2, 0), Vec2(-1, 0)}, {}, 2, n0);
  EXPECT_NEAR(fx.a1, -2 * fx.a0, 1e-15);
  EXPECT_NEAR(fx.a2, 2 * fx.a0, 1e-15);
  const double theta = 0.3;
  const auto   ft    = dem::fabric({from_axis1(theta)}, {}, 1, n0);
  EXPECT_NEAR(dem::orientation_from_axis1(from_axis1(theta)), theta, 1e-15);
  EXPECT_NEAR(ft.a1, 2 * ft.a0 * std::cos(2 * theta), 1e-14);
  EXPECT_NEAR(ft.b1, 2 * ft.a0 * std::sin(2 * theta), 1e-14);
  EXPECT_NEAR(ft.a2, 2 * ft.a0 * std::cos(4 * theta), 1e-14);
  EXPECT_NEAR(ft.b2, 2 * ft.a0 * std::sin(4 * theta), 1e-14);
}

// Contacts whose orientations follow Ω = N0 [a0 + a1 cos 2ϕ + a2 cos 4ϕ] (quantiles of its
// distribution) give back a0, a1, a2; Ωs on a subset likewise; (1/2π)∫Ω dϕ = N.
TEST(Fabric, RecoversCoefficientsOfSampledDistributions)
{
  const double      n0 = 4.0, a0 = 0.9, a1 = 0.35, a2 = -0.12;
  const int         n_grains = 10000;
  const int         n_c      = static_cast<int>(std::lround(a0 * n0 * n_grains / 2));
  const auto        phi      = quantile_orientations(a0, a1, a2, n_c);
  std::vector<Vec2> b;
  for (int k = 0; k < n_c; ++k)
    b.push_back((k % 2 ? 1.0 : -1.0) * (1 + 0.1 * (k % 7)) * from_axis1(phi[k]));

  // Sliding: every contact of a second distribution, appended.
  const double      c0 = 0.1, c1 = -0.05, c2 = 0.03;
  const int         n_s   = static_cast<int>(std::lround(c0 * n0 * n_grains / 2));
  const auto        phi_s = quantile_orientations(c0, c1, c2, n_s);
  std::vector<Vec2> all   = b;
  for (int k = 0; k < n_s; ++k)
    all.push_back(from_axis1(phi_s[k]));
  std::vector<bool> sliding(n_c, false);
  sliding.resize(all.size(), true);

  const dem::Fabric f = dem::fabric(b, {}, n_grains, n0);
  EXPECT_NEAR(f.a0, a0, 1e-12);
  EXPECT_NEAR(f.a1, a1, 1e-6);
  EXPECT_NEAR(f.a2, a2, 1e-6);
  EXPECT_NEAR(f.b1, 0.0, 1e-6);
  EXPECT_NEAR(f.b2, 0.0, 1e-6);
  EXPECT_NEAR(f.anisotropy, (n0 - a0 * n0) / (a0 * n0), 1e-12);

  const dem::Fabric fs = dem::fabric(all, sliding, n_grains, n0);
  EXPECT_NEAR(fs.c0, c0, 1e-12);
  EXPECT_NEAR(fs.c1, c1, 1e-6);
  EXPECT_NEAR(fs.c2, c2, 1e-6);

  // (1/2π)∫Ω dϕ = N and (1/2π)∫Ωs dϕ = N_s,ends/N_g, by the trapezoidal rule (exact for
  // trigonometric polynomials of low degree).
  const int n_q  = 64;
  double    mean = 0, mean_s = 0;
  for (int q = 0; q < n_q; ++q)
    {
      mean += fs.omega(2 * M_PI * q / n_q) / n_q;
      mean_s += fs.omega_sliding(2 * M_PI * q / n_q) / n_q;
    }
  EXPECT_NEAR(mean, fs.coordination, 1e-12);
  EXPECT_NEAR(mean_s, static_cast<double>(fs.n_sliding_ends) / n_grains, 1e-12);
  EXPECT_DOUBLE_EQ(fs.coordination, static_cast<double>(fs.n_ends) / n_grains);
}

// A column of three overlapping squares: two contacts along y, N = 4/3, a1 = a2 = 2N/N0;
// a row gives a1 = −2N/N0; a subset counts each contact once per member grain.
TEST(Fabric, AssemblyContacts)
{
  const double n0 = 4.0;
  for (bool column : {true, false})
    {
      dem::Assembly a;
      for (int k = 0; k < 3; ++k)
        a.add_grain(rectangle(column ? Vec2(0, 0.0099 * k) : Vec2(0.0099 * k, 0), 0.01, 0.01));
      ASSERT_TRUE(a.step().ok());
      ASSERT_EQ(a.contacts().size(), 2u);
      const dem::Fabric f = dem::fabric(a, n0);
      EXPECT_NEAR(f.coordination, 4.0 / 3.0, 1e-15);
      EXPECT_NEAR(f.a1, (column ? 2 : -2) * f.coordination / n0, 1e-9);
      EXPECT_NEAR(f.a2, 2 * f.coordination / n0, 1e-9);
      const dem::Fabric fn = dem::fabric(a, n0, {}, dem::FabricDirection::normal);
      EXPECT_NEAR(fn.a1, f.a1, 1e-9) << "face-to-face contacts: normal ∥ branch vector";
      const dem::Fabric end = dem::fabric(a, n0, {0});
      EXPECT_EQ(end.n_grains, 1);
      EXPECT_EQ(end.n_ends, 1);
      EXPECT_NEAR(end.coordination, 1.0, 1e-15);
      const dem::Fabric mid = dem::fabric(a, n0, {1});
      EXPECT_EQ(mid.n_ends, 2);
    }
}

TEST(Fabric, RejectsBadInput)
{
  EXPECT_THROW(dem::fabric({Vec2(1, 0)}, {}, 1, 0.0), dem::ParameterError);
  EXPECT_THROW(dem::fabric({Vec2(1, 0)}, {}, 0, 4.0), std::invalid_argument);
  EXPECT_THROW(dem::fabric({Vec2(0, 0)}, {}, 1, 4.0), std::invalid_argument);
  EXPECT_THROW(dem::fabric({Vec2(1, 0)}, {true, false}, 1, 4.0), std::invalid_argument);
}
