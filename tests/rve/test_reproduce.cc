// The verdicts of `rve reproduce` (lab/reproduce.h) on synthetic stage summaries whose
// per-seed values are known: the pass rule over seeds, the row combination, the per-sample
// flow-rule fits of E4, missing stages, and B1–B4 and E2 each with a pass, a miss and the
// edges of its bands (B3's band widened by the estimator's error).
#include "lab/reproduce.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <ostream>

namespace rve
{
/// Verdicts print as PASS, MISS, INCONCLUSIVE in failure messages.
void PrintTo(Verdict v, std::ostream *os)
{
  *os << to_string(v);
}
} // namespace rve

namespace
{
using nlohmann::json;
using rve::ReproduceRow;
using rve::ReproduceStage;
using rve::Verdict;

ReproduceStage stage(const std::string &name, json summary)
{
  ReproduceStage s;
  s.name      = name;
  s.command   = name;
  s.exit_code = 0;
  s.cpu_s     = 1;
  s.summary   = std::move(summary);
  return s;
}

const ReproduceRow &row(const std::vector<ReproduceRow> &rows, const std::string &id)
{
  for (const ReproduceRow &r : rows)
    if (r.id == id)
      return r;
  throw std::runtime_error("no row " + id);
}

json envelope_summary(const std::vector<double> &phi, const std::vector<double> &psi)
{
  json s = {{"per_sample", json::array()}};
  for (std::size_t i = 0; i < phi.size(); ++i)
    s["per_sample"].push_back({{"status", "ok"},
                               {"yield_direction_deg", phi[i]},
                               {"flow_direction_deg", psi[i]},
                               {"quasi_static_change", 0.001}});
  return s;
}

TEST(Reproduce, E1PassRuleOverSeeds)
{
  // φ in band, ψ in band, φ − ψ = 15°: PASS with 5 seeds.
  std::map<std::string, ReproduceStage> st;
  st["envelope"] =
      stage("envelope", envelope_summary({90, 91, 89, 90.5, 89.5}, {75, 76, 74, 75.5, 74.5}));
  auto rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E1").verdict, Verdict::pass);
  EXPECT_EQ(row(rows, "E1").seeds, 5u);
  EXPECT_NEAR(row(rows, "E1").items[0].value.mean, 90.0, 1e-12);
  // Four seeds only: INCONCLUSIVE, with the reason.
  st["envelope"] = stage("envelope", envelope_summary({90, 91, 89, 90.5}, {75, 76, 74, 75.5}));
  rows           = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E1").verdict, Verdict::inconclusive);
  EXPECT_EQ(row(rows, "E1").items[0].note, "fewer than 5 seeds");
  // ψ = 86° as measured on the periodic perfect packing: MISS.
  st["envelope"] =
      stage("envelope", envelope_summary({94, 95, 94.5, 95, 94}, {85, 86, 85.5, 86, 85}));
  rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E1").verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "E1").items[0].verdict, Verdict::pass);
  EXPECT_EQ(row(rows, "E1").items[1].verdict, Verdict::miss);
  // A spread larger than the band: standard error above half the width → INCONCLUSIVE.
  st["envelope"] =
      stage("envelope", envelope_summary({60, 120, 70, 110, 90}, {75, 76, 74, 75.5, 74.5}));
  rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E1").items[0].verdict, Verdict::inconclusive);
}

TEST(Reproduce, PeriodicCellIsAVariantBesideTheThesisRows)
{
  // The periodic stage judges only its own variant row; the thesis's E1 stays unjudged
  // without its (membrane) stage, and the variant never takes the thesis row's id.
  std::map<std::string, ReproduceStage> st;
  st["envelope_periodic"] =
      stage("envelope_periodic", envelope_summary({94, 95, 94.5, 95, 94}, {85, 86, 85.5, 86, 85}));
  st["envelope_periodic"].args = {"--boundary", "periodic"};
  const auto rows              = rve::evaluate_rows(st);
  EXPECT_TRUE(row(rows, "E1").items.empty());
  EXPECT_FALSE(row(rows, "E1").variant);
  const ReproduceRow &v = row(rows, "E1-periodic");
  EXPECT_TRUE(v.variant);
  EXPECT_EQ(v.stage, "envelope_periodic");
  EXPECT_EQ(v.verdict, Verdict::miss);
  ASSERT_FALSE(v.notes.empty());
  EXPECT_NE(v.notes[0].find("periodic cell"), std::string::npos) << v.notes[0];
  int variants = 0;
  for (const ReproduceRow &r : rows)
    variants += r.variant;
  EXPECT_EQ(variants, 5); // E1–E5
}

TEST(Reproduce, MissingStagesAreInconclusiveWithANote)
{
  const auto rows = rve::evaluate_rows({});
  ASSERT_EQ(rows.size(), 17u); // 12 TARGETS.md rows and the 5 periodic variants
  for (const ReproduceRow &r : rows)
    {
      EXPECT_EQ(r.verdict, Verdict::inconclusive) << r.id;
      EXPECT_TRUE(r.items.empty()) << r.id;
      ASSERT_FALSE(r.notes.empty()) << r.id;
      EXPECT_NE(r.notes[0].find("was not run"), std::string::npos) << r.id;
    }
}

TEST(Reproduce, V1FrequenciesAndIdentities)
{
  const std::map<int, double> thesis = {
      {3, 0.19}, {4, 5.44}, {5, 26.9}, {6, 37.9}, {7, 22.0}, {8, 6.52}, {9, 0.97}, {10, 0.09}};
  json freq = json::object();
  for (const auto &[k, t] : thesis)
    freq[std::to_string(k)] = {{"mean", t / 100 + (k == 5 ? 0.009 : 0.0)},
                               {"standard_error", 0.001}};
  json                                  s = {{"n_tessellations", 5},
                                             {"sum_edges", 108000},
                                             {"six_n_polygons", 108000},
                                             {"sum_areas_relative_error", -6e-16},
                                             {"per_sample", {{"edge_frequency", freq}}}};
  std::map<std::string, ReproduceStage> st;
  st["voronoi"] = stage("voronoi", s);
  auto rows     = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "V1").verdict, Verdict::pass);  // class 5 off by 0.9 points < 1.0
  freq["9"]["mean"]                 = 0.0097 + 0.004; // class 9 off by 0.4 points > 0.3
  s["per_sample"]["edge_frequency"] = freq;
  st["voronoi"]                     = stage("voronoi", s);
  rows                              = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "V1").verdict, Verdict::miss);
  freq["9"]["mean"]                 = 0.0097;
  s["per_sample"]["edge_frequency"] = freq;
  s["sum_edges"]                    = 108002; // Σ edges ≠ 6N
  st["voronoi"]                     = stage("voronoi", s);
  rows                              = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "V1").verdict, Verdict::miss);
}

