#include "rve_selection.h"

#include "polygon.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace dem
{
namespace
{
struct Piece
{
  int  local = 0; ///< index into the polygon list
  Vec2 a, b;
};

/// Parameter interval [lo, hi] of the segment p0 + t d, t ∈ [0, 1], covered by the convex
/// counter-clockwise polygon q; false when empty. Whether it is covered is decided with q
/// enlarged by tol; the bounds are those of q itself, from its edges that the segment
/// crosses by more than tol, so that pieces end exactly at the vertices and crossings.
/// A segment lying along an edge of q in the same direction is on the boundary of the
/// union: it is covered only when q keeps that piece of the boundary (q_keeps_boundary:
/// the lower grain index wins), so exactly one of the two grains keeps it.
bool covered_interval(const Vec2              &p0,
                      const Vec2              &d,
                      const std::vector<Vec2> &q,
                      double                   tol,
                      bool                     q_keeps_boundary,
                      double                  &lo,
                      double                  &hi)
{
  double lo_tol = 0, hi_tol = 1;
  lo                  = 0;
  hi                  = 1;
  const std::size_t n = q.size();
  for (std::size_t k = 0; k < n; ++k)
    {
      const Vec2   e   = q[(k + 1) % n] - q[k];
      const double len = e.norm();
      if (len == 0)
        continue;
      const double f0 = cross(e, p0 - q[k]) / len;
      const double fd = cross(e, d) / len;
      if (!q_keeps_boundary && e.dot(d) > 0 && std::abs(f0) <= tol && std::abs(f0 + fd) <= tol)
        return false;
      if (fd > 0)
        lo_tol = std::max(lo_tol, -(f0 + tol) / fd);
      else if (fd < 0)
        hi_tol = std::min(hi_tol, -(f0 + tol) / fd);
      else if (f0 + tol < 0)
        return false;
      if (!(lo_tol < hi_tol))
        return false;
      if (fd > tol)
        lo = std::max(lo, -f0 / fd);
      else if (fd < -tol)
        hi = std::min(hi, -f0 / fd);
    }
  return lo < hi;
}

/// Common end point of consecutive pieces u → w: the intersection of their lines when it
/// lies within max_gap of both ends, otherwise the midpoint of the gap.
Vec2 junction(const Piece &u, const Piece &w, double max_gap)
{
  const Vec2   du = u.b - u.a, dw = w.b - w.a;
  const double den = cross(du, dw);
  const Vec2   mid = 0.5 * (u.b + w.a);
  if (std::abs(den) <= 1e-6 * du.norm() * dw.norm())
    return mid;
  const Vec2 p = u.a + du * (cross(w.a - u.a, dw) / den);
  if ((p - u.b).norm() <= max_gap && (p - w.a).norm() <= max_gap)
    return p;
  return mid;
}
} // namespace

RveContour build_rve_contour(const std::vector<int>               &grains,
                             const std::vector<std::vector<Vec2>> &polygons,
                             const std::vector<Vec2>              &centroids,
                             const ContourOptions                 &options)
{
  const std::size_t n = grains.size();
  if (polygons.size() != n || centroids.size() != n)
    throw std::invalid_argument("build_rve_contour: grains, polygons and centroids differ in size");
  RveContour out;
  out.grains    = grains;
  out.positions = centroids;
  if (n == 0)
    return out;

  double              mean_radius = 0;
  std::vector<double> reach(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    {
      mean_radius += equal_area_radius(std::abs(signed_area(polygons[i])));
      for (const Vec2 &v : polygons[i])
        reach[i] = std::max(reach[i], (v - centroids[i]).norm());
    }
  mean_radius /= n;
  const double tol     = options.tolerance * mean_radius;
  const double max_gap = options.max_gap * mean_radius;

  std::vector<Piece>                     pieces;
  std::vector<std::pair<double, double>> covered;
  for (std::size_t i = 0; i < n; ++i)
    {
      const auto &p = polygons[i];
      for (std::size_t k = 0; k < p.size(); ++k)
        {
          const Vec2   p0 = p[k], d = p[(k + 1) % p.size()] - p0;
          const double length = d.norm();
          if (length == 0)
            continue;
          const Vec2 mid = p0 + 0.5 * d;
          covered.clear();
          for (std::size_t j = 0; j < n; ++j)
            {
              if (j == i || (centroids[j] - mid).norm() > reach[j] + 0.5 * length + tol)
                continue;
              double lo, hi;
              if (covered_interval(p0, d, polygons[j], tol, j < i, lo, hi))
                covered.emplace_back(lo, hi);
            }
          std::sort(covered.begin(), covered.end());
          const double min_piece = 4 * tol / length;
          double       t         = 0;
          auto         emit      = [&](double t0, double t1) {
            if (t1 - t0 > min_piece)
              pieces.push_back({static_cast<int>(i), p0 + t0 * d, p0 + t1 * d});
          };
          for (const auto &c : covered)
            {
              if (c.first > t)
                emit(t, c.first);
              t = std::max(t, c.second);
            }
          emit(t, 1.0);
        }
    }

  // Chain the pieces into loops, each time taking the nearest start.
  std::vector<char> used(pieces.size(), 0);
  for (std::size_t first = 0; first < pieces.size(); ++first)
    {
      if (used[first])
        continue;
      std::vector<std::size_t> loop{first};
      used[first] = 1;
      for (;;)
        {
          const Vec2 &tail   = pieces[loop.back()].b;
          std::size_t best   = first;
          double      best_d = (pieces[first].a - tail).norm();
          for (std::size_t k = first + 1; k < pieces.size(); ++k)
            if (!used[k])
              {
                const double dist = (pieces[k].a - tail).norm();
                if (dist < best_d)
                  {
                    best   = k;
                    best_d = dist;
                  }
              }
          if (best_d > max_gap)
            throw std::runtime_error("build_rve_contour: open contour, gap of " +
                                     std::to_string(best_d / mean_radius) +
                                     " grain radii after an edge of grain " +
                                     std::to_string(grains[pieces[loop.back()].local]));
          if (best == first)
            break;
          used[best] = 1;
          loop.push_back(best);
        }

      const std::size_t m = loop.size();
      std::vector<Vec2> corner(m);
      for (std::size_t s = 0; s < m; ++s)
        corner[s] = junction(pieces[loop[(s + m - 1) % m]], pieces[loop[s]], max_gap);
      double area2 = 0;
      for (std::size_t s = 0; s < m; ++s)
        area2 += cross(corner[s], corner[(s + 1) % m]);
      if (!(area2 > 0))
        {
          ++out.n_holes;
          continue;
        }
      ++out.n_loops;
      out.volume += 0.5 * area2;
      for (std::size_t s = 0; s < m; ++s)
        {
          ContourSegment seg;
          const int      local = pieces[loop[s]].local;
          seg.owner            = grains[local];
          seg.start            = corner[s];
          seg.end              = corner[(s + 1) % m];
          const Vec2 d         = seg.end - seg.start;
          if (d.x() == 0 && d.y() == 0)
            continue;
          seg.arm    = 0.5 * (seg.start + seg.end) - centroids[local];
          seg.normal = Vec2(d.y(), -d.x());
          out.segments.push_back(seg);
        }
    }
  return out;
}

Vec2 nearest_image(const Assembly &a, const Vec2 &x, const Vec2 &center)
{
  if (!a.periodic())
    return x;
  const Mat2 &h    = a.cell();
  const Vec2  s    = h.inverse() * (x - center);
  const Vec2  base = x - h * Vec2(std::round(s.x()), std::round(s.y()));
  Vec2        best = base;
  for (int kx = -1; kx <= 1; ++kx)
    for (int ky = -1; ky <= 1; ++ky)
      {
        const Vec2 y = base + h * Vec2(kx, ky);
        if ((y - center).squaredNorm() < (best - center).squaredNorm())
          best = y;
      }
  return best;
}

RveContour rve_contour(const Assembly         &a,
                       const std::vector<int> &grains,
                       const Vec2             &center,
                       const ContourOptions   &options)
{
  std::vector<std::vector<Vec2>> polygons;
  std::vector<Vec2>              centroids;
  polygons.reserve(grains.size());
  centroids.reserve(grains.size());
  for (int g : grains)
    {
      if (g < 0 || g >= a.n_grains())
        throw std::invalid_argument("rve_contour: grain index " + std::to_string(g) +
                                    " out of range");
      const Vec2        x     = a.position(g);
      const Vec2        shift = nearest_image(a, x, center) - x;
      std::vector<Vec2> v     = a.vertices(g);
      for (Vec2 &p : v)
        p += shift;
      polygons.push_back(std::move(v));
      centroids.push_back(x + shift);
    }
  return build_rve_contour(grains, polygons, centroids, options);
}

std::vector<int> grains_within(const Assembly &a, const Vec2 &center, double diameter)
{
  check_range("diameter", diameter, 0, std::numeric_limits<double>::infinity(), true, true);
  std::vector<int> out;
  const double     r2 = 0.25 * diameter * diameter;
  for (int g = 0; g < a.n_grains(); ++g)
    if ((nearest_image(a, a.position(g), center) - center).squaredNorm() < r2)
      out.push_back(g);
  return out;
}

RveContour
select_rve(const Assembly &a, const Vec2 &center, double diameter, const ContourOptions &options)
{
  return rve_contour(a, grains_within(a, center, diameter), center, options);
}
} // namespace dem
