// Relaxations that never settle (MODEL.md §4, README "Period-two chatter"): with Gear
// c0 = 3/16 a grain at a sliding contact can lock into an oscillation with a period of two
// time steps; relax() then fails with a message naming the grain and its sliding contacts.
//
// RelaxationChatter (default suite, ≈ 10 s CPU): the 25-grain periodic sample (seed 1,
// shrink 0.6, 160 kPa; the quick sample of `rve limits`) ramped by an axial strain of 1e-4
// and relaxed at dt = 0.15 ts within 20000 steps: Gear 3/16 ends not relaxed with that
// diagnosis, and so does Gear 3/20 from the same state and dt (measured 2026-12-17: it did
// not relax wherever Gear 3/16 chattered, on this sample and on those of seeds 2–8 at
// 0.13–0.15 ts and the 100-grain sample at 0.11–0.13 ts); Verlet relaxes it. And the 10×10
// preparation of tessellation 4 with turn seed 4, which chatters under both Gear variants
// (below), prepares with Verlet.
//
// The periodic preparation (dem/sample_preparation.h) does not stop there: a stage that ends
// in the chatter under Gear continues with Verlet at the same dt (relax_stage). Default
// suite: the 5×5 preparation of seed 1 at dt = 0.12 ts chatters under Gear and is relaxed
// by Verlet. RelaxationChatterPreparation (slow): the 10×10 preparation of tessellation 4,
// which stalls in the chatter under Gear 3/16 with turn seeds 2 and 4 and under Gear 3/20
// with turn seed 4 (each runs its budget of 10⁶ steps), is prepared the same way.
#include "dem/sample_preparation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

using namespace dem;

namespace
{
const std::string chatter_phrase = "oscillates with a period of two steps";

/// ts = √(ρ ℓ²/kn) with ℓ = 1 cm (MODEL.md §4), as `rve limits`.
double characteristic_time(const SimulationParameters &sp)
{
  return std::sqrt(sp.density * 0.01 * 0.01 / sp.contact.normal_stiffness);
}

/// The isotropic sample of lab/isotropic_sample.h: cells × cells Voronoi grains shrunk by
/// 0.6, prepared at 160 kPa, then the default servo and the strain reference reset.
PreparedSample prepare(int cells, std::uint64_t seed, std::uint64_t turn_seed, std::string integ)
{
  VoronoiParameters vp;
  vp.cells_x = vp.cells_y = cells;
  vp.seed                 = seed;
  PeriodicPreparationParameters prep;
  prep.seed = turn_seed;
  SimulationParameters sp;
  sp.integrator     = integ;
  PreparedSample ps = prepare_periodic_sample(generate_voronoi_tessellation(vp), sp, prep);
  ps.control.set_servo(CellServoParameters());
  ps.control.reset_reference(ps.assembly);
  return ps;
}

/// The relaxation case of `rve limits` (lab/limits.cc): a ramp of the axial strain by −1e-4
/// over 25 ts under strain control, then relax() with `integrator` at dt = dt_over_ts · ts,
/// σ_ref = 16 Pa, within `budget` steps.
RelaxationResult relax_after_step(const PreparedSample &ps,
                                  const std::string    &integrator,
                                  double                dt_over_ts,
                                  long                  budget)
{
  Assembly             a  = ps.assembly;
  PeriodicCellControl  c  = ps.control;
  SimulationParameters sp = a.parameters();
  const double         ts = characteristic_time(sp);
  sp.integrator           = integrator;
  sp.time_step            = dt_over_ts * ts;
  a.set_parameters(sp);
  const double ramp = 25 * ts;
  c.set_strain_target(cell_xx, 0.0, ramp);
  c.set_strain_target(cell_yy, -1e-4, ramp);
  c.set_strain_target(cell_xy, 0.0, ramp);
  const StepResult st = c.run(a, std::lround(ramp / sp.time_step));
  EXPECT_TRUE(st.ok()) << integrator << ": ramp failed: " << st.message;
  RelaxationCriteria crit;
  crit.stress_scale        = 16;
  crit.max_steps           = budget;
  crit.check_interval      = 50;
  const RelaxationResult r = relax(a, c, crit);
  std::printf("%s at %g ts: %s after %ld steps; %s\n",
              integrator.c_str(),
              dt_over_ts,
              r.converged ? "relaxed" : "not relaxed",
              r.steps,
              r.message.c_str());
  return r;
}

void expect_chatter(const std::string &msg)
{
  EXPECT_NE(msg.find(chatter_phrase), std::string::npos) << msg;
  const std::size_t at = msg.find("its sliding contacts:");
  ASSERT_NE(at, std::string::npos) << msg;
  EXPECT_NE(msg.compare(at, 26, "its sliding contacts: none"), 0)
      << "the chattering grain has no sliding contact: " << msg;
}
} // namespace

