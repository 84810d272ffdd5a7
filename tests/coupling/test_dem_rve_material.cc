// DemRveMaterial (MODEL.md §9) on a small periodic RVE: the fem::Material protocol
// (evaluate from the committed state, commit, rollback), the probe tangent, determinism,
// failure status and parameter validation.
#include "coupling/dem_rve_material.h"

#include "coupling_test_sample.h"
#include "dem/relaxation.h"
#include "dem/sample_preparation.h"
#include "fem/load_programme.h"
#include "fem/solver.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>

using coupling::DemRveMaterial;
using coupling::DemRveParameters;
using coupling::ProbeScheme;
using fem::MaterialStatus;
using fem::TangentKind;
using fem::Voigt;
using fem::VoigtMatrix;

namespace
{
/// The shared 5×5 sample (coupling_test_sample.h).
const dem::PreparedSample &sample()
{
  return coupling_test::five_by_five_sample();
}

Voigt voigt(double a, double b, double c)
{
  Voigt v;
  v[0] = a;
  v[1] = b;
  v[2] = c;
  return v;
}

double max_abs(const Voigt &v)
{
  return std::max({std::abs(v[0]), std::abs(v[1]), std::abs(v[2])});
}

double frobenius(const VoigtMatrix &m)
{
  double s = 0;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      s += m[i][j] * m[i][j];
  return std::sqrt(s);
}

void print_tangent(const char *label, const VoigtMatrix &c)
{
  std::printf("%s [MPa]:\n", label);
  for (unsigned int i = 0; i < 3; ++i)
    std::printf("  %10.4f %10.4f %10.4f\n", c[i][0] * 1e-6, c[i][1] * 1e-6, c[i][2] * 1e-6);
}

fem::MaterialResponse
timed_evaluate(DemRveMaterial &m, const Voigt &d, TangentKind k, const char *label)
{
  const auto            t0 = std::chrono::steady_clock::now();
  fem::MaterialResponse r  = m.evaluate(d, k);
  std::printf("%s: %.3f s, %ld relaxation steps, %ld steps with probes, status %d\n",
              label,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              m.last_relaxation_steps(),
              m.last_total_steps(),
              static_cast<int>(r.status));
  return r;
}
} // namespace

TEST(DemRveMaterial, CommittedStateIsThePreparedSample)
{
  DemRveMaterial m(sample());
  const Voigt    s = m.committed_stress();
  EXPECT_NEAR(m.pressure(), 160e3, 0.01 * 160e3) << "p of the prepared sample";
  EXPECT_TRUE(std::isnan(m.evaluate(Voigt(), TangentKind::elastic).stress_zz)) << "2D RVE: no σ_zz";
  EXPECT_GT(m.coordination(), 2.0);
  EXPECT_GT(m.void_ratio(), 0.0);
  EXPECT_LT(m.void_ratio(), 0.5);
  EXPECT_GE(m.sliding_fraction(), 0.0);
  EXPECT_NO_THROW(m.set_initial_stress(s, 0.0));
  EXPECT_EQ(m.initial_stress_mismatch(), 0.0);
  EXPECT_THROW(m.set_initial_stress(voigt(-100e3, -100e3, 0), 0.0), std::invalid_argument)
      << "a prescribed initial stress far from the RVE's must be refused";
}

