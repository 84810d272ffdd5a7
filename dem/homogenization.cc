#include "homogenization.h"

#include <algorithm>
#include <cmath>

namespace dem
{
Mat2 cell_stress(const Assembly &a)
{
  Mat2 s = Mat2::Zero();
  for (const Contact &c : a.contacts())
    s += c.branch * c.force.transpose();
  return s / std::abs(a.cell().determinant());
}

Mat2 branch_vector_stress(const Assembly &a, const std::vector<int> &grains, double volume)
{
  std::vector<char> member(a.n_grains(), 0);
  for (int g : grains)
    member.at(g) = 1;
  Mat2 s = Mat2::Zero();
  for (const Contact &c : a.contacts())
    {
      const int i = c.key.i, j = c.key.j;
      if (member[i])
        s += (c.point - a.position(i)) * c.force.transpose();
      if (member[j])
        {
          const Vec2 lj = c.point - (a.position(i) + c.branch);
          s -= lj * c.force.transpose();
        }
    }
  for (const WallContact &w : a.wall_contacts())
    if (member[w.grain])
      s += (w.point - a.position(w.grain)) * w.force.transpose();
  return s / volume;
}

std::vector<Mat2> grain_stresses(const Assembly &a)
{
  std::vector<Mat2> s(a.n_grains(), Mat2::Zero());
  for (const Contact &c : a.contacts())
    {
      const int i = c.key.i, j = c.key.j;
      s[i] += (c.point - a.position(i)) * c.force.transpose();
      s[j] -= (c.point - (a.position(i) + c.branch)) * c.force.transpose();
    }
  for (const WallContact &w : a.wall_contacts())
    s[w.grain] += (w.point - a.position(w.grain)) * w.force.transpose();
  for (int g = 0; g < a.n_grains(); ++g)
    s[g] /= a.grain(g).area;
  return s;
}

std::vector<int> contact_counts(const Assembly &a)
{
  std::vector<int> n(a.n_grains(), 0);
  for (const Contact &c : a.contacts())
    {
      ++n[c.key.i];
      ++n[c.key.j];
    }
  return n;
}

double coordination_number(const Assembly &a, bool exclude_rattlers)
{
  if (a.n_grains() == 0)
    return 0;
  if (!exclude_rattlers)
    return 2.0 * a.contacts().size() / a.n_grains();
  // Remove grains with fewer than two contacts until none is left (their removal can
  // turn neighbours into rattlers).
  std::vector<char> active(a.n_grains(), 1);
  for (bool changed = true; changed;)
    {
      changed = false;
      std::vector<int> n(a.n_grains(), 0);
      for (const Contact &c : a.contacts())
        if (active[c.key.i] && active[c.key.j])
          {
            ++n[c.key.i];
            ++n[c.key.j];
          }
      for (int g = 0; g < a.n_grains(); ++g)
        if (active[g] && n[g] < 2)
          {
            active[g] = 0;
            changed   = true;
          }
    }
  long n_grains = 0, n_contacts = 0;
  for (int g = 0; g < a.n_grains(); ++g)
    n_grains += active[g];
  for (const Contact &c : a.contacts())
    n_contacts += active[c.key.i] && active[c.key.j];
  return n_grains > 0 ? 2.0 * n_contacts / n_grains : 0.0;
}

double elastic_energy(const Assembly &a)
{
  const double kt = a.parameters().contact.tangential_stiffness;
  double       e  = 0;
  for (const Contact &c : a.contacts())
    {
      const double len   = c.contact_line.norm();
      const double depth = len > 0 ? c.area / len : std::sqrt(c.area);
      const double ft    = kt * c.history.tangential_displacement;
      e += 0.5 * c.normal_elastic * depth + (kt > 0 ? 0.5 * ft * ft / kt : 0.0);
    }
  for (const WallContact &w : a.wall_contacts())
    e += 0.5 * w.force.squaredNorm() / a.parameters().wall_stiffness;
  return e;
}

double sliding_fraction(const Assembly &a)
{
  if (a.contacts().empty())
    return 0;
  const long n = std::count_if(
      a.contacts().begin(), a.contacts().end(), [](const Contact &c) { return c.sliding; });
  return static_cast<double>(n) / a.contacts().size();
}

double coulomb_limit_fraction(const Assembly &a, double tolerance)
{
  const ContactParameters &c = a.parameters().contact;
  if (a.contacts().empty() || !std::isfinite(c.friction))
    return 0;
  const long n = std::count_if(a.contacts().begin(), a.contacts().end(), [&](const Contact &k) {
    return k.normal_elastic > 0 &&
           c.tangential_stiffness * std::abs(k.history.tangential_displacement) >=
               (1 - tolerance) * c.friction * k.normal_elastic;
  });
  return static_cast<double>(n) / a.contacts().size();
}
} // namespace dem