TEST(RelaxationChatter, GearChattersWhereVerletRelaxes)
{
  const PreparedSample ps     = prepare(5, 1, 1, "gear");
  const long           budget = 20000;

  for (const std::string integrator : {"gear", "gear-3/20"})
    {
      const RelaxationResult r = relax_after_step(ps, integrator, 0.15, budget);
      EXPECT_FALSE(r.converged) << integrator << " relaxed in " << r.steps << " steps";
      EXPECT_TRUE(r.step.ok()) << integrator << ": a chatter, not a blow-up: " << r.step.message;
      EXPECT_EQ(r.steps, budget) << integrator;
      expect_chatter(r.message);
    }

  const RelaxationResult verlet = relax_after_step(ps, "verlet", 0.15, budget);
  EXPECT_TRUE(verlet.converged) << "Verlet: " << verlet.message;
  EXPECT_EQ(verlet.message.find(chatter_phrase), std::string::npos) << verlet.message;
  EXPECT_LT(verlet.steps, 5000) << "Verlet relaxed in 1250 steps when measured";
}

TEST(RelaxationChatter, TessellationFourTurnsFourPreparesWithVerlet)
{
  const PreparedSample s = prepare(10, 4, 4, "verlet");
  EXPECT_TRUE(s.converged) << s.protocol;
  EXPECT_NEAR(s.void_ratio, 0.187, 0.005) << "README: 83 600 steps, e = 0.187";
  std::printf("tessellation 4, turns 4 (verlet): prepared in %ld steps, e = %g; %s\n",
              s.steps,
              s.void_ratio,
              s.protocol.c_str());
}

TEST(RelaxationChatter, APreparationThatChattersUnderGearIsRelaxedByVerlet)
{
  VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 5;
  vp.seed                 = 1;
  PeriodicPreparationParameters prep;
  prep.relaxation.max_steps = 200000;
  SimulationParameters sp;
  sp.time_step            = 0.12 * characteristic_time(sp);
  const PreparedSample ps = prepare_periodic_sample(generate_voronoi_tessellation(vp), sp, prep);
  std::printf("5x5, seed 1, Gear at 0.12 ts: %ld steps: %s\n", ps.steps, ps.protocol.c_str());
  EXPECT_TRUE(ps.converged);
  EXPECT_NE(ps.protocol.find("compression: gear chattered after 200000 steps, relaxed on with "
                             "verlet at the same dt"),
            std::string::npos)
      << ps.protocol;
  EXPECT_GT(ps.steps, 200000);
  EXPECT_LT(ps.steps, 200000 + 100000) << "Verlet relaxed it in 29 100 steps when measured";
  EXPECT_EQ(ps.assembly.parameters().integrator, "gear") << "the integrator is restored";
  EXPECT_GT(ps.void_ratio, 0.1);
  EXPECT_LT(ps.void_ratio, 0.25);
  // at the end it is relaxed by the preparation's own criterion
  EXPECT_LT(unbalanced_force_ratio(ps.assembly), prep.relaxation.unbalanced_tolerance);
}

TEST(RelaxationChatterPreparation, TessellationFourChattersUnderGearAndIsRelaxedByVerlet)
{
  const std::pair<std::uint64_t, const char *> cases[] = {
      {2, "gear"}, {4, "gear"}, {4, "gear-3/20"}};
  for (const auto &[turns, integrator] : cases)
    {
      const PreparedSample s = prepare(10, 4, turns, integrator);
      std::printf("tessellation 4, turns %llu (%s): %ld steps, e = %g; %s\n",
                  static_cast<unsigned long long>(turns),
                  integrator,
                  s.steps,
                  s.void_ratio,
                  s.protocol.c_str());
      EXPECT_TRUE(s.converged);
      EXPECT_NE(s.protocol.find(std::string(integrator) + " chattered after 1000000 steps"),
                std::string::npos)
          << s.protocol;
      EXPECT_NEAR(s.void_ratio, 0.187, 0.02) << "Verlet from the start: e = 0.187";
    }
}
