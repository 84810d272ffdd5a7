// The residual-window averaging of `rve critical-state` (lab/critical_state.h) on
// synthetic curves with known means, and the axial path at constant lateral pressure of
// dem/stress_path.h on a small sample.
#include "lab/critical_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace rve;

namespace
{
/// x_k = k h on [0, x_end] and y = f(x_k).
template <class F>
void sample(double x_end, int n, F f, std::vector<double> &x, std::vector<double> &y)
{
  x.clear();
  y.clear();
  for (int k = 0; k <= n; ++k)
    {
      x.push_back(x_end * k / n);
      y.push_back(f(x.back()));
    }
}
} // namespace

TEST(ResidualMeanError, BatchMeansOfKnownCurves)
{
  // y = x on [0, 1], 5 batches: batch means 0.1 … 0.9, sd √0.1, error √0.1/√5 = √0.02.
  const std::vector<double> x{0.0, 0.25, 0.5, 0.75, 1.0};
  EXPECT_NEAR(rve::residual_mean_error(x, x, 0.0, 1.0), std::sqrt(0.02), 1e-14);
  EXPECT_NEAR(rve::residual_mean_error(x, {2.0, 2.0, 2.0, 2.0, 2.0}, 0.0, 1.0), 0.0, 1e-15);
  // Two batches of y = x on [0, 1]: means 0.25 and 0.75, sd √0.125, error 0.25.
  EXPECT_NEAR(rve::residual_mean_error(x, x, 0.0, 1.0, 2), 0.25, 1e-14);
  EXPECT_THROW(rve::residual_mean_error(x, x, 0.0, 1.0, 1), std::invalid_argument);
  EXPECT_TRUE(std::isnan(rve::residual_mean_error(x, x, 0.0, 1.5)));
}

TEST(ResidualMean, IsExactForALinearCurveWithAWindowBetweenSamples)
{
  std::vector<double> x, y;
  sample(
      0.3, 37, [](double e) { return 2.0 + 5.0 * e; }, x, y);
  // 0.2 and 0.3 - 1e-3 fall between samples (h = 0.3/37).
  const double lo = 0.2, hi = 0.299;
  EXPECT_NEAR(residual_mean(x, y, lo, hi), 2.0 + 5.0 * 0.5 * (lo + hi), 1e-13);
}

TEST(ResidualMean, AveragesOverStrainNotOverRecords)
{
  // Uneven spacing: many records near 0.2, few near 0.3; y = 1 on [0.2, 0.25), 3 after
  // (a step resolved by two records 1e-9 apart). The mean over strain is 2; the plain mean
  // of the records in the window would be near 1.
  std::vector<double> x, y;
  for (int k = 0; k <= 100; ++k)
    {
      x.push_back(0.1 + 0.15 * k / 100.0);
      y.push_back(1.0);
    }
  x.push_back(0.25 + 1e-9);
  y.push_back(3.0);
  x.push_back(0.3);
  y.push_back(3.0);
  EXPECT_NEAR(residual_mean(x, y, 0.2, 0.3), 2.0, 1e-7);
}

TEST(ResidualMean, MatchesTheAnalyticMeanOfASmoothCurve)
{
  // Softening to a residual value with a fluctuation: y = q_r + a exp(-x/s) + b sin(2π x/λ).
  const double        qr = 300e3, a = 500e3, s = 0.03, b = 20e3, lambda = 0.013;
  std::vector<double> x, y;
  sample(
      0.3,
      3000,
      [&](double e) { return qr + a * std::exp(-e / s) + b * std::sin(2 * M_PI * e / lambda); },
      x,
      y);
  const double lo = 0.2, hi = 0.3;
  const double exact = qr + a * s * (std::exp(-lo / s) - std::exp(-hi / s)) / (hi - lo) +
                       b * lambda / (2 * M_PI) *
                           (std::cos(2 * M_PI * lo / lambda) - std::cos(2 * M_PI * hi / lambda)) /
                           (hi - lo);
  // Trapezoid error ≈ h² |y''| / 12 with h = 1e-4: ≈ 0.2 Pa from the sine.
  EXPECT_NEAR(residual_mean(x, y, lo, hi), exact, 1.0);
  // The plain mean over the whole curve differs by far more (the peak), so the window matters.
  EXPECT_GT(std::abs(residual_mean(x, y, 0.0, 0.3) - exact), 10e3);
}

