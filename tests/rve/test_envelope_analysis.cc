/// Envelope analysis of MODEL.md §7 on synthetic envelopes built from known laws.
#include "lab/envelope_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace
{
using rve::EnvelopePoint;
using rve::Vec2;

constexpr double deg         = M_PI / 180.0;
constexpr double dsigma_norm = 16.0; ///< |dσ| = 1e-4 p0 at p0 = 160 kPa, Pa

rve::ElastoPlasticLaw thesis_like_law()
{
  rve::ElastoPlasticLaw law;
  law.elastic.youngs_modulus = 150e6;
  law.elastic.poisson_ratio  = 0.12;
  law.elastic.coupling       = 0.05;
  law.flow.yield_direction   = 87.3 * deg;
  law.flow.flow_direction    = 76.7 * deg;
  law.flow.plastic_modulus   = 50e6;
  return law;
}

rve::HypoplasticLaw shifted_ellipse_law()
{
  rve::HypoplasticLaw law;
  law.linear << 1.2e-8, -0.3e-8, -0.1e-8, 1.6e-8;
  law.shift << 0.4e-8, 0.9e-8;
  return law;
}

std::vector<EnvelopePoint> envelope(const std::vector<double>   &theta,
                                    const rve::ElastoPlasticLaw &law)
{
  std::vector<EnvelopePoint> points;
  for (double t : theta)
    {
      EnvelopePoint p;
      p.theta        = t;
      p.dsigma       = dsigma_norm * Vec2(std::cos(t), std::sin(t));
      p.deps         = law.strain(p.dsigma);
      p.deps_plastic = law.flow.plastic_strain(p.dsigma);
      points.push_back(p);
    }
  return points;
}

std::vector<EnvelopePoint> envelope(const std::vector<double> &theta,
                                    const rve::HypoplasticLaw &law)
{
  std::vector<EnvelopePoint> points;
  for (double t : theta)
    {
      EnvelopePoint p;
      p.theta        = t;
      p.dsigma       = dsigma_norm * Vec2(std::cos(t), std::sin(t));
      p.deps         = law.strain(p.dsigma);
      p.deps_plastic = Vec2::Zero();
      points.push_back(p);
    }
  return points;
}

/// 23 directions, irregularly spaced, neither 0° nor 90° among them.
std::vector<double> irregular_directions()
{
  std::vector<double> theta;
  for (int k = 0; k < 23; ++k)
    theta.push_back(2.0 * M_PI * (k + 0.3 + 0.35 * std::sin(1.7 * k)) / 23.0);
  return theta;
}

double relative(double a, double b)
{
  return std::abs(a - b) / std::abs(b);
}

double angle_error(double a, double b)
{
  return std::abs(std::remainder(a - b, 2.0 * M_PI));
}

void expect_elastic(const rve::ElasticConstants &got,
                    const rve::ElasticConstants &want,
                    double                       tolerance,
                    const char                  *route)
{
  EXPECT_LT(relative(got.youngs_modulus, want.youngs_modulus), tolerance) << route << ": E";
  EXPECT_LT(std::abs(got.poisson_ratio - want.poisson_ratio), tolerance) << route << ": nu";
  EXPECT_LT(std::abs(got.coupling - want.coupling), tolerance) << route << ": alpha";
}

TEST(ElasticConstants, ResponseIsTheQuadraticFormOfTheCompliance)
{
  const rve::ElasticConstants e = thesis_like_law().elastic;
  for (double t : rve::uniform_directions(12))
    {
      const Vec2 n(std::cos(t), std::sin(t));
      EXPECT_NEAR(e.response(t), n.dot(e.compliance() * n), 1e-12 * e.response(t)) << "theta " << t;
    }
  expect_elastic(rve::ElasticConstants::from_compliance(e.compliance()), e, 1e-14, "round trip");
}

TEST(FitElastic, UniformDirectionsReturnTheGeneratingConstants)
{
  const rve::ElastoPlasticLaw law = thesis_like_law();
  const rve::ElasticFit       fit = rve::fit_elastic(envelope(rve::uniform_directions(36), law));
  expect_elastic(fit.fourier, law.elastic, 1e-10, "Fourier");
  expect_elastic(fit.compliance, law.elastic, 1e-10, "compliance");
  EXPECT_LT(fit.fourier_residual, 1e-12);
  EXPECT_LT(fit.compliance_residual, 1e-12);
  // 0° and 90° are probed: R(0°) = 2(1−ν)/E, R(90°) = 2(1+ν)/E exactly.
  EXPECT_LT(relative(fit.r0, law.elastic.response(0.0)), 1e-12);
  EXPECT_LT(relative(fit.r90, law.elastic.response(M_PI / 2)), 1e-12);
  EXPECT_LT(relative(fit.direct.youngs_modulus, law.elastic.youngs_modulus), 1e-12);
  EXPECT_LT(std::abs(fit.direct.poisson_ratio - law.elastic.poisson_ratio), 1e-12);
}

TEST(FitElastic, IrregularDirectionsReturnTheGeneratingConstants)
{
  const rve::ElastoPlasticLaw law = thesis_like_law();
  const rve::ElasticFit       fit = rve::fit_elastic(envelope(irregular_directions(), law));
  expect_elastic(fit.fourier, law.elastic, 1e-10, "Fourier, irregular");
  expect_elastic(fit.compliance, law.elastic, 1e-10, "compliance, irregular");
  // R(0°), R(90°) interpolated (quadratic through the three nearest probes, ≈ 16° apart).
  EXPECT_LT(relative(fit.r0, law.elastic.response(0.0)), 5e-3);
  EXPECT_LT(relative(fit.r90, law.elastic.response(M_PI / 2)), 5e-3);
  EXPECT_LT(relative(fit.direct.youngs_modulus, fit.fourier.youngs_modulus), 0.01)
      << "direct check of E (TARGETS.md E3 asks 5 %)";
  EXPECT_LT(std::abs(fit.direct.poisson_ratio - fit.fourier.poisson_ratio), 0.01);
}

TEST(FitElastic, NoiseMovesTheConstantsLittle)
{
  const rve::ElastoPlasticLaw      law    = thesis_like_law();
  std::vector<EnvelopePoint>       points = envelope(rve::uniform_directions(36), law);
  std::mt19937_64                  rng(7);
  std::normal_distribution<double> noise(0.0,
                                         0.01 * 2.0 * dsigma_norm / law.elastic.youngs_modulus);
  for (EnvelopePoint &p : points)
    p.deps += Vec2(noise(rng), noise(rng));
  const rve::ElasticFit fit = rve::fit_elastic(points);
  expect_elastic(fit.fourier, law.elastic, 0.01, "Fourier, 1 % noise");
  EXPECT_GT(fit.fourier_residual, 1e-4) << "the noise must show in the residual";
}

TEST(FitElastic, RejectsTooFewDirections)
{
  const rve::ElastoPlasticLaw law = thesis_like_law();
  EXPECT_THROW(rve::fit_elastic(envelope({0.0, 1.0}, law)), std::invalid_argument);
  EXPECT_THROW(rve::fit_elastic(envelope({0.0, M_PI, 2.0 * M_PI - 1e-17}, law)),
               std::invalid_argument);
}

TEST(InterpolatePeriodic, ExactForQuadraticsAndAtSamples)
{
  const std::vector<double> theta = irregular_directions();
  std::vector<double>       v;
  for (double t : theta)
    v.push_back(std::cos(t));
  EXPECT_DOUBLE_EQ(rve::interpolate_periodic(theta, v, theta[5]), v[5]);
  // Across the wrap: samples near 2π and 0 are neighbours.
  EXPECT_NEAR(rve::interpolate_periodic(theta, v, 0.0), 1.0, 2e-3);
  EXPECT_NEAR(rve::interpolate_periodic(theta, v, M_PI), -1.0, 2e-3);
}

TEST(FitFlowRule, OffGridYieldDirectionIsRecovered)
{
  const rve::ElastoPlasticLaw law = thesis_like_law();
  const rve::FlowRuleFit      fit = rve::fit_flow_rule(envelope(rve::uniform_directions(36), law));
  EXPECT_LT(angle_error(fit.rule.yield_direction, law.flow.yield_direction),
            1e-6 * law.flow.yield_direction)
      << "phi = " << fit.rule.yield_direction / deg << " deg, not on the 10° grid";
  EXPECT_LT(angle_error(fit.rule.flow_direction, law.flow.flow_direction),
            1e-6 * law.flow.flow_direction);
  EXPECT_LT(relative(fit.rule.plastic_modulus, law.flow.plastic_modulus), 1e-6);
  EXPECT_LT(fit.residual, 1e-10);
}

TEST(FitFlowRule, IrregularDirectionsAndAnotherLaw)
{
  rve::ElastoPlasticLaw law  = thesis_like_law();
  law.flow.yield_direction   = 301.17 * deg;
  law.flow.flow_direction    = 200.4 * deg;
  law.flow.plastic_modulus   = 3e6;
  const rve::FlowRuleFit fit = rve::fit_flow_rule(envelope(irregular_directions(), law));
  EXPECT_LT(angle_error(fit.rule.yield_direction, law.flow.yield_direction),
            1e-6 * law.flow.yield_direction);
  EXPECT_LT(angle_error(fit.rule.flow_direction, law.flow.flow_direction),
            1e-6 * law.flow.flow_direction);
  EXPECT_LT(relative(fit.rule.plastic_modulus, law.flow.plastic_modulus), 1e-6);
}

TEST(FitFlowRule, SmallNoiseGivesSmallErrors)
{
  const rve::ElastoPlasticLaw law    = thesis_like_law();
  std::vector<EnvelopePoint>  points = envelope(rve::uniform_directions(36), law);
  // Noise of 2 % of the largest plastic strain |dσ|/h on each component.
  std::mt19937_64                  rng(11);
  std::normal_distribution<double> noise(0.0, 0.02 * dsigma_norm / law.flow.plastic_modulus);
  for (EnvelopePoint &p : points)
    p.deps_plastic += Vec2(noise(rng), noise(rng));
  const rve::FlowRuleFit fit = rve::fit_flow_rule(points);
  EXPECT_LT(angle_error(fit.rule.yield_direction, law.flow.yield_direction), 1.5 * deg);
  EXPECT_LT(angle_error(fit.rule.flow_direction, law.flow.flow_direction), 1.5 * deg);
  EXPECT_LT(relative(fit.rule.plastic_modulus, law.flow.plastic_modulus), 0.03);
  EXPECT_GT(fit.residual, 1e-3);
}

TEST(FitFlowRule, RejectsAZeroPlasticEnvelope)
{
  EXPECT_THROW(rve::fit_flow_rule(envelope(rve::uniform_directions(8), shifted_ellipse_law())),
               std::invalid_argument);
}

TEST(EnvelopeFits, ElastoPlasticFitRecoversItsLaw)
{
  const rve::ElastoPlasticLaw law = thesis_like_law();
  for (const auto &theta : {rve::uniform_directions(36), irregular_directions()})
    {
      const rve::ElastoPlasticFit fit = rve::fit_elastoplastic(envelope(theta, law));
      EXPECT_LT(fit.residual, 1e-10);
      expect_elastic(fit.law.elastic, law.elastic, 1e-8, "elasto-plastic fit");
      EXPECT_LT(angle_error(fit.law.flow.yield_direction, law.flow.yield_direction), 1e-8);
      EXPECT_LT(angle_error(fit.law.flow.flow_direction, law.flow.flow_direction), 1e-8);
      EXPECT_LT(relative(fit.law.flow.plastic_modulus, law.flow.plastic_modulus), 1e-8);
    }
}

TEST(EnvelopeFits, HypoplasticFitRecoversItsLaw)
{
  const rve::HypoplasticLaw law = shifted_ellipse_law();
  const rve::HypoplasticFit fit = rve::fit_hypoplastic(envelope(irregular_directions(), law));
  EXPECT_LT(fit.residual, 1e-12);
  EXPECT_LT((fit.law.linear - law.linear).norm(), 1e-12 * law.linear.norm());
  EXPECT_LT((fit.law.shift - law.shift).norm(), 1e-12 * law.shift.norm());
}

TEST(EnvelopeFits, EachLawFitsItsOwnDataBetter)
{
  const auto   ep_data    = envelope(rve::uniform_directions(36), thesis_like_law());
  const double ep_on_ep   = rve::fit_elastoplastic(ep_data).residual;
  const double hypo_on_ep = rve::fit_hypoplastic(ep_data).residual;
  EXPECT_LT(ep_on_ep, 1e-3 * hypo_on_ep)
      << "elasto-plastic data: " << ep_on_ep << " vs " << hypo_on_ep;
  EXPECT_GT(hypo_on_ep, 1e-3) << "one ellipse cannot fit two half ellipses";

  const auto   hypo_data    = envelope(rve::uniform_directions(36), shifted_ellipse_law());
  const double ep_on_hypo   = rve::fit_elastoplastic(hypo_data).residual;
  const double hypo_on_hypo = rve::fit_hypoplastic(hypo_data).residual;
  EXPECT_LT(hypo_on_hypo, 1e-3 * ep_on_hypo)
      << "hypoplastic data: " << hypo_on_hypo << " vs " << ep_on_hypo;
  EXPECT_GT(ep_on_hypo, 1e-3);
}

/// ν = α = 0, φ = 90°, ψ = 10°, h = 0.3 E/4: d2W = 2/E + ⟨cos(θ − φ)⟩ cos(θ − ψ)/h is negative
/// where cos(2θ − φ − ψ) < −4h/E − cos(φ − ψ), i.e. between (φ + ψ ± acos(c))/2 (mod π).
struct UnstableLaw
{
  rve::ElastoPlasticLaw law;
  double                from, to, minimum;
  UnstableLaw()
  {
    law.elastic.youngs_modulus = 150e6;
    law.flow.yield_direction   = 90.0 * deg;
    law.flow.flow_direction    = 10.0 * deg;
    law.flow.plastic_modulus   = 0.3 * law.elastic.youngs_modulus / 4.0;
    const double phi = law.flow.yield_direction, psi = law.flow.flow_direction;
    const double c = -0.3 - std::cos(phi - psi);
    from           = 0.5 * (phi + psi + std::acos(c));
    to             = 0.5 * (phi + psi - std::acos(c)) + M_PI;
    minimum        = 2.0 / law.elastic.youngs_modulus +
              (std::cos(phi - psi) - 1.0) / (2.0 * law.flow.plastic_modulus);
  }
};

TEST(SecondOrderWork, AnalyticUnstableDirections)
{
  const UnstableLaw          u;
  const auto                 theta = rve::uniform_directions(360);
  const rve::SecondOrderWork w =
      rve::second_order_work(envelope(theta, u.law), u.law.elastic, u.law.flow);
  ASSERT_EQ(w.measured.size(), theta.size());
  for (std::size_t k = 0; k < theta.size(); ++k)
    {
      const double t        = theta[k];
      const double analytic = 2.0 / u.law.elastic.youngs_modulus + std::max(std::sin(t), 0.0) *
                                                                       std::cos(t - 10.0 * deg) /
                                                                       u.law.flow.plastic_modulus;
      ASSERT_NEAR(w.measured[k], analytic, 1e-12 * std::abs(u.minimum)) << "theta " << t / deg;
      ASSERT_NEAR(w.model[k], analytic, 1e-12 * std::abs(u.minimum)) << "theta " << t / deg;
    }
  EXPECT_NEAR(u.from / deg, 109.136, 1e-3) << "the analytic reference itself";
  EXPECT_NEAR(w.min_model, u.minimum, 1e-9 * std::abs(u.minimum));
  EXPECT_NEAR(w.min_measured, u.minimum, 1e-12 * std::abs(u.minimum)) << "140° is probed";

  ASSERT_EQ(w.unstable_model.size(), 1u);
  EXPECT_NEAR(w.unstable_model[0].from, u.from, 1e-10);
  EXPECT_NEAR(w.unstable_model[0].to, u.to, 1e-10);
  ASSERT_EQ(w.unstable_measured.size(), 1u);
  EXPECT_NEAR(w.unstable_measured[0].from, u.from, 1e-4) << "linear interpolation on a 1° grid";
  EXPECT_NEAR(w.unstable_measured[0].to, u.to, 1e-4);
  EXPECT_EQ(w.unstable_directions.size(), 61u) << "probes 110°…170°";
}

TEST(SecondOrderWork, AssociatedFlowIsStable)
{
  rve::ElastoPlasticLaw law = thesis_like_law();
  law.flow.flow_direction   = law.flow.yield_direction;
  const rve::SecondOrderWork w =
      rve::second_order_work(envelope(rve::uniform_directions(36), law), law.elastic, law.flow);
  EXPECT_TRUE(w.unstable_model.empty());
  EXPECT_TRUE(w.unstable_measured.empty());
  EXPECT_TRUE(w.unstable_directions.empty());
  EXPECT_GT(w.min_measured, 0.0);
}

TEST(NegativeIntervals, WrapThroughZeroAndAllNegative)
{
  const auto f     = [](double t) { return 0.5 - std::cos(t); }; // negative on (−60°, 60°)
  const auto model = rve::negative_intervals(f);
  ASSERT_EQ(model.size(), 1u);
  EXPECT_NEAR(model[0].from, 300.0 * deg, 1e-10);
  EXPECT_NEAR(model[0].to, 420.0 * deg, 1e-10);

  std::vector<double> theta = irregular_directions(), v;
  for (double t : theta)
    v.push_back(f(t));
  const auto sampled = rve::negative_intervals(theta, v);
  ASSERT_EQ(sampled.size(), 1u);
  EXPECT_NEAR(sampled[0].from, 300.0 * deg, 3.0 * deg);
  EXPECT_NEAR(sampled[0].to, 420.0 * deg, 3.0 * deg);

  const auto all = rve::negative_intervals([](double) { return -1.0; });
  ASSERT_EQ(all.size(), 1u);
  EXPECT_DOUBLE_EQ(all[0].to - all[0].from, 2.0 * M_PI);
  EXPECT_TRUE(rve::negative_intervals([](double t) { return 2.0 + std::sin(3.0 * t); }).empty());
  EXPECT_EQ(rve::negative_intervals([](double t) { return std::sin(3.0 * t); }).size(), 3u);
}

TEST(AnalyseEnvelope, CombinesTheFits)
{
  const rve::ElastoPlasticLaw law = thesis_like_law();
  const rve::EnvelopeAnalysis a = rve::analyse_envelope(envelope(rve::uniform_directions(36), law));
  expect_elastic(a.elastic.fourier, law.elastic, 1e-10, "analysis");
  EXPECT_LT(angle_error(a.flow.rule.yield_direction, law.flow.yield_direction), 1e-8);
  EXPECT_LT(a.elastoplastic.residual, a.hypoplastic.residual);
  for (std::size_t k = 0; k < a.d2w.measured.size(); ++k)
    EXPECT_NEAR(a.d2w.model[k], a.d2w.measured[k], 1e-9 * std::abs(a.d2w.measured[k]));
}

} // namespace
