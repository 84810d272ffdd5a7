// Pieces of the tangent-method study (studies/through_peak.h) and of the condensed tangent's
// record (coupling/condensed_tangent_record.h), without a DEM run: the reasons of a failed
// condensation, the counts per step and their log (once per step and reason), and the
// measures of a run (peak, iterations before and after it, failure, rejected attempts) on a
// hand-made summary.
#include "coupling/condensed_tangent_record.h"
#include "studies/through_peak.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <thread>

namespace
{
dem::CondensedTangentResult failed(int grains, int rattlers, double reciprocal_condition)
{
  dem::CondensedTangentResult r;
  r.ok                   = false;
  r.n_grains             = grains;
  r.n_rattlers           = rattlers;
  r.n_contacts           = 2 * grains;
  r.n_sliding            = grains;
  r.reciprocal_condition = reciprocal_condition;
  r.message              = "reason of " + std::to_string(grains);
  return r;
}

std::size_t count(const std::string &text, const std::string &what)
{
  std::size_t n = 0;
  for (std::size_t k = text.find(what); k != std::string::npos; k = text.find(what, k + 1))
    ++n;
  return n;
}
} // namespace

// The reason of each way condense_contact_network() refuses, the real empty network included.
TEST(CondensedTangentRecord, ReasonsOfTheFallbacks)
{
  dem::ContactNetwork net;
  net.n_grains                            = 3; // no contact: every grain a rattler
  const dem::CondensedTangentResult empty = dem::condense_contact_network(net);
  ASSERT_FALSE(empty.ok);
  EXPECT_EQ(coupling::fallback_reason(empty), coupling::FallbackReason::no_network)
      << empty.message;
  EXPECT_EQ(coupling::fallback_reason(failed(10, 0, 0.)), coupling::FallbackReason::singular);
  EXPECT_EQ(coupling::fallback_reason(failed(10, 0, 1e-13)), coupling::FallbackReason::singular);
  EXPECT_EQ(coupling::fallback_reason(failed(10, 0, 1e-6)), coupling::FallbackReason::not_finite);
  EXPECT_EQ(coupling::fallback_reason(failed(0, 0, 0.)), coupling::FallbackReason::other);
  EXPECT_STREQ(coupling::to_string(coupling::FallbackReason::singular), "singular");
}

// Counts per step and reason; the log names each reason once per step; the summary's
// message is the earliest step's least, whatever the order of the records.
TEST(CondensedTangentRecord, CountsPerStepAndLogsEachReasonOncePerStep)
{
  std::ostringstream               log;
  coupling::CondensedTangentRecord record;
  record.set_log(&log);
  dem::CondensedTangentResult ok;
  ok.ok         = true;
  ok.n_contacts = 10;
  ok.n_sliding  = 1;
  record.record(1, ok);
  record.record(1, failed(12, 0, 0.));
  record.record(1, failed(11, 0, 0.));
  record.record(1, failed(0, 3, 0.));
  record.record(3, failed(13, 0, 0.));
  record.record(3, ok);
  const auto steps = record.steps();
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].condensations, 4u);
  EXPECT_EQ(steps[0].total_fallbacks(), 3u);
  EXPECT_EQ(steps[0].fallbacks[static_cast<int>(coupling::FallbackReason::singular)], 2u);
  EXPECT_EQ(steps[0].fallbacks[static_cast<int>(coupling::FallbackReason::no_network)], 1u);
  EXPECT_EQ(steps[1].condensations, 0u);
  EXPECT_TRUE(std::isnan(steps[1].sliding_fraction())) << "no condensation in step 2";
  EXPECT_EQ(steps[2].total_fallbacks(), 1u);
  // step 1: 10 + 24 + 22 + 0 contacts, 1 + 12 + 11 + 0 sliding
  EXPECT_DOUBLE_EQ(steps[0].sliding_fraction(), 24. / 56.);
  EXPECT_EQ(record.total().total_fallbacks(), 4u);
  const std::string text = log.str();
  EXPECT_EQ(count(text, "step 1: "), 2u) << text; // singular once, no_network once
  EXPECT_EQ(count(text, "step 3: "), 1u) << text;
  EXPECT_EQ(count(text, "(singular: "), 2u) << text;
  EXPECT_EQ(record.first_messages()[static_cast<int>(coupling::FallbackReason::singular)],
            "reason of 11");
}

// Records from several threads: exact integer counts.
TEST(CondensedTangentRecord, ThreadSafeCounts)
{
  coupling::CondensedTangentRecord record;
  std::vector<std::thread>         threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&record, t] {
      for (int k = 0; k < 500; ++k)
        record.record(1 + (k + t) % 3, failed(5, 0, 0.));
    });
  for (auto &t : threads)
    t.join();
  EXPECT_EQ(record.total().condensations, 2000u);
  EXPECT_EQ(record.total().fallbacks[static_cast<int>(coupling::FallbackReason::singular)], 2000u);
  EXPECT_EQ(record.total().sliding, 2000u * 5);
}