TEST(Reproduce, E4FitsPerSampleOverResolvedStates)
{
  // Five samples of an exact flow rule φ = 80 + 60 q/p, ψ = 50 + 90 q/p (crossing 90° at
  // q/p = 0.444…) plus a per-sample offset; the unresolved state q/p = 0 carries nonsense
  // directions that must be ignored.
  json states = json::array();
  for (const double p : {160e3, 1280e3})
    for (const double q : {0.0, 0.2, 0.4, 0.6})
      {
        json per = json::array();
        for (int i = 0; i < 5; ++i)
          {
            const double off = 0.5 * (i - 2);
            const bool   res = q > 0;
            per.push_back({{"plastic_envelope_resolved", res},
                           {"yield_direction_deg", res ? 80 + 60 * q + off : 170.0},
                           {"flow_direction_deg", res ? 50 + 90 * q + off : -20.0},
                           {"E_Pa", 2e8},
                           {"nu", 0.1},
                           {"alpha", 0.0},
                           {"fit_residual_elastoplastic", 1.0},
                           {"fit_residual_hypoplastic", 2.0},
                           {"quasi_static_change", 0.002}});
          }
        states.push_back({{"p_Pa", p}, {"q_over_p", q}, {"per_sample", per}});
      }
  std::map<std::string, ReproduceStage> st;
  st["response"]   = stage("response", {{"states", states}});
  const auto  rows = rve::evaluate_rows(st);
  const auto &e4   = row(rows, "E4");
  ASSERT_GE(e4.items.size(), 5u);
  EXPECT_NEAR(e4.items[0].value.mean, 80, 1e-9); // φ0
  EXPECT_NEAR(e4.items[1].value.mean, 60, 1e-9); // φ0′
  EXPECT_NEAR(e4.items[2].value.mean, 50, 1e-9); // ψ0
  EXPECT_NEAR(e4.items[3].value.mean, 90, 1e-9); // ψ0′
  EXPECT_EQ(e4.items[3].verdict, Verdict::pass);
  EXPECT_NEAR(e4.items[0].value.se, std::sqrt(0.625 / 5), 1e-9); // offsets −1 … 1 in steps of 0.5
  EXPECT_EQ(e4.items[4].verdict, Verdict::pass);                 // crossing ≈ 0.44
  EXPECT_EQ(e4.verdict, Verdict::pass);
  // E5: ratio 0.5 everywhere → PASS.
  EXPECT_EQ(row(rows, "E5").verdict, Verdict::pass);
}

/// A response grid at 160 and 1280 kPa, q/p = 0, 0.4, 0.7, five samples; `nu(q/p)` and
/// `e(q/p)` [Pa] give the elastic constants, the direct check agrees within 1 %.
json response_grid(const std::function<double(double)> &nu, const std::function<double(double)> &e)
{
  json states = json::array();
  for (const double p : {160e3, 1280e3})
    for (const double q : {0.0, 0.4, 0.7})
      {
        json per = json::array();
        for (int i = 0; i < 5; ++i)
          per.push_back({{"plastic_envelope_resolved", false},
                         {"E_Pa", e(q) * (1 + 0.001 * i)},
                         {"nu", nu(q)},
                         {"alpha", q > 0.5 ? 0.2 : 0.0},
                         {"direct_check",
                          {{"E_relative_difference", 0.01}, {"nu_relative_difference", 0.01}}},
                         {"fit_residual_elastoplastic", 1.0},
                         {"fit_residual_hypoplastic", 2.0},
                         {"quasi_static_change", 0.002}});
        states.push_back({{"p_Pa", p}, {"q_over_p", q}, {"per_sample", per}});
      }
  return {{"states", states}};
}

