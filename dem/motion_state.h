#pragma once
/// Degrees of freedom advanced by the time integrators: positions (x, y, φ of the
/// grains, wall positions …) with their time derivatives up to the fifth.

#include <array>
#include <cstddef>
#include <vector>

namespace dem
{
/// Number of stored time derivatives (0 = position … 5 = fifth derivative).
constexpr int max_derivatives = 6;

/// Structure of arrays over n DOFs. d[k][i] = k-th time derivative of DOF i (unscaled,
/// so a restart may change dt). A DOF with inv_mass 0 is kinematic: its acceleration is
/// zero and it keeps its velocity.
struct MotionState
{
  std::array<std::vector<double>, max_derivatives> d;
  std::vector<double>                              inv_mass; ///< 1/m or 1/I, 0 for kinematic DOFs

  std::size_t size() const { return inv_mass.size(); }
  void        resize(std::size_t n)
  {
    for (auto &v : d)
      v.resize(n, 0.0);
    inv_mass.resize(n, 0.0);
  }
  double &position(std::size_t i) { return d[0][i]; }
  double  position(std::size_t i) const { return d[0][i]; }
  double &velocity(std::size_t i) { return d[1][i]; }
  double  velocity(std::size_t i) const { return d[1][i]; }
};
} // namespace dem