namespace
{
/// A failed condensed run of four accepted steps, peak at step 2, the fifth never accepted.
studies::ProblemRun synthetic_run()
{
  studies::ProblemRun run;
  run.parameters.biaxial.height = 0.1;
  fem::RunSummary &s            = run.summary;
  s.ok                          = false;
  s.status = "failed: load step below the minimum (0.001 of nominal) in step 5, stage 0";
  const double       forces[] = {-10e3, -12e3, -11.5e3, -11e3};
  const unsigned int its[]    = {3, 4, 5, 6};
  for (int k = 0; k < 4; ++k)
    {
      fem::StepRecord r;
      r.reaction_force        = forces[k];
      r.boundary_displacement = -2e-4 * (k + 1);
      r.newton_iterations     = its[k];
      r.cuts                  = k == 1 ? 1 : 0;
      s.steps.push_back(r);
    }
  s.material.work_units = 12345;
  s.material_entries.texts.emplace_back("tangent_method", "condensed");
  s.material_entries.numbers = {{"condensed_tangents", 40.},
                                {"condensed_fallbacks", 3.},
                                {"condensed_fallbacks_singular", 3.}};
  s.material_entries.lists   = {{"condensed_tangents_per_step", {8., 12., 10., 10.}},
                                {"condensed_fallbacks_per_step", {0., 1., 0., 1.}},
                                {"condensed_sliding_fraction_per_step", {0.2, 0.5, 0.4, NAN}}};
  s.material_entries.texts.emplace_back("condensed_fallback_singular", "K_gg is singular");
  return run;
}
} // namespace

TEST(ThroughPeak, MeasuresOfARun)
{
  const std::string             log = "step 1 (stage 0, lambda 0.2) accepted: 3 Newton iterations\n"
                                      "step 2 rejected: Newton: no convergence in 25 iterations; cutting "
                                      "the load step to 0.5 of nominal\n"
                                      "step 5 rejected: DEM RVE protocol not converged; cutting the load "
                                      "step to 0.5 of nominal\n";
  const studies::ThroughPeakRun r   = studies::through_peak_run("condensed", synthetic_run(), log);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.steps.size(), 4u);
  EXPECT_DOUBLE_EQ(r.steps[2].axial_strain, 6e-3);
  EXPECT_EQ(r.peak_step, 2u);
  EXPECT_DOUBLE_EQ(r.peak_force, -12e3);
  EXPECT_DOUBLE_EQ(r.peak_axial_strain, 4e-3);
  EXPECT_DOUBLE_EQ(r.post_peak_drop, 1. - 11. / 12.);
  EXPECT_EQ(r.newton_iterations, 18u);
  EXPECT_EQ(r.max_newton_iterations, 6u);
  EXPECT_EQ(r.iterations_before_peak, 7u);
  EXPECT_EQ(r.iterations_after_peak, 11u);
  EXPECT_DOUBLE_EQ(r.mean_iterations_before_peak(), 3.5);
  EXPECT_DOUBLE_EQ(r.mean_iterations_after_peak(), 5.5);
  EXPECT_EQ(r.cuts, 1u);
  ASSERT_TRUE(r.failed_step.has_value());
  EXPECT_EQ(*r.failed_step, 5u);
  ASSERT_EQ(r.rejections.size(), 2u);
  EXPECT_EQ(r.rejections[0].step, 2u);
  EXPECT_EQ(r.rejections[0].reason, "Newton: no convergence in 25 iterations");
  EXPECT_EQ(r.rejections[1].step, 5u);
  EXPECT_TRUE(r.condensed);
  EXPECT_DOUBLE_EQ(r.fallbacks, 3.);
  EXPECT_DOUBLE_EQ(r.steps[1].condensed_fallbacks, 1.);
  EXPECT_DOUBLE_EQ(r.sliding_fraction_at_peak, 0.5);
  EXPECT_DOUBLE_EQ(r.max_sliding_fraction, 0.5);
  ASSERT_EQ(r.fallback_messages.size(), 1u);
  EXPECT_EQ(r.fallback_messages[0].first, "singular");

  studies::ThroughPeakResult result;
  result.problem         = "p.prm";
  result.runs            = {r};
  const std::string json = studies::through_peak_json(result);
  EXPECT_EQ(json.find("nan"), std::string::npos) << json;
  EXPECT_NE(json.find("\"failed_step\": 5"), std::string::npos) << json;
  const std::string csv = studies::through_peak_csv(result);
  EXPECT_EQ(count(csv, "\ncondensed,"), 4u) << csv;
  const std::string md = studies::through_peak_markdown(result);
  EXPECT_NE(md.find("| condensed | failed | 4 | 2 (0.40 %)"), std::string::npos) << md;
}

