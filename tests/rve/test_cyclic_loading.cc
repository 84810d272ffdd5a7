// The cyclic loading driver (lab/cyclic_test.h, MODEL.md §8) on a small frame: the load
// law, the per-cycle record, the loops, and the μ = ∞ control accumulating far less than
// the frictional sample.
#include "lab/cyclic_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace rve;

TEST(CyclicLoad, LateralStressLaw)
{
  const double p0 = 160e3, ds = 0.6 * p0, t0 = 0.25;
  EXPECT_DOUBLE_EQ(cyclic_lateral_stress(p0, ds, t0, 0), p0);
  EXPECT_NEAR(cyclic_lateral_stress(p0, ds, t0, t0), p0 + ds, 1e-9);
  EXPECT_NEAR(cyclic_lateral_stress(p0, ds, t0, 2 * t0), p0, 1e-9);
  EXPECT_NEAR(cyclic_lateral_stress(p0, ds, t0, 0.5 * t0), p0 + 0.5 * ds, 1e-9);
}

TEST(CyclicLoad, BadParametersAreRejected)
{
  CyclicTestParameters p;
  p.amplitude = 0;
  EXPECT_THROW(p.validate(), dem::ParameterError);
  p    = CyclicTestParameters();
  p.t0 = -1;
  EXPECT_THROW(p.validate(), dem::ParameterError);
  p          = CyclicTestParameters();
  p.friction = -0.1;
  EXPECT_THROW(p.validate(), dem::ParameterError);
  // the cycles' integration: each bad value is named
  for (auto set : std::vector<void (*)(CyclicTestParameters &)>{
           [](CyclicTestParameters &q) { q.integrator = "leapfrog"; },
           [](CyclicTestParameters &q) { q.time_step = 0; },
           [](CyclicTestParameters &q) { q.time_step = 2e-4; },
           [](CyclicTestParameters &q) { q.clip = "naive"; }})
    {
      p = CyclicTestParameters();
      set(p);
      try
        {
          p.validate();
          ADD_FAILURE() << "accepted";
        }
      catch (const dem::ParameterError &e)
        {
          const std::string m = e.what();
          EXPECT_TRUE(m.find("integrator") != std::string::npos ||
                      m.find("time_step") != std::string::npos ||
                      m.find("clip") != std::string::npos)
              << m;
        }
    }
}

namespace
{
/// The small frame of these tests: 10 × 10 cells, an RVE of radius 3 grain sizes, three
/// preparation cycles, ten records per cycle.
CyclicTestParameters small_frame(double t0, int cycles)
{
  CyclicTestParameters p;
  p.cells             = 10;
  p.rve_radius        = 3;
  p.t0                = t0;
  p.cycles            = cycles;
  p.prep_cycles       = 3;
  p.records_per_cycle = 10;
  return p;
}
} // namespace

