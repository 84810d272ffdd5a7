// AdaptiveRveMaterial (coupling/README.md, "Adaptive model choice"; issue 15's tests): lazy
// resynchronisation against stepping the skipped increments on an elastic path; a surrogate
// point driven into sliding caught by the indicator, and by the audit when the indicator is
// blind; never leaving the DEM is bit-identical to the plain coupling; thread and restart
// bit-identity with the surrogate active, the model map in the checkpoint.
#include "coupling/adaptive_rve_material.h"
#include "coupling/dem_rve_material.h"

#include "coupling_test_sample.h"
#include "dem/homogenization.h"
#include "dem/sample_preparation.h"
#include "fem/load_programme.h"
#include "fem/solver.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

using coupling::AdaptiveRveMaterial;
using coupling::AdaptivityParameters;
using coupling::DemRveMaterial;
using coupling::DemRveParameters;
using coupling::PointModel;
using fem::TangentKind;
using fem::Voigt;

namespace
{
/// The shared 5×5 sample (coupling_test_sample.h).
const dem::PreparedSample &sample()
{
  return coupling_test::five_by_five_sample();
}

/// The fast protocol with the condensed tangent (C_e without DEM steps).
DemRveParameters rve_parameters()
{
  DemRveParameters p;
  p.tangent_method          = dem::TangentMethod::condensed;
  p.relaxation.stress_scale = 16.; // 1e-4 of p0, as the coupling sets it
  return p;
}

/// The prepared sample's stress [Pa].
Voigt sample_stress()
{
  return DemRveMaterial(sample(), rve_parameters()).committed_stress();
}

std::unique_ptr<DemRveMaterial> rve()
{
  return std::make_unique<DemRveMaterial>(sample(), rve_parameters());
}

Voigt voigt(double a, double b, double c)
{
  Voigt v;
  v[0] = a;
  v[1] = b;
  v[2] = c;
  return v;
}

/// Steps `m` through `increments` (each evaluated twice, as Newton would, then committed).
template <typename M> void walk(M &m, const std::vector<Voigt> &increments)
{
  for (const Voigt &d : increments)
    {
      ASSERT_EQ(m.evaluate(0.5 * d, TangentKind::consistent).status, fem::MaterialStatus::ok);
      ASSERT_EQ(m.evaluate(d, TangentKind::consistent).status, fem::MaterialStatus::ok);
      m.commit();
    }
}
} // namespace

// Lazy resynchronisation (issue 15): a point that skipped three increments in the (secant)
// surrogate and ramps them with the fourth in one DEM update ends where a DEM that stepped
// all four ends, within the RVE noise, on an elastic path (isotropic compression).
TEST(AdaptiveRveMaterial, LazyResynchronisationMatchesSteppingTheSkippedIncrements)
{
  AdaptivityParameters a;
  a.yield_stress_ratio     = 1.;
  a.audit_fraction         = 0.;
  a.maximum_skipped_strain = 5e-5; // three skipped increments of 1.41e-5 fit, four do not
  AdaptiveRveMaterial     adaptive(rve(), a);
  DemRveMaterial          plain(sample(), rve_parameters());
  const Voigt             d = voigt(-1e-5, -1e-5, 0.);
  std::vector<PointModel> models;
  for (int k = 0; k < 6; ++k)
    {
      walk(adaptive, {d});
      walk(plain, {d});
      models.push_back(adaptive.model());
      std::printf("step %d: model %d, predictor error %.3g, skipped %.3g, sigma (%.6g, %.6g, %.6g) "
                  "plain (%.6g, %.6g, "
                  "%.6g)\n",
                  k + 1,
                  static_cast<int>(adaptive.model()),
                  adaptive.predictor_error(),
                  adaptive.skipped_strain().norm(),
                  adaptive.committed_stress()[0],
                  adaptive.committed_stress()[1],
                  adaptive.committed_stress()[2],
                  plain.committed_stress()[0],
                  plain.committed_stress()[1],
                  plain.committed_stress()[2]);
    }
  // two DEM steps (the first measures the secant, the second confirms it), three surrogate
  // steps, the resynchronising DEM step
  ASSERT_EQ(models[0], PointModel::dem);
  ASSERT_EQ(models[1], PointModel::dem) << "no secant before the first DEM step";
  ASSERT_EQ(models[2], PointModel::surrogate) << "the secant predicted the second DEM step";
  ASSERT_EQ(models[3], PointModel::surrogate);
  ASSERT_EQ(models[4], PointModel::surrogate);
  ASSERT_EQ(models[5], PointModel::dem) << "the skipped strain reached its bound";
  const Voigt total = adaptive.rve().committed_strain();
  for (unsigned int c = 0; c < 3; ++c)
    EXPECT_NEAR(total[c], plain.committed_strain()[c], 1e-18) << "the RVE holds all the strain";
  const Voigt  s0    = DemRveMaterial(sample(), rve_parameters()).committed_stress();
  const double delta = (plain.committed_stress() - s0).norm();
  const double error = (adaptive.committed_stress() - plain.committed_stress()).norm() / delta;
  std::printf("lazy resynchronisation: |sigma - sigma_stepped| = %.3g of |dsigma| = %.4g Pa\n",
              error,
              delta);
  EXPECT_LT(error, 0.02) << "within the noise of the fast protocol (1 % of each increment)";
}

