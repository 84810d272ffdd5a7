// fem::FittedEnvelopeLaw, the fitted hypoplastic law dε = M dσ + m |dσ| of MODEL.md §7:
// the closed-form inverse reproduces prescribed stress increments through the forward law,
// m = 0 is linear and equals M⁻¹ (for an isotropic M the plane-strain elastic stiffness),
// the consistent tangent matches central differences, invalid laws are refused.
#include "fitted_envelope_law.h"
#include "linear_elastic.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace fem;

namespace
{
using Vector2 = dealii::Tensor<1, 2>;

FittedEnvelopeParameters law(double m11, double m12, double m21, double m22, double s1, double s2)
{
  FittedEnvelopeParameters p;
  p.linear[0][0] = m11, p.linear[0][1] = m12;
  p.linear[1][0] = m21, p.linear[1][1] = m22;
  p.shift[0] = s1, p.shift[1] = s2;
  return p;
}

/// Synthetic laws of the size `rve envelope` fits (1/Pa at p ≈ 160 kPa): symmetric and
/// non-symmetric M, det M < 0, shifts up to |M⁻¹ m| ≈ 0.9.
std::vector<FittedEnvelopeParameters> synthetic_laws()
{
  return {law(5e-8, -1e-8, -1e-8, 6e-8, 1e-8, 2e-8),
          law(4e-8, 1.5e-8, -0.5e-8, 9e-8, -2.5e-8, 3e-8),
          law(2e-8, 0, 0, 3e-8, 0, 2.7e-8),
          law(-1e-8, 5e-8, 4e-8, 3e-8, 1e-9, -2e-9),
          law(5e-8, -1e-8, -1e-8, 6e-8, 0, 0)};
}

/// (de, dγ) of a Voigt strain and (dp, dq) of a Voigt stress (MODEL.md §0).
Vector2 thesis_strain(const Voigt &e)
{
  return Vector2({-(e[0] + e[1]), -(e[1] - e[0])});
}
Vector2 thesis_stress(const Voigt &s)
{
  return Vector2({-(s[0] + s[1]) / 2, -(s[1] - s[0]) / 2});
}

double shift_ratio(const FittedEnvelopeParameters &p)
{
  return (dealii::invert(p.linear) * p.shift).norm();
}
} // namespace

TEST(FittedEnvelopeLaw, InverseReproducesPrescribedStressIncrements)
{
  for (const FittedEnvelopeParameters &p : synthetic_laws())
    {
      const FittedEnvelopeLaw m(p);
      double                  worst = 0;
      for (int k = 0; k < 360; ++k)
        for (const double size : {1e-3, 16., 1e5})
          {
            const double  t = 2 * M_PI * (k + 0.37) / 360;
            const Vector2 ds({size * std::cos(t), size * std::sin(t)});
            const Vector2 back = m.stress_increment(m.strain_increment(ds));
            worst              = std::max(worst, (back - ds).norm() / ds.norm());
          }
      EXPECT_LT(worst, 1e-10) << "|M⁻¹ m| = " << shift_ratio(p);
      std::printf("|M^-1 m| = %.3f: worst relative inverse error %.2e\n", shift_ratio(p), worst);
    }
}

// Through evaluate(): the Voigt stress increment, mapped to (dp, dq) and through the forward
// law, gives back the Voigt strain increment's (de, dγ); σ_xy = (M⁻¹)_22 γ_xy.
TEST(FittedEnvelopeLaw, EvaluateIsTheInverseInVoigtVariables)
{
  const FittedEnvelopeParameters p = synthetic_laws()[1];
  FittedEnvelopeLaw              m(p);
  const Voigt                    s0({-150e3, -170e3, 2e3});
  m.set_initial_stress(s0, -160e3);
  for (int k = 0; k < 24; ++k)
    {
      const double           t = 2 * M_PI * k / 24;
      const Voigt            de({1e-4 * std::cos(t), 1e-4 * std::sin(t), 3e-5 * std::cos(3 * t)});
      const MaterialResponse r = m.evaluate(de, TangentKind::consistent);
      ASSERT_EQ(r.status, MaterialStatus::ok);
      EXPECT_TRUE(std::isnan(r.stress_zz));
      const Vector2 forward = m.strain_increment(thesis_stress(r.stress - s0));
      EXPECT_LT((forward - thesis_strain(de)).norm(), 1e-10 * thesis_strain(de).norm()) << k;
      EXPECT_NEAR(r.stress[2] - s0[2],
                  dealii::invert(p.linear)[1][1] * de[2],
                  1e-12 * std::abs(r.stress[2]));
      EXPECT_EQ(r.tangent[0][2], 0.);
      EXPECT_EQ(r.tangent[2][0], 0.);
    }
  EXPECT_EQ(m.committed_stress(), s0) << "evaluate does not commit";
  {
    // cost of one evaluate() with the consistent tangent (printed for fem/README.md)
    const int  n   = 200000;
    double     sum = 0;
    const auto t0  = std::chrono::steady_clock::now();
    for (int k = 0; k < n; ++k)
      {
        const double t = 1e-3 * k;
        sum += m.evaluate(Voigt({1e-4 * std::cos(t), 1e-4 * std::sin(t), 1e-5}),
                          TangentKind::consistent)
                   .tangent[0][0];
      }
    const double ns =
        1e9 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
    EXPECT_TRUE(std::isfinite(sum));
    std::printf("evaluate() with the consistent tangent: %.0f ns per call\n", ns);
  }
  m.commit();
  EXPECT_NE(m.committed_stress(), s0);
  const Voigt committed = m.committed_stress();
  m.evaluate(Voigt({1e-3, 0., 0.}), TangentKind::consistent);
  m.rollback();
  m.commit();
  EXPECT_EQ(m.committed_stress(), committed) << "rollback drops the trial state";

  std::string bytes;
  m.save_committed_state(bytes);
  FittedEnvelopeLaw restored(p);
  restored.load_committed_state(bytes);
  EXPECT_EQ(restored.committed_stress(), committed);
  EXPECT_THROW(restored.load_committed_state(bytes + "x"), std::runtime_error);
}

