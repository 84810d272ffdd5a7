#pragma once
/// Basic vector types and small helpers shared by the whole DEM library.
/// Conventions (MODEL.md §0): mechanics signs (tension positive), counter-clockwise
/// rotations positive, axis 1 = y (axial), axis 2 = x (lateral) for thesis-style output.

#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dem
{
using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

/// z-component of the cross product a × b.
inline double cross(const Vec2 &a, const Vec2 &b)
{
  return a.x() * b.y() - a.y() * b.x();
}

/// ω × ℓ for an out-of-plane rotation rate ω: ω (−ℓ_y, ℓ_x) (MODEL.md §0).
inline Vec2 spin_cross(double omega, const Vec2 &l)
{
  return Vec2(-omega * l.y(), omega * l.x());
}

/// Vector rotated by +90°.
inline Vec2 perp(const Vec2 &v)
{
  return Vec2(-v.y(), v.x());
}

/// Rotation matrix of angle phi (counter-clockwise).
inline Mat2 rotation(double phi)
{
  const double c = std::cos(phi), s = std::sin(phi);
  Mat2         r;
  r << c, -s, s, c;
  return r;
}

/// Thrown for user input outside its allowed range: the message names the
/// parameter, its value and the range.
class ParameterError : public std::invalid_argument
{
public:
  using std::invalid_argument::invalid_argument;
};

/// Throws ParameterError unless lo <= value <= hi (bounds inclusive unless the
/// open flags say otherwise).
void check_range(const std::string &name,
                 double             value,
                 double             lo,
                 double             hi,
                 bool               lo_open = false,
                 bool               hi_open = false);

} // namespace dem