namespace
{
/// Isotropic compression until the secant surrogate runs, then `shear` steps of deviatoric
/// loading (axial shortening, lateral extension); returns the step (from 1) of the first
/// committed DEM step of the shear, 0 if none. `plain` follows the same path.
int compress_then_shear(AdaptiveRveMaterial &m, DemRveMaterial &plain, const int shear)
{
  const Voigt iso = voigt(-1e-5, -1e-5, 0.), dev = voigt(1e-4, -1e-4, 0.);
  for (int k = 0; k < 3; ++k)
    {
      walk(m, {iso});
      walk(plain, {iso});
    }
  EXPECT_EQ(m.model(), PointModel::surrogate) << "the surrogate runs before the shear";
  int first = 0;
  for (int k = 1; k <= shear; ++k)
    {
      walk(m, {dev});
      walk(plain, {dev});
      std::printf("shear step %d: model %d, audits %llu (failed %llu, largest error %.3g), "
                  "|sigma - sigma_DEM| / |dsigma| = %.3g\n",
                  k,
                  static_cast<int>(m.model()),
                  m.statistics().audits,
                  m.statistics().audit_failures,
                  m.statistics().audit_max_error,
                  (m.committed_stress() - plain.committed_stress()).norm() /
                      (plain.committed_stress() - sample_stress()).norm());
      if (first == 0 && m.model() == PointModel::dem)
        first = k;
    }
  return first;
}
} // namespace

// A surrogate point driven into sliding (issue 15): after an isotropic compression the
// secant surrogate runs; a deviatoric increment turns away from its last DEM increment, so
// the indicator sends the point to the DEM in that very step: its RVE is ramped over the
// skipped compression, then by the shear, so here (one increment skipped) its state is bit
// for bit that of a DEM RVE that stepped every increment.
TEST(AdaptiveRveMaterial, SurrogateDrivenIntoSlidingIsCaughtByTheIndicator)
{
  AdaptivityParameters a;
  a.audit_fraction = 0.;
  AdaptiveRveMaterial m(rve(), a);
  DemRveMaterial      plain(sample(), rve_parameters());
  EXPECT_EQ(compress_then_shear(m, plain, 1), 1) << "caught in the first shear step";
  for (unsigned int c = 0; c < 3; ++c)
    EXPECT_EQ(m.committed_stress()[c], plain.committed_stress()[c]) << "component " << c;
  EXPECT_GT(dem::sliding_fraction(m.rve().committed_assembly()), 0.) << "the shear slides";
}

