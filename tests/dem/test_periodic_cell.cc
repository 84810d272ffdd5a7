// Periodic deformable cell (MODEL.md §3): strain, stress and mixed control, relaxation
// relative to a stress increment (§4), clones, and the periodic preparation route (§5).
#include "dem/homogenization.h"
#include "dem/periodic_rve.h"
#include "dem/sample_preparation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

using namespace dem;

namespace
{
const double p0     = 160e3;
const double dsigma = 1e-4 * p0; // envelope increment |dσ| = 16 Pa

PreparedSample prepared_sample(unsigned seed)
{
  VoronoiParameters vp;
  vp.seed = seed;
  return prepare_periodic_sample(
      generate_voronoi_tessellation(vp), SimulationParameters(), PeriodicPreparationParameters());
}

/// Prepared 10×10 periodic samples shared by the tests (preparation takes seconds): seed 1
/// and, for the mixed control, seed 3.
const PreparedSample &sample()
{
  static const PreparedSample s = prepared_sample(1);
  return s;
}

const PreparedSample &second_sample()
{
  static const PreparedSample s = prepared_sample(3);
  return s;
}

std::vector<int> all_grains(const Assembly &a)
{
  std::vector<int> g(a.n_grains());
  for (int i = 0; i < a.n_grains(); ++i)
    g[i] = i;
  return g;
}

double component(const Mat2 &m, CellComponent c)
{
  return c == cell_xx ? m(0, 0) : c == cell_yy ? m(1, 1) : 0.5 * (m(0, 1) + m(1, 0));
}
} // namespace