TEST(Reproduce, E3ModulusFallsAndPoissonRatioRises)
{
  std::map<std::string, ReproduceStage> st;
  // E = 200 MPa at every pressure (no rise with p: not judged), falling to 0.8 E(0.4) at
  // q/p = 0.7; ν from 0.08 to 0.12: PASS.
  auto e = [](double q) { return q > 0.5 ? 1.6e8 : 2e8; };
  st["response"] =
      stage("response", response_grid([](double q) { return 0.08 + 0.04 * q / 0.7; }, e));
  auto                rows = rve::evaluate_rows(st);
  const ReproduceRow *e3   = &row(rows, "E3");
  EXPECT_EQ(e3->verdict, Verdict::pass);
  bool ratio_noted = false;
  for (const std::string &n : e3->notes)
    ratio_noted = ratio_noted || n.find("no band") != std::string::npos;
  EXPECT_TRUE(ratio_noted);
  // ν falling with q/p: the rise items miss.
  st["response"] =
      stage("response", response_grid([](double q) { return 0.12 - 0.04 * q / 0.7; }, e));
  rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E3").verdict, Verdict::miss);
  int rise_missed = 0;
  for (const rve::ReproduceItem &it : row(rows, "E3").items)
    rise_missed +=
        it.name.find("ν(q/p = 0.7) − ν(q = 0)") != std::string::npos && it.verdict == Verdict::miss;
  EXPECT_EQ(rise_missed, 2);
  // E not falling above q/p = 0.4: MISS.
  st["response"] =
      stage("response", response_grid([](double) { return 0.1; }, [](double) { return 2e8; }));
  rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E3").verdict, Verdict::miss);
}

/// A cyclic summary: per sample the longest regime (0: none), the rise of Φ and the μ = ∞
/// control's accumulation; `cycles` per sample at t0.
json cyclic_summary(const std::vector<double> &regime_cycles,
                    const std::vector<double> &phi_rise,
                    double                     control,
                    int                        cycles = 600,
                    double                     t0     = 0.25)
{
  json s = {{"per_sample", json::array()},
            {"quasi_static_change", 0.003},
            {"t0_s", t0},
            {"integrator", "verlet"},
            {"time_step_s", 5e-6},
            {"clip", "walk"},
            {"preparation_cycles", 600},
            {"initial_volume_fraction", 0.84},
            {"mu_infinite_control", {{"cycles", 20}}}};
  for (std::size_t i = 0; i < regime_cycles.size(); ++i)
    {
      json p              = {{"seed", i + 1},
                             {"ok", true},
                             {"cycles_run", cycles},
                             {"volume_fraction_first", 0.84},
                             {"volume_fraction_last", 0.84 + phi_rise[i]},
                             {"bursts", json::array({json::object(), json::object()})},
                             {"mu_infinite_control", {{"mean_abs_accumulation_second_half", control}}}};
      p["longest_regime"] = regime_cycles[i] > 0 ? json{{"first", 50},
                                                        {"last", 49 + regime_cycles[i]},
                                                        {"cycles", regime_cycles[i]},
                                                        {"r2", 0.99}}
                                                 : json();
      s["per_sample"].push_back(p);
    }
  return s;
}

TEST(Reproduce, C1JudgedPerSample)
{
  std::map<std::string, ReproduceStage> st;
  // Three samples suffice for C1 (TARGETS.md).
  st["cyclic"] = stage("cyclic", cyclic_summary({250, 240, 230}, {1e-3, 2e-3, 3e-3}, 1e-14));
  auto                rows = rve::evaluate_rows(st);
  const ReproduceRow &c1   = row(rows, "C1");
  EXPECT_EQ(c1.verdict, Verdict::pass);
  EXPECT_EQ(c1.seeds, 3u);
  ASSERT_EQ(c1.items.size(), 5u);
  EXPECT_NEAR(c1.items[0].value.mean, 240.0, 1e-12);
  EXPECT_NEAR(c1.items[1].value.mean, 0.842, 1e-12);
  EXPECT_EQ(c1.items[3].value.mean, 600);
  EXPECT_NEAR(c1.items[4].value.mean, 1e4, 1e-8);
  // Two samples are not enough.
  st["cyclic"] = stage("cyclic", cyclic_summary({250, 240}, {1e-3, 2e-3}, 0));
  EXPECT_EQ(row(rve::evaluate_rows(st), "C1").verdict, Verdict::inconclusive);
  // A sample without a regime counts as 0 cycles. The μ = ∞ control is a diagnostic: a
  // drifting one is reported, not judged.
  st["cyclic"] = stage("cyclic", cyclic_summary({250, 0, 220}, {1e-3, 2e-3, 1e-3}, 2e-6));
  rows         = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "C1").verdict, Verdict::miss);
  EXPECT_NEAR(row(rows, "C1").items[0].value.mean, 470.0 / 3, 1e-12);
  EXPECT_EQ(row(rows, "C1").items[0].verdict, Verdict::miss);
  bool control_noted = false;
  for (const std::string &n : row(rows, "C1").notes)
    control_noted |= n.find("μ = ∞ control (diagnostic, not judged)") != std::string::npos &&
                     n.find("2e-06") != std::string::npos;
  EXPECT_TRUE(control_noted);
  // Compaction that reverses: Φ not rising.
  st["cyclic"] = stage("cyclic", cyclic_summary({250, 240, 220}, {-1e-3, -2e-3, -1e-3}, 0));
  rows         = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "C1").items[2].verdict, Verdict::miss);
  // Too few cycles, or faster than the thesis's rate: MISS.
  st["cyclic"] = stage("cyclic", cyclic_summary({250, 240, 230}, {1e-3, 2e-3, 3e-3}, 0, 300));
  rows         = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "C1").items[3].verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "C1").verdict, Verdict::miss);
  st["cyclic"] =
      stage("cyclic", cyclic_summary({250, 240, 230}, {1e-3, 2e-3, 3e-3}, 0, 600, 0.025));
  rows = rve::evaluate_rows(st);
  EXPECT_NEAR(row(rows, "C1").items[4].value.mean, 1e3, 1e-9);
  EXPECT_EQ(row(rows, "C1").items[4].verdict, Verdict::miss);
}