TEST(DemRveMaterial, EvaluateCommitRollback)
{
  DemRveMaterial m(sample());
  const Voigt    s0 = m.committed_stress();
  const double   p0 = m.pressure();

  const fem::MaterialResponse zero =
      timed_evaluate(m, Voigt(), TangentKind::consistent, "evaluate(0)");
  ASSERT_EQ(zero.status, MaterialStatus::ok) << zero.message;
  const double drift = max_abs(zero.stress - s0);
  std::printf("evaluate(0) - committed stress: %.3g Pa (p = %.0f Pa)\n", drift, p0);
  // The relaxation criterion bounds kinetic energy and unbalanced force, not stress; with
  // stress_scale 16 Pa the drift measured here is a few Pa. 1e-4 p0 = 16 Pa is the bound.
  EXPECT_LT(drift, 1e-4 * p0) << "zero increment must return the committed stress";
  print_tangent("probe tangent (forward, h = 1e-5)", zero.tangent);
  EXPECT_GT(zero.tangent[0][0], 0.0);
  EXPECT_GT(zero.tangent[1][1], 0.0);
  EXPECT_GT(zero.tangent[2][2], 0.0);

  const Voigt                 compress = voigt(-2e-4, -2e-4, 0);
  const fem::MaterialResponse c =
      timed_evaluate(m, compress, TangentKind::consistent, "evaluate(compression 2e-4)");
  ASSERT_EQ(c.status, MaterialStatus::ok) << c.message;
  std::printf("compression: dsigma = (%.1f, %.1f, %.1f) Pa\n",
              c.stress[0] - s0[0],
              c.stress[1] - s0[1],
              c.stress[2] - s0[2]);
  EXPECT_LT(c.stress[0], s0[0] - 1e3) << "σ_xx more compressive";
  EXPECT_LT(c.stress[1], s0[1] - 1e3) << "σ_yy more compressive";
  EXPECT_EQ(m.committed_stress(), s0) << "evaluate must not change the committed state";

  m.rollback();
  EXPECT_EQ(m.committed_stress(), s0);
  const fem::MaterialResponse again = m.evaluate(Voigt(), TangentKind::consistent);
  EXPECT_EQ(again.stress, zero.stress) << "after rollback evaluate(0) repeats bit for bit";
  EXPECT_EQ(again.tangent, zero.tangent);

  m.evaluate(compress, TangentKind::consistent);
  m.commit();
  EXPECT_EQ(m.committed_stress(), c.stress) << "commit adopts the trial stress";
  EXPECT_EQ(m.committed_strain(), compress);
  EXPECT_GT(m.pressure(), p0);
  const fem::MaterialResponse after = m.evaluate(Voigt(), TangentKind::consistent);
  ASSERT_EQ(after.status, MaterialStatus::ok) << after.message;
  EXPECT_LT(max_abs(after.stress - c.stress), 1e-4 * p0)
      << "zero increment from the new committed state returns its stress";
}

// evaluate(0), the solver's first pass of every load step, returns the committed response
// without DEM steps: the committed stress exactly and the consistent tangent of the trial that
// was committed; only the sampled points relax a copy to measure the noise.
TEST(DemRveMaterial, ZeroIncrementReturnsTheCommittedResponse)
{
  DemRveParameters never;
  never.noise_sample_interval = 1000000; // this point (key 0) is not in the sample
  DemRveMaterial              m(sample(), never);
  const Voigt                 compress({-2e-4, -2e-4, 0.});
  const fem::MaterialResponse c = m.evaluate(compress, TangentKind::consistent);
  ASSERT_EQ(c.status, MaterialStatus::ok) << c.message;
  m.commit();
  const fem::MaterialResponse zero = m.evaluate(Voigt(), TangentKind::consistent);
  ASSERT_EQ(zero.status, MaterialStatus::ok) << zero.message;
  EXPECT_EQ(zero.stress, c.stress) << "the committed stress, bit for bit";
  EXPECT_EQ(zero.tangent, c.tangent) << "the tangent of the committed trial";
  EXPECT_EQ(m.last_total_steps(), 0) << "no DEM step";
  EXPECT_EQ(m.statistics().noise_level, 0.) << "not a sampled point";
  m.commit(); // Newton converged at its first pass: the committed state stays
  EXPECT_EQ(m.committed_stress(), c.stress);

  // A restored copy (no cached tangent) probes the committed state and gets the same bits.
  std::string bytes;
  m.save_committed_state(bytes);
  DemRveMaterial restored(sample(), never);
  restored.load_committed_state(bytes);
  const fem::MaterialResponse again = restored.evaluate(Voigt(), TangentKind::consistent);
  EXPECT_EQ(again.stress, c.stress);
  EXPECT_EQ(again.tangent, c.tangent) << "probes at the committed state = the trial's tangent";
  EXPECT_GT(restored.last_total_steps(), 0) << "the probes ran";

  DemRveParameters every;
  every.noise_sample_interval = 1;
  DemRveMaterial              n(sample(), every);
  const fem::MaterialResponse z = n.evaluate(Voigt(), TangentKind::elastic);
  ASSERT_EQ(z.status, MaterialStatus::ok) << z.message;
  EXPECT_EQ(z.stress, n.committed_stress());
  EXPECT_GT(n.statistics().noise_level, 0.) << "a sampled point relaxes a copy";
  // The fast protocol moves the prepared state by 31 Pa (2e-4 p) before it stops (its
  // criterion is relative to the update's own increment, here none): bound 1e-3 p.
  EXPECT_LT(n.statistics().noise_level, 1e-3 * n.pressure());

  DemRveParameters bad;
  bad.noise_sample_interval = 0;
  EXPECT_THROW(DemRveMaterial(sample(), bad), dem::ParameterError);
}