// The same with the indicator blind (any direction accepted): the audit of every surrogate
// point at the next step's start measures the surrogate's error, finds it above the
// tolerance, sends the point to the DEM and tightens its entry; the audit's errors are
// reported, and the point follows the DEM afterwards within the tolerance.
TEST(AdaptiveRveMaterial, SurrogateDrivenIntoSlidingIsCaughtByTheAudit)
{
  AdaptivityParameters a;
  a.audit_fraction           = 1.;
  a.minimum_direction_cosine = -1.;
  a.maximum_skipped_strain   = 0.5;
  AdaptiveRveMaterial m(rve(), a);
  DemRveMaterial      plain(sample(), rve_parameters());
  const int           first = compress_then_shear(m, plain, 4);
  EXPECT_GE(first, 1) << "the audit sent the point to the DEM";
  EXPECT_GE(m.statistics().audit_failures, 1u);
  EXPECT_GT(m.statistics().audit_max_error, a.tolerance);
  const double error = (m.committed_stress() - plain.committed_stress()).norm() /
                       (plain.committed_stress() - sample_stress()).norm();
  EXPECT_LT(error, a.tolerance) << "after the catch the point follows the DEM";
}

// The correction of a converged step (Adaptivity/Correction = surrogate): once Newton has
// converged on the surrogate, the next evaluation at the same increment runs the point's DEM
// over the skipped strain and that increment in one ramp (bit for bit what a copy of its RVE
// does), later evaluations add the surrogate's response to the correction only, the DEM
// state committed is that of the converged strain, and the run counts as an audit.
TEST(AdaptiveRveMaterial, CorrectedStepRunsTheDemAtTheConvergedStrain)
{
  AdaptivityParameters a;
  a.audit_fraction = 0.;
  a.correction     = coupling::Correction::surrogate;
  AdaptiveRveMaterial m(rve(), a);
  const Voigt         iso = voigt(-1e-5, -1e-5, 0.);
  walk(m, {iso, iso});
  ASSERT_EQ(m.model(), PointModel::dem) << "no secant before the first DEM step";
  EXPECT_FALSE(m.correct_converged_trial()) << "no trial state between steps";
  walk(m, {iso});
  ASSERT_EQ(m.model(), PointModel::surrogate);
  // a surrogate step without a correction: the strain is skipped
  walk(m, {iso});
  ASSERT_EQ(m.model(), PointModel::surrogate);
  const Voigt skipped = m.skipped_strain();
  ASSERT_GT(skipped.norm(), 0.);
  const Voigt e_dem = m.rve().committed_strain();

  // the step: Newton on the surrogate, then the correction at the converged Δε*
  std::unique_ptr<fem::Material> copy = m.rve().clone();
  const fem::MaterialResponse    want = copy->evaluate(skipped + iso, TangentKind::none);
  ASSERT_EQ(want.status, fem::MaterialStatus::ok);
  ASSERT_EQ(m.evaluate(0.5 * iso, TangentKind::consistent).status, fem::MaterialStatus::ok);
  const fem::MaterialResponse surrogate = m.evaluate(iso, TangentKind::consistent);
  ASSERT_EQ(m.trial_model(), PointModel::surrogate);
  ASSERT_TRUE(m.correct_converged_trial());
  EXPECT_FALSE(m.correct_converged_trial()) << "one correction per step";
  const fem::MaterialResponse corrected = m.evaluate(iso, TangentKind::consistent);
  ASSERT_EQ(corrected.status, fem::MaterialStatus::ok);
  for (unsigned int c = 0; c < 3; ++c)
    EXPECT_EQ(corrected.stress[c], want.stress[c]) << "the DEM at Δε*, component " << c;
  std::printf("correction: |sigma_surrogate - sigma_DEM| = %.4g Pa of |dsigma| = %.4g Pa\n",
              (surrogate.stress - want.stress).norm(),
              (want.stress - m.rve().committed_stress()).norm());
  EXPECT_FALSE(m.correct_converged_trial()) << "corrected already";
  // Newton on: the surrogate for the correction only
  const Voigt                 extra = voigt(-1e-7, 2e-8, 0.);
  const fem::MaterialResponse after = m.evaluate(iso + extra, TangentKind::consistent);
  const Voigt                 step  = after.stress - want.stress - after.tangent * extra;
  EXPECT_LT(step.norm(), 1e-9 * want.stress.norm()) << "sigma_DEM + C (de - de*)";
  const unsigned long long audits = m.statistics().audits;
  m.commit();
  EXPECT_EQ(m.model(), PointModel::surrogate) << "tolerance 0.1 held";
  EXPECT_EQ(m.statistics().audits, audits + 1) << "the correction audits the surrogate";
  for (unsigned int c = 0; c < 3; ++c)
    {
      EXPECT_NEAR(m.rve().committed_strain()[c], (e_dem + skipped + iso)[c], 1e-18)
          << "the DEM state is that of the converged strain";
      EXPECT_NEAR(m.skipped_strain()[c], extra[c], 1e-18) << "only the correction is skipped";
    }
  EXPECT_EQ(m.committed_stress()[0], after.stress[0]);
}

