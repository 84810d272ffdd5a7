// Newton convergence with the elasto-plastic law on a rough-platen biaxial
// test: asymptotically quadratic with the consistent tangent once the pattern
// of plastically loading quadrature points stops changing; the elastic tangent
// converges linearly and needs more iterations (the measured slowdown is printed); the
// secant tangent (Broyden updates of the elastic one) needs far fewer than the elastic.
#include "elastoplastic.h"
#include "linear_elastic.h"
#include "load_programme.h"
#include "response_table.h"
#include "solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

using namespace fem;

namespace
{
std::shared_ptr<const Material> material()
{
  const auto table = std::make_shared<const ResponseTable>(
      ResponseTable::read(FEM_EXAMPLES_DIR "/elastoplastic_table.csv"));
  ElastoplasticSettings s;
  s.substep_tolerance = 1e-7;
  s.maximum_substeps  = 100000;
  return std::make_shared<Elastoplastic>(table, s);
}

RunSummary run(const TangentKind tangent, std::string &log_text, const bool secant = false)
{
  BiaxialSetup b;
  b.cells_x      = 4;
  b.cells_y      = 8;
  b.axial_strain = 0.006;
  b.axial_steps  = 3;
  SolverSettings s;
  s.degree                = 2;
  s.tangent               = tangent;
  s.secant_tangent        = secant;
  s.linear_solver         = LinearSolverType::direct;
  s.newton_max_iterations = 200;
  s.newton_tolerance      = 1e-10;
  s.line_search           = false;
  std::ostringstream log;
  QuasiStaticSolver  solver(MPI_COMM_WORLD, s, make_biaxial(b), material(), log);
  const RunSummary   summary = solver.run();
  log_text                   = log.str();
  return summary;
}

unsigned int total_iterations(const RunSummary &s)
{
  unsigned int n = 0;
  for (const auto &r : s.steps)
    n += r.newton_iterations;
  return n;
}
} // namespace

TEST(NewtonElastoplastic, ConsistentTangentConvergesQuadratically)
{
  std::string      log;
  const RunSummary consistent = run(TangentKind::consistent, log);
  ASSERT_TRUE(consistent.ok) << consistent.status << '\n' << log;
  ASSERT_EQ(consistent.steps.size(), 3u) << "no step cuts expected\n" << log;
  unsigned int checked = 0;
  for (const StepRecord &step : consistent.steps)
    {
      const auto &r = step.residual_norms;
      std::cout << "step residuals:";
      for (const double x : r)
        std::cout << ' ' << x;
      std::cout << '\n';
      // iterations k ≥ 2 whose residual was evaluated with an unchanged pattern
      for (std::size_t k = 2; k + 1 < r.size(); ++k)
        {
          if (step.pattern_changes[k] != 0 || step.pattern_changes[k + 1] != 0)
            continue;
          if (r[k + 1] < 1e-6 || r[k] > 1e-1 * r[1])
            continue; // below the round-off floor or not yet asymptotic
          const double order = std::log(r[k + 1] / r[k]) / std::log(r[k] / r[k - 1]);
          std::cout << "  observed order at iteration " << k << ": " << order << '\n';
          EXPECT_GT(order, 1.7) << "quadratic convergence at iteration " << k;
          ++checked;
        }
      EXPECT_LE(step.newton_iterations, 8u) << "consistent tangent iterations per step";
    }
  EXPECT_GE(checked, 1u) << "at least one asymptotic pair was measured";

  const RunSummary elastic = run(TangentKind::elastic, log);
  ASSERT_TRUE(elastic.ok) << elastic.status << '\n' << log;
  const unsigned int nc = total_iterations(consistent), ne = total_iterations(elastic);
  std::cout << "Newton iterations over 3 steps: consistent " << nc << ", elastic tangent " << ne
            << " (slowdown " << double(ne) / nc << "x)\n";
  RecordProperty("iterations_consistent", std::to_string(nc));
  RecordProperty("iterations_elastic", std::to_string(ne));
  EXPECT_GT(ne, 2 * nc) << "the elastic tangent converges only linearly";
  EXPECT_NEAR(elastic.steps.back().reaction_force,
              consistent.steps.back().reaction_force,
              1e-7 * std::abs(consistent.steps.back().reaction_force))
      << "both tangents converge to the same solution";

  // Tangent = secant: the elastic stiffness at each point's first evaluation, then Broyden
  // updates (update_secant_tangent) carried from step to step
  const RunSummary secant = run(TangentKind::elastic, log, true);
  ASSERT_TRUE(secant.ok) << secant.status << '\n' << log;
  ASSERT_EQ(secant.steps.size(), 3u) << "no step cuts expected\n" << log;
  const unsigned int ns = total_iterations(secant);
  std::cout << "Newton iterations over 3 steps: secant " << ns << '\n';
  RecordProperty("iterations_secant", std::to_string(ns));
  EXPECT_LT(3 * ns, ne) << "the secant updates cut the elastic tangent's iterations threefold";
  EXPECT_NEAR(secant.steps.back().reaction_force,
              consistent.steps.back().reaction_force,
              1e-7 * std::abs(consistent.steps.back().reaction_force))
      << "the secant tangent converges to the same solution";
}