/// Tangent accuracy: σ(Δε) − σ(0) against C Δε and forward against central probes.
struct TangentCheck
{
  double forward_vs_central = 0; ///< ‖C_f − C_c‖_F / ‖C_c‖_F
  double prediction_error   = 0; ///< max_i |Δσ_i − (C_f Δε)_i| / max_i |Δσ_i|
};

TangentCheck check_tangent(const dem::PreparedSample &s,
                           const Voigt               &d,
                           const char                *label,
                           const DemRveParameters    &route = {})
{
  DemRveParameters forward = route;
  DemRveParameters central = route;
  central.probe_scheme     = ProbeScheme::central;
  DemRveMaterial mf(s, forward);
  DemRveMaterial mc(s, central);

  TangentCheck                result;
  const fem::MaterialResponse base = mf.evaluate(Voigt(), TangentKind::consistent);
  EXPECT_EQ(base.status, MaterialStatus::ok) << base.message;
  const fem::MaterialResponse basec =
      timed_evaluate(mc, Voigt(), TangentKind::consistent, "evaluate(0), central");
  EXPECT_EQ(basec.status, MaterialStatus::ok) << basec.message;
  std::printf("--- %s\n", label);
  print_tangent("forward probe tangent", base.tangent);
  print_tangent("central probe tangent", basec.tangent);
  result.forward_vs_central = frobenius(base.tangent - basec.tangent) / frobenius(basec.tangent);

  const fem::MaterialResponse r = mf.evaluate(d, TangentKind::consistent);
  EXPECT_EQ(r.status, MaterialStatus::ok) << r.message;
  const Voigt measured    = r.stress - base.stress;
  const Voigt predicted   = base.tangent * d;
  result.prediction_error = max_abs(measured - predicted) / max_abs(measured);
  std::printf("increment (%.2g, %.2g, %.2g): measured (%.2f, %.2f, %.2f) Pa, predicted (%.2f, "
              "%.2f, %.2f) Pa\n",
              d[0],
              d[1],
              d[2],
              measured[0],
              measured[1],
              measured[2],
              predicted[0],
              predicted[1],
              predicted[2]);
  std::printf("forward vs central %.3g, prediction error %.3g\n",
              result.forward_vs_central,
              result.prediction_error);
  return result;
}

dem::PreparedSample without_sliding(const dem::PreparedSample &s)
{
  dem::PreparedSample       copy = s;
  dem::SimulationParameters p    = copy.assembly.parameters();
  p.contact.friction             = std::numeric_limits<double>::infinity();
  copy.assembly.set_parameters(p);
  return copy;
}

// Without sliding (μ = ∞) the RVE is incrementally linear: measured forward vs central
// 4.5e-4 and a mixed increment of 0.3 h predicted within 6.9e-4 (relative).
TEST(DemRveMaterial, ProbeTangentWithoutSliding)
{
  const double       h = DemRveParameters().probe_size;
  const TangentCheck c = check_tangent(
      without_sliding(sample()), voigt(0.3 * h, -0.2 * h, 0.25 * h), "mu = inf, mixed direction");
  EXPECT_LT(c.forward_vs_central, 1e-2) << "forward and central probes agree without sliding";
  EXPECT_LT(c.prediction_error, 1e-2) << "the probe tangent predicts a mixed increment";
}