// Repeated corrections (Adaptivity/Maximum corrections): after the first DEM run at Δε*, a
// point that Newton moves by more than the threshold runs its DEM again in one ramp from its
// DEM state to the new Δε (bit for bit as a copy of its RVE does), its secant corrected by that
// run; a point that did not move, or moved less than the threshold, or ran its most runs,
// answers false.
TEST(AdaptiveRveMaterial, RepeatedCorrectionRunsTheDemFromItsDemStateAgain)
{
  AdaptivityParameters a;
  a.audit_fraction       = 0.;
  a.tolerance            = 10.;
  a.correction           = coupling::Correction::surrogate;
  a.maximum_corrections  = 2;
  a.correction_threshold = 0.1;
  AdaptiveRveMaterial m(rve(), a);
  const Voigt         iso = voigt(-1e-5, -1e-5, 0.);
  walk(m, {iso, iso, iso, iso});
  ASSERT_EQ(m.model(), PointModel::surrogate);
  const Voigt skipped = m.skipped_strain();
  ASSERT_GT(skipped.norm(), 0.);

  // Newton on the surrogate, then the first DEM run at Δε*
  ASSERT_EQ(m.evaluate(iso, TangentKind::consistent).status, fem::MaterialStatus::ok);
  ASSERT_TRUE(m.correct_converged_trial());
  ASSERT_EQ(m.evaluate(iso, TangentKind::consistent).status, fem::MaterialStatus::ok);
  EXPECT_FALSE(m.correct_converged_trial()) << "not moved since the DEM run";
  // a move below the threshold (5 % of the ramp) keeps the corrected surrogate
  const Voigt small = 0.05 * (skipped + iso);
  ASSERT_EQ(m.evaluate(iso + small, TangentKind::consistent).status, fem::MaterialStatus::ok);
  EXPECT_FALSE(m.correct_converged_trial()) << "moved below the threshold";
  // a move above it (a shear of 30 % of the ramp's norm): the DEM again, from the DEM state
  const Voigt moved = iso + voigt(0., 0., 0.3 * (skipped + iso).norm());
  ASSERT_EQ(m.evaluate(moved, TangentKind::consistent).status, fem::MaterialStatus::ok);
  ASSERT_TRUE(m.correct_converged_trial()) << "moved by 30 % of the ramp";
  std::unique_ptr<fem::Material> copy = m.rve().clone();
  const fem::MaterialResponse    want = copy->evaluate(skipped + moved, TangentKind::none);
  ASSERT_EQ(want.status, fem::MaterialStatus::ok);
  const fem::MaterialResponse again = m.evaluate(moved, TangentKind::consistent);
  ASSERT_EQ(again.status, fem::MaterialStatus::ok);
  for (unsigned int c = 0; c < 3; ++c)
    EXPECT_EQ(again.stress[c], want.stress[c]) << "one ramp from the DEM state, component " << c;
  // the corrected secant holds both runs' secant along the last ramp
  const Voigt ramp = skipped + moved;
  const Voigt ds   = want.stress - m.rve().committed_stress();
  EXPECT_LT((again.tangent * ramp - ds).norm(), 1e-9 * ds.norm()) << "S' dE = dsigma_DEM";
  // the most runs reached: a further move answers false
  ASSERT_EQ(m.evaluate(2. * moved, TangentKind::consistent).status, fem::MaterialStatus::ok);
  EXPECT_FALSE(m.correct_converged_trial()) << "Maximum corrections = 2 reached";
  // the step commits the DEM state of the last run
  ASSERT_EQ(m.evaluate(moved, TangentKind::consistent).status, fem::MaterialStatus::ok);
  m.commit();
  for (unsigned int c = 0; c < 3; ++c)
    {
      EXPECT_EQ(m.rve().committed_stress()[c], want.stress[c]) << "component " << c;
      EXPECT_EQ(m.committed_stress()[c], want.stress[c]) << "component " << c;
    }
  EXPECT_EQ(m.skipped_strain().norm(), 0.) << "nothing skipped after the last run";

  // Surrogate = tangent: after a run the correction's stiffness is the run's consistent
  // tangent (the plain coupling's Newton tangent), and the next step's surrogate too
  a.surrogate = coupling::SurrogateKind::tangent;
  AdaptiveRveMaterial t(rve(), a);
  walk(t, {iso, iso, iso, iso});
  ASSERT_EQ(t.model(), PointModel::surrogate);
  ASSERT_EQ(t.evaluate(iso, TangentKind::consistent).status, fem::MaterialStatus::ok);
  ASSERT_TRUE(t.correct_converged_trial());
  std::unique_ptr<fem::Material> twin = t.rve().clone();
  const fem::MaterialResponse    tw =
      twin->evaluate(t.skipped_strain() + iso, TangentKind::consistent);
  ASSERT_EQ(tw.status, fem::MaterialStatus::ok);
  const fem::MaterialResponse run = t.evaluate(iso, TangentKind::consistent);
  ASSERT_EQ(run.status, fem::MaterialStatus::ok);
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      EXPECT_EQ(run.tangent[i][j], tw.tangent[i][j]) << "the run's tangent, entry " << i << j;
  t.commit();
  const fem::MaterialResponse next = t.evaluate(iso, TangentKind::consistent);
  ASSERT_EQ(t.trial_model(), PointModel::surrogate);
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      EXPECT_EQ(next.tangent[i][j], tw.tangent[i][j]) << "the next step's surrogate, " << i << j;
  for (unsigned int c = 0; c < 3; ++c)
    EXPECT_EQ(next.stress[c], (tw.stress + tw.tangent * iso)[c]) << "sigma_c + C_t de, " << c;
}