// m = 0: linear, the tangent is M⁻¹ mapped to Voigt for every increment; for the isotropic M
// of MODEL.md §7 (α = 0) with the 2D constants of a plane-strain (E, ν) it is the plane-strain
// elastic stiffness, shear term included.
TEST(FittedEnvelopeLaw, WithoutShiftItIsLinearAndIsotropicMIsPlaneStrainElasticity)
{
  const double                   e3 = 80e6, nu3 = 0.25;
  const double                   e2 = e3 / (1 - nu3 * nu3), nu2 = nu3 / (1 - nu3);
  const FittedEnvelopeParameters iso = law(2 * (1 - nu2) / e2, 0, 0, 2 * (1 + nu2) / e2, 0, 0);
  FittedEnvelopeLaw              m(iso);
  const VoigtMatrix              c = plane_strain_stiffness(e3, nu3);
  const Voigt                    de({2e-4, -5e-4, 1e-4});
  const MaterialResponse         r = m.evaluate(de, TangentKind::consistent);
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      EXPECT_NEAR(r.tangent[i][j], c[i][j], 1e-9 * c.norm()) << i << j;
  const Voigt expected = c * de;
  for (unsigned int i = 0; i < 3; ++i)
    EXPECT_NEAR(r.stress[i], expected[i], 1e-9 * expected.norm());

  const FittedEnvelopeParameters general = synthetic_laws()[4];
  FittedEnvelopeLaw              g(general);
  const dealii::Tensor<2, 2>     inv = dealii::invert(general.linear);
  // B M⁻¹ A with A: (ε_xx, ε_yy) → (de, dγ), B: (dp, dq) → (σ_xx, σ_yy)
  const double           a[2][2] = {{-1, -1}, {1, -1}}, b[2][2] = {{-1, 1}, {-1, -1}};
  const MaterialResponse r0 = g.evaluate(Voigt(), TangentKind::consistent);
  for (const Voigt &d : {Voigt({1e-4, 0, 0}), Voigt({-3e-4, 2e-4, 5e-5}), Voigt()})
    {
      const MaterialResponse rd = g.evaluate(d, TangentKind::consistent);
      for (unsigned int i = 0; i < 2; ++i)
        for (unsigned int j = 0; j < 2; ++j)
          {
            double want = 0;
            for (unsigned int k = 0; k < 2; ++k)
              for (unsigned int l = 0; l < 2; ++l)
                want += b[i][k] * inv[k][l] * a[l][j];
            EXPECT_NEAR(rd.tangent[i][j], want, 1e-12 * std::abs(want) + 1e-3);
            EXPECT_EQ(rd.tangent[i][j], r0.tangent[i][j]);
          }
      const Voigt linear = rd.tangent * d;
      for (unsigned int i = 0; i < 3; ++i)
        EXPECT_NEAR(rd.stress[i], linear[i], 1e-12 * (linear.norm() + 1));
    }
}

TEST(FittedEnvelopeLaw, ConsistentTangentMatchesCentralDifferences)
{
  for (const FittedEnvelopeParameters &p : synthetic_laws())
    {
      FittedEnvelopeLaw m(p);
      double            worst = 0;
      for (int k = 0; k < 36; ++k)
        {
          const double      t = 2 * M_PI * (k + 0.5) / 36;
          const Voigt       de({2e-4 * std::cos(t), 2e-4 * std::sin(t), 1e-4 * std::sin(2 * t)});
          const VoigtMatrix c = m.evaluate(de, TangentKind::consistent).tangent;
          const double      h = 1e-5 * de.norm();
          VoigtMatrix       fd;
          for (unsigned int j = 0; j < 3; ++j)
            {
              Voigt plus = de, minus = de;
              plus[j] += h;
              minus[j] -= h;
              const Voigt diff = (m.evaluate(plus, TangentKind::consistent).stress -
                                  m.evaluate(minus, TangentKind::consistent).stress) /
                                 (2 * h);
              for (unsigned int i = 0; i < 3; ++i)
                fd[i][j] = diff[i];
            }
          worst = std::max(worst, (c - fd).norm() / c.norm());
        }
      EXPECT_LT(worst, 1e-6) << "|M⁻¹ m| = " << shift_ratio(p);
      std::printf("|M^-1 m| = %.3f: worst relative tangent error %.2e\n", shift_ratio(p), worst);
    }
}

TEST(FittedEnvelopeLaw, LawsWithoutUniqueInverseAreRefused)
{
  const auto refused = [](const FittedEnvelopeParameters &p, const std::string &names) {
    try
      {
        FittedEnvelopeLaw m(p);
        ADD_FAILURE() << names << " accepted";
      }
    catch (const std::invalid_argument &e)
      {
        EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
      }
  };
  refused(law(1e-8, 2e-8, 2e-8, 4e-8, 0, 0), "M =");
  refused(law(5e-8, 0, 0, 6e-8, 5e-8, 1e-8), "m =");
  refused(law(5e-8, 0, 0, 6e-8, NAN, 0), "finite");
  refused(law(5e-8, 0, 0, -6e-8, 0, 0), "M22");
}