TEST(ResidualMean, IsNanWhenTheWindowIsNotCovered)
{
  std::vector<double> x, y;
  sample(
      0.25, 10, [](double e) { return e; }, x, y);
  EXPECT_TRUE(std::isnan(residual_mean(x, y, 0.2, 0.3))) << "curve ends before the window";
  EXPECT_TRUE(std::isnan(residual_mean(x, y, 0.2, 0.2))) << "empty window";
  EXPECT_TRUE(std::isnan(residual_mean({0.0}, {1.0}, 0.0, 0.0)));
  y[9] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(residual_mean(x, y, 0.2, 0.25))) << "NaN inside the window";
  EXPECT_FALSE(std::isnan(residual_mean(x, y, 0.0, 0.2))) << "NaN outside the window";
}

TEST(ResidualMean, RejectsMalformedCurves)
{
  EXPECT_THROW(residual_mean({0.0, 0.1}, {1.0}, 0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(residual_mean({0.0, 0.1, 0.1}, {1.0, 2.0, 3.0}, 0.0, 0.1), std::invalid_argument);
}

TEST(RelativeDifference, IsTheDifferenceOverTheMean)
{
  EXPECT_DOUBLE_EQ(relative_difference(0.22, 0.18), 0.2);
  EXPECT_DOUBLE_EQ(relative_difference(0.18, 0.22), 0.2);
  EXPECT_EQ(relative_difference(5.0, 5.0), 0.0);
}

TEST(AxialPath, StrainsAtTheRateAndHoldsTheLateralStress)
{
  // 4×4 perfect packing at 160 kPa, axial compression at 0.1 /s for 20 000 steps (ε1 = 5e-3,
  // well before the peak): the axial strain of every record is rate × time (the cell is
  // strain-controlled exactly), the lateral stress stays at p0 and σ_xy at 0 within the
  // servo error, and the deviator grows.
  const double          p0 = 160e3;
  dem::PreparedSample   ps = prepare_isotropic_sample(4, 1.0, p0, 3);
  dem::PeriodicRveState c  = dem::rve_state_of(ps);
  c.control.set_servo(dem::mixed_control_servo());
  dem::AxialPathParameters ap;
  ap.pressure             = p0;
  ap.strain_rate          = 0.1;
  ap.record_interval      = 500;
  const double         dt = c.assembly.parameters().time_step;
  const dem::AxialPath path =
      dem::axial_path(c, ap, [](const dem::AxialPathRecord &r) { return r.steps >= 20000; });
  ASSERT_TRUE(path.ok) << path.message;
  ASSERT_EQ(path.records.size(), 41u);
  for (const dem::AxialPathRecord &r : path.records)
    {
      EXPECT_NEAR(-r.strain(1, 1), ap.strain_rate * r.steps * dt, 1e-12) << "step " << r.steps;
      EXPECT_NEAR(-r.stress(0, 0), p0, 0.02 * p0) << "lateral stress at step " << r.steps;
      EXPECT_NEAR(r.stress(0, 1), 0.0, 0.02 * p0) << "shear stress at step " << r.steps;
    }
  const dem::Mat2 &s = path.records.back().stress;
  EXPECT_GT(-(s(1, 1) - s(0, 0)), 0.1 * p0) << "the deviator grows under axial compression";
}

TEST(AxialPath, FailsAfterMaxTime)
{
  dem::PreparedSample      ps = prepare_isotropic_sample(3, 1.0, 160e3, 1);
  dem::PeriodicRveState    c  = dem::rve_state_of(ps);
  dem::AxialPathParameters ap;
  ap.record_interval = 100;
  ap.max_time        = 1.1e-3; // 440 steps: fails at the check after step 500
  const dem::AxialPath path =
      dem::axial_path(c, ap, [](const dem::AxialPathRecord &) { return false; });
  EXPECT_FALSE(path.ok);
  EXPECT_NE(path.message.find("did not end"), std::string::npos) << path.message;
  EXPECT_EQ(path.records.size(), 5u) << "the start and the records after 100 … 400 steps";
  EXPECT_EQ(path.steps, 500);
}
