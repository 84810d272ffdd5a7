// Unit tests of the material laws: tangents against finite differences, the
// thesis flow rule, the coaxial extension and its rotation choice, the table.
#include "elastoplastic.h"
#include "hypoplastic.h"
#include "linear_elastic.h"
#include "response_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

using namespace fem;

namespace
{
constexpr double deg = M_PI / 180.;

/// Table with constant (E, ν, α, φ, ψ, h) over a 2 × 2 grid.
std::shared_ptr<const ResponseTable>
constant_table(double E, double nu, double alpha, double phi_deg, double psi_deg, double h)
{
  std::vector<ResponseTable::Row> rows;
  for (double p : {1e4, 1e7})
    for (double r : {0., 1.})
      rows.push_back({p, r, E, nu, alpha, phi_deg, psi_deg, h});
  return std::make_shared<const ResponseTable>(rows);
}

/// The example-like table: parameters varying with p and q/p.
std::shared_ptr<const ResponseTable> varying_table()
{
  std::vector<ResponseTable::Row> rows;
  for (double p : {40e3, 160e3, 640e3})
    for (double r : {0., 0.2, 0.4, 0.6, 0.8})
      rows.push_back({p,
                      r,
                      150e6 * std::sqrt(p / 160e3) * (1. - 0.3 * std::max(0., r - 0.4)),
                      0.07 + 0.15 * r,
                      r > 0.4 ? 0.3 * (r - 0.4) : 0.,
                      78.9 + 59.1 * r,
                      46. + 88.3 * r,
                      200. * p * (1. - r / 0.9)});
  return std::make_shared<const ResponseTable>(rows);
}

/// Stress of principal values (axial s1 along axis 1, lateral s2) in a frame rotated by β.
Voigt rotated_stress(const double s1, const double s2, const double beta)
{
  const double c = std::cos(beta), s = std::sin(beta);
  // axis 1 = (−s, c), axis 2 = (c, s)
  return Voigt{{s1 * s * s + s2 * c * c, s1 * c * c + s2 * s * s, (s2 - s1) * s * c}};
}

/// Voigt strain (ε_xx, ε_yy, γ_xy) of frame components (e11, e22, g12) in a frame rotated by β.
Voigt rotated_strain(const double e11, const double e22, const double g12, const double beta)
{
  const double c = std::cos(beta), s = std::sin(beta);
  const double exx = e11 * s * s + e22 * c * c - g12 * s * c;
  const double eyy = e11 * c * c + e22 * s * s + g12 * s * c;
  const double gxy = 2. * s * c * (e22 - e11) + g12 * (c * c - s * s);
  return Voigt{{exx, eyy, gxy}};
}

/// Rotation of a Voigt stress / strain by ω (tensor rotation Q σ Qᵀ).
Voigt rotate(const Voigt &v, const double omega, const bool strain)
{
  const double c = std::cos(omega), s = std::sin(omega);
  const double xy      = strain ? 0.5 * v[2] : v[2];
  const double t[2][2] = {{v[0], xy}, {xy, v[1]}};
  const double q[2][2] = {{c, -s}, {s, c}};
  double       r[2][2] = {{0., 0.}, {0., 0.}};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        for (int l = 0; l < 2; ++l)
          r[i][j] += q[i][k] * t[k][l] * q[j][l];
  return Voigt{{r[0][0], r[1][1], strain ? 2. * r[0][1] : r[0][1]}};
}

VoigtMatrix finite_difference_tangent(Material &m, const Voigt &de, const double h)
{
  VoigtMatrix c;
  for (unsigned int j = 0; j < 3; ++j)
    {
      Voigt plus = de, minus = de;
      plus[j] += h;
      minus[j] -= h;
      const Voigt sp = m.evaluate(plus, TangentKind::consistent).stress;
      const Voigt sm = m.evaluate(minus, TangentKind::consistent).stress;
      for (unsigned int i = 0; i < 3; ++i)
        c[i][j] = (sp[i] - sm[i]) / (2. * h);
    }
  return c;
}

double max_abs(const VoigtMatrix &c)
{
  double m = 0.;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      m = std::max(m, std::abs(c[i][j]));
  return m;
}
} // namespace

