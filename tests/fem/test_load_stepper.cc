// fem::LoadStepper: nominal steps, cuts, regrowth after two accepted steps, the minimum
// step, stages, and the position round trip of checkpoints (fem/README.md).

#include "fem/load_stepper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
using fem::LoadStepper;

TEST(LoadStepper, NominalStepsReachTheEndOfTheStage)
{
  LoadStepper s({4});
  EXPECT_FALSE(s.done());
  EXPECT_EQ(s.step_fraction(), 1.);
  for (int k = 1; k <= 4; ++k)
    {
      ASSERT_TRUE(s.in_stage());
      EXPECT_EQ(s.target(), 0.25 * k);
      EXPECT_EQ(s.accept(), 0u);
      EXPECT_EQ(s.lambda(), 0.25 * k);
    }
  EXPECT_FALSE(s.in_stage());
  EXPECT_TRUE(s.finished_programme());
  EXPECT_EQ(s.step(), 4u);
}

TEST(LoadStepper, CutsHalveAndTwoAcceptedStepsDoubleUpToTheNominalStep)
{
  LoadStepper s({2});
  EXPECT_TRUE(s.cut(0.1));
  EXPECT_EQ(s.step_fraction(), 0.5);
  EXPECT_TRUE(s.cut(0.1));
  EXPECT_EQ(s.step_fraction(), 0.25);
  EXPECT_EQ(s.target(), 0.125);
  EXPECT_EQ(s.accept(), 2u) << "the accepted step took two cuts";
  EXPECT_EQ(s.step_fraction(), 0.25) << "one accepted step does not grow the step";
  EXPECT_EQ(s.accept(), 0u);
  EXPECT_EQ(s.lambda(), 0.25);
  EXPECT_EQ(s.step_fraction(), 0.5) << "two accepted steps in a row double it";
  s.accept();
  EXPECT_EQ(s.step_fraction(), 1.);
  s.accept();
  EXPECT_EQ(s.lambda(), 1.);
  EXPECT_EQ(s.step_fraction(), 1.) << "never beyond the nominal step";
  EXPECT_EQ(s.step(), 4u);
}

TEST(LoadStepper, ACutResetsTheRunOfAcceptedSteps)
{
  LoadStepper s({1});
  s.cut(0.01);
  s.cut(0.01); // Δλ = 1/4
  s.accept();
  s.cut(0.01); // Δλ = 1/8, no growth pending
  s.accept();
  EXPECT_EQ(s.step_fraction(), 0.125) << "one accepted step after a cut";
  s.accept();
  EXPECT_EQ(s.step_fraction(), 0.25);
}

TEST(LoadStepper, CutBelowTheMinimumStepIsRefused)
{
  LoadStepper s({1});
  EXPECT_TRUE(s.cut(0.25));  // 1/2
  EXPECT_TRUE(s.cut(0.25));  // 1/4: at the minimum, still allowed
  EXPECT_FALSE(s.cut(0.25)); // 1/8
}

TEST(LoadStepper, StagesRestartAtTheirNominalStep)
{
  LoadStepper s({2, 3});
  s.cut(0.1);
  s.accept();
  s.accept();
  s.accept();
  EXPECT_FALSE(s.in_stage());
  EXPECT_FALSE(s.finished_programme()) << "stage 1 is left";
  s.next_stage();
  EXPECT_EQ(s.stage(), 1u);
  EXPECT_EQ(s.lambda(), 0.);
  EXPECT_EQ(s.step_fraction(), 1.);
  EXPECT_EQ(s.target(), 1. / 3.);
  s.accept();
  s.accept();
  s.accept();
  EXPECT_TRUE(s.finished_programme());
  EXPECT_EQ(s.step(), 6u) << "steps count over the stages";
  s.next_stage();
  EXPECT_TRUE(s.done());
  EXPECT_TRUE(LoadStepper({}).done());
}

TEST(LoadStepper, ZeroStepsCountAsOne)
{
  LoadStepper s({0});
  EXPECT_EQ(s.target(), 1.);
}

