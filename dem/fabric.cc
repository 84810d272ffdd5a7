#include "fabric.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dem
{
namespace
{
/// Sums of cos 2ϕ, cos 4ϕ, sin 2ϕ, sin 4ϕ over contact ends.
struct HarmonicSums
{
  int    n  = 0;
  double c2 = 0, c4 = 0, s2 = 0, s4 = 0;

  void add(const Vec2 &b, int weight)
  {
    const double l2 = b.squaredNorm();
    if (!(l2 > 0))
      throw std::invalid_argument("fabric: zero branch vector");
    // ϕ from y, counter-clockwise: cos ϕ = b_y/|b|, sin ϕ = −b_x/|b|.
    const double cos2 = (b.y() * b.y() - b.x() * b.x()) / l2;
    const double sin2 = -2 * b.x() * b.y() / l2;
    n += weight;
    c2 += weight * cos2;
    s2 += weight * sin2;
    c4 += weight * (cos2 * cos2 - sin2 * sin2);
    s4 += weight * 2 * sin2 * cos2;
  }
};

Fabric make_fabric(const HarmonicSums &all, const HarmonicSums &sliding, int n_grains, double n0)
{
  check_range("initial_coordination", n0, 0, std::numeric_limits<double>::infinity(), true, true);
  if (n_grains <= 0)
    throw std::invalid_argument("fabric: no grains");
  Fabric f;
  f.n_grains             = n_grains;
  f.n_ends               = all.n;
  f.n_sliding_ends       = sliding.n;
  f.initial_coordination = n0;
  f.coordination         = static_cast<double>(all.n) / n_grains;
  const double w         = 2.0 / (n0 * n_grains);
  f.a0                   = f.coordination / n0;
  f.a1                   = w * all.c2;
  f.a2                   = w * all.c4;
  f.b1                   = w * all.s2;
  f.b2                   = w * all.s4;
  f.c0                   = static_cast<double>(sliding.n) / (n0 * n_grains);
  f.c1                   = w * sliding.c2;
  f.c2                   = w * sliding.c4;
  f.d1                   = w * sliding.s2;
  f.d2                   = w * sliding.s4;
  f.anisotropy           = f.coordination > 0 ? (n0 - f.coordination) / f.coordination : 0.0;
  return f;
}
} // namespace

double Fabric::omega(double phi) const
{
  return initial_coordination * (a0 + a1 * std::cos(2 * phi) + a2 * std::cos(4 * phi) +
                                 b1 * std::sin(2 * phi) + b2 * std::sin(4 * phi));
}

double Fabric::omega_sliding(double phi) const
{
  return initial_coordination * (c0 + c1 * std::cos(2 * phi) + c2 * std::cos(4 * phi) +
                                 d1 * std::sin(2 * phi) + d2 * std::sin(4 * phi));
}

double orientation_from_axis1(const Vec2 &b)
{
  return std::atan2(-b.x(), b.y());
}

Fabric fabric(const std::vector<Vec2> &branches,
              const std::vector<bool> &sliding,
              int                      n_grains,
              double                   initial_coordination)
{
  if (!sliding.empty() && sliding.size() != branches.size())
    throw std::invalid_argument("fabric: " + std::to_string(sliding.size()) +
                                " sliding flags for " + std::to_string(branches.size()) +
                                " contacts");
  HarmonicSums all, slid;
  for (std::size_t c = 0; c < branches.size(); ++c)
    {
      all.add(branches[c], 2);
      if (!sliding.empty() && sliding[c])
        slid.add(branches[c], 2);
    }
  return make_fabric(all, slid, n_grains, initial_coordination);
}

Fabric fabric(const Assembly         &a,
              double                  initial_coordination,
              const std::vector<int> &grains,
              FabricDirection         direction)
{
  std::vector<char> member(a.n_grains(), grains.empty() ? 1 : 0);
  for (int g : grains)
    member.at(g) = 1;
  const int    n_grains = grains.empty() ? a.n_grains() : static_cast<int>(grains.size());
  HarmonicSums all, slid;
  for (const Contact &c : a.contacts())
    {
      const int ends = member[c.key.i] + member[c.key.j];
      if (ends == 0)
        continue;
      const Vec2 &b = direction == FabricDirection::branch ? c.branch : c.normal;
      all.add(b, ends);
      if (c.sliding)
        slid.add(b, ends);
    }
  return make_fabric(all, slid, n_grains, initial_coordination);
}
} // namespace dem