TEST(LinearElastic, PlaneStrainStressAndTangent)
{
  const double  E = 100e6, nu = 0.25;
  LinearElastic m(E, nu);
  m.set_initial_stress(Voigt{{-1e3, -2e3, 5e2}}, -7e2);
  const Voigt            de{{1e-4, -2e-4, 3e-4}};
  const MaterialResponse r      = m.evaluate(de, TangentKind::consistent);
  const double           lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  EXPECT_NEAR(r.stress[0], -1e3 + (lambda + 2 * mu) * 1e-4 + lambda * -2e-4, 1e-6) << "sigma_xx";
  EXPECT_NEAR(r.stress[1], -2e3 + lambda * 1e-4 + (lambda + 2 * mu) * -2e-4, 1e-6) << "sigma_yy";
  EXPECT_NEAR(r.stress[2], 5e2 + mu * 3e-4, 1e-6) << "sigma_xy uses engineering gamma";
  EXPECT_NEAR(r.stress_zz, -7e2 + lambda * (1e-4 - 2e-4), 1e-6) << "sigma_zz of plane strain";
  m.rollback();
  EXPECT_NEAR(m.committed_stress()[0], -1e3, 0.) << "rollback keeps the committed state";
  m.evaluate(de, TangentKind::consistent);
  m.commit();
  EXPECT_NEAR(m.committed_stress()[2], 5e2 + mu * 3e-4, 1e-9) << "commit takes the trial state";
}

TEST(Elastoplastic, FlowRuleInFixedAxesMatchesThesisCompliance)
{
  // Principal axes aligned with the sample (β = 0): the law is MODEL.md §7 verbatim.
  const double  E = 120e6, nu = 0.15, alpha = 0.05, phi = 80., psi = 60., h = 20e6;
  Elastoplastic m(constant_table(E, nu, alpha, phi, psi, h));
  const Voigt   stress{{-100e3, -220e3, 0.}}; // σ2 = lateral (x), σ1 = axial (y)
  for (const double angle : {0., 40., 95., 170., 230., 300.})
    {
      const Voigt de{{-1e-4 * std::cos(angle * deg), -1e-4 * std::sin(angle * deg), 0.}};
      bool        loading = false;
      const Voigt ds      = m.stress_rate(stress, de, loading);
      // thesis variables, 1 = axial = y, compression positive
      const double dp = -0.5 * (ds[1] + ds[0]), dq = -0.5 * (ds[1] - ds[0]);
      const double dee = -(de[1] + de[0]), dg = -(de[1] - de[0]);
      const double load   = std::cos(phi * deg) * dp + std::sin(phi * deg) * dq;
      double       e_pred = (2. / E) * ((1. - nu) * dp - alpha * dq);
      double       g_pred = (2. / E) * (-alpha * dp + (1. + nu) * dq);
      if (load > 0.)
        {
          e_pred += load * std::cos(psi * deg) / h;
          g_pred += load * std::sin(psi * deg) / h;
        }
      EXPECT_EQ(loading, load > 0.) << "loading branch at strain direction " << angle;
      EXPECT_NEAR(e_pred, dee, 1e-12) << "de = D^-1 dsigma + <phi.dsigma> psi/h at " << angle;
      EXPECT_NEAR(g_pred, dg, 1e-12) << "dgamma at " << angle;
      EXPECT_NEAR(ds[2], 0., 1e-9) << "no shear stress without shear strain in the principal frame";
    }
}