TEST(Reproduce, ReportEscapesBarsInTableCells)
{
  // E2's band "|α| < 0.03" must not end its Markdown cell.
  std::map<std::string, ReproduceStage> st;
  ReproduceRow                          r;
  r.id         = "E2";
  r.experiment = "test";
  r.thesis     = "test";
  r.stage      = "response";
  rve::ReproduceItem i;
  i.name      = "|x| of something";
  i.band_text = "|α| < 0.03";
  r.items.push_back(i);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "reproduce_report_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  rve::write_reproduce_report(dir, st, {r}, "note");
  std::ifstream     in(dir / "report.md");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| \\|x\\| of something | "), std::string::npos) << text;
  EXPECT_NE(text.find(" | \\|α\\| < 0.03 | "), std::string::npos) << text;
  std::filesystem::remove_all(dir);
}

TEST(Reproduce, CombineVerdicts)
{
  rve::ReproduceItem pass, miss, inc;
  pass.verdict = Verdict::pass;
  miss.verdict = Verdict::miss;
  inc.verdict  = Verdict::inconclusive;
  EXPECT_EQ(rve::combine_verdicts({pass, pass}), Verdict::pass);
  EXPECT_EQ(rve::combine_verdicts({pass, inc}), Verdict::inconclusive);
  EXPECT_EQ(rve::combine_verdicts({inc, miss, pass}), Verdict::miss);
  EXPECT_EQ(rve::combine_verdicts({}), Verdict::inconclusive);
}

// ---------------------------------------------------------------------------------------
// B1–B4 and E2 on synthetic summaries: a pass, a miss and each band's edge (a mean just
// inside and just outside it; `eps` is far above the rounding of a five-value mean).
constexpr double eps = 1e-6;

/// One run of the biaxial summary (lab/biaxial_test.h keys read by rows B1–B3).
json biaxial_run(std::uint64_t seed, double p0, const json &values)
{
  json r = {{"seed", seed},
            {"p0_Pa", p0},
            {"status", "ok"},
            {"eps1_peak", 0.027},
            {"dilatancy_onset", 0.01},
            {"post_peak_drop", 0.2},
            {"friction_angle_deg", 32.0},
            {"dilatancy_angle_deg", 12.0},
            {"sigma1_peak_Pa", 3.0 * p0},
            {"sigma2_peak_Pa", p0},
            {"band_found", true},
            {"shear_band_deg", 58.0},
            {"shear_band_error_deg", 2.0}};
  r.update(values);
  return r;
}

/// A biaxial summary of five seeds at `pressures`; `values(seed, p0)` overrides keys of a run.
json biaxial_summary(const std::vector<double>                        &pressures,
                     const std::function<json(std::uint64_t, double)> &values)
{
  json s = {{"runs", json::array()}, {"quasi_static_change", 0.01}};
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    for (const double p0 : pressures)
      s["runs"].push_back(biaxial_run(seed, p0, values(seed, p0)));
  return s;
}

std::vector<ReproduceRow> biaxial_rows(const json &summary)
{
  std::map<std::string, ReproduceStage> st;
  st["biaxial"] = stage("biaxial", summary);
  return rve::evaluate_rows(st);
}