// Retry in DEM: a rejected attempt (rollback) of a surrogate point is retried in the DEM, bit
// for bit as a plain point ramps its skipped strain and the step; the step after it chooses
// its model again.
TEST(AdaptiveRveMaterial, RejectedAttemptIsRetriedInTheDem)
{
  AdaptivityParameters a;
  a.audit_fraction = 0.;
  a.tolerance      = 10.;
  a.retry_in_dem   = true;
  AdaptiveRveMaterial m(rve(), a);
  const Voigt         iso = voigt(-1e-5, -1e-5, 0.);
  walk(m, {iso, iso, iso});
  ASSERT_EQ(m.model(), PointModel::surrogate);
  const Voigt skipped = m.skipped_strain();
  ASSERT_GT(skipped.norm(), 0.);
  ASSERT_EQ(m.evaluate(iso, TangentKind::consistent).status, fem::MaterialStatus::ok);
  ASSERT_EQ(m.trial_model(), PointModel::surrogate);
  m.rollback();
  std::unique_ptr<fem::Material> plain = m.rve().clone();
  ASSERT_EQ(plain->evaluate(skipped, TangentKind::none).status, fem::MaterialStatus::ok);
  plain->commit();
  const fem::MaterialResponse want = plain->evaluate(0.5 * iso, TangentKind::consistent);
  const fem::MaterialResponse got  = m.evaluate(0.5 * iso, TangentKind::consistent);
  ASSERT_EQ(got.status, fem::MaterialStatus::ok);
  EXPECT_EQ(m.trial_model(), PointModel::dem) << "the retry runs the DEM";
  for (unsigned int c = 0; c < 3; ++c)
    EXPECT_EQ(got.stress[c], want.stress[c]) << "component " << c;
  m.commit();
  walk(m, {iso});
  EXPECT_EQ(m.model(), PointModel::surrogate) << "the next step chooses again";
  // without the option the retry keeps the surrogate
  a.retry_in_dem = false;
  AdaptiveRveMaterial n(rve(), a);
  walk(n, {iso, iso, iso});
  ASSERT_EQ(n.evaluate(iso, TangentKind::consistent).status, fem::MaterialStatus::ok);
  n.rollback();
  ASSERT_EQ(n.evaluate(0.5 * iso, TangentKind::consistent).status, fem::MaterialStatus::ok);
  EXPECT_EQ(n.trial_model(), PointModel::surrogate);
}

