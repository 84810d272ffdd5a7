// Front selection of `rve update-pareto` (apps/rve/update_pareto.h) on synthetic data.
#include "lab/update_pareto.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace rve;

TEST(UpdatePareto, FrontOfSyntheticPoints)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  //                        0     1     2     3     4     5     6     7
  std::vector<double>            cost{400, 100, 200, 200, 800, 50, 300, 100};
  std::vector<double>            error{0.01, 0.05, 0.02, 0.03, 0.001, nan, 0.02, 0.05};
  const std::vector<std::size_t> front = pareto_front(cost, error);
  // By increasing cost: 1 (100, 5 %; 7 ties it and comes later), 2 (200, 2 %),
  // 0 (400, 1 %), 4 (800, 0.1 %); 3 and 6 are dominated by 2, 5 has no error.
  ASSERT_EQ(front, (std::vector<std::size_t>{1, 2, 0, 4}));
  EXPECT_EQ(cheapest_below(front, cost, error, 0.02), 2);
  EXPECT_EQ(cheapest_below(front, cost, error, 0.005), 4);
  EXPECT_EQ(cheapest_below(front, cost, error, 1e-4), -1);
  EXPECT_TRUE(pareto_front({}, {}).empty());
}

TEST(UpdatePareto, OptionsValidate)
{
  UpdateParetoOptions o;
  o.grains = {24};
  EXPECT_THROW(o.validate(), dem::ParameterError);
  o.grains = {25, 400};
  EXPECT_NO_THROW(o.validate());
}
