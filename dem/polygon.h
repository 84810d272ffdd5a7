#pragma once
/// Convex polygon geometry (MODEL.md §1): area, centroid, second moment,
/// equal-area radius. Vertices are counter-clockwise.

#include "types.h"

#include <vector>

namespace dem
{
/// Signed area of the polygon v[0..n) (positive for counter-clockwise order) [m²].
double signed_area(const Vec2 *v, int n);

/// Area centroid of the polygon v[0..n) [m]. Requires a non-zero area.
Vec2 centroid(const Vec2 *v, int n);

/// Polar second moment of area about the point c, ∫ |x − c|² dA [m⁴]
/// (multiply by the density to get the moment of inertia per unit thickness).
double polar_second_moment(const Vec2 *v, int n, const Vec2 &c);

/// Radius of the circle with the same area, sqrt(A/π) [m] (MODEL.md §2, R_i).
inline double equal_area_radius(double area)
{
  return std::sqrt(area / M_PI);
}

/// True when v[0..n) is strictly convex and counter-clockwise (tolerance relative to the
/// size): left turns at every vertex and one turn in all (no star that winds twice).
bool is_convex_ccw(const Vec2 *v, int n);

/// Geometric properties of one polygon.
struct PolygonProperties
{
  double area              = 0;            ///< [m²]
  Vec2   centroid          = Vec2::Zero(); ///< [m]
  double polar_moment      = 0;            ///< ∫|x − centroid|² dA [m⁴]
  double equal_area_radius = 0;            ///< [m]
};

PolygonProperties polygon_properties(const std::vector<Vec2> &v);

inline double signed_area(const std::vector<Vec2> &v)
{
  return signed_area(v.data(), static_cast<int>(v.size()));
}
inline Vec2 centroid(const std::vector<Vec2> &v)
{
  return centroid(v.data(), static_cast<int>(v.size()));
}
} // namespace dem
