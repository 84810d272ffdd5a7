#pragma once
// Simple shapes for the dem tests.
#include "dem/types.h"

#include <cmath>
#include <vector>

namespace dem_test
{
using dem::Vec2;

/// Axis-aligned rectangle of size w × h centred at c, counter-clockwise.
inline std::vector<Vec2> rectangle(Vec2 c, double w, double h)
{
  return {c + Vec2(-w / 2, -h / 2),
          c + Vec2(w / 2, -h / 2),
          c + Vec2(w / 2, h / 2),
          c + Vec2(-w / 2, h / 2)};
}

/// Regular n-gon of circumradius r centred at c, first vertex at angle phase.
inline std::vector<Vec2> regular_polygon(Vec2 c, double r, int n, double phase = 0)
{
  std::vector<Vec2> v;
  for (int k = 0; k < n; ++k)
    {
      const double a = phase + 2 * M_PI * k / n;
      v.push_back(c + r * Vec2(std::cos(a), std::sin(a)));
    }
  return v;
}

/// The polygon rotated by angle about the origin.
inline std::vector<Vec2> rotated(const std::vector<Vec2> &p, double angle)
{
  const dem::Mat2   r = dem::rotation(angle);
  std::vector<Vec2> out;
  for (const Vec2 &v : p)
    out.push_back(r * v);
  return out;
}
} // namespace dem_test
