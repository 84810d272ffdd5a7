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
#include <sstream>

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

/// Every number of a JSON document is finite (NaN would have been written as null, so a
/// literal nan/inf means some writer bypassed util::JsonWriter).
void expect_no_nan_text(const std::string &text, const std::string &what)
{
  for (const char *bad : {"nan", "NaN", "inf", "Infinity"})
    EXPECT_EQ(text.find(bad), std::string::npos) << what << " contains '" << bad << "'";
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