namespace
{

TEST(PeriodicCell, PreparedSampleIsInEquilibriumAtP0)
{
  const PreparedSample &s = sample();
  ASSERT_TRUE(s.converged);
  const Mat2 sigma = cell_stress(s.assembly);
  EXPECT_NEAR(sigma(0, 0), -p0, 0.01 * p0);
  EXPECT_NEAR(sigma(1, 1), -p0, 0.01 * p0);
  // Stress symmetric at equilibrium.
  EXPECT_LT(antisymmetric_part(sigma).norm() / sigma.norm(), 1e-3);
  // Cell form and branch-vector form (over all grains, V = |det H|) agree.
  const Mat2 branch = branch_vector_stress(
      s.assembly, all_grains(s.assembly), std::abs(s.assembly.cell().determinant()));
  EXPECT_LT((branch - sigma).norm(), 1e-10 * sigma.norm());
  std::printf(
      "prepared: e = %.4f, coordination %.3f, %ld steps\n", s.void_ratio, s.coordination, s.steps);
}

// A preparation friction above μ (B4's loose route, sample_preparation.h): the compression
// runs at μ_prep, and the sample ends relaxed at p0 with μ restored.
TEST(PeriodicCell, PreparationFrictionAboveMuIsRestoredAfterTheCompression)
{
  VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 5;
  vp.seed                 = 1;
  PeriodicPreparationParameters prep;
  prep.preparation_friction = 1.0;
  const SimulationParameters parameters;
  const PreparedSample       s =
      prepare_periodic_sample(generate_voronoi_tessellation(vp), parameters, prep);
  ASSERT_TRUE(s.converged);
  EXPECT_EQ(s.assembly.parameters().contact.friction, parameters.contact.friction);
  EXPECT_NE(s.protocol.find("mu_prep = 1,"), std::string::npos) << s.protocol;
  EXPECT_NE(s.protocol.find("mu restored to 0.25"), std::string::npos) << s.protocol;
  const Mat2 sigma = cell_stress(s.assembly);
  EXPECT_NEAR(sigma(0, 0), -p0, 0.01 * p0);
  EXPECT_NEAR(sigma(1, 1), -p0, 0.01 * p0);
}

TEST(PeriodicCell, CellStrainEqualsTheImposedOneExactly)
{
  Assembly            a = sample().assembly;
  PeriodicCellControl c = sample().control;
  c.set_strain_target(cell_xx, 5e-4, 2.5e-3);
  c.set_strain_target(cell_yy, -1e-3, 2.5e-3);
  c.set_strain_target(cell_xy, 2e-4, 2.5e-3);
  ASSERT_TRUE(c.run(a, 1200).ok());
  EXPECT_FALSE(c.ramping());
  const Mat2 e = c.strain();
  EXPECT_EQ(e(0, 0), 5e-4);
  EXPECT_EQ(e(1, 1), -1e-3);
  EXPECT_EQ(e(0, 1), 2e-4);
  const Mat2 cell_strain =
      symmetric_part(a.cell() * c.reference_cell().inverse()) - Mat2::Identity();
  EXPECT_LT((cell_strain - e).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(PeriodicCell, StressControlReachesAnEnvelopeIncrement)
{
  Assembly            a      = sample().assembly;
  PeriodicCellControl c      = sample().control;
  Mat2                target = -p0 * Mat2::Identity();
  target(1, 1) -= dsigma;
  c.set_stress_target(target);
  RelaxationCriteria crit;
  crit.stress_scale        = dsigma;
  const RelaxationResult r = relax(a, c, crit);
  ASSERT_TRUE(r.converged) << r.message;
  const Mat2 sigma = cell_stress(a);
  for (CellComponent k : {cell_xx, cell_yy, cell_xy})
    EXPECT_LE(std::abs(component(sigma, k) - component(target, k)), 0.01 * dsigma)
        << "component " << k;
  std::printf("increment of %.1f Pa reached within %.3f Pa after %ld steps\n",
              dsigma,
              r.stress_error,
              r.steps);
}

/// Lag of mixed control: σ_xx and σ_xy stress-controlled at their values −p0 and 0 while
/// E_yy is ramped by −1e-4 (axial compression at constant lateral pressure, MODEL.md §7).
/// Measured as the mean deviation of σ_xx and σ_xy from their targets over consecutive
/// windows of 400 steps (1 ms = 40 ts, longer than the sample's wave periods); `largest` is
/// the largest over all windows of the (last) ramp, `first` the first window, `late` the
/// largest over the second half, `last` the final window.
struct MixedRun
{
  double           largest = 0, first = 0, late = 0, last = 0;
  RelaxationResult pilot; ///< measure_coupling() before the first ramp, if asked for
  RelaxationResult relaxation;
  Mat2             sigma;
  Mat2             strain;
  double           start_coupling = 0; ///< A_xx,yy at the start of the (first) ramp
  double           coupling       = 0; ///< A_xx,yy at the end of the ramp
};

/// Ramps E_yy to `target` over `ramp_time` (unless that ramp is already set and running)
/// and records the window means into `out`.
void windowed_ramp(
    Assembly &a, PeriodicCellControl &c, double target, double ramp_time, MixedRun &out)
{
  const int window = 400;
  if (!c.ramping())
    c.set_strain_target(cell_yy, target, ramp_time);
  const long steps  = std::lround(ramp_time / a.parameters().time_step);
  double     sum_xx = 0, sum_xy = 0;
  out.largest = out.first = out.late = out.last = 0;
  for (long n = 1; c.ramping(); ++n)
    {
      EXPECT_TRUE(c.step(a).ok());
      const Mat2 sigma = cell_stress(a);
      sum_xx += sigma(0, 0) + p0;
      sum_xy += 0.5 * (sigma(0, 1) + sigma(1, 0));
      if (n % window == 0)
        {
          const double d = std::max(std::abs(sum_xx), std::abs(sum_xy)) / window;
          out.largest    = std::max(out.largest, d);
          if (n == window)
            out.first = d;
          if (n > steps / 2)
            out.late = std::max(out.late, d);
          out.last = d;
          sum_xx = sum_xy = 0;
        }
    }
  out.coupling = c.coupling()(cell_xx, cell_yy);
}

/// `ramps` consecutive ramps of E_yy by −1e-4/ramps, each over ramp_time/ramps, from a
/// sample relaxed at σ = −p0 I under the mixed-control servo; the coupling of the first
/// ramp starts from zero or, for pilot_strain > 0, from measure_coupling(pilot_strain).
/// The figures are those of the last ramp, then the sample is relaxed.
MixedRun mixed_ramp(const PreparedSample &s, double ramp_time, double pilot_strain, int ramps = 1)
{
  Assembly            a = s.assembly;
  PeriodicCellControl c = s.control;
  c.set_servo(mixed_control_servo());
  RelaxationCriteria crit;
  crit.stress_scale = dsigma;
  // Start from σ = −p0 I within 1 % of |dσ| (the preparation stops within 1 % of p0).
  c.set_stress_target(-p0 * Mat2::Identity());
  MixedRun out;
  out.relaxation = relax(a, c, crit);
  if (!out.relaxation.converged)
    return out;
  c.set_strain_target(cell_yy, -1e-4 / ramps, ramp_time / ramps);
  if (pilot_strain > 0)
    {
      out.pilot = c.measure_coupling(a, pilot_strain, crit);
      if (!out.pilot.converged)
        return out;
    }
  out.start_coupling = c.coupling()(cell_xx, cell_yy);
  for (int k = 1; k <= ramps; ++k)
    windowed_ramp(a, c, -1e-4 * k / ramps, ramp_time / ramps, out);
  out.relaxation = relax(a, c, crit);
  out.sigma      = cell_stress(a);
  out.strain     = c.strain();
  return out;
}

void check_mixed_run(const MixedRun &r, const char *label)
{
  ASSERT_TRUE(r.relaxation.converged) << r.relaxation.message;
  EXPECT_LE(std::abs(r.sigma(0, 0) + p0), 0.01 * dsigma);
  EXPECT_LE(std::abs(0.5 * (r.sigma(0, 1) + r.sigma(1, 0))), 0.01 * dsigma);
  EXPECT_LT(r.sigma(1, 1), -p0 - 10 * dsigma) << "axial compression must raise the axial stress";
  EXPECT_EQ(r.strain(1, 1), -1e-4);
  // Axial compression pushes the sides out: holding σ_xx needs Ė_xx = A Ė_yy > 0, |A| < 1
  // (a secant ratio, also after the last, partial step of the ramp).
  EXPECT_LT(r.coupling, 0.0);
  EXPECT_GT(r.coupling, -1.0);
  std::printf(
      "%s: A_xx,yy = %.4f at the start (pilot: %ld steps), %.4f at the end; window-mean "
      "lateral/shear deviation, whole ramp %.3f Pa (%.2f %% of |dsigma|), first window "
      "%.3f Pa, second half %.3f Pa, last window %.3f Pa; relaxed in %ld steps to %.3f Pa\n",
      label,
      r.start_coupling,
      r.pilot.steps,
      r.coupling,
      r.largest,
      100 * r.largest / dsigma,
      r.first,
      r.late,
      r.last,
      r.relaxation.steps,
      r.relaxation.stress_error);
}

/// Pilot strain of measure_coupling() in the tests: the probe size h of RveUpdateParameters.
const double pilot_size = RveUpdateParameters().probe_size;
} // namespace

// The requirement: mixed control holds its stress components within 1 % of |dσ|
// while straining, over the whole first ramp of a sample (all windows, the first included),
// with the coupling started from a pilot (measure_coupling).
TEST(PeriodicCell, MixedControlHoldsItsStressWhileStraining)
{
  // 1e-4 over t0 = 0.25 s (MODEL.md §4): 4e-4 /s.
  const MixedRun r = mixed_ramp(sample(), 0.25, pilot_size);
  ASSERT_TRUE(r.pilot.converged) << r.pilot.message;
  check_mixed_run(r, "seed 1, 4e-4 /s, pilot");
  EXPECT_LE(r.largest, 0.01 * dsigma);
}

TEST(PeriodicCell, MixedControlCarriesItsCouplingIntoTheNextRamp)
{
  // A strain path in two increments without a pilot: the second ramp starts with the
  // coupling adapted in the first, so the whole ramp, its start included, stays within 1 %
  // of |dσ|.
  const MixedRun r = mixed_ramp(sample(), 0.25, 0, 2);
  check_mixed_run(r, "seed 1, 4e-4 /s, second of two ramps");
  EXPECT_LE(r.largest, 0.01 * dsigma);
}

TEST(PeriodicCell, MixedControlOnAnotherSample)
{
  const MixedRun r = mixed_ramp(second_sample(), 0.25, pilot_size);
  ASSERT_TRUE(r.pilot.converged) << r.pilot.message;
  check_mixed_run(r, "seed 3, 4e-4 /s, pilot");
  EXPECT_LE(r.largest, 0.01 * dsigma);
}

TEST(PeriodicCell, MixedControlAtAFasterRate)
{
  // Five times faster (2e-3 /s), on both samples. Without the pilot the coupling starts
  // from zero and the first windows deviate by several |dσ|/100 (the adaptation needs a
  // few ms); the late windows are the same.
  const MixedRun adaptive = mixed_ramp(sample(), 0.05, 0);
  const MixedRun piloted  = mixed_ramp(sample(), 0.05, pilot_size);
  const MixedRun other    = mixed_ramp(second_sample(), 0.05, pilot_size);
  ASSERT_TRUE(piloted.pilot.converged) << piloted.pilot.message;
  ASSERT_TRUE(other.pilot.converged) << other.pilot.message;
  check_mixed_run(adaptive, "seed 1, 2e-3 /s, no pilot");
  check_mixed_run(piloted, "seed 1, 2e-3 /s, pilot");
  check_mixed_run(other, "seed 3, 2e-3 /s, pilot");
  EXPECT_LE(adaptive.late, 0.01 * dsigma);
  EXPECT_LE(piloted.largest, 0.01 * dsigma);
  EXPECT_LE(other.largest, 0.01 * dsigma);
  EXPECT_LT(piloted.first, 0.1 * adaptive.first);
}

TEST(PeriodicCell, MeasureCouplingIsASecantOnAClone)
{
  // The pilot leaves the sample and the control's strains as they were and sets A_S,yy to
  // ΔE_S/ΔE_yy of the same pilot run by hand (ramp of the first h at the ramp's rate,
  // then relaxed under mixed control).
  Assembly            a = sample().assembly;
  PeriodicCellControl c = sample().control;
  c.set_servo(mixed_control_servo());
  c.set_stress_target(cell_xx, -p0);
  c.set_stress_target(cell_xy, 0);
  RelaxationCriteria crit;
  crit.stress_scale = dsigma;
  EXPECT_THROW(c.measure_coupling(a, pilot_size, crit), std::logic_error) << "no ramp";
  const Mat2 e0 = c.strain();
  c.set_strain_target(cell_yy, e0(1, 1) - 1e-4, 0.05);
  EXPECT_THROW(c.measure_coupling(a, 0, crit), ParameterError);
  const Assembly         before = a;
  const RelaxationResult r      = c.measure_coupling(a, pilot_size, crit);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_EQ(c.strain(), e0);
  EXPECT_TRUE(c.ramping());
  for (int k = 0; k < max_derivatives; ++k)
    ASSERT_EQ(0,
              std::memcmp(a.grain_motion().d[k].data(),
                          before.grain_motion().d[k].data(),
                          a.grain_motion().d[k].size() * sizeof(double)));

  Assembly            b = sample().assembly;
  PeriodicCellControl p = sample().control;
  p.set_servo(mixed_control_servo());
  p.set_stress_target(cell_xx, -p0);
  p.set_stress_target(cell_xy, 0);
  const double target = e0(1, 1) - 1e-4;
  const double f      = std::min(1.0, pilot_size / std::abs(target - e0(1, 1)));
  p.set_strain_target(cell_yy, e0(1, 1) + f * (target - e0(1, 1)), f * 0.05);
  ASSERT_TRUE(relax(b, p, crit).converged);
  const Mat2 de = p.strain() - e0;
  EXPECT_NEAR(c.coupling()(cell_xx, cell_yy), de(0, 0) / de(1, 1), 1e-12);
  EXPECT_NEAR(c.coupling()(cell_xy, cell_yy), de(0, 1) / de(1, 1), 1e-12);
  EXPECT_EQ(c.coupling()(cell_yy, cell_yy), 0.0);
  EXPECT_LT(c.coupling()(cell_xx, cell_yy), 0.0);
  EXPECT_GT(c.coupling()(cell_xx, cell_yy), -1.0);
  std::printf("pilot of %.0e: A_xx,yy = %.4f, A_xy,yy = %.4f after %ld steps\n",
              pilot_size,
              c.coupling()(cell_xx, cell_yy),
              c.coupling()(cell_xy, cell_yy),
              r.steps);
}

TEST(PeriodicCell, NoChatterReportedOnARelaxedSample)
{
  EXPECT_EQ(period_two_oscillation(sample().assembly, sample().control), "");
}

TEST(PeriodicCell, FeedForwardCouplingFromAStiffness)
{
  // A = −D_SS⁻¹ D_SK for σ_xx, σ_xy controlled and E_yy strained.
  PeriodicCellControl c = sample().control;
  CellStiffness       d;
  d << 4, 1, 0.5, //
      1, 3, 0.2,  //
      0.5, 0.2, 2;
  c.set_stiffness_estimate(d);
  c.set_stress_target(cell_xx, -p0);
  c.set_stress_target(cell_xy, 0);
  c.set_strain_target(cell_yy, 0, 0);
  Assembly a = sample().assembly;
  ASSERT_TRUE(c.step(a).ok());
  Eigen::Matrix2d dss;
  dss << 4, 0.5, 0.5, 2;
  const Eigen::Vector2d expected = -dss.inverse() * Eigen::Vector2d(1, 0.2);
  EXPECT_NEAR(c.coupling()(cell_xx, cell_yy), expected(0), 1e-15);
  EXPECT_NEAR(c.coupling()(cell_xy, cell_yy), expected(1), 1e-15);
  EXPECT_EQ(c.coupling()(cell_yy, cell_xx), 0.0);
  // The Voigt conversion doubles the shear column.
  const CellStiffness v = cell_stiffness_from_voigt(d);
  EXPECT_EQ(v(0, 2), 1.0);
  EXPECT_EQ(v(1, 1), 3.0);
}

TEST(PeriodicCell, ClonesEvolveBitIdentically)
{
  Assembly            a  = sample().assembly;
  PeriodicCellControl ca = sample().control;
  Assembly            b  = a;
  PeriodicCellControl cb = ca;
  ca.set_strain_target(cell_yy, -2e-4, 2.5e-3);
  cb.set_strain_target(cell_yy, -2e-4, 2.5e-3);
  ASSERT_TRUE(ca.run(a, 2000).ok());
  ASSERT_TRUE(cb.run(b, 2000).ok());
  for (int k = 0; k < max_derivatives; ++k)
    ASSERT_EQ(0,
              std::memcmp(a.grain_motion().d[k].data(),
                          b.grain_motion().d[k].data(),
                          a.grain_motion().d[k].size() * sizeof(double)))
        << "derivative " << k;
  ASSERT_EQ(a.contacts().size(), b.contacts().size());
  for (std::size_t i = 0; i < a.contacts().size(); ++i)
    {
      EXPECT_TRUE(a.contacts()[i].key == b.contacts()[i].key);
      EXPECT_EQ(a.contacts()[i].history.tangential_displacement,
                b.contacts()[i].history.tangential_displacement);
    }
}

TEST(PeriodicCell, BadParametersAreRejected)
{
  CellServoParameters servo;
  servo.time_constant = -1;
  EXPECT_THROW(servo.validate(), ParameterError);
  RelaxationCriteria crit;
  crit.stress_tolerance = 0;
  EXPECT_THROW(crit.validate(), ParameterError);
  PeriodicPreparationParameters prep;
  prep.preparation_friction = -0.1;
  EXPECT_THROW(prep.validate(), ParameterError);
  prep.preparation_friction = max_preparation_friction * 1.01;
  EXPECT_THROW(prep.validate(), ParameterError);
  prep.preparation_friction = 1.0; // above mu: the loose route of B4, accepted
  EXPECT_NO_THROW(prep.validate());
  prep               = PeriodicPreparationParameters();
  prep.shrink_factor = 1.5;
  try
    {
      prep.validate();
      FAIL() << "shrink_factor = 1.5 accepted";
    }
  catch (const ParameterError &e)
    {
      EXPECT_NE(std::string(e.what()).find("shrink_factor"), std::string::npos) << e.what();
    }
}