namespace
{
/// One Q1 element (4 RVEs) of a smooth-platen biaxial test, `steps` steps of 1e-4.
fem::LoadProgramme programme(const unsigned int steps)
{
  fem::BiaxialSetup b;
  b.width         = 0.05;
  b.height        = 0.05;
  b.cells_x       = 1;
  b.cells_y       = 1;
  b.rough_platens = false;
  b.axial_strain  = 1e-4 * steps;
  b.axial_steps   = steps;
  return fem::make_biaxial(b);
}

fem::SolverSettings settings()
{
  fem::SolverSettings s;
  s.degree                    = 1;
  s.linear_solver             = fem::LinearSolverType::direct;
  s.newton_tolerance          = 1e-4;
  s.newton_absolute_tolerance = 1e-6;
  s.threads                   = 1;
  s.verbose                   = false;
  s.progress                  = false;
  return s;
}

struct Outcome
{
  fem::RunSummary         summary;
  std::vector<fem::Voigt> stresses;
  std::vector<double>     solution;
};

Outcome run(const fem::SolverSettings &s, std::shared_ptr<const fem::Material> m, unsigned steps)
{
  std::ostringstream     log;
  fem::QuasiStaticSolver solver(MPI_COMM_WORLD, s, programme(steps), std::move(m), log);
  Outcome                o;
  o.summary  = solver.run();
  o.stresses = solver.committed_stresses();
  o.solution = solver.owned_solution();
  EXPECT_TRUE(o.summary.ok) << o.summary.status << '\n' << log.str();
  return o;
}

void expect_identical(const Outcome &a, const Outcome &b, const std::string &what)
{
  ASSERT_EQ(a.summary.steps.size(), b.summary.steps.size()) << what;
  for (std::size_t i = 0; i < a.summary.steps.size(); ++i)
    {
      EXPECT_EQ(a.summary.steps[i].residual_norms, b.summary.steps[i].residual_norms)
          << what << ": Newton residuals of step " << i;
      EXPECT_EQ(a.summary.steps[i].material_reduced_points,
                b.summary.steps[i].material_reduced_points)
          << what << ": surrogate points of step " << i;
    }
  EXPECT_EQ(a.solution, b.solution) << what << ": displacement dofs";
  ASSERT_EQ(a.stresses.size(), b.stresses.size());
  for (std::size_t q = 0; q < a.stresses.size(); ++q)
    for (unsigned int c = 0; c < 3; ++c)
      EXPECT_EQ(a.stresses[q][c], b.stresses[q][c]) << what << ": point " << q << " comp " << c;
}

std::shared_ptr<const fem::Material> adaptive(const AdaptivityParameters &a)
{
  return std::make_shared<AdaptiveRveMaterial>(rve(), a);
}
} // namespace