// The Broyden update of one point (update_secant_tangent): the first evaluation adopts the
// law's tangent; each later one makes C (Δε − Δε') = σ − σ' exact and leaves directions
// orthogonal to Δε − Δε' alone; a difference below the minimum change and a failed response
// change nothing; commit-time bookkeeping is the solver's (tested through the runs below).
TEST(SecantTangent, BroydenUpdateMeetsTheSecantCondition)
{
  QuadraturePointState qp;
  MaterialResponse     r;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      r.tangent[i][j] = (i == j ? 100. : 10.) + i;
  const VoigtMatrix initial = r.tangent;
  r.stress                  = Voigt{{1., 2., 3.}};
  update_secant_tangent(qp, Voigt(), r, 0.05);
  ASSERT_TRUE(qp.has_secant);
  EXPECT_EQ(r.tangent, initial) << "the first evaluation adopts the law's tangent";

  const Voigt d1{{1e-3, -2e-3, 0.5e-3}};
  r.tangent = VoigtMatrix(); // a stress-only response
  r.stress  = Voigt{{1.05, 1.9, 3.02}};
  update_secant_tangent(qp, d1, r, 0.05);
  const Voigt mapped = r.tangent * d1, expected = r.stress - Voigt{{1., 2., 3.}};
  for (unsigned int i = 0; i < 3; ++i)
    EXPECT_NEAR(mapped[i], expected[i], 1e-12) << "secant condition, component " << i;
  Voigt orthogonal{{2e-3, 1e-3, 0.}};
  ASSERT_NEAR(orthogonal * d1, 0., 1e-20);
  const Voigt a = r.tangent * orthogonal, b = initial * orthogonal;
  for (unsigned int i = 0; i < 3; ++i)
    EXPECT_NEAR(a[i], b[i], 1e-12) << "orthogonal directions unchanged, component " << i;

  const VoigtMatrix before = qp.secant;
  const Voigt       d2     = d1 + 0.01 * d1; // 1 % of |Δε| apart: below 0.05
  r.stress                 = Voigt{{7., 7., 7.}};
  update_secant_tangent(qp, d2, r, 0.05);
  EXPECT_EQ(qp.secant, before) << "a difference below the minimum change is not used";

  r.status = MaterialStatus::not_converged;
  r.stress = Voigt{{-7., 7., 7.}};
  update_secant_tangent(qp, 2. * d1, r, 0.05);
  EXPECT_EQ(qp.secant, before) << "a failed response changes nothing";
  EXPECT_EQ(qp.secant_strain, d2);
}