// With friction the response is incrementally non-linear (contacts at the Coulomb limit
// slide in some directions only): along a probe direction the forward tangent predicts an
// increment of 0.3 h within 0.5–2.2 % (measured; the relaxation noise is ≈ 0.4 Pa of
// 20–100 Pa), while superposition across directions fails by ≈ 50 % and forward and
// central probes differ by ≈ 55 % (printed, not asserted: that is the physics, MODEL.md §7).
// These figures need the legacy relaxation (to 0.4 Pa): the fast protocol stops at 1e-2 of
// an increment of 20–100 Pa, below its 1e-4 p floor, and predicts the ray within 21.5 %
// (coupling/README.md: use a probe size of 1e-4 with it).
TEST(DemRveMaterial, ProbeTangentWithFriction)
{
  DemRveParameters legacy;
  legacy.use_protocol = false;
  const double h      = legacy.probe_size;
  check_tangent(sample(), voigt(0.3 * h, -0.2 * h, 0.25 * h), "mu = 0.25, mixed direction", legacy);
  for (unsigned int j = 0; j < 3; ++j)
    {
      Voigt d;
      d[j] = 0.3 * h;
      const TangentCheck ray =
          check_tangent(sample(), d, "mu = 0.25, along a probe direction", legacy);
      EXPECT_LT(ray.prediction_error, 0.05) << "increment 0.3 h along Voigt component " << j;
    }
}

TEST(DemRveMaterial, ElasticTangentIsCached)
{
  DemRveMaterial              m(sample());
  const double                h = m.parameters().probe_size;
  const Voigt                 d = voigt(0.3 * h, -0.2 * h, 0.25 * h);
  const fem::MaterialResponse e =
      timed_evaluate(m, Voigt(), TangentKind::elastic, "evaluate(0), elastic");
  ASSERT_EQ(e.status, MaterialStatus::ok) << e.message;
  print_tangent("elastic tangent (mu = inf)", e.tangent);
  const long                  first = m.last_total_steps();
  const fem::MaterialResponse e2    = m.evaluate(d, TangentKind::elastic);
  EXPECT_EQ(e2.tangent, e.tangent) << "elastic tangent of the committed state is cached";
  EXPECT_LT(m.last_total_steps(), first);
  EXPECT_GT(e.tangent[0][0], 0.0);
  EXPECT_GT(e.tangent[1][1], 0.0);
}

// The condensed tangent's fallback, counted and logged (coupling/condensed_tangent_record.h):
// a cell stretched by 2 % in both directions loses every contact, so its network has no
// load-bearing grain; the probes give the tangent, the clones share the count, the log
// names the reason once per step, and summary.json gets the keys.
TEST(DemRveMaterial, CondensedFallbackIsCountedAndLogged)
{
  DemRveParameters p;
  p.tangent_method = dem::TangentMethod::condensed;
  DemRveMaterial     m(sample(), p);
  std::ostringstream log;
  m.set_fallback_log(&log);
  const fem::MaterialResponse ok = m.evaluate(voigt(-2e-4, -2e-4, 0.), TangentKind::consistent);
  ASSERT_EQ(ok.status, MaterialStatus::ok) << ok.message;
  EXPECT_EQ(m.condensed_tangent_record().total().condensations, 1u);
  EXPECT_EQ(m.condensed_tangent_record().total().total_fallbacks(), 0u);
  const auto clone = m.clone();
  for (int k = 0; k < 2; ++k)
    {
      const fem::MaterialResponse r =
          clone->evaluate(voigt(2e-2, 2e-2, 0.), TangentKind::consistent);
      ASSERT_EQ(r.status, MaterialStatus::ok) << r.message;
    }
  clone->commit(); // its step 1: the summary's list holds the counts of one step
  const coupling::CondensedTangentRecord::Counts t = m.condensed_tangent_record().total();
  EXPECT_EQ(t.condensations, 3u) << "the clone records into the prototype's record";
  EXPECT_EQ(t.fallbacks[static_cast<int>(coupling::FallbackReason::no_network)], 2u);
  std::printf("%s", log.str().c_str());
  EXPECT_EQ(log.str().find("fell back"), log.str().rfind("fell back")) << "logged once in step 1";
  EXPECT_NE(log.str().find("step 1: the condensed tangent fell back to the probe tangent "
                           "(no_network: no load-bearing contact network"),
            std::string::npos)
      << log.str();
  fem::MaterialRunTotals totals;
  totals.step_work_units               = {0};
  const fem::SummaryEntries e          = m.summary_entries(totals);
  double                    no_network = -1, tangents = -1;
  for (const auto &[key, x] : e.numbers)
    {
      if (key == "condensed_fallbacks_no_network")
        no_network = x;
      if (key == "condensed_tangents")
        tangents = x;
    }
  EXPECT_EQ(no_network, 2.);
  EXPECT_EQ(tangents, 3.);
  bool listed = false;
  for (const auto &[key, v] : e.lists)
    if (key == "condensed_fallbacks_per_step")
      listed = v.size() == 1 && v[0] == 2.;
  EXPECT_TRUE(listed) << "condensed_fallbacks_per_step = {2}";
}