namespace
{
/// The largest |F − F_plain| / |F_plain − F_plain,1| over the steps of `a` against `plain`.
double reaction_error(const Outcome &a, const Outcome &plain)
{
  double err = 0;
  for (std::size_t i = 0; i < plain.summary.steps.size(); ++i)
    err = std::max(
        err,
        std::abs(a.summary.steps[i].reaction_force - plain.summary.steps[i].reaction_force) /
            std::abs(plain.summary.steps[i].reaction_force - plain.summary.steps[0].reaction_force +
                     1e-300));
  return err;
}
} // namespace

// With the model choice present but never leaving the DEM (entry after 10⁶ elastic steps), a
// coupled run is bit-identical to the plain coupling: the wrapper adds nothing to the DEM.
TEST(AdaptiveRveMaterial, NeverLeavingTheDemIsBitIdenticalToThePlainCoupling)
{
  AdaptivityParameters a;
  a.entry_steps = 1000000;
  const Outcome plain =
      run(settings(), std::make_shared<DemRveMaterial>(sample(), rve_parameters()), 3);
  const Outcome wrapped = run(settings(), adaptive(a), 3);
  expect_identical(plain, wrapped, "plain vs adaptive that never leaves the DEM");
  for (const auto &r : wrapped.summary.steps)
    EXPECT_EQ(r.material_reduced_points, 0u);
}

// The surrogate active in a coupled run: fewer DEM steps than the plain run, 1 and 2 threads
// bit-identical, and a restart after step 4 (its checkpoint holds the model map, the skipped
// strains and the secants) bit-identical to the uninterrupted run.
TEST(AdaptiveRveMaterial, ThreadAndRestartBitIdenticalWithTheSurrogateActive)
{
  AdaptivityParameters a;
  a.audit_fraction             = 0.5;
  a.tolerance                  = 0.2; // the secant of 1e-4 steps predicts the next within 3-30 %
  const Outcome      one       = run(settings(), adaptive(a), 6);
  unsigned long long surrogate = 0, dem_adaptive = 0, dem_plain = 0;
  for (const auto &r : one.summary.steps)
    {
      surrogate += r.material_reduced_points;
      dem_adaptive += r.material_work_units;
    }
  const Outcome plain =
      run(settings(), std::make_shared<DemRveMaterial>(sample(), rve_parameters()), 6);
  for (const auto &r : plain.summary.steps)
    dem_plain += r.material_work_units;
  const double err = reaction_error(one, plain);
  std::printf("surrogate point-steps %llu of %zu; DEM steps %llu against %llu plain; largest "
              "reaction difference %.3g of the reaction change\n",
              surrogate,
              4 * one.summary.steps.size(),
              dem_adaptive,
              dem_plain,
              err);
  EXPECT_GT(surrogate, 0u) << "the surrogate ran";
  EXPECT_LT(dem_adaptive, dem_plain);

  fem::SolverSettings two = settings();
  two.threads             = 2;
  expect_identical(one, run(two, adaptive(a), 6), "adaptive, 1 vs 2 material threads");

  const std::string dir = "adaptive_material_restart";
  std::filesystem::remove_all(dir);
  fem::SolverSettings s = settings();
  s.output_directory    = dir;
  s.checkpoint_interval = 1;
  s.stop_after_steps    = 4;
  const Outcome first   = run(s, adaptive(a), 6);
  ASSERT_EQ(first.summary.status, "stopped after step 4");
  ASSERT_GT(first.summary.steps.back().material_reduced_points, 0u)
      << "the checkpoint holds surrogate points";
  fem::SolverSettings r = settings();
  r.restart_file        = dir + "/checkpoint.h5";
  expect_identical(one, run(r, adaptive(a), 6), "adaptive, restart after step 4");

  // a plain run refuses the adaptive checkpoint, naming why
  std::ostringstream     log;
  fem::QuasiStaticSolver solver(MPI_COMM_WORLD,
                                r,
                                programme(6),
                                std::make_shared<DemRveMaterial>(sample(), rve_parameters()),
                                log);
  try
    {
      solver.run();
      ADD_FAILURE() << "an adaptive checkpoint accepted by a plain run";
    }
  catch (const std::exception &e)
    {
      std::printf("plain run on the adaptive checkpoint: %s\n", e.what());
      EXPECT_NE(std::string(e.what()).find("not a DEM RVE state"), std::string::npos) << e.what();
    }
}

