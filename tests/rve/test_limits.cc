// `rve limits` (lab/limits.h): each numerical limit driven through its edge ends with the
// expected status and a diagnosis, no signal and no NaN in any output.
#include "dem/relaxation.h"
#include "dem/time_step_limit.h"
#include "lab/limits.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

using namespace rve;

namespace
{
const double ts = 2.5e-5; // √(ρℓ²/kn), MODEL.md §4

const dem::Assembly &small_box()
{
  static const dem::Assembly a = dem::time_step_sample(4, dem::SimulationParameters(), 160e3);
  return a;
}

std::string read(const std::filesystem::path &p)
{
  std::ifstream      f(p);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// No NaN or infinity written as a word anywhere in an output (util::JsonWriter writes
/// them as null, the CSV writer as an empty cell).
void expect_no_nan_text(const std::string &text, const std::string &what)
{
  static const std::regex bad(R"((^|[^A-Za-z_])(nan|inf|infinity)([^A-Za-z_]|$))",
                              std::regex::icase);
  std::smatch             m;
  EXPECT_FALSE(std::regex_search(text, m, bad)) << what << " contains '" << m.str(0) << "'";
}

const LimitCase *find_case(const LimitsResult &r, const std::string &sweep, double value)
{
  for (const LimitCase &c : r.cases)
    if (c.sweep == sweep && std::abs(c.value - value) <= 1e-9 * std::abs(value))
      return &c;
  return nullptr;
}
} // namespace

// Far above the critical dt the run blows up: reported with its step, grain and cause, the
// state never NaN; well below it is bounded.
TEST(Limits, TimeStepBlowUpIsReported)
{
  dem::TimeStepRunSettings s;
  s.integrator                   = "gear";
  s.duration                     = 100 * ts;
  const dem::TimeStepRun bounded = dem::run_at_time_step(small_box(), s, 0.1 * ts);
  EXPECT_TRUE(bounded.bounded) << bounded.cause;
  EXPECT_EQ(bounded.step, -1);
  EXPECT_TRUE(std::isfinite(bounded.energy_ratio));
  const dem::TimeStepRun blown = dem::run_at_time_step(small_box(), s, 1.0 * ts);
  EXPECT_FALSE(blown.bounded) << "gear at dt = ts must blow up";
  EXPECT_GE(blown.step, 1);
  EXPECT_LT(blown.step, 100);
  EXPECT_GE(blown.grain, 0);
  EXPECT_LT(blown.grain, small_box().n_grains());
  EXPECT_FALSE(blown.cause.empty());
  EXPECT_TRUE(std::isfinite(blown.energy_ratio));
  std::cout << "blow-up: step " << blown.step << ", grain " << blown.grain << ", " << blown.cause
            << '\n';
}

// The bisection brackets the critical dt; Verlet's lies above Gear's, and the Gershgorin
// estimate (dem/relaxation.h) is below the measured Verlet limit (it is a bound).
TEST(Limits, CriticalTimeStepBracket)
{
  dem::TimeStepRunSettings s;
  s.duration   = 100 * ts;
  s.integrator = "gear";
  const dem::CriticalTimeStep gear =
      dem::bisect_critical_time_step(small_box(), s, 0.05 * ts, 2 * ts, 5);
  s.integrator = "verlet";
  const dem::CriticalTimeStep verlet =
      dem::bisect_critical_time_step(small_box(), s, 0.05 * ts, 2 * ts, 5);
  EXPECT_GT(gear.lower, 0.1 * ts);
  EXPECT_LT(gear.upper, 0.5 * ts);
  EXPECT_GT(verlet.lower, gear.upper) << "Verlet's limit lies above Gear's";
  EXPECT_FALSE(gear.first_unbounded.bounded);
  const double estimate = dem::critical_time_step(small_box(), "verlet");
  EXPECT_LT(estimate, verlet.upper) << "the Gershgorin estimate is a lower bound";
  std::cout << "gear [" << gear.lower / ts << ", " << gear.upper / ts << "] ts, verlet ["
            << verlet.lower / ts << ", " << verlet.upper / ts << "] ts, estimate " << estimate / ts
            << " ts\n";
}

TEST(Limits, SettingsNameTheBadEntry)
{
  LimitsSettings s = limits_settings(true);
  EXPECT_NO_THROW(s.validate());
  s.theta_threshold = {4.0};
  try
    {
      s.validate();
      ADD_FAILURE() << "theta_threshold = 4 accepted";
    }
  catch (const dem::ParameterError &e)
    {
      EXPECT_NE(std::string(e.what()).find("theta_threshold"), std::string::npos) << e.what();
    }
  EXPECT_TRUE(is_limit_status("membrane_flipping"));
  EXPECT_FALSE(is_limit_status("flipping"));
  EXPECT_TRUE(is_limit_parameter("relaxation_budget"));
}

// The quick run end to end: every sweep reaches its edge and each case ends with the status
// the issue names for it, a diagnosis, and nothing NaN in the outputs.
TEST(Limits, QuickRunEndsWithTheExpectedStatuses)
{
  const LimitsSettings s = limits_settings(true);
  const LimitsResult   r = run_limits(s);
  for (const LimitCase &c : r.cases)
    {
      EXPECT_TRUE(is_limit_status(c.status)) << c.status;
      EXPECT_TRUE(is_limit_parameter(c.parameter)) << c.parameter;
      EXPECT_GT(c.diagnosis.size(), 20u) << c.variant << ": " << c.diagnosis;
      EXPECT_TRUE(std::isfinite(c.value)) << c.variant;
      std::cout << c.parameter << " = " << c.value << ": " << c.status << " — "
                << c.diagnosis.substr(0, 160) << '\n';
    }
  // dt: Gear bounded at 0.1 ts and blown up at 0.6 ts (step, grain, cause), Verlet bounded
  // at 0.4 ts.
  auto dt_case = [&](const std::string &variant, double value) -> const LimitCase & {
    for (const LimitCase &c : r.cases)
      if (c.variant == variant && c.parameter == "dt_over_ts" && std::abs(c.value - value) < 1e-12)
        return c;
    throw std::runtime_error("no case " + variant);
  };
  EXPECT_EQ(dt_case("gear (c0 = 3/16) damped", 0.1).status, "ok");
  const LimitCase &blown = dt_case("gear (c0 = 3/16) damped", 0.6);
  EXPECT_EQ(blown.status, "blow_up");
  EXPECT_GE(blown.step, 1);
  EXPECT_GE(blown.grain, 0);
  EXPECT_FALSE(blown.cause.empty());
  EXPECT_EQ(dt_case("verlet undamped", 0.4).status, "ok");
  EXPECT_EQ(dt_case("verlet undamped", 0.6).status, "blow_up");
  ASSERT_EQ(r.critical.size(), 6u);
  for (const CriticalTimeStepRow &c : r.critical)
    {
      const bool verlet = c.integrator == "verlet";
      EXPECT_GT(c.measured_lower, verlet ? 0.4 : 0.15) << c.integrator;
      EXPECT_LT(c.measured_lower, verlet ? 0.8 : 0.3) << c.integrator;
      EXPECT_GT(c.measured_upper, c.measured_lower);
      EXPECT_LT(c.estimate, c.measured_lower) << "the linear estimate is conservative";
      EXPECT_FALSE(c.blow_up.empty());
    }
  // Loading rate: the fastest ramp is not quasi-static, the slowest is.
  const LimitCase *fastest = nullptr, *slowest = nullptr;
  for (const LimitCase &c : r.cases)
    if (c.parameter == "loading_rate")
      {
        if (!fastest)
          fastest = &c;
        slowest = &c;
      }
  ASSERT_NE(fastest, nullptr);
  EXPECT_EQ(fastest->status, "not_quasi_static") << fastest->diagnosis;
  EXPECT_EQ(slowest->status, "ok") << slowest->diagnosis;
  EXPECT_TRUE(std::isfinite(r.quasi_static_rate));
  EXPECT_TRUE(std::isfinite(r.first_not_quasi_static_rate));
  EXPECT_GT(r.first_not_quasi_static_rate, r.quasi_static_rate);
  // Membrane: detaching at a tiny θth, flipping near π, detaching at π, intact at π/4.
  auto membrane = [&](double theta) -> const LimitCase & {
    const LimitCase *c = find_case(r, "membrane", theta);
    if (!c)
      throw std::runtime_error("no membrane case");
    return *c;
  };
  EXPECT_EQ(membrane(0.01 * M_PI).status, "membrane_detached") << membrane(0.01 * M_PI).diagnosis;
  EXPECT_EQ(membrane(M_PI / 4).status, "ok") << membrane(M_PI / 4).diagnosis;
  EXPECT_EQ(membrane(0.9 * M_PI).status, "membrane_flipping") << membrane(0.9 * M_PI).diagnosis;
  EXPECT_EQ(membrane(M_PI).status, "membrane_detached") << membrane(M_PI).diagnosis;
  // Relaxation: a short budget is not enough, a long one is; Gear 3/16 at 0.15 ts chatters
  // (the grain named), Verlet at the same dt relaxes.
  std::vector<const LimitCase *> relax;
  for (const LimitCase &c : r.cases)
    if (c.parameter == "relaxation_budget")
      relax.push_back(&c);
  ASSERT_EQ(relax.size(), s.relaxation_budget.size() + s.chatter_dt_over_ts.size() + 1);
  EXPECT_EQ(relax.front()->status, "not_relaxed") << relax.front()->diagnosis;
  EXPECT_EQ(relax[s.relaxation_budget.size() - 1]->status, "ok");
  const LimitCase &chatter = *relax[relax.size() - 2];
  EXPECT_NE(chatter.variant.find("at 0.15 ts"), std::string::npos) << chatter.variant;
  EXPECT_EQ(chatter.status, "chatter") << chatter.diagnosis;
  EXPECT_GE(chatter.grain, 0);
  EXPECT_NE(chatter.diagnosis.find("period of two steps"), std::string::npos);
  EXPECT_EQ(relax.back()->status, "ok") << relax.back()->diagnosis;

  // Outputs: parseable, the issue's keys in every case, no NaN or infinity anywhere.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("test_limits_" + std::to_string(::getpid()));
  write_limits(dir, s, r);
  write_limits_report(dir, s, r);
  const std::string json = read(dir / "summary.json");
  expect_no_nan_text(json, "summary.json");
  expect_no_nan_text(read(dir / "limits.csv"), "limits.csv");
  expect_no_nan_text(read(dir / "critical_dt.csv"), "critical_dt.csv");
  const nlohmann::json j = nlohmann::json::parse(json);
  ASSERT_EQ(j["cases"].size(), r.cases.size());
  for (const auto &c : j["cases"])
    for (const char *key : {"parameter", "value", "status", "diagnosis"})
      EXPECT_TRUE(c.contains(key)) << key;
  EXPECT_NE(read(dir / "limits.md").find("Time step through its critical value"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}
