// The per-run checkpoints of `rve cyclic` (lab/cyclic_experiment.h): every number read back
// bit for bit, and a checkpoint that is damaged, of another run or of another version is
// refused with the reason (the run is then done again).
#include "lab/cyclic_experiment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace
{
bool same_bits(double a, double b)
{
  return std::memcmp(&a, &b, sizeof a) == 0;
}

rve::CyclicRun example_run()
{
  rve::CyclicRun r;
  r.ok              = false;
  r.message         = "not converged at cycle 2, \"quoted\"\n";
  r.rve_grains      = 57;
  r.rve_diameter    = 0.1 + 0.2; // not a short decimal
  r.grain_size      = 1e-300;
  r.steps           = 123456789012L;
  r.wall_time       = std::numeric_limits<double>::infinity();
  r.cycles_per_hour = std::numeric_limits<double>::quiet_NaN();
  r.cycles.push_back({1, -5.178e-3, -0.0, 1.0 / 3.0, 0.84, 0.01, 3.7, 12, 9});
  r.cycles.push_back({2, std::nextafter(1.0, 2.0), 2, 3, 4, 5, 6, 0, -1});
  r.loops.push_back({1, 0.001, 160e3, -std::numeric_limits<double>::denorm_min(), 1, 2, 3});
  return r;
}
} // namespace

TEST(CyclicCheckpoint, EveryNumberBitForBit)
{
  const rve::CyclicRun a = example_run();
  const rve::CyclicRun b =
      rve::read_cyclic_run_checkpoint(rve::cyclic_run_checkpoint("key 1", a), "key 1");
  EXPECT_EQ(b.ok, a.ok);
  EXPECT_EQ(b.message, a.message);
  EXPECT_EQ(b.rve_grains, a.rve_grains);
  EXPECT_EQ(b.steps, a.steps);
  EXPECT_TRUE(same_bits(b.rve_diameter, a.rve_diameter));
  EXPECT_TRUE(same_bits(b.grain_size, a.grain_size));
  EXPECT_TRUE(same_bits(b.wall_time, a.wall_time));
  EXPECT_TRUE(same_bits(b.cycles_per_hour, a.cycles_per_hour)) << "NaN kept";
  ASSERT_EQ(b.cycles.size(), a.cycles.size());
  for (std::size_t k = 0; k < a.cycles.size(); ++k)
    {
      const rve::CycleRecord &x = a.cycles[k], &y = b.cycles[k];
      EXPECT_EQ(y.n, x.n);
      EXPECT_TRUE(same_bits(y.gamma, x.gamma)) << "cycle " << k;
      EXPECT_TRUE(same_bits(y.eps1, x.eps1)) << "cycle " << k << " (-0 kept)";
      EXPECT_TRUE(same_bits(y.eps2, x.eps2)) << "cycle " << k;
      EXPECT_TRUE(same_bits(y.volume_fraction, x.volume_fraction));
      EXPECT_TRUE(same_bits(y.sliding_fraction, x.sliding_fraction));
      EXPECT_TRUE(same_bits(y.coordination, x.coordination));
      EXPECT_EQ(y.contacts_made, x.contacts_made);
      EXPECT_EQ(y.contacts_lost, x.contacts_lost);
    }
  ASSERT_EQ(b.loops.size(), a.loops.size());
  const rve::LoopPoint &x = a.loops[0], &y = b.loops[0];
  EXPECT_EQ(y.n, x.n);
  for (auto [p, q] : {std::pair{x.time, y.time},
                      {x.sigma2, y.sigma2},
                      {x.q, y.q},
                      {x.eps1, y.eps1},
                      {x.eps2, y.eps2},
                      {x.gamma, y.gamma}})
    EXPECT_TRUE(same_bits(p, q)) << p << " read back as " << q;
}

TEST(CyclicCheckpoint, DamagedOrOtherRunsAreRefusedWithTheReason)
{
  const std::string text    = rve::cyclic_run_checkpoint("job 0; seed 1", example_run());
  auto              refused = [](const std::string &t, const std::string &key) {
    try
      {
        rve::read_cyclic_run_checkpoint(t, key);
      }
    catch (const std::runtime_error &e)
      {
        return std::string(e.what());
      }
    return std::string();
  };
  EXPECT_NE(refused(text, "job 0; seed 2").find("other parameters"), std::string::npos)
      << "a checkpoint of another seed";
  for (std::size_t n : {std::size_t(0), std::size_t(1), text.size() / 2, text.size() - 3})
    EXPECT_FALSE(refused(text.substr(0, n), "job 0; seed 1").empty())
        << "truncated to " << n << " bytes";
  std::string other = text;
  other.replace(other.find("\"version\":1"), 11, "\"version\":2");
  EXPECT_NE(refused(other, "job 0; seed 1").find("version 1"), std::string::npos);
  std::string flipped                             = text;
  flipped[flipped.find("\"cycles\":[[1,\"") + 14] = 'x'; // the first digit of gamma
  EXPECT_NE(refused(flipped, "job 0; seed 1").find("bit pattern"), std::string::npos)
      << "a damaged number";
}
