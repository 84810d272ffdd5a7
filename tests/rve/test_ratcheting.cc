/// Ratcheting-regime detection (MODEL.md §8, TARGETS.md C1) on synthetic γ_N series.
#include "lab/ratcheting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

namespace
{
struct Truth
{
  std::size_t first, last;
  double      rate;
};

/// Builds γ_N from regimes of constant increment joined by bursts whose extra strain J
/// follows a raised cosine over the cycles between two regimes; adds white noise σ to γ_N
/// and, when `walk` > 0, a random walk (independent increments of standard deviation `walk`,
/// the way a contact network adds a random strain every cycle).
std::vector<double> series(const std::vector<Truth>  &regimes,
                           const std::vector<double> &jumps,
                           double                     sigma,
                           unsigned                   seed,
                           double                     walk = 0.0)
{
  const std::size_t   n = regimes.back().last + 1;
  std::vector<double> gamma(n, 0.0);
  for (std::size_t r = 0; r < regimes.size(); ++r)
    {
      for (std::size_t i = regimes[r].first + 1; i <= regimes[r].last; ++i)
        gamma[i] = gamma[i - 1] + regimes[r].rate;
      if (r + 1 < regimes.size())
        {
          const std::size_t b0 = regimes[r].last, b1 = regimes[r + 1].first;
          const double      length = static_cast<double>(b1 - b0);
          for (std::size_t i = b0 + 1; i <= b1; ++i)
            gamma[i] =
                gamma[b0] +
                jumps[r] * 0.5 * (1.0 - std::cos(M_PI * static_cast<double>(i - b0) / length));
        }
    }
  std::mt19937_64                  rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  double                           w = 0.0;
  for (double &g : gamma)
    {
      if (walk > 0.0)
        w += walk * noise(rng);
      g += w + (sigma > 0.0 ? sigma * noise(rng) : 0.0);
    }
  return gamma;
}

long distance(std::size_t a, std::size_t b)
{
  return std::labs(static_cast<long>(a) - static_cast<long>(b));
}

TEST(FitLine, ExactForALine)
{
  std::vector<double> v;
  for (int i = 0; i < 50; ++i)
    v.push_back(0.3 - 2e-5 * i);
  const rve::LinearFit fit = rve::fit_line(v, 10, 40);
  EXPECT_NEAR(fit.rate, -2e-5, 1e-17);
  EXPECT_NEAR(fit.intercept, v[10], 1e-15);
  EXPECT_NEAR(fit.r2, 1.0, 1e-12);
  EXPECT_LT(fit.rms_residual, 1e-15);
  EXPECT_THROW(rve::fit_line(v, 40, 10), std::invalid_argument);
  EXPECT_THROW(rve::fit_line(v, 10, 50), std::invalid_argument);
}

TEST(DetectRatcheting, ThreeRegimesWithBurstsAndNoise)
{
  const std::vector<Truth>  truth{{0, 350, 2e-5}, {358, 757, 5e-6}, {763, 1199, 1.2e-5}};
  const std::vector<double> jumps{1.5e-3, 8e-4};
  for (unsigned seed : {1u, 2u, 3u})
    {
      const std::vector<double>     gamma = series(truth, jumps, 2e-6, seed);
      const rve::RatchetingAnalysis a     = rve::detect_ratcheting(gamma);
      ASSERT_EQ(a.regimes.size(), truth.size()) << "seed " << seed;
      for (std::size_t r = 0; r < truth.size(); ++r)
        {
          const rve::Regime &got = a.regimes[r];
          EXPECT_LE(distance(got.first, truth[r].first), 2) << "seed " << seed << " regime " << r;
          EXPECT_LE(distance(got.last, truth[r].last), 2) << "seed " << seed << " regime " << r;
          EXPECT_LT(std::abs(got.rate_per_cycle - truth[r].rate), 0.01 * truth[r].rate)
              << "seed " << seed << " regime " << r << ": rate " << got.rate_per_cycle;
          EXPECT_GT(got.r2, 0.95);
        }
      ASSERT_EQ(a.bursts.size(), 2u);
      for (std::size_t b = 0; b < 2; ++b)
        {
          EXPECT_EQ(a.bursts[b].first, a.regimes[b].last);
          EXPECT_EQ(a.bursts[b].last, a.regimes[b + 1].first);
          EXPECT_NEAR(a.bursts[b].delta_gamma, jumps[b], 0.05 * jumps[b])
              << "seed " << seed << " burst " << b;
        }
      // The burst increments lie inside the bursts.
      ASSERT_FALSE(a.burst_increments.empty());
      for (std::size_t i : a.burst_increments)
        EXPECT_TRUE((i > 348 && i <= 360) || (i > 755 && i <= 765)) << "seed " << seed << ": " << i;
      const rve::Regime *longest = rve::longest_regime(a);
      ASSERT_NE(longest, nullptr);
      EXPECT_EQ(longest, &a.regimes[2]);
    }
}

TEST(DetectRatcheting, RandomWalkDriftIsOneRegime)
{
  // A constant drift plus a random walk of increments (σ = 0.3 of the drift per cycle): the
  // line has R² ≈ 1 over the whole series, which is one regime (TARGETS.md C1's test), even
  // though the local rate wanders by tens of per cent.
  for (unsigned seed : {11u, 12u, 13u})
    {
      const std::vector<double>     gamma = series({{0, 299, -3e-7}}, {}, 0.0, seed, 1e-7);
      const rve::RatchetingAnalysis a     = rve::detect_ratcheting(gamma);
      ASSERT_EQ(a.regimes.size(), 1u) << "seed " << seed;
      EXPECT_LE(a.regimes[0].first, 5u) << "seed " << seed;
      EXPECT_GE(a.regimes[0].last, 294u) << "seed " << seed;
      EXPECT_NEAR(a.regimes[0].rate_per_cycle, -3e-7, 0.6e-7) << "seed " << seed;
      EXPECT_TRUE(a.burst_increments.empty()) << "seed " << seed;
    }
}

TEST(DetectRatcheting, NoiseFreeLineIsOneRegime)
{
  const std::vector<double>     gamma = series({{0, 499, 3e-5}}, {}, 0.0, 0);
  const rve::RatchetingAnalysis a     = rve::detect_ratcheting(gamma);
  ASSERT_EQ(a.regimes.size(), 1u);
  EXPECT_EQ(a.regimes[0].first, 0u);
  EXPECT_EQ(a.regimes[0].last, 499u);
  EXPECT_NEAR(a.regimes[0].rate_per_cycle, 3e-5, 1e-15);
  EXPECT_TRUE(a.bursts.empty());
  EXPECT_TRUE(a.burst_increments.empty());
}

TEST(DetectRatcheting, KinkWithoutBurstSplitsTheRegimes)
{
  // The rate rises 2.5-fold at cycle 200 without a burst: one line over all 400 cycles still has
  // R² > 0.95, but its halves differ by more than the factor 1.5 of a constant rate.
  std::vector<double> gamma(400);
  for (std::size_t i = 0; i < gamma.size(); ++i)
    gamma[i] =
        i <= 200 ? 1e-5 * static_cast<double>(i) : 2e-3 + 2.5e-5 * static_cast<double>(i - 200);
  EXPECT_GT(rve::fit_line(gamma, 0, 399).r2, 0.95);
  const rve::RatchetingAnalysis a = rve::detect_ratcheting(gamma);
  ASSERT_EQ(a.regimes.size(), 2u);
  EXPECT_LE(distance(a.regimes[0].last, 200), 1);
  EXPECT_EQ(a.regimes[1].first, a.regimes[0].last + 1);
  EXPECT_NEAR(a.regimes[0].rate_per_cycle, 1e-5, 1e-7);
  EXPECT_NEAR(a.regimes[1].rate_per_cycle, 2.5e-5, 1e-7);
}

TEST(DetectRatcheting, DecayingTransientIsNotARegime)
{
  // Shakedown: increments decaying like e^{−N/30} over 120 cycles, then a constant drift.
  std::vector<double> gamma(320, 0.0);
  for (std::size_t i = 1; i < gamma.size(); ++i)
    gamma[i] = gamma[i - 1] - 1e-4 * std::exp(-static_cast<double>(i) / 30.0) - 3e-7;
  const rve::RatchetingAnalysis a = rve::detect_ratcheting(gamma);
  const rve::Regime            *r = rve::longest_regime(a);
  ASSERT_NE(r, nullptr);
  EXPECT_GE(r->first, 100u) << "the decaying part is not a constant rate";
  EXPECT_EQ(r->last, 319u);
  EXPECT_NEAR(r->rate_per_cycle, -3e-7, 0.75e-7) << "halves within a factor 1.5";
}

TEST(DetectRatcheting, PureNoiseHasNoRegime)
{
  const std::vector<double> gamma = series({{0, 599, 0.0}}, {}, 1e-6, 5);
  EXPECT_TRUE(rve::detect_ratcheting(gamma).regimes.empty()) << "R² of a flat noisy series is ~0";
}

TEST(DetectRatcheting, ShortStretchesAreNotRegimes)
{
  // Bursts of 5e-4 over 3 cycles around a 10-cycle stretch at four times the rate.
  const std::vector<Truth>  truth{{0, 299, 1e-5}, {302, 311, 4e-5}, {314, 599, 1e-5}};
  const std::vector<double> gamma = series(truth, {5e-4, 5e-4}, 1e-6, 9);
  rve::RegimeOptions        options;
  options.min_length              = 20;
  const rve::RatchetingAnalysis a = rve::detect_ratcheting(gamma, options);
  ASSERT_EQ(a.regimes.size(), 2u) << "the 10-cycle stretch is shorter than min_length";
  ASSERT_EQ(a.bursts.size(), 1u);
  EXPECT_LE(distance(a.bursts[0].first, 299), 2);
  EXPECT_LE(distance(a.bursts[0].last, 314), 2);
  options.min_length = 5;
  EXPECT_EQ(rve::detect_ratcheting(gamma, options).regimes.size(), 3u);
}

TEST(DetectRatcheting, EmptyTinySeriesAndBadOptions)
{
  EXPECT_TRUE(rve::detect_ratcheting({}).regimes.empty());
  EXPECT_TRUE(rve::detect_ratcheting({1.0, 2.0, 3.0}).regimes.empty()) << "shorter than min_length";
  EXPECT_EQ(rve::longest_regime(rve::RatchetingAnalysis()), nullptr);
  rve::RegimeOptions o;
  o.min_length = 3;
  EXPECT_THROW(rve::detect_ratcheting({1.0, 2.0, 3.0, 4.0}, o), std::invalid_argument);
  o              = rve::RegimeOptions();
  o.burst_window = 20;
  EXPECT_THROW(rve::detect_ratcheting({1.0, 2.0, 3.0, 4.0}, o), std::invalid_argument);
}

} // namespace
