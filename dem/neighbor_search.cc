#include "neighbor_search.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dem
{
namespace
{
bool close_enough(const Vec2 &d, double cut)
{
  return d.squaredNorm() < cut * cut;
}

/// Heights of the parallelogram spanned by the columns of H (distance between
/// opposite sides).
void cell_heights(const Mat2 &h, double &h1, double &h2)
{
  const double area = std::abs(h.determinant());
  h1                = area / h.col(1).norm(); // extent along the first scaled axis
  h2                = area / h.col(0).norm();
}
} // namespace

void find_candidate_pairs_brute_force(const std::vector<Vec2>    &position,
                                      const std::vector<double>  &radius,
                                      double                      skin,
                                      bool                        periodic,
                                      const Mat2                 &cell,
                                      std::vector<CandidatePair> &out)
{
  out.clear();
  const int n  = static_cast<int>(position.size());
  const int kr = periodic ? 1 : 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int kx = -kr; kx <= kr; ++kx)
        for (int ky = -kr; ky <= kr; ++ky)
          {
            const Vec2 shift = periodic ? Vec2(cell * Vec2(kx, ky)) : Vec2::Zero();
            const Vec2 d     = position[j] + shift - position[i];
            if (close_enough(d, radius[i] + radius[j] + skin))
              out.push_back({i, j, static_cast<std::int8_t>(kx), static_cast<std::int8_t>(ky)});
          }
  std::sort(out.begin(), out.end());
}

void find_candidate_pairs(const std::vector<Vec2>    &position,
                          const std::vector<double>  &radius,
                          double                      skin,
                          bool                        periodic,
                          const Mat2                 &cell,
                          std::vector<CandidatePair> &out)
{
  NeighborSearchWorkspace work;
  find_candidate_pairs(position, radius, skin, periodic, cell, out, work);
}

void find_candidate_pairs(const std::vector<Vec2>    &position,
                          const std::vector<double>  &radius,
                          double                      skin,
                          bool                        periodic,
                          const Mat2                 &cell,
                          std::vector<CandidatePair> &out,
                          NeighborSearchWorkspace    &work)
{
  out.clear();
  const int n = static_cast<int>(position.size());
  if (n == 0)
    return;
  double r_max = 0;
  for (double r : radius)
    r_max = std::max(r_max, r);
  const double cut = 2 * r_max + skin;

  // Bins in scaled coordinates s (periodic: s = H⁻¹ x in [0, 1)²; otherwise the bounding box).
  Mat2 to_scaled = Mat2::Identity();
  Vec2 origin    = Vec2::Zero();
  int  nb1, nb2;
  if (periodic)
    {
      double h1, h2;
      cell_heights(cell, h1, h2);
      if (!(h1 > cut && h2 > cut))
        throw std::runtime_error("periodic cell too small for its grains: cell heights " +
                                 std::to_string(h1) + ", " + std::to_string(h2) +
                                 " m must exceed the contact cut-off " + std::to_string(cut) +
                                 " m");
      to_scaled = cell.inverse();
      nb1       = std::max(1, static_cast<int>(std::floor(h1 / cut)));
      nb2       = std::max(1, static_cast<int>(std::floor(h2 / cut)));
      if (nb1 < 3 || nb2 < 3)
        return find_candidate_pairs_brute_force(position, radius, skin, periodic, cell, out);
    }
  else
    {
      Vec2 lo = position[0], hi = position[0];
      for (const Vec2 &p : position)
        {
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
      origin          = lo;
      const Vec2 span = (hi - lo).cwiseMax(Vec2(cut, cut));
      // At most about 2n bins, so that a scattered assembly cannot exhaust the memory.
      const double max_bins = 2.0 * n + 16;
      nb1 = static_cast<int>(std::clamp(std::floor(span.x() / cut), 1.0, max_bins));
      nb2 = static_cast<int>(
          std::clamp(std::floor(span.y() / cut), 1.0, std::max(1.0, max_bins / nb1)));
      to_scaled       = Mat2::Identity();
      to_scaled(0, 0) = 1.0 / span.x();
      to_scaled(1, 1) = 1.0 / span.y();
    }

  // Counting sort of the grains into bins.
  std::vector<int> &bin_of = work.bin_of, &start = work.start, &members = work.members;
  bin_of.resize(n);
  members.resize(n);
  start.assign(nb1 * nb2 + 1, 0);
  for (int i = 0; i < n; ++i)
    {
      const Vec2 s  = to_scaled * (position[i] - origin);
      int        b1 = static_cast<int>(std::floor(s.x() * nb1));
      int        b2 = static_cast<int>(std::floor(s.y() * nb2));
      if (periodic && (b1 < 0 || b1 >= nb1 || b2 < 0 || b2 >= nb2))
        {
          if (s.x() < -1e-12 || s.x() > 1 + 1e-12 || s.y() < -1e-12 || s.y() > 1 + 1e-12)
            throw std::runtime_error("grain " + std::to_string(i) +
                                     " lies outside the periodic cell");
        }
      b1        = std::clamp(b1, 0, nb1 - 1);
      b2        = std::clamp(b2, 0, nb2 - 1);
      bin_of[i] = b1 + nb1 * b2;
      ++start[bin_of[i] + 1];
    }
  for (int b = 0; b < nb1 * nb2; ++b)
    start[b + 1] += start[b];
  {
    std::vector<int> &fill = work.fill;
    fill.assign(start.begin(), start.end() - 1);
    for (int i = 0; i < n; ++i)
      members[fill[bin_of[i]]++] = i;
  }

  for (int i = 0; i < n; ++i)
    {
      const int b1 = bin_of[i] % nb1, b2 = bin_of[i] / nb1;
      for (int d2 = -1; d2 <= 1; ++d2)
        for (int d1 = -1; d1 <= 1; ++d1)
          {
            int c1 = b1 + d1, c2 = b2 + d2, kx = 0, ky = 0;
            if (periodic)
              {
                if (c1 < 0)
                  c1 += nb1, kx = -1;
                else if (c1 >= nb1)
                  c1 -= nb1, kx = 1;
                if (c2 < 0)
                  c2 += nb2, ky = -1;
                else if (c2 >= nb2)
                  c2 -= nb2, ky = 1;
              }
            else if (c1 < 0 || c1 >= nb1 || c2 < 0 || c2 >= nb2)
              continue;
            const int  c     = c1 + nb1 * c2;
            const Vec2 shift = periodic ? Vec2(cell * Vec2(kx, ky)) : Vec2::Zero();
            for (int m = start[c]; m < start[c + 1]; ++m)
              {
                const int j = members[m];
                if (j <= i)
                  continue;
                if (close_enough(position[j] + shift - position[i], radius[i] + radius[j] + skin))
                  out.push_back({i, j, static_cast<std::int8_t>(kx), static_cast<std::int8_t>(ky)});
              }
          }
    }
  std::sort(out.begin(), out.end());
}
} // namespace dem