namespace
{
/// Linear elasticity (E = 50 MPa, ν = 0.25) whose responses `Change` alters: the test laws
/// below. Change has name() and operator()(Δε, response).
template <class Change> class ChangedElastic final : public Material
{
public:
  explicit ChangedElastic(const Change change) : inner_(50e6, 0.25), change_(change) {}
  std::unique_ptr<Material> clone() const override
  {
    return std::make_unique<ChangedElastic>(*this);
  }
  std::string name() const override { return change_.name(); }
  void        set_initial_stress(const Voigt &s, const double zz) override
  {
    inner_.set_initial_stress(s, zz);
  }
  Voigt            committed_stress() const override { return inner_.committed_stress(); }
  MaterialResponse evaluate(const Voigt &d, const TangentKind k) override
  {
    MaterialResponse r = inner_.evaluate(d, k);
    change_(d, r);
    return r;
  }
  void commit() override { inner_.commit(); }
  void rollback() override { inner_.rollback(); }
  bool has_symmetric_tangent() const override { return true; }
  void save_committed_state(std::string &out) const override { inner_.save_committed_state(out); }
  void load_committed_state(const std::string &in) override { inner_.load_committed_state(in); }

private:
  LinearElastic inner_;
  Change        change_;
};

/// Fails (MaterialStatus::failed) when |σ_yy| would exceed a limit: a law that cannot go
/// past a given load, so the run must end there.
struct StressLimit
{
  double      limit;
  std::string name() const { return "stress-limited elastic"; }
  void        operator()(const Voigt &, MaterialResponse &r) const
  {
    if (std::abs(r.stress[1]) > limit)
      r.status = MaterialStatus::failed;
  }
};
using StressLimited = ChangedElastic<StressLimit>;

/// A quiet run of the biaxial test on 2 × 4 Q1 cells (direct solver) to `axial_strain` in
/// `axial_steps`, with the test's other settings `s`.
RunSummary small_biaxial_run(const double                    axial_strain,
                             const unsigned int              axial_steps,
                             SolverSettings                  s,
                             std::shared_ptr<const Material> material)
{
  BiaxialSetup b;
  b.cells_x       = 2;
  b.cells_y       = 4;
  b.axial_strain  = axial_strain;
  b.axial_steps   = axial_steps;
  s.degree        = 1;
  s.linear_solver = LinearSolverType::direct;
  s.verbose       = false;
  s.progress      = false;
  std::ostringstream log;
  QuasiStaticSolver  solver(MPI_COMM_WORLD, s, make_biaxial(b), std::move(material), log);
  return solver.run();
}
} // namespace

// A run that cannot go on ends with a message naming the step, the stage, λ and the reason,
// and the last converged state stays: checkpointed when the run checkpoints, and a restart
// from that checkpoint goes on from the same state (it fails again the same way, as nothing
// changed).
TEST(LoadStepping, FailureNamesTheStepAndKeepsTheLastConvergedStateCheckpointed)
{
  const std::string dir = "fem_failure_checkpoint";
  // axial steps of 2.5e-2 (about 1.25 MPa each at E = 50 MPa) until the law's 3.5 MPa; the
  // run checkpoints every 100 steps, so only the failure writes a checkpoint
  auto run = [&](const std::string &restart) {
    SolverSettings s;
    s.minimum_step_fraction = 0.25;
    s.output_directory      = dir;
    s.point_output          = false;
    s.checkpoint_interval   = 100;
    s.restart_file          = restart;
    return small_biaxial_run(0.1, 4, s, std::make_shared<StressLimited>(StressLimit{3.5e6}));
  };
  const RunSummary failed = run("");
  std::printf("status: %s\n", failed.status.c_str());
  ASSERT_FALSE(failed.ok);
  ASSERT_FALSE(failed.steps.empty()) << "the test wants a failure after a converged step";
  const std::string step = "step " + std::to_string(failed.steps.size() + 1) + ", stage ";
  EXPECT_NE(failed.status.find("load step below the minimum (0.25 of nominal) in " + step),
            std::string::npos)
      << failed.status;
  EXPECT_NE(failed.status.find("last reason: "), std::string::npos) << failed.status;
  EXPECT_NE(failed.status.find("the last converged state (step " +
                               std::to_string(failed.steps.size()) + ") is in the checkpoint " +
                               dir + "/checkpoint.h5"),
            std::string::npos)
      << failed.status;
  const RunSummary again = run(dir + "/checkpoint.h5");
  EXPECT_EQ(again.first_step, failed.steps.size()) << "restarted from the last converged step";
  ASSERT_EQ(again.steps.size(), failed.steps.size());
  EXPECT_EQ(again.steps.back().reaction_force, failed.steps.back().reaction_force);
  EXPECT_FALSE(again.ok) << again.status;
}

namespace
{
/// A deterministic stress "noise" of amplitude `amplitude` that jumps at the scale of 1e-7 in
/// strain: σ(Δε) is not smooth at the scale of Newton's corrections, as a DEM RVE's (contacts
/// start and stop sliding), so |R| has a floor of about the noise.
struct JumpNoise
{
  double      amplitude;
  std::string name() const { return "noisy elastic"; }
  void        operator()(const Voigt &d, MaterialResponse &r) const
  {
    const double phase = 1e7 * (d[0] + 2. * d[1] + 3. * d[2]);
    for (unsigned int c = 0; c < 3; ++c)
      {
        const double x = phase * (c + 1.);
        r.stress[c] += amplitude * (2. * (x - std::floor(x)) - 1.);
      }
  }
};

RunSummary noisy_run(const double amplitude, const double floor_tolerance)
{
  SolverSettings s;
  s.newton_tolerance      = 1e-7;
  s.newton_max_iterations = 20;
  s.minimum_step_fraction = 0.2;
  s.noise_floor_tolerance = floor_tolerance;
  return small_biaxial_run(
      2e-3, 2, s, std::make_shared<ChangedElastic<JumpNoise>>(JumpNoise{amplitude}));
}
} // namespace