TEST(Reproduce, B1PeakStrainOnsetAndDrop)
{
  const std::vector<double> ps = {160e3, 640e3};
  // ε1 peak at 160 kPa 0.025–0.029 over the seeds, onset before the peak, drop 0.2: PASS.
  auto                rows = biaxial_rows(biaxial_summary(ps, [](std::uint64_t seed, double) {
    return json{{"eps1_peak", 0.024 + 0.001 * seed}};
  }));
  const ReproduceRow *b1   = &row(rows, "B1");
  ASSERT_EQ(b1->items.size(), 3u);
  EXPECT_EQ(b1->verdict, Verdict::pass);
  EXPECT_EQ(b1->seeds, 5u);
  EXPECT_NEAR(b1->items[0].value.mean, 0.027, 1e-12);
  EXPECT_NEAR(b1->items[1].value.mean, 1.0, 1e-12);
  EXPECT_NEAR(b1->items[2].value.mean, 0.2, 1e-12);
  // Only the 160 kPa runs give the peak strain: a 640 kPa peak of 0.2 does not count.
  rows = biaxial_rows(biaxial_summary(ps, [](std::uint64_t, double p0) {
    return p0 > 200e3 ? json{{"eps1_peak", 0.2}} : json::object();
  }));
  EXPECT_NEAR(row(rows, "B1").items[0].value.mean, 0.027, 1e-12);
  EXPECT_EQ(row(rows, "B1").items[0].value.n, 5u);
  // Peak strain 0.06 > 0.05: MISS of that item and of the row.
  rows = biaxial_rows(biaxial_summary(ps, [](std::uint64_t, double) {
    return json{{"eps1_peak", 0.06}, {"dilatancy_onset", 0.001}};
  }));
  b1   = &row(rows, "B1");
  EXPECT_EQ(b1->items[0].verdict, Verdict::miss);
  EXPECT_EQ(b1->verdict, Verdict::miss);
  // Dilatancy onset after the peak at one of the two pressures in every seed: 0.5 < 0.9.
  rows = biaxial_rows(biaxial_summary(ps, [](std::uint64_t, double p0) {
    return json{{"dilatancy_onset", p0 > 200e3 ? 0.03 : 0.01}};
  }));
  EXPECT_NEAR(row(rows, "B1").items[1].value.mean, 0.5, 1e-12);
  EXPECT_EQ(row(rows, "B1").items[1].verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "B1").verdict, Verdict::miss);
  // Edges: the peak strain at 0.05 ∓ eps, the drop at 0.05 ± eps.
  for (const double d : {-eps, eps})
    {
      rows = biaxial_rows(biaxial_summary(ps, [d](std::uint64_t, double) {
        return json{{"eps1_peak", 0.05 + d}};
      }));
      EXPECT_EQ(row(rows, "B1").items[0].verdict, d < 0 ? Verdict::pass : Verdict::miss) << d;
      rows = biaxial_rows(biaxial_summary(ps, [d](std::uint64_t, double) {
        return json{{"post_peak_drop", 0.05 + d}};
      }));
      EXPECT_EQ(row(rows, "B1").items[2].verdict, d > 0 ? Verdict::pass : Verdict::miss) << d;
    }
  // A failed run is left out and named in a note; its seed keeps the other pressure.
  rows = biaxial_rows(biaxial_summary(ps, [](std::uint64_t seed, double p0) {
    return seed == 3 && p0 < 200e3 ? json{{"status", "failed"}} : json::object();
  }));
  EXPECT_EQ(row(rows, "B1").items[0].value.n, 4u);
  EXPECT_EQ(row(rows, "B1").items[0].verdict, Verdict::inconclusive);
  EXPECT_EQ(row(rows, "B1").items[2].value.n, 5u);
  bool named = false;
  for (const std::string &n : row(rows, "B1").notes)
    named = named || n.find("1 runs failed") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Reproduce, B2FailureLineInPAndQ)
{
  const std::vector<double> ps = {160e3, 320e3, 640e3, 1280e3};
  // The failure state of each run lies on q = c p^β (MPa) with p ≠ p0 (the failure state's
  // p, not the confining pressure): the fit must recover c and β from σ1, σ2 at the peak.
  auto peak = [](double c, double beta) {
    return [c, beta](std::uint64_t seed, double p0) {
      const double p = 1.7 * p0 * (1 + 0.01 * static_cast<double>(seed)) / 1e6; // [MPa]
      const double q = c * std::pow(p, beta);
      return json{{"sigma1_peak_Pa", (p + q) * 1e6},
                  {"sigma2_peak_Pa", (p - q) * 1e6},
                  {"friction_angle_deg", 33.0}};
    };
  };
  auto                rows = biaxial_rows(biaxial_summary(ps, peak(0.625, 0.93)));
  const ReproduceRow *b2   = &row(rows, "B2");
  ASSERT_EQ(b2->items.size(), 4u);
  EXPECT_NEAR(b2->items[0].value.mean, 0.93, 1e-9);
  EXPECT_NEAR(b2->items[1].value.mean, 0.625, 1e-9);
  // sin φ_t = c β p^(β−1): 41.6° at 160 kPa, 35.4° at 1280 kPa for the thesis's line.
  const double deg = 180 / M_PI;
  EXPECT_NEAR(
      b2->items[2].value.mean, std::asin(0.625 * 0.93 * std::pow(0.16, 0.93 - 1)) * deg, 1e-9);
  EXPECT_NEAR(
      b2->items[3].value.mean, std::asin(0.625 * 0.93 * std::pow(1.28, 0.93 - 1)) * deg, 1e-9);
  EXPECT_EQ(b2->verdict, Verdict::pass);
  ASSERT_EQ(b2->notes.size(), 3u);
  EXPECT_NE(b2->notes[1].find("33 ± 0"), std::string::npos) << b2->notes[1]; // secant φ
  EXPECT_NE(b2->notes[2].find("12 ± 0"), std::string::npos) << b2->notes[2]; // ψ, not judged
  // Super-linear (β = 1.1): the exponent misses, and so does the row.
  rows = biaxial_rows(biaxial_summary(ps, peak(0.6, 1.1)));
  EXPECT_EQ(row(rows, "B2").items[0].verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "B2").verdict, Verdict::miss);
  // Edges: β at 0.85 and 1.0, c at 0.50 and 0.75, the tangent angle at 160 kPa at 43°.
  for (const double d : {-eps, eps})
    {
      rows = biaxial_rows(biaxial_summary(ps, peak(0.6, 1.0 + d)));
      EXPECT_EQ(row(rows, "B2").items[0].verdict, d < 0 ? Verdict::pass : Verdict::miss) << d;
      rows = biaxial_rows(biaxial_summary(ps, peak(0.6, 0.85 + d)));
      EXPECT_EQ(row(rows, "B2").items[0].verdict, d > 0 ? Verdict::pass : Verdict::miss) << d;
      rows = biaxial_rows(biaxial_summary(ps, peak(0.75 + d, 0.95)));
      EXPECT_EQ(row(rows, "B2").items[1].verdict, d < 0 ? Verdict::pass : Verdict::miss) << d;
      rows = biaxial_rows(biaxial_summary(ps, peak(0.50 + d, 0.95)));
      EXPECT_EQ(row(rows, "B2").items[1].verdict, d > 0 ? Verdict::pass : Verdict::miss) << d;
      const double c43 = std::sin((43 + d) / deg) / (0.95 * std::pow(0.16, 0.95 - 1));
      rows             = biaxial_rows(biaxial_summary(ps, peak(c43, 0.95)));
      EXPECT_EQ(row(rows, "B2").items[2].verdict, d < 0 ? Verdict::pass : Verdict::miss) << d;
      EXPECT_EQ(row(rows, "B2").items[3].verdict, Verdict::pass) << d;
    }
}

