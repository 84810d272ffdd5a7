#pragma once
/// Frictionless rigid walls (MODEL.md §3, thesis §3.5): each polygon vertex that
/// penetrates a wall by δ receives f = −kn δ n − γb m v_n n.

#include "types.h"

namespace dem
{
enum class WallControl
{
  velocity, ///< the wall moves with a prescribed normal velocity
  force     ///< servo: the wall is a damped mass pushed by a prescribed load
};

/// An infinite straight wall {x : x·normal = position}. The sample lies on the side
/// x·normal < position.
struct Wall
{
  Vec2        normal   = Vec2(0, 1); ///< unit normal pointing out of the sample into the wall
  double      position = 0;          ///< s [m]
  WallControl control  = WallControl::velocity;
  double      velocity = 0; ///< ds/dt for velocity control (initial value otherwise) [m/s]
  /// Force control: compressive load per unit thickness pushing the wall into the sample
  /// [N/m]; when stress_span_walls are set it is recomputed every step as
  /// target_stress × (distance between those two walls).
  double target_force  = 0;
  double target_stress = 0;        ///< compressive stress for force control [Pa]
  int    span_walls[2] = {-1, -1}; ///< walls whose separation is the loaded length
  double mass          = 1;        ///< servo mass per unit thickness [kg/m]
  double damping       = 0;        ///< viscous damping of the wall motion [1/s]
};
} // namespace dem