TEST(Elastoplastic, IsotropicElasticTableIsIsotropicElasticityInAnyFrame)
{
  // h → ∞ switches plasticity off; α = 0: the coaxial extension with G = E/(2(1+ν))
  // must be 2D isotropic elasticity whatever the principal frame (the rotation choice).
  const double  E = 80e6, nu = 0.2;
  Elastoplastic m(constant_table(E, nu, 0., 80., 60., 1e300));
  const double  K = E / (2. * (1. - nu)), G = E / (2. * (1. + nu));
  for (const double beta : {0., 0.3, 1.1, 2.0})
    {
      const Voigt stress = rotated_stress(-300e3, -100e3, beta);
      const Voigt de{{2e-5, -7e-5, 4e-5}};
      bool        loading = false;
      const Voigt ds      = m.stress_rate(stress, de, loading);
      const Voigt expected{
          {(K + G) * de[0] + (K - G) * de[1], (K - G) * de[0] + (K + G) * de[1], G * de[2]}};
      for (unsigned int i = 0; i < 3; ++i)
        EXPECT_NEAR(ds[i], expected[i], 1e-9 * E * 1e-4) << "component " << i << ", beta " << beta;
    }
}

TEST(Elastoplastic, RotationOfPrincipalAxesIsResistedByElasticShearModulus)
{
  // A pure shear strain in the principal frame (e11 = e22 = 0) does not load the
  // (p, q) law: the frame shear stress is G γ12 with G = E/(2(1+ν)) of the table,
  // and the principal axes rotate by tan 2Δβ = 2Gγ12 / (σ2 − σ1).
  auto                  table = varying_table();
  ElastoplasticSettings exact_frame;
  exact_frame.isotropy_scale = 0.;
  Elastoplastic m(table, exact_frame);
  const double  beta = 0.4, s1 = -250e3, s2 = -110e3;
  const Voigt   stress = rotated_stress(s1, s2, beta);
  EXPECT_NEAR(Elastoplastic::principal_frame_angle(stress), beta, 1e-12) << "frame angle";
  const double g12     = 1e-5;
  bool         loading = true;
  const Voigt  ds      = m.stress_rate(stress, rotated_strain(0., 0., g12, beta), loading);
  EXPECT_FALSE(loading) << "a frame rotation alone is elastic";
  const double          p = -0.5 * (s1 + s2), r = -0.5 * (s1 - s2) / p;
  ResponseTable::Values v, dp, dr;
  table->interpolate(p, r, v, dp, dr);
  const double G = v[0] / (2. * (1. + v[1]));
  // back to the frame: σ12' = a1·dσ·a2
  const double c = std::cos(beta), s = std::sin(beta);
  const double ds12 = -s * c * ds[0] + s * c * ds[1] + (c * c - s * s) * ds[2];
  const double ds11 = ds[0] * s * s + ds[1] * c * c - 2. * ds[2] * s * c;
  EXPECT_NEAR(ds12, G * g12, 1e-9 * G * g12) << "frame shear stress = G gamma12";
  EXPECT_NEAR(ds11, 0., 1e-9 * G * g12) << "no normal stress from a frame rotation";
  const Voigt  after    = stress + ds;
  const double rotation = Elastoplastic::principal_frame_angle(after) - beta;
  EXPECT_NEAR(std::tan(2. * rotation), 2. * G * g12 / (s2 - s1), 1e-3 * 2. * G * g12 / (s2 - s1))
      << "principal axes rotate as the elastic shear modulus allows";
}

TEST(Elastoplastic, FrameIsTheContinuedPrincipalFrame)
{
  EXPECT_NEAR(Elastoplastic::principal_frame_angle(Voigt{{-100., -200., 0.}}), 0., 1e-15)
      << "sigma_yy more compressive: axis 1 = y, q > 0";
  EXPECT_NEAR(Elastoplastic::principal_frame_angle(Voigt{{-200., -100., 0.}}), 0., 1e-15)
      << "sigma_xx more compressive: still axis 1 = y (sample axes), q < 0";
  EXPECT_NEAR(Elastoplastic::principal_frame_angle(rotated_stress(-200., -100., 1.0)),
              1.0 - M_PI / 2.,
              1e-12)
      << "from the sample frame: the principal branch nearest y";
  EXPECT_NEAR(
      Elastoplastic::principal_frame_angle(rotated_stress(-200., -100., 1.0), 0.9), 1.0, 1e-12)
      << "from a committed frame at 0.9 rad: the branch continued from it";
  EXPECT_EQ(Elastoplastic::principal_frame_angle(Voigt{{-100., -100., 0.}}, 0.3), 0.3)
      << "isotropic stress keeps the committed frame";
}