TEST(Reproduce, B5InitialPoissonRatioAt160kPa)
{
  const std::vector<double> ps = {160e3, 640e3};
  // ν0 = 0.06 + 0.01 seed at 160 kPa (mean 0.09), 0.5 at 640 kPa (not read): PASS.
  auto                rows = biaxial_rows(biaxial_summary(ps, [](std::uint64_t seed, double p0) {
    return json{{"initial_poisson_ratio", p0 < 200e3 ? 0.06 + 0.01 * seed : 0.5},
                {"initial_poisson_ratio_plane_strain", 0.08}};
  }));
  const ReproduceRow *b5   = &row(rows, "B5");
  ASSERT_EQ(b5->items.size(), 1u);
  EXPECT_NEAR(b5->items[0].value.mean, 0.09, 1e-12);
  EXPECT_EQ(b5->verdict, Verdict::pass);
  ASSERT_FALSE(b5->notes.empty());
  EXPECT_NE(b5->notes[0].find("0.08"), std::string::npos) << b5->notes[0];
  for (const double d : {-eps, eps})
    {
      rows = biaxial_rows(biaxial_summary(ps, [d](std::uint64_t, double) {
        return json{{"initial_poisson_ratio", 0.15 + d}};
      }));
      EXPECT_EQ(row(rows, "B5").verdict, d < 0 ? Verdict::pass : Verdict::miss) << d;
      rows = biaxial_rows(biaxial_summary(ps, [d](std::uint64_t, double) {
        return json{{"initial_poisson_ratio", 0.03 + d}};
      }));
      EXPECT_EQ(row(rows, "B5").verdict, d > 0 ? Verdict::pass : Verdict::miss) << d;
    }
}

TEST(Reproduce, B3BandBetweenRoscoeAndCoulombWidenedByItsError)
{
  const std::vector<double> ps = {160e3, 320e3, 640e3};
  // φ = 30° → Coulomb 60°, ψ = 10° → Roscoe 50°; the band is [50 − e, 60 + e] with e the
  // mean error of the estimator. The 160 kPa runs and runs without a band are left out.
  auto runs = [](double angle, double error) {
    return [angle, error](std::uint64_t, double p0) {
      if (p0 < 200e3)
        return json{{"shear_band_deg", 90.0}, {"shear_band_error_deg", 50.0}};
      if (p0 > 500e3)
        return json{{"band_found", false}, {"shear_band_deg", 10.0}};
      return json{{"friction_angle_deg", 30.0},
                  {"dilatancy_angle_deg", 10.0},
                  {"shear_band_deg", angle},
                  {"shear_band_error_deg", error}};
    };
  };
  auto                rows = biaxial_rows(biaxial_summary(ps, runs(57, 2)));
  const ReproduceRow *b3   = &row(rows, "B3");
  ASSERT_EQ(b3->items.size(), 1u);
  EXPECT_NEAR(b3->items[0].band.lo, 48, 1e-12);
  EXPECT_NEAR(b3->items[0].band.hi, 62, 1e-12);
  EXPECT_NEAR(b3->items[0].value.mean, 57, 1e-12);
  EXPECT_EQ(b3->verdict, Verdict::pass);
  // Outside Coulomb by more than the error: MISS.
  rows = biaxial_rows(biaxial_summary(ps, runs(66, 2)));
  EXPECT_EQ(row(rows, "B3").verdict, Verdict::miss);
  // The widening: 61° lies beyond Coulomb's 60°; it passes with an error of 2° and misses
  // with an error of 0, and 63° misses even with the error of 2°.
  rows = biaxial_rows(biaxial_summary(ps, runs(61, 0)));
  EXPECT_NEAR(row(rows, "B3").items[0].band.hi, 60, 1e-12);
  EXPECT_EQ(row(rows, "B3").verdict, Verdict::miss);
  rows = biaxial_rows(biaxial_summary(ps, runs(61, 2)));
  EXPECT_EQ(row(rows, "B3").verdict, Verdict::pass);
  rows = biaxial_rows(biaxial_summary(ps, runs(49, 2))); // below Roscoe, within its error
  EXPECT_EQ(row(rows, "B3").verdict, Verdict::pass);
  rows = biaxial_rows(biaxial_summary(ps, runs(63, 2)));
  EXPECT_EQ(row(rows, "B3").verdict, Verdict::miss);
  // The band is closed: 62 and 48 (exact in binary, as are the band's ends) pass.
  rows = biaxial_rows(biaxial_summary(ps, runs(62, 2)));
  EXPECT_EQ(row(rows, "B3").verdict, Verdict::pass);
  rows = biaxial_rows(biaxial_summary(ps, runs(48, 2)));
  EXPECT_EQ(row(rows, "B3").verdict, Verdict::pass);
  // Edges of the widened band: 62 ∓ eps and 48 ± eps.
  for (const double d : {-eps, eps})
    {
      rows = biaxial_rows(biaxial_summary(ps, runs(62 + d, 2)));
      EXPECT_EQ(row(rows, "B3").verdict, d < 0 ? Verdict::pass : Verdict::miss) << d;
      rows = biaxial_rows(biaxial_summary(ps, runs(48 + d, 2)));
      EXPECT_EQ(row(rows, "B3").verdict, d > 0 ? Verdict::pass : Verdict::miss) << d;
    }
}