TEST(LoadStepper, PositionRoundTripContinuesTheSameSteps)
{
  LoadStepper a({3, 5});
  a.accept();
  a.cut(0.01);
  a.cut(0.01);
  a.accept(); // mid-way: λ = 1/3 + 1/12, one success, Δλ = 1/12
  std::string bytes = "prefix";
  a.save(bytes);
  std::size_t offset = 6;
  LoadStepper b({3, 5});
  b.load(bytes, offset);
  EXPECT_EQ(offset, bytes.size()) << "load reads exactly what save wrote";
  EXPECT_EQ(b.stage(), a.stage());
  EXPECT_EQ(b.lambda(), a.lambda());
  EXPECT_EQ(b.step_fraction(), a.step_fraction());
  EXPECT_EQ(b.step(), a.step());
  // The same decisions give the same steps bit for bit (the run of successes and the
  // pending cuts are part of the position).
  a.cut(0.01);
  b.cut(0.01);
  EXPECT_EQ(a.accept(), 1u);
  EXPECT_EQ(b.accept(), 1u);
  while (!a.done())
    {
      ASSERT_FALSE(b.done());
      while (a.in_stage())
        {
          ASSERT_EQ(b.target(), a.target());
          a.accept();
          b.accept();
        }
      ASSERT_FALSE(b.in_stage());
      a.next_stage();
      b.next_stage();
    }
  EXPECT_TRUE(b.done());
  EXPECT_EQ(b.step(), a.step());
}

TEST(LoadStepper, ContinuationStepsEndWhereTheyReachAndTheStateRoundTrips)
{
  LoadStepper s({4, 2});
  s.accept();
  s.cut(0.01); // Δλ = 1/8
  EXPECT_FALSE(s.continuation());
  EXPECT_EQ(s.arc_length(), 0.);
  s.start_continuation(2e-4);
  EXPECT_TRUE(s.continuation());
  EXPECT_EQ(s.step_fraction(), 1.) << "a continuation starts from the nominal step";
  EXPECT_EQ(s.arc_length(), 2e-4);
  EXPECT_EQ(s.accept_at(0.2), 1u) << "the cut before the continuation counts";
  EXPECT_EQ(s.lambda(), 0.2) << "lambda may fall in a continuation";
  EXPECT_EQ(s.stage_steps(), 2u);
  s.cut(0.01);
  EXPECT_EQ(s.arc_length(), 1e-4) << "a cut halves the arc length";
  std::string bytes;
  s.save(bytes);
  std::size_t offset = 0;
  LoadStepper r({4, 2});
  r.load(bytes, offset);
  EXPECT_EQ(offset, bytes.size());
  EXPECT_TRUE(r.continuation());
  EXPECT_EQ(r.arc_length(), s.arc_length());
  EXPECT_EQ(r.nominal_arc_length(), 2e-4);
  EXPECT_EQ(r.stage_steps(), 2u);
  EXPECT_EQ(r.accept_at(1.5), 1u);
  EXPECT_EQ(r.lambda(), 1.) << "never beyond the end of the stage";
  EXPECT_FALSE(r.in_stage());
  r.next_stage();
  EXPECT_FALSE(r.continuation()) << "each stage starts without continuation";
  EXPECT_EQ(r.stage_steps(), 0u);
  EXPECT_THROW(r.start_continuation(0.), std::invalid_argument);
  EXPECT_THROW(r.start_continuation(std::nan("")), std::invalid_argument);
}

TEST(LoadStepper, LoadRefusesShortBytesAndAStageOutsideTheProgramme)
{
  LoadStepper a({2, 2, 2});
  a.next_stage();
  a.next_stage();
  a.next_stage(); // stage 3 = done, a valid position
  std::string bytes;
  a.save(bytes);

  std::size_t offset = 0;
  LoadStepper three({2, 2, 2});
  EXPECT_NO_THROW(three.load(bytes, offset));
  EXPECT_TRUE(three.done());

  offset = 0;
  LoadStepper two({2, 2});
  try
    {
      two.load(bytes, offset);
      FAIL() << "stage 3 of a 2-stage programme was accepted";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find("stage 3 of a 2-stage programme"), std::string::npos)
          << e.what();
    }

  offset = 0;
  LoadStepper none({});
  EXPECT_NO_THROW(none.load(bytes, offset)) << "no programme, no stage check";

  offset                        = 0;
  const std::string short_bytes = bytes.substr(0, bytes.size() - 1);
  EXPECT_THROW(three.load(short_bytes, offset), std::runtime_error);
}
} // namespace