TEST(DemRveMaterial, CopiesAreBitIdentical)
{
  DemRveMaterial                 a(sample());
  std::unique_ptr<fem::Material> b  = a.clone();
  const Voigt                    d1 = voigt(-1e-4, 5e-5, 2e-5);
  const Voigt                    d2 = voigt(-5e-5, -5e-5, -1e-5);
  for (const Voigt &d : {d1, d2})
    {
      const fem::MaterialResponse ra = a.evaluate(d, TangentKind::consistent);
      const fem::MaterialResponse rb = b->evaluate(d, TangentKind::consistent);
      ASSERT_EQ(ra.status, MaterialStatus::ok) << ra.message;
      EXPECT_EQ(ra.stress, rb.stress);
      EXPECT_EQ(ra.tangent, rb.tangent);
      a.commit();
      b->commit();
    }
  EXPECT_EQ(a.committed_stress(), b->committed_stress());
}

// with_parameters: a copy with the committed state, whose updates use the new parameters
// (the same parameters give the same bits; another protocol another route, e.g. more steps
// for the accurate preset, and a stress-only evaluation computes no tangent).
TEST(DemRveMaterial, WithParametersKeepsTheStateAndChangesTheRoute)
{
  DemRveMaterial a(sample());
  const Voigt    d1 = voigt(-1e-4, 5e-5, 2e-5), d2 = voigt(-5e-5, -5e-5, -1e-5);
  ASSERT_EQ(a.evaluate(d1, TangentKind::none).status, MaterialStatus::ok);
  a.commit();
  const auto same = a.with_parameters(a.parameters());
  EXPECT_EQ(same->committed_stress(), a.committed_stress());
  const fem::MaterialResponse ra = a.evaluate(d2, TangentKind::none);
  const fem::MaterialResponse rs = same->evaluate(d2, TangentKind::none);
  ASSERT_EQ(ra.status, MaterialStatus::ok) << ra.message;
  EXPECT_EQ(ra.stress, rs.stress);
  EXPECT_EQ(a.last_total_steps(), a.last_relaxation_steps()) << "stress only: no probe";

  DemRveParameters accurate = a.parameters();
  accurate.protocol         = dem::protocol_preset("accurate");
  const auto other          = a.with_parameters(accurate);
  EXPECT_EQ(other->committed_stress(), a.committed_stress());
  const fem::MaterialResponse ro = other->evaluate(d2, TangentKind::none);
  ASSERT_EQ(ro.status, MaterialStatus::ok) << ro.message;
  EXPECT_GT(other->last_relaxation_steps(), 2 * a.last_relaxation_steps())
      << "the accurate preset ramps ten times slower (above the shortest ramp)";
  EXPECT_NE(ro.stress, ra.stress);
  EXPECT_LT((ro.stress - ra.stress).norm(), 0.1 * (ra.stress - a.committed_stress()).norm())
      << "both routes reach nearly the same state";

  accurate.protocol.inertial_number = -1;
  EXPECT_THROW(a.with_parameters(accurate), dem::ParameterError);
}

