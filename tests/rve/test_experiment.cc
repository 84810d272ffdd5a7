// Services of the experiments (lab/experiment.h) and the stress-path conversions
// and probes of dem/stress_path.h.
#include "dem/stress_path.h"
#include "lab/envelope_experiment.h"
#include "lab/experiment.h"
#include "lab/isotropic_sample.h"

#include "dem/homogenization.h"
#include "dem/sample_preparation.h"
#include "dem/voronoi_packing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

using namespace rve;

namespace
{
/// A task whose result depends only on its index, with floating-point work that a change of
/// order would expose.
double task(std::size_t i)
{
  double s = 0;
  for (int k = 1; k < 2000; ++k)
    s += std::sin(0.001 * k * static_cast<double>(i + 1)) / k;
  return s;
}
} // namespace

TEST(Experiment, ParallelMapIsIndependentOfTheThreadCount)
{
  const std::function<double(std::size_t)> f = task;
  const std::vector<double>                a = parallel_map<double>(37, 1, f);
  for (int threads : {2, 3, 8})
    {
      const std::vector<double> b = parallel_map<double>(37, threads, f);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_EQ(a[i], b[i]) << "task " << i << " with " << threads << " threads";
    }
  EXPECT_EQ(a[5], task(5));
}

TEST(Experiment, ParallelMapRethrowsTheLowestFailingTask)
{
  const std::function<int(std::size_t)> f = [](std::size_t i) -> int {
    if (i == 7 || i == 3)
      throw std::runtime_error("task " + std::to_string(i));
    return static_cast<int>(i);
  };
  for (int threads : {1, 4})
    {
      try
        {
          parallel_map<int>(10, threads, f);
          FAIL() << "no exception with " << threads << " threads";
        }
      catch (const std::runtime_error &e)
        {
          EXPECT_STREQ(e.what(), "task 3");
        }
    }
}

TEST(Experiment, MeanAndStandardError)
{
  // 1, 2, 3, 4: mean 2.5, sample variance 5/3, se = sqrt(5/3/4).
  const MeanSe m = mean_se({1.0, 2.0, std::numeric_limits<double>::quiet_NaN(), 3.0, 4.0});
  EXPECT_EQ(m.n, 4u);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.se, std::sqrt(5.0 / 3.0 / 4.0), 1e-15);
  const MeanSe one = mean_se({7.0});
  EXPECT_EQ(one.mean, 7.0);
  EXPECT_TRUE(std::isnan(one.se));
  EXPECT_TRUE(std::isnan(mean_se({}).mean));
}

TEST(Experiment, PassRuleOfTargets)
{
  const Band band{84.5, 96.5}; // E1 φ band, half width 6
  EXPECT_EQ(judge({90.0, 1.0, 5}, band), Verdict::pass);
  EXPECT_EQ(judge({97.0, 1.0, 5}, band), Verdict::miss);
  EXPECT_EQ(judge({90.0, 6.5, 5}, band), Verdict::inconclusive) << "se above half the width";
  EXPECT_EQ(judge({90.0, 1.0, 4}, band), Verdict::inconclusive) << "fewer than 5 seeds";
  EXPECT_EQ(judge({90.0, std::nan(""), 5}, band), Verdict::inconclusive);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(judge({1.3, 0.5, 5}, Band{1.2, inf}), Verdict::pass) << "one-sided band";
  EXPECT_EQ(judge({1.1, 0.5, 5}, Band{1.2, inf}), Verdict::miss);
  EXPECT_EQ(to_string(Verdict::inconclusive), "INCONCLUSIVE");
}

TEST(Experiment, QuasiStaticCheck)
{
  const QuasiStaticCheck a = quasi_static_check(1.03, 1.0);
  EXPECT_NEAR(a.relative_change, 0.03, 1e-12);
  EXPECT_TRUE(a.ok());
  EXPECT_FALSE(quasi_static_check(1.06, 1.0).ok());
  // ‖(3, 4) − (0, 0)‖ / ‖(0, 0) + …‖: vector form uses Euclidean norms.
  const QuasiStaticCheck v = quasi_static_check({3.0, 4.0}, {0.0, 10.0});
  EXPECT_NEAR(v.relative_change, std::sqrt(9.0 + 36.0) / 10.0, 1e-15);
  EXPECT_THROW(quasi_static_check({1.0}, {1.0, 2.0}), std::invalid_argument);
}

TEST(Experiment, CsvWriterWritesRoundTripNumbersAndChecksTheRowLength)
{
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / "fedem_test_experiment.csv";
  {
    CsvWriter csv(path, {"a", "b", "c"}, "two\nlines");
    csv.add(0.1).add(std::numeric_limits<double>::quiet_NaN()).add("x");
    csv.end_row();
    csv.add(1);
    EXPECT_THROW(csv.end_row(), std::logic_error);
  }
  std::ifstream     in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str().substr(0, 30), "# two\n# lines\na,b,c\n0.1,,x\n1") << ss.str();
  std::filesystem::remove(path);
}

