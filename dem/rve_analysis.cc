#include "rve_analysis.h"

#include "homogenization.h"

#include <stdexcept>
#include <string>

namespace dem
{
VoidRatio void_ratio(double enclosed_area, double grain_area, double overlap_area)
{
  const double solid = grain_area - overlap_area;
  if (!(enclosed_area > 0) || !(solid > 0))
    throw std::invalid_argument(
        "void_ratio: needs Vt > 0 and Vf > V0 (Vt = " + std::to_string(enclosed_area) +
        ", Vf = " + std::to_string(grain_area) + ", V0 = " + std::to_string(overlap_area) + ")");
  VoidRatio e;
  e.enclosed_area   = enclosed_area;
  e.grain_area      = grain_area;
  e.overlap_area    = overlap_area;
  e.void_ratio      = enclosed_area / solid - 1;
  e.volume_fraction = solid / enclosed_area;
  return e;
}

VoidRatio cell_void_ratio(const Assembly &a)
{
  if (!a.periodic())
    throw std::logic_error("cell_void_ratio: the assembly is not periodic");
  double vf = 0, v0 = 0;
  for (int g = 0; g < a.n_grains(); ++g)
    vf += a.grain(g).area;
  for (const Contact &c : a.contacts())
    v0 += c.area;
  return void_ratio(std::abs(a.cell().determinant()), vf, v0);
}

VoidRatio void_ratio(const Assembly &a, const std::vector<int> &grains, double enclosed_area)
{
  std::vector<char> member(a.n_grains(), 0);
  double            vf = 0, v0 = 0;
  for (int g : grains)
    {
      member.at(g) = 1;
      vf += a.grain(g).area;
    }
  for (const Contact &c : a.contacts())
    if (member[c.key.i] && member[c.key.j])
      v0 += c.area;
  return void_ratio(enclosed_area, vf, v0);
}

RveReference make_rve_reference(const Assembly       &a,
                                const Vec2           &center,
                                double                diameter,
                                const ContourOptions &options)
{
  RveReference r;
  r.center        = center;
  r.diameter      = diameter;
  r.contour       = select_rve(a, center, diameter, options);
  r.configuration = grain_configuration(a);
  return r;
}

RveState rve_state(const Assembly       &a,
                   const RveReference   &reference,
                   double                initial_coordination,
                   const ContourOptions &options)
{
  const std::vector<int> &grains = reference.contour.grains;
  if (grains.empty())
    throw std::invalid_argument("rve_state: the RVE has no grains");
  RveState         s;
  const RveContour now = rve_contour(a, grains, reference.center, options);
  s.volume             = now.volume;
  s.stress             = branch_vector_stress(a, grains, now.volume);
  s.displacement_gradient =
      contour_displacement_gradient(reference.contour, reference.configuration, a);
  s.strain       = symmetric_part(s.displacement_gradient);
  s.fabric       = fabric(a, initial_coordination, grains);
  s.coordination = s.fabric.coordination;
  s.sliding_fraction =
      s.fabric.n_ends > 0 ? static_cast<double>(s.fabric.n_sliding_ends) / s.fabric.n_ends : 0.0;
  s.void_ratio = void_ratio(a, grains, now.volume);
  double xi    = 0;
  for (int g : grains)
    xi += a.accumulated_slip()[g];
  s.mean_slip = xi / grains.size();
  return s;
}
} // namespace dem