// The weak zone (an imperfection of the BVP): a point inside the box gets the zone's contact
// friction, a point outside keeps μ, and the zone's RVE is the weaker one: along the same
// deviatoric strain it carries a smaller deviator q (MODEL.md §2: the Coulomb cone is
// narrower). Its committed state at zero strain is the template's.
TEST(DemRveMaterial, WeakZoneLowersTheFrictionOfThePointsInside)
{
  DemRveMaterial     base(sample());
  coupling::WeakZone zone;
  zone.x0 = 0.01, zone.y0 = 0.02, zone.x1 = 0.02, zone.y1 = 0.04, zone.friction = 0.05;
  base.set_weak_zone(zone);
  const auto at = [&base](const double x, const double y) {
    return std::unique_ptr<DemRveMaterial>(
        static_cast<DemRveMaterial *>(base.clone_for_point(1, dealii::Point<2>(x, y)).release()));
  };
  const auto inside = at(0.015, 0.03), edge = at(0.02, 0.04), outside = at(0.025, 0.03);
  EXPECT_EQ(inside->friction(), 0.05);
  EXPECT_EQ(edge->friction(), 0.05) << "the box's edges belong to it";
  EXPECT_EQ(outside->friction(), dem::ContactParameters().friction);
  EXPECT_EQ(inside->committed_stress(), base.committed_stress());
  const Voigt shear = voigt(3e-3, -3e-3, 0.);
  ASSERT_EQ(inside->evaluate(shear, TangentKind::none).status, MaterialStatus::ok);
  ASSERT_EQ(outside->evaluate(shear, TangentKind::none).status, MaterialStatus::ok);
  inside->commit();
  outside->commit();
  std::printf("q after a 0.3 %% shear: weak zone (mu 0.05) %.0f Pa, outside (mu 0.25) %.0f Pa\n",
              inside->deviator(),
              outside->deviator());
  EXPECT_LT(inside->deviator(), 0.8 * outside->deviator());

  zone.friction = 0.3;
  EXPECT_THROW(base.set_weak_zone(zone), dem::ParameterError);
  zone.friction = 0.1;
  zone.x1       = zone.x0;
  EXPECT_THROW(base.set_weak_zone(zone), dem::ParameterError);
}

