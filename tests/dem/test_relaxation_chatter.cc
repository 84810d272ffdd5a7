// Relaxations that never settle (MODEL.md §4): on two 10×10 periodic preparations the
// compression stalls because one grain at a sliding contact oscillates with a period of two
// time steps under Gear (c0 = 3/16). The preparation must either converge or fail with a
// message that names this chatter (relax() diagnoses it); a fix of the integration makes
// both converge, which this test accepts.
#include "dem/sample_preparation.h"

#include <gtest/gtest.h>

using namespace dem;

namespace
{
void prepare_or_name_the_chatter(std::uint64_t tessellation_seed, std::uint64_t turn_seed)
{
  VoronoiParameters vp;
  vp.seed = tessellation_seed;
  PeriodicPreparationParameters prep;
  prep.seed = turn_seed;
  try
    {
      const PreparedSample s =
          prepare_periodic_sample(generate_voronoi_tessellation(vp), SimulationParameters(), prep);
      EXPECT_TRUE(s.converged);
      std::printf("tessellation %llu, turns %llu: prepared, %s\n",
                  static_cast<unsigned long long>(tessellation_seed),
                  static_cast<unsigned long long>(turn_seed),
                  s.protocol.c_str());
    }
  catch (const std::runtime_error &e)
    {
      const std::string msg = e.what();
      std::printf("tessellation %llu, turns %llu: %s\n",
                  static_cast<unsigned long long>(tessellation_seed),
                  static_cast<unsigned long long>(turn_seed),
                  msg.c_str());
      EXPECT_NE(msg.find("oscillates with a period of two steps"), std::string::npos) << msg;
      EXPECT_NE(msg.find("its sliding contacts:"), std::string::npos) << msg;
    }
}
} // namespace

TEST(RelaxationChatter, TessellationFourTurnsTwo)
{
  prepare_or_name_the_chatter(4, 2);
}

TEST(RelaxationChatter, TessellationFourTurnsFour)
{
  prepare_or_name_the_chatter(4, 4);
}