TEST(Elastoplastic, ResponseIsContinuousThroughIsotropicStates)
{
  // Lateral and axial deviators of the same tiny size give nearly the same
  // response at a nearly isotropic state: no jump of the frame at q = 0.
  Elastoplastic m(varying_table());
  const Voigt   de{{-1e-4, -2e-4, 0.}};
  bool          l1 = false, l2 = false;
  const Voigt   a = m.stress_rate(Voigt{{-160e3, -160e3 - 1e-3, 0.}}, de, l1);
  const Voigt   b = m.stress_rate(Voigt{{-160e3 - 1e-3, -160e3, 0.}}, de, l2);
  EXPECT_LT((a - b).norm(), 1e-6 * a.norm()) << "stress rate on both sides of q = 0";

  // A vanishing shear deviator: principal axes at ±45°, but the biased frame
  // stays at the sample axes, so the response does not jump with its sign.
  const Voigt c = m.stress_rate(Voigt{{-160e3, -160e3, 1e-3}}, de, l1);
  const Voigt d = m.stress_rate(Voigt{{-160e3, -160e3, -1e-3}}, de, l2);
  EXPECT_LT((c - d).norm(), 1e-6 * c.norm()) << "biased frame near isotropy";
  EXPECT_NEAR(m.frame_angle(Voigt{{-160e3, -160e3, 1e-3}}), 0., 1e-6)
      << "sample axes near isotropy";
  EXPECT_NEAR(m.frame_angle(rotated_stress(-250e3, -100e3, 0.3)), 0.3, 1e-3)
      << "principal axes once the deviator is large (rho = 0.43 >> rho0 = 0.01)";
  ElastoplasticSettings exact_frame;
  exact_frame.isotropy_scale = 0.;
  Elastoplastic raw(varying_table(), exact_frame);
  const Voigt   e = raw.stress_rate(Voigt{{-160e3, -160e3, 1e-3}}, de, l1);
  const Voigt   f = raw.stress_rate(Voigt{{-160e3, -160e3, -1e-3}}, de, l2);
  EXPECT_GT((e - f).norm(), 1e-3 * e.norm())
      << "without the bias the response jumps (the test can fail)";
}

TEST(Elastoplastic, ResponseIsObjectiveUnderRotation)
{
  ElastoplasticSettings exact_frame;
  exact_frame.isotropy_scale = 0.;
  Elastoplastic a(varying_table(), exact_frame), b(varying_table(), exact_frame);
  const Voigt   stress = rotated_stress(-300e3, -150e3, 0.2);
  const Voigt   de{{3e-4, -8e-4, 2e-4}};
  const double  omega = 0.4; // both frames are continued from the sample axes (|beta| < 45 deg)
  a.set_initial_stress(stress, 0.);
  b.set_initial_stress(rotate(stress, omega, false), 0.);
  const Voigt sa = a.evaluate(de, TangentKind::consistent).stress;
  const Voigt sb = b.evaluate(rotate(de, omega, true), TangentKind::consistent).stress;
  const Voigt ra = rotate(sa, omega, false);
  for (unsigned int i = 0; i < 3; ++i)
    EXPECT_NEAR(sb[i], ra[i], 1e-6 * 300e3) << "rotated state and increment give rotated stress, "
                                            << "component " << i;
}