// A method other than condensed has no condensed record; a run without steps no peak.
TEST(ThroughPeak, NoRecordAndNoStep)
{
  studies::ProblemRun run = synthetic_run();
  run.summary.material_entries.texts.clear();
  run.summary.material_entries.texts.emplace_back("tangent_method", "probe");
  studies::ThroughPeakRun r = studies::through_peak_run("probe", run, "");
  EXPECT_FALSE(r.condensed);
  EXPECT_TRUE(std::isnan(r.steps[0].condensed_fallbacks));
  EXPECT_TRUE(r.rejections.empty());
  run.summary.steps.clear();
  r = studies::through_peak_run("probe", run, "");
  EXPECT_EQ(r.peak_step, 0u);
  EXPECT_TRUE(std::isnan(r.peak_force));
  EXPECT_TRUE(std::isnan(r.mean_iterations_before_peak()));
  EXPECT_EQ(*r.failed_step, 1u);
  studies::ThroughPeakResult result;
  result.runs = {r};
  EXPECT_EQ(studies::through_peak_json(result).find("nan"), std::string::npos);
}

// The onsets of a hand-made summary: the first step of each indicator with its point's p and q
// (p = −(σxx + σyy)/2, q = −(σyy − σxx)/2) and the direction of the stress increment.
TEST(OnsetComparison, OnsetsOfARun)
{
  fem::RunSummary s;
  s.steps.resize(4);
  for (std::size_t k = 0; k < 4; ++k)
    {
      fem::StepRecord &r               = s.steps[k];
      r.reaction_force                 = -1e3 * static_cast<double>(k + 1);
      r.min_normalized_det_acoustic    = k >= 2 ? -0.1 : 0.5;
      r.min_det_point                  = static_cast<unsigned int>(10 + k);
      r.min_det_stress                 = fem::Voigt{{-100e3, -300e3, 0.}}; // p = 200e3, q = 100e3
      r.negative_second_order_work_qps = k >= 1 ? 2 : 0;
      r.min_d2w_point                  = static_cast<unsigned int>(20 + k);
      r.min_d2w_stress                 = fem::Voigt{{-160e3, -480e3, 0.}};
      // dp = −(dσxx + dσyy)/2 = 0, dq = −(dσyy − dσxx)/2 = −1e3: θ = 270°
      r.min_d2w_stress_increment = fem::Voigt{{-1e3, 1e3, 0.}};
    }
  s.steps[3].reaction_force = -2e3; // the peak is step 3
  const studies::RunOnset o = studies::run_onset(s);
  ASSERT_TRUE(o.loss_of_ellipticity && o.negative_second_order && o.peak);
  EXPECT_EQ(o.loss_of_ellipticity->step, 3u);
  EXPECT_EQ(o.loss_of_ellipticity->index, 12u);
  EXPECT_DOUBLE_EQ(o.loss_of_ellipticity->p, 200e3);
  EXPECT_DOUBLE_EQ(o.loss_of_ellipticity->q, 100e3);
  EXPECT_TRUE(std::isnan(o.loss_of_ellipticity->theta_deg));
  EXPECT_EQ(o.negative_second_order->step, 2u);
  EXPECT_EQ(o.negative_second_order->index, 21u);
  EXPECT_DOUBLE_EQ(o.negative_second_order->q_over_p(), 0.5);
  EXPECT_NEAR(o.negative_second_order->theta_deg, 270., 1e-12);
  EXPECT_EQ(o.first(), &*o.negative_second_order) << "the earlier indicator";
  EXPECT_EQ(o.peak->step, 3u);
  s.steps.clear();
  const studies::RunOnset none = studies::run_onset(s);
  EXPECT_FALSE(none.loss_of_ellipticity || none.negative_second_order || none.peak);
  EXPECT_EQ(none.first(), nullptr);
}

// A direction is inside the cone when it is within half a probe spacing of an unstable one,
// across 0°/360° too.
TEST(OnsetComparison, InsideTheUnstableCone)
{
  rve::StabilityMapState m;
  m.keys.unstable_directions_deg = {0., 210.};
  EXPECT_TRUE(studies::inside_unstable_cone(m, 225., 12)); // spacing 30°: 210 ± 15
  EXPECT_FALSE(studies::inside_unstable_cone(m, 226., 12));
  EXPECT_TRUE(studies::inside_unstable_cone(m, 350., 12));
  EXPECT_FALSE(studies::inside_unstable_cone(m, 100., 12));
  m.keys.unstable_directions_deg.clear();
  EXPECT_FALSE(studies::inside_unstable_cone(m, 0., 12));
}

// A run whose RVEs are not one shared template has no standalone RVE of its own: the study
// says so instead of running another sample.
TEST(OnsetComparison, NoStandaloneWithoutASharedTemplate)
{
  coupling::RvePreparationParameters p;
  p.seed_policy = coupling::SeedPolicy::template_pool;
  const studies::StandaloneResult r =
      studies::standalone_onset(p, studies::standalone_settings(200e3, true));
  EXPECT_FALSE(r.ran);
  EXPECT_NE(r.status.find("'template pool', not 'shared template'"), std::string::npos) << r.status;
  studies::ThroughPeakResult result;
  result.standalone      = r;
  const std::string json = studies::through_peak_json(result);
  EXPECT_EQ(json.find("nan"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ran\": false"), std::string::npos) << json;
}
