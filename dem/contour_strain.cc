#include "contour_strain.h"

#include "homogenization.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dem
{
GrainConfiguration grain_configuration(const Assembly &a)
{
  GrainConfiguration c;
  c.positions.resize(a.n_grains());
  c.orientations.resize(a.n_grains());
  for (int g = 0; g < a.n_grains(); ++g)
    {
      c.positions[g]    = a.position(g);
      c.orientations[g] = a.orientation(g);
    }
  c.periodic = a.periodic();
  c.cell     = a.cell();
  return c;
}

Mat2 contour_displacement_gradient(const RveContour          &contour,
                                   const std::vector<Vec2>   &displacement,
                                   const std::vector<double> &rotation)
{
  if (!(contour.volume > 0))
    throw std::invalid_argument("contour_displacement_gradient: contour without area");
  Mat2 f = Mat2::Zero();
  for (const ContourSegment &s : contour.segments)
    {
      if (s.owner < 0 || static_cast<std::size_t>(s.owner) >= displacement.size() ||
          static_cast<std::size_t>(s.owner) >= rotation.size())
        throw std::invalid_argument("contour_displacement_gradient: no increment for grain " +
                                    std::to_string(s.owner));
      const Vec2 u = displacement[s.owner] + spin_cross(rotation[s.owner], s.arm);
      f += u * s.normal.transpose();
    }
  return f / contour.volume;
}

void grain_increments(const GrainConfiguration &reference,
                      const Assembly           &current,
                      std::vector<Vec2>        &displacement,
                      std::vector<double>      &rotation)
{
  const int n = current.n_grains();
  if (static_cast<int>(reference.positions.size()) != n ||
      static_cast<int>(reference.orientations.size()) != n)
    throw std::invalid_argument("grain_increments: reference has " +
                                std::to_string(reference.positions.size()) +
                                " grains, the assembly " + std::to_string(n));
  displacement.resize(n);
  rotation.resize(n);
  const Mat2 h     = current.cell();
  const Mat2 h_inv = h.inverse();
  for (int g = 0; g < n; ++g)
    {
      Vec2 d = current.position(g) - reference.positions[g];
      if (current.periodic())
        {
          const Vec2 s = h_inv * d;
          d -= h * Vec2(std::round(s.x()), std::round(s.y()));
        }
      displacement[g] = d;
      rotation[g]     = current.orientation(g) - reference.orientations[g];
    }
}

Mat2 contour_displacement_gradient(const RveContour         &contour,
                                   const GrainConfiguration &reference,
                                   const Assembly           &current)
{
  std::vector<Vec2>   displacement;
  std::vector<double> rotation;
  grain_increments(reference, current, displacement, rotation);
  return contour_displacement_gradient(contour, displacement, rotation);
}

Mat2 contour_strain(const RveContour         &contour,
                    const GrainConfiguration &reference,
                    const Assembly           &current)
{
  return symmetric_part(contour_displacement_gradient(contour, reference, current));
}

Mat2 contour_arm_moment(const RveContour &contour)
{
  Mat2 s = Mat2::Zero();
  for (const ContourSegment &seg : contour.segments)
    s += seg.arm * seg.normal.transpose();
  return s;
}

Mat2 contour_position_moment(const RveContour &contour)
{
  Mat2 s = Mat2::Zero();
  for (const ContourSegment &seg : contour.segments)
    s += (0.5 * (seg.start + seg.end)) * seg.normal.transpose();
  return s;
}
} // namespace dem