// The corrected setting through the solver (Material::correct_converged_trial): Newton on
// the surrogate, then the DEM of every surrogate point at the converged strain and Newton
// on. Its DEM state follows the step's own strain, so its reactions are closer to the plain
// coupling's than those of the staggered setting (the DEM once per step on the last step's
// strain), at the same number of DEM updates per step, and so are those of the correction by
// the DEM (Correction = dem); bit-identical for 1 and 2 threads.
TEST(AdaptiveRveMaterial, CorrectedStepsThroughTheSolver)
{
  AdaptivityParameters staggered;
  staggered.audit_fraction         = 1.;
  staggered.tolerance              = 10.;
  staggered.maximum_skipped_strain = 0.05;
  AdaptivityParameters corrected   = staggered;
  corrected.audit_fraction         = 0.;
  corrected.correction             = coupling::Correction::surrogate;
  const unsigned int steps         = 8;
  const Outcome      plain =
      run(settings(), std::make_shared<DemRveMaterial>(sample(), rve_parameters()), steps);
  const Outcome        g             = run(settings(), adaptive(staggered), steps);
  const Outcome        c             = run(settings(), adaptive(corrected), steps);
  AdaptivityParameters corrected_dem = corrected;
  corrected_dem.correction           = coupling::Correction::dem;
  const Outcome d                    = run(settings(), adaptive(corrected_dem), steps);
  const double  eg = reaction_error(g, plain), ec = reaction_error(c, plain),
               ed = reaction_error(d, plain);
  std::printf("corrected with the DEM for Newton's correction: %.3g\n", ed);
  EXPECT_LT(ed, eg) << "the DEM for the correction";
  std::printf("largest reaction difference against the plain coupling: staggered %.3g (%.0f "
              "audits), corrected %.3g (%.0f audits, %.0f failed)\n",
              eg,
              static_cast<double>(g.summary.material.audits),
              ec,
              static_cast<double>(c.summary.material.audits),
              static_cast<double>(c.summary.material.audit_failures));
  EXPECT_GT(c.summary.material.audits, 0u) << "the corrections ran";
  EXPECT_LT(ec, eg) << "the DEM at the converged strain is closer than at the last step's";
  // repeated DEM runs until Newton no longer moves a point (a quasi-Newton per point): the
  // step's residual is that of the DEM stresses. At the tolerance above the residual after the
  // first run already passes (1e-4 steps), so these run at 1e-5
  fem::SolverSettings tight = settings();
  tight.newton_tolerance    = 1e-5;
  const Outcome tight_plain =
      run(tight, std::make_shared<DemRveMaterial>(sample(), rve_parameters()), steps);
  const Outcome        tight_single = run(tight, adaptive(corrected), steps);
  AdaptivityParameters repeated     = corrected;
  repeated.maximum_corrections      = 6;
  const Outcome r                   = run(tight, adaptive(repeated), steps);
  const double  er = reaction_error(r, tight_plain), es = reaction_error(tight_single, tight_plain);
  std::printf("at 1e-5: repeated corrections (at most 6) %.3g, corrected %.3g; DEM steps %.0f, "
              "%.0f and %.0f (plain)\n",
              er,
              es,
              static_cast<double>(r.summary.material.work_units),
              static_cast<double>(tight_single.summary.material.work_units),
              static_cast<double>(tight_plain.summary.material.work_units));
  EXPECT_GT(r.summary.material.work_units, tight_single.summary.material.work_units)
      << "a point ran its DEM more than once in a step";
  EXPECT_LT(er, es) << "the repeated DEM runs are closer than the single one";
  fem::SolverSettings two = settings();
  two.threads             = 2;
  expect_identical(c, run(two, adaptive(corrected), steps), "corrected, 1 vs 2 threads");
}
