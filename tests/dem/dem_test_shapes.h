#pragma once
// Simple shapes for the dem tests.
#include "dem/types.h"

#include <algorithm>
#include <cmath>
#include <random>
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
/// Convex n-gon (3 ≤ n ≤ 12) with vertices on a circle of radius r around c.
inline std::vector<Vec2> random_polygon(std::mt19937_64 &rng, const Vec2 &c, double r)
{
  std::uniform_real_distribution<double> u(0, 1);
  const int                              n = 3 + static_cast<int>(u(rng) * 10);
  std::vector<double>                    ang(n);
  for (double &x : ang)
    x = 2 * M_PI * u(rng);
  std::sort(ang.begin(), ang.end());
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i)
    if (i == 0 || ang[i] - ang[i - 1] > 1e-3)
      p.push_back(c + r * Vec2(std::cos(ang[i]), std::sin(ang[i])));
  return p;
}

} // namespace dem_test