/// A critical-state summary: per seed the dense–loose differences de, dq, the initial void
/// ratios e0_dense and e0_loose, on a cells × cells tessellation.
json critical_summary(const std::vector<double> &de,
                      const std::vector<double> &dq,
                      double                     e0_loose = 0.25,
                      int                        cells    = 20,
                      double                     e0_dense = 1e-6)
{
  json s = {{"samples", json::array()},
            {"cells", cells},
            {"quasi_static_change", 0.02},
            {"quasi_static_noise", 0.01},
            {"quasi_static_quantity", "q"}};
  for (std::size_t i = 0; i < de.size(); ++i)
    s["samples"].push_back({{"void_ratio_difference", de[i]},
                            {"q_difference", dq[i]},
                            {"dense",
                             {{"initial_void_ratio", e0_dense},
                              {"residual_void_ratio", 0.2 + de[i] / 2},
                              {"residual_q_Pa", 1e5}}},
                            {"loose",
                             {{"initial_void_ratio", e0_loose},
                              {"residual_void_ratio", 0.2 - de[i] / 2},
                              {"residual_q_Pa", 1e5}}}});
  return s;
}

TEST(Reproduce, B4DenseAndLooseMeetAtLargeStrain)
{
  std::map<std::string, ReproduceStage> st;
  st["critical"] = stage(
      "critical", critical_summary({0.04, 0.05, 0.06, 0.05, 0.05}, {0.1, 0.12, 0.08, 0.1, 0.1}));
  auto                rows = rve::evaluate_rows(st);
  const ReproduceRow *b4   = &row(rows, "B4");
  ASSERT_EQ(b4->items.size(), 5u);
  EXPECT_NEAR(b4->items[0].value.mean, 0.05, 1e-12);
  EXPECT_NEAR(b4->items[1].value.mean, 0.10, 1e-12);
  EXPECT_NEAR(b4->items[2].value.mean, 1e-6, 1e-18);
  EXPECT_NEAR(b4->items[3].value.mean, 0.25, 1e-12);
  EXPECT_EQ(b4->items[4].value.mean, 400);
  EXPECT_EQ(b4->items[4].value.n, 5u);
  EXPECT_EQ(b4->verdict, Verdict::pass);
  EXPECT_NE(b4->quasi_static.find("1 %"), std::string::npos) << b4->quasi_static; // the noise
  // The void ratios 12 % apart: MISS.
  st["critical"] = stage(
      "critical", critical_summary(std::vector<double>(5, 0.12), std::vector<double>(5, 0.1)));
  rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "B4").items[0].verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "B4").verdict, Verdict::miss);
  // Edges: e at 0.10 ∓ eps, q at 0.15 ∓ eps.
  for (const double d : {-eps, eps})
    {
      st["critical"] = stage(
          "critical",
          critical_summary(std::vector<double>(5, 0.10 + d), std::vector<double>(5, 0.15 + d)));
      rows            = rve::evaluate_rows(st);
      const Verdict v = d < 0 ? Verdict::pass : Verdict::miss;
      EXPECT_EQ(row(rows, "B4").items[0].verdict, v) << d;
      EXPECT_EQ(row(rows, "B4").items[1].verdict, v) << d;
    }
  // The samples TARGETS.md asks for: a loose one below e0 = 0.24, a dense one above 0.16,
  // or fewer than 400 grains each miss the row even when the residual states meet.
  const std::vector<double> de(5, 0.05), dq(5, 0.1);
  for (const double d : {-eps, eps})
    {
      st["critical"] = stage("critical", critical_summary(de, dq, 0.24 + d));
      rows           = rve::evaluate_rows(st);
      EXPECT_EQ(row(rows, "B4").items[3].verdict, d > 0 ? Verdict::pass : Verdict::miss) << d;
      st["critical"] = stage("critical", critical_summary(de, dq, 0.25, 20, 0.16 + d));
      rows           = rve::evaluate_rows(st);
      EXPECT_EQ(row(rows, "B4").items[2].verdict, d < 0 ? Verdict::pass : Verdict::miss) << d;
    }
  st["critical"] = stage("critical", critical_summary(de, dq, 0.19));
  EXPECT_EQ(row(rve::evaluate_rows(st), "B4").verdict, Verdict::miss);
  st["critical"] = stage("critical", critical_summary(de, dq, 0.25, 19));
  rows           = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "B4").items[4].verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "B4").verdict, Verdict::miss);
}

/// A response summary at 160 and 1280 kPa, five samples per state, α from `alpha(p, q/p)`.
json response_summary(const std::vector<double>                   &ratios,
                      const std::function<double(double, double)> &alpha)
{
  json states = json::array();
  for (const double p : {160e3, 1280e3})
    for (const double q : ratios)
      {
        json per = json::array();
        for (int i = 0; i < 5; ++i)
          per.push_back({{"seed", i + 1},
                         {"E_Pa", 2e8},
                         {"nu", 0.1},
                         {"alpha", alpha(p, q) + 0.001 * (i - 2)},
                         {"quasi_static_change", 0.002}});
        states.push_back({{"p_Pa", p}, {"q_over_p", q}, {"per_sample", per}});
      }
  return {{"states", states}};
}

