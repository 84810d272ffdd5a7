#pragma once
// Simple shapes for the dem tests.
#include "dem/polygon.h"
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

/// Pair k of the random clip corpora: near the origin or far from it (k odd) and at grain or
/// unit scale (k % 3), A about the origin and B within 1.6 scales of it, both drawn with
/// random_polygon from `rng` and `u` (uniform on [−1, 1]). False when either is not a convex
/// counter-clockwise polygon of at least three vertices (the pair is then skipped).
inline bool random_pair(std::mt19937_64                        &rng,
                        std::uniform_real_distribution<double> &u,
                        int                                     k,
                        std::vector<Vec2>                      &a,
                        std::vector<Vec2>                      &b,
                        double                                 &scale)
{
  scale             = k % 3 == 0 ? 0.01 : 1.0;
  const Vec2 origin = k % 2 == 0 ? Vec2(0, 0) : Vec2(37.5, -12.25);
  a                 = random_polygon(rng, origin, scale * (0.8 + 0.4 * std::abs(u(rng))));
  b                 = random_polygon(
      rng, origin + scale * 1.6 * Vec2(u(rng), u(rng)), scale * (0.5 + std::abs(u(rng))));
  return a.size() >= 3 && b.size() >= 3 && dem::is_convex_ccw(a.data(), int(a.size())) &&
         dem::is_convex_ccw(b.data(), int(b.size()));
}

} // namespace dem_test