TEST(Elastoplastic, ConsistentTangentMatchesFiniteDifferences)
{
  ElastoplasticSettings settings;
  settings.substep_tolerance = 1e-9;
  settings.maximum_substeps  = 1000000;
  Elastoplastic m(varying_table(), settings);
  for (const double beta : {0., 0.35})
    for (const double angle : {10., 60., 120., 200., 290.})
      {
        m.set_initial_stress(rotated_stress(-260e3, -120e3, beta), 0.);
        const Voigt de{{4e-4 * std::cos(angle * deg), 4e-4 * std::sin(angle * deg), 1.5e-4}};
        const MaterialResponse r = m.evaluate(de, TangentKind::consistent);
        ASSERT_EQ(r.status, MaterialStatus::ok) << r.message;
        const VoigtMatrix fd    = finite_difference_tangent(m, de, 1e-7);
        const double      scale = max_abs(fd);
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            EXPECT_NEAR(r.tangent[i][j], fd[i][j], 1e-4 * scale)
                << "C(" << i << "," << j << ") at beta " << beta << ", direction " << angle
                << ", substeps " << m.last_substeps();
      }
}

TEST(Elastoplastic, SubsteppingControlsTheError)
{
  const Voigt           stress = rotated_stress(-200e3, -150e3, 0.1);
  const Voigt           de{{1e-3, -4e-3, 1e-3}};
  ElastoplasticSettings tight;
  tight.substep_tolerance = 1e-11;
  tight.maximum_substeps  = 10000000;
  Elastoplastic reference(varying_table(), tight);
  reference.set_initial_stress(stress, 0.);
  const MaterialResponse rr = reference.evaluate(de, TangentKind::consistent);
  ASSERT_EQ(rr.status, MaterialStatus::ok) << rr.message;
  const Voigt  ref      = rr.stress;
  unsigned int previous = 0;
  for (const double tol : {1e-3, 1e-5, 1e-7})
    {
      ElastoplasticSettings s;
      s.substep_tolerance = tol;
      s.maximum_substeps  = 1000000;
      Elastoplastic m(varying_table(), s);
      m.set_initial_stress(stress, 0.);
      const MaterialResponse r = m.evaluate(de, TangentKind::consistent);
      ASSERT_EQ(r.status, MaterialStatus::ok) << r.message;
      EXPECT_LT((r.stress - ref).norm(), 50. * tol * ref.norm())
          << "global error follows the local tolerance " << tol;
      EXPECT_GE(m.last_substeps(), previous) << "tighter tolerance needs at least as many substeps";
      previous = m.last_substeps();
    }
  EXPECT_GT(previous, 1u) << "a 4e-3 increment is substepped";
}

TEST(Elastoplastic, TensileStateIsAFailedStatus)
{
  Elastoplastic m(varying_table());
  m.set_initial_stress(Voigt{{-10e3, -10e3, 0.}}, 0.);
  const MaterialResponse r = m.evaluate(Voigt{{5e-3, 5e-3, 0.}}, TangentKind::consistent);
  EXPECT_EQ(r.status, MaterialStatus::failed) << "isotropic extension into tension";
  EXPECT_NE(r.message.find("pressure"), std::string::npos) << r.message;
}

TEST(Elastoplastic, ElasticTangentIsTheUnloadingStiffness)
{
  Elastoplastic m(varying_table());
  m.set_initial_stress(rotated_stress(-260e3, -120e3, 0.2), 0.);
  const Voigt            unload = rotated_strain(1e-6, 0., 0., 0.2); // axial extension
  const MaterialResponse e      = m.evaluate(Voigt{{-1e-4, -3e-4, 0.}}, TangentKind::elastic);
  const MaterialResponse u      = m.evaluate(unload, TangentKind::consistent);
  EXPECT_FALSE(u.inelastic) << "axial unloading is elastic";
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      EXPECT_NEAR(e.tangent[i][j], u.tangent[i][j], 1e-3 * max_abs(u.tangent))
          << "elastic tangent at the committed state, C(" << i << "," << j << ")";
}