// A checkpoint of an RVE restores bit-identically and writes no file in the temporary directory.
TEST(DemRveMaterial, CheckpointRestoresBitIdentically)
{
  namespace fs            = std::filesystem;
  const fs::path    tmp   = fs::temp_directory_path() / "fedem-rve-checkpoint-tmpdir";
  const char       *old   = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  ASSERT_EQ(::setenv("TMPDIR", tmp.c_str(), 1), 0);
  ASSERT_EQ(fs::temp_directory_path(), tmp) << "TMPDIR is what the library would use";

  DemRveMaterial a(sample());
  ASSERT_EQ(a.evaluate(voigt(-1e-4, 5e-5, 2e-5), TangentKind::elastic).status, MaterialStatus::ok);
  a.commit();
  std::string bytes;
  a.save_committed_state(bytes);
  std::unique_ptr<fem::Material> b = DemRveMaterial(sample()).clone();
  b->load_committed_state(bytes);
  const bool empty = fs::is_empty(tmp);

  if (old)
    ::setenv("TMPDIR", saved.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
  fs::remove_all(tmp);
  EXPECT_TRUE(empty) << "a checkpoint left a file in the temporary directory";

  EXPECT_EQ(a.committed_stress(), b->committed_stress());
  const Voigt                 d  = voigt(-5e-5, -5e-5, -1e-5);
  const fem::MaterialResponse ra = a.evaluate(d, TangentKind::consistent);
  const fem::MaterialResponse rb = b->evaluate(d, TangentKind::consistent);
  ASSERT_EQ(ra.status, MaterialStatus::ok) << ra.message;
  EXPECT_EQ(ra.stress, rb.stress) << "the restored RVE continues bit-identically";
  EXPECT_EQ(ra.tangent, rb.tangent);
  std::string again;
  b->save_committed_state(again);
  EXPECT_EQ(again, bytes) << "saving the restored state gives the same bytes";
  std::string first;
  DemRveMaterial(sample()).save_committed_state(first);
  EXPECT_NE(first, bytes) << "the saved state is the committed one, not the prepared sample";
  EXPECT_THROW(b->load_committed_state(bytes.substr(0, bytes.size() - 1)), std::runtime_error);
  EXPECT_THROW(b->load_committed_state(bytes + "x"), std::runtime_error);
}

TEST(DemRveMaterial, SmallRelaxationBudgetIsAStatus)
{
  DemRveParameters p;
  p.protocol.max_steps = 50; // shorter than the ramp of the update
  DemRveMaterial        m(sample(), p);
  fem::MaterialResponse r;
  ASSERT_NO_THROW(r = m.evaluate(voigt(-1e-4, 0, 0), TangentKind::consistent));
  EXPECT_EQ(r.status, MaterialStatus::not_converged);
  EXPECT_FALSE(r.message.empty());
  EXPECT_NE(r.message.find("not relaxed"), std::string::npos) << r.message;
  std::printf("message: %s (residual %.3g)\n", r.message.c_str(), r.residual);
}

TEST(DemRveMaterial, BadParametersNameTheEntry)
{
  const auto expect_rejected = [](DemRveParameters p, const std::string &entry) {
    try
      {
        DemRveMaterial m(sample(), p);
        ADD_FAILURE() << entry << " accepted";
      }
    catch (const std::invalid_argument &e)
      {
        EXPECT_NE(std::string(e.what()).find(entry), std::string::npos) << e.what();
      }
  };
  DemRveParameters p;
  p.probe_size = 0;
  expect_rejected(p, "probe_size");
  p             = DemRveParameters();
  p.strain_rate = -1;
  expect_rejected(p, "strain_rate");
  p                      = DemRveParameters();
  p.relaxation.max_steps = 0;
  expect_rejected(p, "relaxation.max_steps");
  p                         = DemRveParameters();
  p.relaxation.stress_scale = 0;
  expect_rejected(p, "relaxation.stress_scale");
  p                   = DemRveParameters();
  p.minimum_ramp_time = std::nan("");
  expect_rejected(p, "minimum_ramp_time");
}

// One Q1 element (4 RVEs) of a smooth-platen biaxial test through fem::QuasiStaticSolver:
// the RVEs start from their own stress, the lateral traction −p0 is held, the top is
// shortened by 1e-3 in 2 steps. The state is homogeneous, so every quadrature point
// carry σ_xx = −p0 and σ_yy = reaction / W up to the residual the Newton tolerance leaves
// (1e-4 of |f_int|, set above the RVE noise of ≈ 3e-6 p0): measured 26 Pa, bound 5e-4 p0.
// Newton converges linearly (11 and 16 iterations): the forward probe tangent is not the
// stiffness of the actual loading direction (incremental non-linearity, see above).
TEST(DemRveMaterial, SingleElementBiaxialThroughTheFeSolver)
{
  fem::BiaxialSetup b;
  b.width                            = 0.05;
  b.height                           = 0.05;
  b.cells_x                          = 1;
  b.cells_y                          = 1;
  b.rough_platens                    = false;
  b.axial_strain                     = 1e-3;
  b.axial_steps                      = 2;
  const fem::LoadProgramme programme = fem::make_biaxial(b);

  fem::SolverSettings s;
  s.degree                    = 1;
  s.linear_solver             = fem::LinearSolverType::direct;
  s.newton_tolerance          = 1e-4;
  s.newton_absolute_tolerance = 1e-6;
  s.threads                   = 1;
  s.verbose                   = true;

  std::ostringstream     log;
  const auto             t0 = std::chrono::steady_clock::now();
  fem::QuasiStaticSolver solver(
      MPI_COMM_WORLD, s, programme, std::make_shared<DemRveMaterial>(sample()), log);
  const fem::RunSummary r = solver.run();
  std::printf("FE run: %.2f s, status %s\n%s",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              r.status.c_str(),
              log.str().c_str());
  ASSERT_TRUE(r.ok) << r.status;
  ASSERT_EQ(r.steps.size(), 2u);
  const double sigma_yy = r.steps.back().reaction_force / b.width;
  std::printf("reaction %.3f N/m -> sigma_yy %.1f Pa; Newton iterations %u, %u\n",
              r.steps.back().reaction_force,
              sigma_yy,
              r.steps[0].newton_iterations,
              r.steps[1].newton_iterations);
  EXPECT_LT(sigma_yy, -b.initial_pressure - 1e3) << "axial shortening raises the axial stress";
  const double err = solver.max_stress_error(voigt(-b.initial_pressure, sigma_yy, 0));
  std::printf("max |sigma - (-p0, sigma_yy, 0)| over the quadrature points: %.3g Pa\n", err);
  EXPECT_LT(err, 5e-4 * b.initial_pressure) << "homogeneous state with the lateral traction held";
}

// A checkpoint's RVE state holds its cell control (save_committed_state /
// read_committed_state, the restart path of the coupled solver). Saved in the middle of a
// mixed-control ramp (σ_xx and σ_xy held by the servo while E_yy ramps, the feed-forward
// coupling adapting) and during a stress-controlled relaxation towards a changed target, the
// state read back continues bit for bit: grain derivatives, cell, strain, coupling, stress.
TEST(DemRveMaterial, MixedAndStressControlledRestartIsBitIdentical)
{
  for (const bool mixed : {true, false})
    {
      const char           *what = mixed ? "mixed control" : "stress control";
      dem::PeriodicRveState s    = dem::initial_rve_state(sample());
      if (mixed)
        {
          s.control.set_servo(dem::mixed_control_servo());
          s.control.set_stress_target(dem::cell_xx, s.stress[0]);
          s.control.set_stress_target(dem::cell_xy, s.stress[2]);
          s.control.set_strain_target(dem::cell_yy, -1e-4, 0.005); // 2000 steps
        }
      else
        {
          dem::Mat2 sigma;
          sigma << 1.01 * s.stress[0], s.stress[2], s.stress[2], 0.99 * s.stress[1];
          s.control.set_stress_target(sigma);
        }
      ASSERT_TRUE(s.control.run(s.assembly, 400).ok()) << what;
      if (mixed)
        {
          ASSERT_TRUE(s.control.ramping()) << what << ": saved in the middle of the ramp";
          EXPECT_NE(s.control.coupling(), dem::CellStiffness::Zero())
              << what << ": adapted coupling";
        }
      std::string bytes;
      DemRveMaterial(s, DemRveParameters()).save_committed_state(bytes);
      dem::PeriodicRveState r = DemRveMaterial::read_committed_state(bytes);
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(r.control.mode(static_cast<dem::CellComponent>(c)),
                  s.control.mode(static_cast<dem::CellComponent>(c)))
            << what << ": mode of component " << c;

      // The same state with a fresh (strain-controlled) control goes elsewhere: the control
      // state is what the restart must carry.
      dem::PeriodicRveState fresh{
          r.assembly, dem::PeriodicCellControl(r.assembly), r.strain, r.stress};
      ASSERT_TRUE(s.control.run(s.assembly, 400).ok()) << what;
      ASSERT_TRUE(r.control.run(r.assembly, 400).ok()) << what;
      ASSERT_TRUE(fresh.control.run(fresh.assembly, 400).ok()) << what;
      for (int k = 0; k < dem::max_derivatives; ++k)
        EXPECT_EQ(0,
                  std::memcmp(s.assembly.grain_motion().d[k].data(),
                              r.assembly.grain_motion().d[k].data(),
                              s.assembly.grain_motion().d[k].size() * sizeof(double)))
            << what << ": derivative " << k << " after the restart";
      EXPECT_EQ(s.assembly.cell(), r.assembly.cell()) << what;
      EXPECT_EQ(s.control.strain(), r.control.strain()) << what;
      EXPECT_EQ(s.control.coupling(), r.control.coupling()) << what;
      EXPECT_EQ(dem::voigt_cell_stress(s.assembly), dem::voigt_cell_stress(r.assembly)) << what;
      EXPECT_NE(s.assembly.cell(), fresh.assembly.cell())
          << what << ": without its control the state would continue differently";
      std::printf("%s: stress after the restart (%.3f, %.3f, %.3f) Pa, strain (%.3g, %.3g, %.3g)\n",
                  what,
                  dem::voigt_cell_stress(r.assembly)[0],
                  dem::voigt_cell_stress(r.assembly)[1],
                  dem::voigt_cell_stress(r.assembly)[2],
                  r.control.strain()(0, 0),
                  r.control.strain()(1, 1),
                  r.control.strain()(0, 1));
    }
}
