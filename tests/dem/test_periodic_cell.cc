// Periodic deformable cell (MODEL.md §3): strain, stress and mixed control, relaxation
// relative to a stress increment (§4), clones, and the periodic preparation route (§5).
#include "dem/homogenization.h"
#include "dem/sample_preparation.h"

#include <gtest/gtest.h>

#include <cstring>

using namespace dem;

namespace
{
const double p0     = 160e3;
const double dsigma = 1e-4 * p0; // envelope increment |dσ| = 16 Pa

/// One prepared 10×10 periodic sample shared by the tests (preparation takes seconds).
const PreparedSample &sample()
{
  static const PreparedSample s = [] {
    VoronoiParameters vp;
    vp.seed = 1;
    return prepare_periodic_sample(generate_voronoi_tessellation(vp), SimulationParameters(),
                                   PeriodicPreparationParameters());
  }();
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
  const Mat2 branch = branch_vector_stress(s.assembly, all_grains(s.assembly),
                                           std::abs(s.assembly.cell().determinant()));
  EXPECT_LT((branch - sigma).norm(), 1e-10 * sigma.norm());
  std::printf("prepared: e = %.4f, coordination %.3f, %ld steps\n", s.void_ratio, s.coordination,
              s.steps);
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
  Assembly            a = sample().assembly;
  PeriodicCellControl c = sample().control;
  Mat2 target = -p0 * Mat2::Identity();
  target(1, 1) -= dsigma;
  c.set_stress_target(target);
  RelaxationCriteria crit;
  crit.stress_scale = dsigma;
  const RelaxationResult r = relax(a, c, crit);
  ASSERT_TRUE(r.converged) << r.message;
  const Mat2 sigma = cell_stress(a);
  for (CellComponent k : {cell_xx, cell_yy, cell_xy})
    EXPECT_LE(std::abs(component(sigma, k) - component(target, k)), 0.01 * dsigma)
      << "component " << k;
  std::printf("increment of %.1f Pa reached within %.3f Pa after %ld steps\n", dsigma,
              r.stress_error, r.steps);
}

TEST(PeriodicCell, MixedControlHoldsItsStressWhileStraining)
{
  Assembly            a = sample().assembly;
  PeriodicCellControl c = sample().control;
  c.set_stress_target(cell_xx, -p0);
  c.set_stress_target(cell_xy, 0.0);
  c.set_strain_target(cell_yy, -1e-4, 0.05); // axial compression at 2e-3 /s
  double max_deviation = 0, late_deviation = 0;
  long   step          = 0;
  while (c.ramping())
    {
      ASSERT_TRUE(c.run(a, 100).ok());
      step += 100;
      const Mat2   sigma = cell_stress(a);
      const double dev   = std::max(std::abs(sigma(0, 0) + p0), std::abs(0.5 * (sigma(0, 1) + sigma(1, 0))));
      max_deviation      = std::max(max_deviation, dev);
      if (step > 10000) // second half of the 20000-step ramp
        late_deviation = std::max(late_deviation, dev);
    }
  RelaxationCriteria crit;
  crit.stress_scale            = dsigma;
  const RelaxationResult r = relax(a, c, crit);
  ASSERT_TRUE(r.converged) << r.message;
  const Mat2 sigma = cell_stress(a);
  EXPECT_LE(std::abs(sigma(0, 0) + p0), 0.01 * dsigma);
  EXPECT_LE(std::abs(0.5 * (sigma(0, 1) + sigma(1, 0))), 0.01 * dsigma);
  EXPECT_LT(sigma(1, 1), -p0 - 10 * dsigma) << "axial compression must raise the axial stress";
  EXPECT_EQ(c.strain()(1, 1), -1e-4);
  std::printf("mixed control: largest lateral/shear stress deviation during the ramp %.2f Pa "
              "(%.1f %% of |dsigma|), in its second half %.2f Pa (%.1f %%); after relaxation "
              "%.3f Pa\n",
              max_deviation, 100 * max_deviation / dsigma, late_deviation,
              100 * late_deviation / dsigma, r.stress_error);
}

TEST(PeriodicCell, ClonesEvolveBitIdentically)
{
  Assembly            a = sample().assembly;
  PeriodicCellControl ca = sample().control;
  Assembly            b = a;
  PeriodicCellControl cb = ca;
  ca.set_strain_target(cell_yy, -2e-4, 2.5e-3);
  cb.set_strain_target(cell_yy, -2e-4, 2.5e-3);
  ASSERT_TRUE(ca.run(a, 2000).ok());
  ASSERT_TRUE(cb.run(b, 2000).ok());
  for (int k = 0; k < max_derivatives; ++k)
    ASSERT_EQ(0, std::memcmp(a.grain_motion().d[k].data(), b.grain_motion().d[k].data(),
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
  prep.preparation_friction = 0.5;
  EXPECT_THROW(prep.validate(0.25), ParameterError);
  prep                      = PeriodicPreparationParameters();
  prep.shrink_factor        = 1.5;
  try
    {
      prep.validate(0.25);
      FAIL() << "shrink_factor = 1.5 accepted";
    }
  catch (const ParameterError &e)
    {
      EXPECT_NE(std::string(e.what()).find("shrink_factor"), std::string::npos) << e.what();
    }
}