// A law with a non-smooth response puts a floor under |R|: Newton without the noise-floor
// acceptance fails at a tolerance below the floor; with it, a step whose iterations stop
// making progress below 'Noise floor tolerance' is accepted and marked, and a smooth law
// never is.
TEST(NoiseFloor, AStagnatingNewtonIsAcceptedBelowTheFloorToleranceAndMarked)
{
  // the noise: 20 Pa against stresses of about 100 kPa (|R|/|f_int| floor of order 1e-4)
  const RunSummary strict = noisy_run(20., 0.);
  EXPECT_FALSE(strict.ok) << "the floor is above 1e-7: " << strict.status;

  const RunSummary floor = noisy_run(20., 1e-2);
  ASSERT_TRUE(floor.ok) << floor.status;
  ASSERT_EQ(floor.steps.size(), 2u);
  for (const StepRecord &r : floor.steps)
    {
      EXPECT_TRUE(r.noise_floor);
      EXPECT_GT(r.newton_iterations, SolverSettings().stagnation_iterations)
          << "accepted only after a window without progress";
      EXPECT_LT(r.newton_iterations, 20u);
      std::printf("step accepted at the noise floor after %u iterations, |R| = %.3g N/m\n",
                  r.newton_iterations,
                  r.residual_norms.back());
    }

  const RunSummary tight = noisy_run(20., 1e-6);
  EXPECT_FALSE(tight.ok) << "a floor tolerance below the floor accepts nothing: " << tight.status;

  const RunSummary smooth = noisy_run(0., 1e-2);
  ASSERT_TRUE(smooth.ok) << smooth.status;
  for (const StepRecord &r : smooth.steps)
    EXPECT_FALSE(r.noise_floor) << "a smooth law converges at the tolerance";
}

// The no-progress test of the noise floor on sequences of |R|: linear convergence at 0.7 per
// iteration is progress; a flat noise band is not, also when the noise now and then gives a
// new smallest |R| (the mean of the window then tells); too short a history is never stagnant.
TEST(NoiseFloor, TheNoProgressTestSeesTheMeanWhenTheNoiseGivesNewLows)
{
  std::vector<double> linear{1.};
  for (int k = 0; k < 16; ++k)
    linear.push_back(0.05 * std::pow(0.7, k));
  EXPECT_FALSE(newton_stagnated(linear, 5)) << "linear convergence makes progress";
  EXPECT_FALSE(newton_stagnated(linear, 3));

  // a noise band about 2.2e-2 with a low every four iterations, each more than 10 % below the
  // one before
  // clang-format off
  const std::vector<double> noise{1., 0.05, 0.022, 0.019, 0.023, 0.024, 0.021, 0.0168, 0.023,
                                  0.022, 0.024, 0.0150, 0.023, 0.024, 0.022, 0.0134, 0.023,
                                  0.024, 0.022};
  // clang-format on
  EXPECT_FALSE(newton_stagnated({1., 0.02, 0.02, 0.02, 0.02, 0.02}, 5))
      << "six norms: none after iteration 0 before the window of five";
  bool min_rule = false;
  for (std::size_t n = 7; n <= noise.size(); ++n)
    {
      const std::vector<double> h(noise.begin(), noise.begin() + n);
      const auto                last = h.end() - 5;
      min_rule                       = min_rule ||
                 *std::min_element(last, h.end()) >= 0.9 * *std::min_element(h.begin() + 1, last);
    }
  EXPECT_FALSE(min_rule) << "the smallest |R| alone never stagnates on this sequence";
  EXPECT_TRUE(newton_stagnated(noise, 5)) << "the mean of the last five is that of the five before";
  EXPECT_TRUE(newton_stagnated({1., 0.02, 0.03, 0.025, 0.021, 0.022}, 3))
      << "the smallest of the window no better than before";
}
