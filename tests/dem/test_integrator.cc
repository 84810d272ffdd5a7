// Order of the integrators on oscillators (MODEL.md §4): Gear's six-value
// predictor–corrector with c0 = 3/20 and 3/16, and velocity Verlet.
//
// Measured behaviour (consistent start, phase-space error max(|Δx|, |Δv|/ω) at t = 2
// periods, 50–400 steps per period): every Gear variant is fifth order, damped or not
// (undamped c0 = 3/16 4.95, c0 = 3/20 5.49, falling to 4.92 at 200–1600 steps per period);
// undamped, 3/20 has the smaller error (0.67 to 0.28 times that of 3/16). The position alone
// at t = 2 periods (an extremum: the phase error enters it squared) converges with order ≈ 7
// for 3/20, its amplitude error. Damped (velocity-dependent force): 3/16 gives the smaller
// velocity error. Verlet: order 2.
#include "dem/integrator.h"
#include "dem/types.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace
{
struct OscillatorError
{
  double position = 0; ///< |x − x_exact|
  double velocity = 0; ///< |v − v_exact| / ω
};

/// Integrates x'' = −ω² x − γ x' from x = 1, v = 0 to t = 2 with consistent initial higher
/// derivatives (from the ODE) and returns the errors against the exact solution.
OscillatorError
oscillator_error(const dem::Integrator &integ, double omega, double gamma, double dt)
{
  dem::MotionState s;
  s.resize(1);
  s.inv_mass[0] = 1.0;
  s.d[0][0]     = 1.0;
  s.d[2][0]     = -omega * omega;
  for (int k = 3; k < dem::max_derivatives; ++k)
    s.d[k][0] = -omega * omega * s.d[k - 2][0] - gamma * s.d[k - 1][0];
  std::vector<double> f(1);
  const long          n = std::lround(2.0 / dt);
  for (long i = 0; i < n; ++i)
    {
      integ.predict(s, dt);
      f[0] = -omega * omega * s.d[0][0] - gamma * s.d[1][0];
      integ.correct(s, f, dt);
    }
  const double               t = n * dt;
  const std::complex<double> disc =
      std::sqrt(std::complex<double>(gamma * gamma / 4 - omega * omega));
  const std::complex<double> r1 = -gamma / 2 + disc, r2 = -gamma / 2 - disc;
  const std::complex<double> a = r2 / (r2 - r1), b = -r1 / (r2 - r1);
  const double               x = std::real(a * std::exp(r1 * t) + b * std::exp(r2 * t));
  const double               v = std::real(a * r1 * std::exp(r1 * t) + b * r2 * std::exp(r2 * t));
  return {std::abs(s.d[0][0] - x), std::abs(s.d[1][0] - v) / omega};
}

/// Least-squares slope of log(error) vs log(dt) over dt0, dt0/2, dt0/4, dt0/8; the error is
/// the position error, or with phase_space the larger of the position and velocity errors
/// (at t = 2 periods an undamped position error is second order in the phase error).
double convergence_order(
    const dem::Integrator &integ, double omega, double gamma, double dt0, bool phase_space = false)
{
  double    sx = 0, sy = 0, sxx = 0, sxy = 0;
  const int m = 4;
  for (int k = 0; k < m; ++k)
    {
      const double          dt = dt0 / std::pow(2.0, k);
      const OscillatorError e  = oscillator_error(integ, omega, gamma, dt);
      const double          x  = std::log(dt);
      const double y = std::log(phase_space ? std::max(e.position, e.velocity) : e.position);
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

const double omega = 2 * M_PI;
const double dt0   = 0.02; // 50 steps per period
} // namespace

TEST(Integrator, GearIsFifthOrderWithBothCoefficients)
{
  const dem::GearIntegrator gear16(3.0 / 16.0), gear20(3.0 / 20.0);
  for (double gamma : {0.0, 2.0, 6.0})
    {
      const double p16 = convergence_order(gear16, omega, gamma, dt0, true);
      const double p20 = convergence_order(gear20, omega, gamma, dt0, true);
      std::printf("gamma = %.1f: phase-space order c0=3/16 %.2f, c0=3/20 %.2f; position at an "
                  "extremum %.2f, %.2f\n",
                  gamma,
                  p16,
                  p20,
                  convergence_order(gear16, omega, gamma, dt0),
                  convergence_order(gear20, omega, gamma, dt0));
      EXPECT_GT(p16, 4.6) << "gamma = " << gamma;
      EXPECT_GT(p20, 4.6) << "gamma = " << gamma;
    }
}

TEST(Integrator, ThreeTwentiethsWinsOnlyForPositionOnlyForces)
{
  const dem::GearIntegrator gear16(3.0 / 16.0), gear20(3.0 / 20.0);
  // Position-only force: both fifth order in phase space (measured 4.95 and 5.49; bounds
  // 4.6–5.8), 3/20 with the smaller phase-space error at every step size (measured 0.67,
  // 0.41, 0.28 times that of 3/16; bound 0.8).
  const double p16 = convergence_order(gear16, omega, 0.0, dt0, true);
  const double p20 = convergence_order(gear20, omega, 0.0, dt0, true);
  EXPECT_GT(p16, 4.6);
  EXPECT_LT(p16, 5.8);
  EXPECT_GT(p20, 4.6);
  EXPECT_LT(p20, 5.8) << "3/20 is not superconvergent in phase space";
  for (double dt : {dt0, dt0 / 2, dt0 / 4})
    {
      const OscillatorError e16 = oscillator_error(gear16, omega, 0.0, dt);
      const OscillatorError e20 = oscillator_error(gear20, omega, 0.0, dt);
      const double r = std::max(e20.position, e20.velocity) / std::max(e16.position, e16.velocity);
      std::printf("undamped, dt = %.4f: phase-space error 3/20 over 3/16 %.2f\n", dt, r);
      EXPECT_LT(r, 0.8) << "dt = " << dt;
    }
  // The position at t = 2 periods, an extremum, sees the phase error squared: there 3/20's
  // amplitude error shows, order ≈ 7 (measured 7.11), against 4.90 for 3/16.
  EXPECT_GT(convergence_order(gear20, omega, 0.0, dt0), 6.5);
  EXPECT_LT(convergence_order(gear16, omega, 0.0, dt0), 5.5);
  // Velocity-dependent force: the advantage of 3/20 is gone (measured 5.11), and 3/16 has
  // the smaller velocity error at every step size.
  EXPECT_LT(convergence_order(gear20, omega, 2.0, dt0, true), 5.5);
  for (double dt : {dt0, dt0 / 2, dt0 / 4})
    EXPECT_LT(oscillator_error(gear16, omega, 2.0, dt).velocity,
              oscillator_error(gear20, omega, 2.0, dt).velocity)
        << "dt = " << dt;
}

TEST(Integrator, VerletIsSecondOrder)
{
  const dem::VerletIntegrator verlet;
  for (double gamma : {0.0, 2.0})
    {
      const double p = convergence_order(verlet, omega, gamma, dt0, true);
      EXPECT_NEAR(p, 2.0, 0.15) << "gamma = " << gamma;
    }
}

TEST(Integrator, KinematicDofKeepsItsVelocity)
{
  for (const char *name : {"gear", "verlet"})
    {
      auto             integ = dem::make_integrator(name);
      dem::MotionState s;
      s.resize(1);
      s.d[1][0] = 0.5;
      std::vector<double> f{123.0};
      for (int i = 0; i < 100; ++i)
        {
          integ->predict(s, 0.01);
          integ->correct(s, f, 0.01);
        }
      EXPECT_EQ(s.d[1][0], 0.5) << name;
      EXPECT_NEAR(s.d[0][0], 0.5, 1e-13) << name;
    }
}

TEST(Integrator, UnknownNameIsRejected)
{
  EXPECT_THROW(dem::make_integrator("euler"), dem::ParameterError);
  EXPECT_THROW(dem::GearIntegrator(-0.1), dem::ParameterError);
}