TEST(Reproduce, E2CentredBelowAndCoupledAbove)
{
  const std::vector<double>             ratios = {0.0, 0.2, 0.4, 0.5, 0.7};
  std::map<std::string, ReproduceStage> st;
  // α ≈ 0 up to q/p = 0.4 at 160 kPa, α = −0.2 at 0.7 (its magnitude is judged); the
  // 1280 kPa states and q/p = 0.5 are not judged.
  st["response"]           = stage("response", response_summary(ratios, [](double p, double q) {
                           return p > 200e3 ? 0.5 : q > 0.6 ? -0.2 : q > 0.45 ? 0.5 : 0.01;
                         }));
  auto                rows = rve::evaluate_rows(st);
  const ReproduceRow *e2   = &row(rows, "E2");
  ASSERT_EQ(e2->items.size(), 4u); // q/p = 0, 0.2, 0.4 and |α| at 0.7
  EXPECT_NEAR(e2->items[0].value.mean, 0.01, 1e-12);
  EXPECT_NEAR(e2->items[3].value.mean, 0.2, 1e-12);
  EXPECT_EQ(e2->verdict, Verdict::pass);
  // An inclined ellipse at q/p = 0.2: MISS.
  st["response"] = stage("response", response_summary(ratios, [](double, double q) {
                           return q > 0.6 ? 0.2 : std::abs(q - 0.2) < 1e-9 ? -0.05 : 0.0;
                         }));
  rows           = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E2").items[1].verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "E2").verdict, Verdict::miss);
  // No coupling at 0.7: MISS.
  st["response"] = stage("response", response_summary(ratios, [](double, double) { return 0.0; }));
  rows           = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E2").items[3].verdict, Verdict::miss);
  // Edges: |α| < 0.03 at ±(0.03 ∓ eps); |α| at 0.7 against 0.1 ± eps.
  for (const double d : {-eps, eps})
    {
      st["response"]        = stage("response", response_summary(ratios, [d](double, double q) {
                               return q > 0.6 ? -(0.1 + d) : q > 0.3 ? -(0.03 + d) : 0.03 + d;
                             }));
      rows                  = rve::evaluate_rows(st);
      const ReproduceRow &r = row(rows, "E2");
      const Verdict       inside = d < 0 ? Verdict::pass : Verdict::miss;
      EXPECT_EQ(r.items[0].verdict, inside) << d; // α = 0.03 + d (mean over the samples)
      EXPECT_EQ(r.items[2].verdict, inside) << d; // α = −(0.03 + d)
      EXPECT_EQ(r.items[3].verdict, d > 0 ? Verdict::pass : Verdict::miss) << d;
    }
  // Without q/p = 0.7 in the sweep: no coupling item, a note instead.
  st["response"] =
      stage("response", response_summary({0.0, 0.4}, [](double, double) { return 0.0; }));
  rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "E2").items.size(), 2u);
  EXPECT_EQ(row(rows, "E2").verdict, Verdict::pass);
  bool noted = false;
  for (const std::string &n : row(rows, "E2").notes)
    noted = noted || n == "q/p = 0.7 was not in the sweep";
  EXPECT_TRUE(noted);
}
} // namespace

TEST(Reproduce, AStageBeingRunIsNeverMarkedFinished)
{
  // A stage rerun (--force) in a directory holding the stage.json of an earlier finished run:
  // while it runs, no stage.json may be there, so that a run killed in the stage leaves it
  // unfinished (run again next time) instead of reused with half its outputs rewritten.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "reproduce_stage_marker_test";
  std::filesystem::remove_all(dir);
  ReproduceStage st;
  st.name     = "voronoi";
  st.command  = "voronoi";
  st.args     = {"--cells", "6"};
  auto finish = [](const ReproduceStage &, const std::vector<std::string> &) { return 0; };
  rve::run_reproduce_stage(dir, st, finish);
  ReproduceStage again = st;
  ASSERT_TRUE(rve::load_finished_stage(dir, again)) << "a finished stage is found again";

  bool marker_seen = true;
  auto killed      = [&](const ReproduceStage &, const std::vector<std::string> &) {
    marker_seen = std::filesystem::exists(dir / "stage.json");
    return 0;
  };
  rve::run_reproduce_stage(dir, st, killed);
  EXPECT_FALSE(marker_seen) << "stage.json of the earlier run is still there while it runs";
  EXPECT_TRUE(rve::load_finished_stage(dir, again)) << "the rerun stage is finished again";
  EXPECT_FALSE(std::filesystem::exists(dir / "stage.json.tmp")) << "no temporary file left";
  std::filesystem::remove_all(dir);
}

TEST(Reproduce, AStageInProgressSaysWhatItsCheckpointsHold)
{
  // A stage longer than a session (C1): killed, it has no stage.json but its checkpoints;
  // the report says how far it got instead of "not run".
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "reproduce_stage_progress_test";
  std::filesystem::remove_all(dir);
  ReproduceStage st;
  st.name    = "cyclic";
  st.command = "cyclic";
  st.args    = {"--cycles", "600"};
  EXPECT_FALSE(rve::load_finished_stage(dir, st));
  EXPECT_EQ(st.progress, "") << "no checkpoints: nothing in progress";
  std::filesystem::create_directories(dir / "checkpoints");
  std::ofstream(dir / "checkpoints" / "run_2.json") << "{}\n";
  std::ofstream(dir / "checkpoints" / "state_0.json") << R"({"run": {"cycles": [[1], [2], [3]]}})";
  std::ofstream(dir / "checkpoints" / "state_0.h5") << "not read here";
  std::ofstream(dir / "checkpoints" / "state_1.json") << R"({"run": {"cycles": [[1]]}})";
  EXPECT_FALSE(rve::load_finished_stage(dir, st));
  EXPECT_EQ(st.progress.rfind("1 of its runs finished, 2 running (cycles done: 3, 1)", 0), 0u)
      << st.progress;
  std::map<std::string, ReproduceStage> stages{{"cyclic", st}};
  const auto                            rows = rve::evaluate_rows(stages);
  const auto                           &c1   = row(rows, "C1");
  ASSERT_FALSE(c1.notes.empty());
  EXPECT_EQ(c1.notes[0].rfind("stage `cyclic` has not finished: 1 of its runs finished", 0), 0u)
      << c1.notes[0];
  std::filesystem::remove_all(dir);
}