TEST(Hypoplastic, TangentMatchesFiniteDifferencesAndLoadingIsSofter)
{
  Hypoplastic m(100e6, 0.25, 0.5);
  m.set_initial_stress(Voigt{{-100e3, -200e3, 20e3}}, 0.);
  const Voigt            de{{1e-4, -3e-4, 2e-4}};
  const MaterialResponse r  = m.evaluate(de, TangentKind::consistent);
  const VoigtMatrix      fd = finite_difference_tangent(m, de, 1e-9);
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      EXPECT_NEAR(r.tangent[i][j], fd[i][j], 1e-6 * max_abs(fd)) << "C(" << i << "," << j << ")";
  EXPECT_GT(std::abs(r.tangent[0][1] - r.tangent[1][0]), 1e3) << "the tangent is non-symmetric";

  m.set_initial_stress(Voigt{{-100e3, -100e3, 0.}}, 0.);
  const Voigt  compress{{-1e-4, -1e-4, 0.}};
  const double load   = -m.evaluate(compress, TangentKind::consistent).stress[0] - 100e3;
  const double unload = m.evaluate(-1. * compress, TangentKind::consistent).stress[0] + 100e3;
  EXPECT_LT(load, unload) << "compression loading is softer than unloading";
}

TEST(ResponseTable, BilinearInterpolationClampingAndDerivatives)
{
  std::vector<ResponseTable::Row> rows;
  for (double p : {1e5, 3e5})
    for (double r : {0., 0.5, 1.})
      rows.push_back({p, r, 1e8 + 100. * p + 2e7 * r, 0.1, 0., 80., 60., 1e6 + 3. * p * r});
  const ResponseTable   t(rows);
  ResponseTable::Values v, dp, dr;
  t.interpolate(2e5, 0.25, v, dp, dr);
  EXPECT_NEAR(v[0], 1e8 + 2e7 + 5e6, 1e-6) << "E is bilinear";
  EXPECT_NEAR(dp[0], 100., 1e-9) << "dE/dp";
  EXPECT_NEAR(dr[0], 2e7, 1e-6) << "dE/d(q/p)";
  EXPECT_NEAR(v[5], 1e6 + 3. * 2e5 * 0.25, 1e-6) << "bilinear term of h is exact";
  EXPECT_NEAR(v[3], 80. * deg, 1e-15) << "phi in radians";
  t.interpolate(5e5, 2., v, dp, dr);
  EXPECT_NEAR(v[0], 1e8 + 3e7 + 2e7, 1e-6) << "clamped outside the grid";
  EXPECT_EQ(dp[0], 0.) << "no derivative across the clamp";
}

TEST(ResponseTable, ReadsTheFileFormatAndRejectsBadFiles)
{
  {
    std::ofstream f("fem_table_ok.csv");
    f << "# comment\n\nq_over_p, p_Pa, E_Pa, nu, alpha, phi_deg, psi_deg, h_Pa, extra\n"
      << "0, 1e5, 1e8, 0.1, 0, 80, 60, 1e6, 7\n0.5, 1e5, 1e8, 0.1, 0, 80, 60, 1e6, 7\n";
  }
  const ResponseTable t = ResponseTable::read("fem_table_ok.csv");
  EXPECT_EQ(t.pressures().size(), 1u) << "single pressure";
  EXPECT_EQ(t.stress_ratios().size(), 2u) << "two stress ratios";

  auto expect_error = [](const std::string &content, const std::string &fragment) {
    {
      std::ofstream f("fem_table_bad.csv");
      f << content;
    }
    try
      {
        ResponseTable::read("fem_table_bad.csv");
        ADD_FAILURE() << "accepted a bad table; expected: " << fragment;
      }
    catch (const std::runtime_error &e)
      {
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      }
  };
  expect_error("p_Pa,q_over_p,E_Pa,nu,alpha,phi_deg,psi_deg\n", "h_Pa");
  expect_error("p_Pa,q_over_p,E_Pa,nu,alpha,phi_deg,psi_deg,h_Pa\n1e5,0,abc,0.1,0,80,60,1e6\n",
               "E_Pa");
  expect_error("p_Pa,q_over_p,E_Pa,nu,alpha,phi_deg,psi_deg,h_Pa\n1e5,0,1e8,0.1,0,80,60,1e6\n"
               "2e5,0.5,1e8,0.1,0,80,60,1e6\n",
               "complete");
  expect_error("", "no header");
}