TEST(StressProbe, ThesisVariablesFollowModelSection0)
{
  const dem::Mat2 s = dem::stress_of_pq(160e3, 40e3);
  EXPECT_EQ(s(1, 1), -200e3) << "axis 1 = y carries sigma1 = p + q, compressive";
  EXPECT_EQ(s(0, 0), -120e3);
  EXPECT_EQ(s(0, 1), 0.0);
  const Vec2 pq = dem::pq_of_stress(s);
  EXPECT_EQ(pq[0], 160e3);
  EXPECT_EQ(pq[1], 40e3);
  dem::Mat2 eps;
  eps << 0.0, 0.0, 0.0, -1e-3; // axial shortening
  const Vec2 e = dem::strain_of_tensor(eps);
  EXPECT_DOUBLE_EQ(e[0], 1e-3) << "compaction is de > 0";
  EXPECT_DOUBLE_EQ(e[1], 1e-3) << "axial shortening is dgamma > 0";
}

TEST(StressProbe, FrictionlessProbesAreLinearAndLeaveNoPlasticStrain)
{
  // A 4×4 perfect packing at 160 kPa; with μ = ∞ the response to ±dσ is elastic: opposite
  // strains, and unloading returns to the start up to the relaxation tolerance.
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 4;
  vp.seed                 = 3;
  dem::PeriodicPreparationParameters prep;
  prep.shrink_factor           = 1.0;
  prep.rotation_disorder       = 0.0;
  const dem::PreparedSample ps = dem::prepare_periodic_sample(
      dem::generate_voronoi_tessellation(vp), dem::SimulationParameters(), prep);
  dem::PeriodicRveState base = dem::rve_state_of(ps);
  base.control.set_servo(dem::CellServoParameters());
  dem::ProbeParameters        pp;
  const dem::StressRampResult r =
      dem::ramp_stress(base, dem::stress_of_pq(160e3, 0.0), 0.0, dem::RelaxationCriteria{16.0});
  ASSERT_TRUE(r.ok) << r.message;
  const dem::PeriodicRveState elastic = dem::frictionless_clone(base);
  const dem::ProbeResult      a       = dem::probe_direction(elastic, 0.0, pp);
  const dem::ProbeResult      b       = dem::probe_direction(elastic, M_PI, pp);
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_TRUE(b.ok) << b.message;
  EXPECT_NEAR(a.point.dsigma[0], 16.0, 0.32) << "measured dp within 2 % of |dsigma|";
  EXPECT_GT(a.point.deps[0], 0.0) << "isotropic compression compacts";
  EXPECT_NEAR(a.point.deps[0], -b.point.deps[0], 0.03 * a.point.deps[0]);
  EXPECT_LT(a.point.deps_plastic.norm(), 0.03 * a.point.deps.norm());
  EXPECT_LE(a.stress_error_load, 0.01 * pp.dsigma);
}

TEST(EnvelopeExperiment, ConsistentChecksAndThreadIndependence)
{
  // A 4×4 periodic perfect packing at p = 160 kPa, q/p = 0.25, 8 directions: the three routes to
  // the elastic constants agree, the half-rate probes agree, the servo reaches dσ, and two thread
  // counts give bit-identical envelopes.
  EnvelopeSettings st;
  st.boundary                         = EnvelopeBoundary::periodic;
  st.cells                            = 4;
  st.directions                       = 8;
  st.qs_directions                    = 2;
  st.path_ramp_time                   = 0.05;
  const std::vector<SampleEnvelope> a = measure_envelopes(st, {2}, 1, "test");
  const std::vector<SampleEnvelope> b = measure_envelopes(st, {2}, 2, "test");
  ASSERT_EQ(a.size(), 1u);
  ASSERT_TRUE(a[0].ok) << a[0].message;
  const EnvelopeKeys k = envelope_keys(a[0], st);
  EXPECT_NEAR(k.E_direct_Pa, k.E_Pa, 0.05 * k.E_Pa) << "Fourier vs direct E";
  EXPECT_NEAR(k.nu_direct, k.nu, 0.05 * k.nu) << "Fourier vs direct nu";
  EXPECT_LT(k.elastic_check_difference, 0.05) << "mu = infinity compliance";
  EXPECT_LT(k.quasi_static_change, 0.05);
  EXPECT_NEAR(a[0].pq_reached[0], 160e3, 0.01 * st.dsigma());
  EXPECT_NEAR(a[0].pq_reached[1], 40e3, 0.01 * st.dsigma());
  for (const dem::ProbeResult &p : a[0].probes)
    EXPECT_NEAR(p.point.dsigma.norm(), st.dsigma(), 0.03 * st.dsigma())
        << "theta " << p.point.theta;
  ASSERT_TRUE(b[0].ok);
  for (std::size_t i = 0; i < a[0].probes.size(); ++i)
    {
      EXPECT_EQ(a[0].probes[i].point.deps[0], b[0].probes[i].point.deps[0]);
      EXPECT_EQ(a[0].probes[i].point.deps_plastic[1], b[0].probes[i].point.deps_plastic[1]);
    }
}