TEST(CyclicLoad, SmallFrameRatchetsAndTheInfiniteFrictionControlDoesMuchLess)
{
  const CyclicTestParameters p = small_frame(0.01, 3);
  const CyclicSample         s = prepare_cyclic_sample(p);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_GT(s.volume_fraction, 0.7);
  EXPECT_LT(s.volume_fraction, 1.0);

  const CyclicRun r = run_cycles(s, p);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.cycles.size(), 3u);
  EXPECT_GT(r.rve_grains, 10);
  EXPECT_EQ(r.loops.size(), 30u);
  // The lateral stress peaks at t0 and returns to p0 at the end of each cycle.
  double top = 0;
  for (const LoopPoint &l : r.loops)
    top = std::max(top, l.sigma2);
  EXPECT_NEAR(top, 1.6 * p.p0, 1e-9 * p.p0);
  EXPECT_NEAR(r.loops.back().sigma2, p.p0, 1e-6 * p.p0);
  for (const CycleRecord &c : r.cycles)
    {
      EXPECT_NEAR(c.gamma, c.eps1 - c.eps2, 1e-15);
      EXPECT_GT(c.coordination, 2.0);
      EXPECT_GE(c.sliding_fraction, 0.0);
      EXPECT_GE(c.contacts_made, 0);
      EXPECT_GE(c.contacts_lost, 0);
    }
  // Contacts made minus lost over a cycle is the change of the contact count between the
  // cycle ends (coordination = 2 N_c / N).
  const double n_grains = static_cast<double>(s.assembly.n_grains());
  for (std::size_t k = 1; k < r.cycles.size(); ++k)
    EXPECT_NEAR(r.cycles[k].contacts_made - r.cycles[k].contacts_lost,
                0.5 * n_grains * (r.cycles[k].coordination - r.cycles[k - 1].coordination),
                1e-9)
        << "cycle " << r.cycles[k].n;
  // Raising σ2 above σ1 = p0 extends the sample along axis 1: γ < 0 accumulates.
  EXPECT_LT(r.cycles.back().gamma, 0.0);
  const double frictional = std::abs(r.cycles[2].gamma - r.cycles[1].gamma);

  CyclicTestParameters c = p;
  c.friction             = std::numeric_limits<double>::infinity();
  const CyclicRun rc     = run_cycles(s, c);
  ASSERT_TRUE(rc.ok) << rc.message;
  const double control = std::abs(rc.cycles[2].gamma - rc.cycles[1].gamma);
  std::printf("accumulation in cycle 3: mu = 0.25 %.3e, mu = inf %.3e\n", frictional, control);
  EXPECT_LT(control, 0.2 * frictional);

  // Same sample, same parameters: bit-identical.
  const CyclicRun again = run_cycles(s, p);
  EXPECT_EQ(again.cycles.back().gamma, r.cycles.back().gamma);
}

// The cycles may run another integrator than the thesis's (CyclicTestParameters::integrator,
// time_step, clip). On a small frame at t0 = 0.05 s, velocity Verlet with the walk clip
// converges in dt to Gear at ts/20: at ts/5 within 1 % of γ (measured 0.6 %), at ts/10 about
// half as far (a first-order error of the damping forces' velocity predictor). On the
// 24 × 24 sample of cyclic_bench at the thesis's rate the same Verlet at ts/5 is within 2e-4
// of Gear at ts/20 (bench/README.md).
TEST(CyclicLoad, VerletCyclesConvergeInTheTimeStepToGear)
{
  const CyclicTestParameters p = small_frame(0.05, 2);
  const CyclicSample         s = prepare_cyclic_sample(p);
  ASSERT_TRUE(s.ok) << s.message;
  auto gammas = [&](const std::string &integrator, double dt, const std::string &clip) {
    CyclicTestParameters q = p;
    q.integrator           = integrator;
    q.time_step            = dt;
    q.clip                 = clip;
    const CyclicRun r      = run_cycles(s, q);
    EXPECT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.steps, 2 * std::lround(2 * p.t0 / dt));
    std::vector<double> g;
    for (const CycleRecord &c : r.cycles)
      g.push_back(c.gamma);
    g.resize(2, 0.0);
    return g;
  };
  const std::vector<double> fine   = gammas("gear", 1.25e-6, "sutherland-hodgman");
  const std::vector<double> coarse = gammas("verlet", 5e-6, "walk");
  const std::vector<double> half   = gammas("verlet", 2.5e-6, "walk");
  std::printf("gamma_1, gamma_2: Gear ts/20 %.6e %.6e, Verlet ts/5 %.6e %.6e, Verlet ts/10 "
              "%.6e %.6e\n",
              fine[0],
              fine[1],
              coarse[0],
              coarse[1],
              half[0],
              half[1]);
  const double scale = std::abs(fine[1]);
  for (std::size_t k = 0; k < 2; ++k)
    {
      EXPECT_NEAR(coarse[k], fine[k], 1e-2 * scale) << "cycle " << k + 1;
      EXPECT_LT(std::abs(half[k] - fine[k]), std::abs(coarse[k] - fine[k])) << "cycle " << k + 1;
    }
}

TEST(CyclicLoad, AnRveThatDoesNotFitIsAStatus)
{
  CyclicTestParameters p;
  p.cells              = 6;
  p.prep_cycles        = 1;
  p.rve_radius         = 10;
  const CyclicSample s = prepare_cyclic_sample(p);
  ASSERT_TRUE(s.ok) << s.message;
  const CyclicRun r = run_cycles(s, p);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("does not fit"), std::string::npos) << r.message;
}
