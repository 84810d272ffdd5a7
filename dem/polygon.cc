#include "polygon.h"

namespace dem
{
double signed_area(const Vec2 *v, int n)
{
  // Relative to the first vertex, to limit cancellation far from the origin.
  double a2 = 0;
  for (int i = 1; i + 1 < n; ++i)
    a2 += cross(v[i] - v[0], v[i + 1] - v[0]);
  return 0.5 * a2;
}

Vec2 centroid(const Vec2 *v, int n)
{
  // Shift to the first vertex to limit cancellation for polygons far from the origin.
  const Vec2 o  = v[0];
  double     a2 = 0, cx = 0, cy = 0;
  for (int i = 0, j = n - 1; i < n; j = i++)
    {
      const Vec2   p = v[j] - o, q = v[i] - o;
      const double w = cross(p, q);
      a2 += w;
      cx += (p.x() + q.x()) * w;
      cy += (p.y() + q.y()) * w;
    }
  return o + Vec2(cx, cy) / (3.0 * a2);
}

double polar_second_moment(const Vec2 *v, int n, const Vec2 &c)
{
  double j = 0;
  for (int i = 0, k = n - 1; i < n; k = i++)
    {
      const Vec2   p = v[k] - c, q = v[i] - c;
      const double w = cross(p, q);
      j += w * (p.squaredNorm() + p.dot(q) + q.squaredNorm());
    }
  return j / 12.0;
}

bool is_convex_ccw(const Vec2 *v, int n)
{
  if (n < 3)
    return false;
  double size = 0;
  for (int i = 0; i < n; ++i)
    size = std::max(size, (v[i] - v[0]).norm());
  const double tol = 1e-14 * size * size;
  for (int i = 0; i < n; ++i)
    {
      const Vec2 &a = v[i], &b = v[(i + 1) % n], &c = v[(i + 2) % n];
      if (cross(b - a, c - b) <= tol)
        return false;
    }
  // Left turns everywhere still allow a star that winds round twice (a pentagram): the
  // edges of a simple convex polygon turn once, so their y components change sign twice.
  int    changes = 0;
  double last    = 0;
  for (int i = 0; i < n; ++i)
    {
      const double dy = v[(i + 1) % n].y() - v[i].y();
      if (dy == 0)
        continue;
      if (last != 0 && (dy > 0) != (last > 0))
        ++changes;
      last = dy;
    }
  for (int i = 0; i < n && last != 0; ++i) // the change across the wrap
    {
      const double dy = v[(i + 1) % n].y() - v[i].y();
      if (dy == 0)
        continue;
      if ((dy > 0) != (last > 0))
        ++changes;
      break;
    }
  return changes == 2 && signed_area(v, n) > 0;
}

PolygonProperties polygon_properties(const std::vector<Vec2> &v)
{
  const int         n = static_cast<int>(v.size());
  PolygonProperties p;
  p.area              = signed_area(v.data(), n);
  p.centroid          = centroid(v.data(), n);
  p.polar_moment      = polar_second_moment(v.data(), n, p.centroid);
  p.equal_area_radius = equal_area_radius(p.area);
  return p;
}
} // namespace dem
