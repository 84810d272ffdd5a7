// The verdicts of `rve reproduce` (lab/reproduce.h) on synthetic stage summaries whose
// per-seed values are known: the pass rule over seeds, the row combination, the per-sample
// flow-rule fits of E4 and missing stages.
#include "lab/reproduce.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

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

TEST(Reproduce, MissingStagesAreInconclusiveWithANote)
{
  const auto rows = rve::evaluate_rows({});
  ASSERT_EQ(rows.size(), 11u);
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
  // E5: ratio 0.5 everywhere → PASS; E3: E(1.28)/E(0.16) = 1 → MISS.
  EXPECT_EQ(row(rows, "E5").verdict, Verdict::pass);
  EXPECT_EQ(row(rows, "E3").verdict, Verdict::miss);
}

json cyclic_summary(const std::vector<double> &regime_cycles,
                    const std::vector<double> &phi_rise,
                    double                     control)
{
  json s = {{"per_sample", json::array()},
            {"quasi_static_change", 0.003},
            {"mu_infinite_control", {{"cycles", 20}}}};
  for (std::size_t i = 0; i < regime_cycles.size(); ++i)
    {
      json p              = {{"seed", i + 1},
                             {"ok", true},
                             {"cycles_run", 300},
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
  st["cyclic"] = stage(
      "cyclic", cyclic_summary({250, 240, 220, 260, 230}, {1e-3, 2e-3, 1e-3, 1e-3, 2e-3}, 1e-14));
  auto                rows = rve::evaluate_rows(st);
  const ReproduceRow &c1   = row(rows, "C1");
  EXPECT_EQ(c1.verdict, Verdict::pass);
  EXPECT_EQ(c1.seeds, 5u);
  EXPECT_NEAR(c1.items[0].value.mean, 240.0, 1e-12);
  EXPECT_NEAR(c1.items[1].value.mean, 0.8414, 1e-12);
  // A sample without a regime counts as 0 cycles; a drifting control misses.
  st["cyclic"] = stage(
      "cyclic", cyclic_summary({250, 0, 220, 260, 230}, {1e-3, 2e-3, 1e-3, 1e-3, 2e-3}, 2e-6));
  rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "C1").verdict, Verdict::miss);
  EXPECT_NEAR(row(rows, "C1").items[0].value.mean, 192.0, 1e-12);
  EXPECT_EQ(row(rows, "C1").items[0].verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "C1").items[3].verdict, Verdict::miss);
  // Compaction that reverses: Φ not rising.
  st["cyclic"] = stage(
      "cyclic", cyclic_summary({250, 240, 220, 260, 230}, {-1e-3, -2e-3, -1e-3, -1e-3, -2e-3}, 0));
  rows = rve::evaluate_rows(st);
  EXPECT_EQ(row(rows, "C1").items[2].verdict, Verdict::miss);
  EXPECT_EQ(row(rows, "C1").items[3].verdict, Verdict::pass);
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
