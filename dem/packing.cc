#include "packing.h"

#include "polygon.h"

#include <cmath>

namespace dem
{
namespace
{
/// Removes repeated and collinear vertices left by clipping at a box side (relative
/// tolerance 10⁻¹² of the squared size), so that the polygon is strictly convex.
std::vector<Vec2> remove_flat_vertices(std::vector<Vec2> v)
{
  double size = 0;
  for (const Vec2 &x : v)
    size = std::max(size, (x - v.front()).norm());
  const double tol = 1e-12 * size * size;
  for (bool changed = true; changed && v.size() >= 3;)
    {
      changed = false;
      for (std::size_t i = 0; i < v.size() && v.size() >= 3; ++i)
        {
          const Vec2 &a = v[(i + v.size() - 1) % v.size()], &b = v[i], &c = v[(i + 1) % v.size()];
          if (cross(b - a, c - b) <= tol)
            {
              v.erase(v.begin() + static_cast<std::ptrdiff_t>(i));
              changed = true;
            }
        }
    }
  return v;
}
} // namespace

void BoxOptions::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("axial_stress", axial_stress, 0, inf, false, true);
  check_range("lateral_stress", lateral_stress, 0, inf, false, true);
  check_range("axial_velocity", axial_velocity, -inf, inf, true, true);
  check_range("lateral_velocity", lateral_velocity, -inf, inf, true, true);
  check_range("wall_mass_factor", wall_mass_factor, 0, inf, true, true);
  check_range("wall_damping", wall_damping, 0, inf, false, true);
  check_range("min_area_fraction", min_area_fraction, 0, 1);
}

std::vector<Vec2>
clip_to_rectangle(const std::vector<Vec2> &polygon, double x0, double y0, double x1, double y1)
{
  const Vec2    box[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  ConvexOverlap ov;
  if (!intersect_convex(polygon.data(), static_cast<int>(polygon.size()), box, 4, ov))
    return {};
  return std::vector<Vec2>(ov.vertices.begin(), ov.vertices.begin() + ov.n_vertices);
}

int add_clipped_cells(Assembly &a, const VoronoiTessellation &tess, double min_area_fraction)
{
  check_range("min_area_fraction", min_area_fraction, 0, 1);
  const double min_area = std::max(1e-12, min_area_fraction) * tess.cell_size * tess.cell_size;
  const double w = tess.width, h = tess.height;
  int          added = 0;
  for (const auto &cell : tess.cells)
    for (int kx = -1; kx <= 1; ++kx)
      for (int ky = -1; ky <= 1; ++ky)
        {
          std::vector<Vec2> shifted(cell);
          for (Vec2 &v : shifted)
            v += Vec2(kx * w, ky * h);
          std::vector<Vec2> part = clip_to_rectangle(shifted, 0, 0, w, h);
          if (part.size() >= 3 && signed_area(part) > min_area)
            part = remove_flat_vertices(part);
          if (part.size() >= 3 && signed_area(part) > min_area)
            {
              a.add_grain(part);
              ++added;
            }
        }
  return added;
}

VoronoiTessellation box_voronoi_tessellation(const VoronoiParameters &parameters)
{
  parameters.validate();
  const double      w     = parameters.cells_x * parameters.cell_size;
  const double      h     = parameters.cells_y * parameters.cell_size;
  std::vector<Vec2> seeds = voronoi_seeds(parameters);
  const std::size_t n     = seeds.size();
  for (std::size_t k = 0; k < n; ++k)
    {
      const Vec2 s = seeds[k];
      seeds.emplace_back(2 * w - s.x(), s.y());
      seeds.emplace_back(s.x(), 2 * h - s.y());
      seeds.emplace_back(2 * w - s.x(), 2 * h - s.y());
    }
  VoronoiTessellation full =
      periodic_voronoi(2 * w, 2 * h, seeds, parameters.cell_size, parameters.merge_tolerance);
  VoronoiTessellation box;
  box.width     = w;
  box.height    = h;
  box.cell_size = parameters.cell_size;
  for (std::size_t k = 0; k < n; ++k)
    {
      std::vector<Vec2> cell = remove_flat_vertices(clip_to_rectangle(full.cells[k], 0, 0, w, h));
      box.seeds.push_back(full.seeds[k]);
      box.cells.push_back(cell);
    }
  return box;
}

Assembly make_box_packing(const VoronoiTessellation  &tess,
                          const SimulationParameters &parameters,
                          const BoxOptions           &options)
{
  options.validate();
  Assembly     a(parameters);
  const double w = tess.width, h = tess.height;
  add_clipped_cells(a, tess, options.min_area_fraction);
  double mass = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    mass += a.grain(i).mass;
  const double row_mass = mass / std::sqrt(static_cast<double>(a.n_grains()));

  auto make_wall = [&](Vec2 n, double s, bool force, double stress, double v) {
    Wall wall;
    wall.normal        = n;
    wall.position      = s;
    wall.control       = force ? WallControl::force : WallControl::velocity;
    wall.velocity      = v;
    wall.target_stress = stress;
    wall.mass          = options.wall_mass_factor * row_mass;
    wall.damping       = options.wall_damping;
    return wall;
  };
  Wall bottom = make_wall(Vec2(0, -1), 0, false, options.axial_stress, 0);
  Wall top    = make_wall(
      Vec2(0, 1), h, options.axial_force_control, options.axial_stress, -options.axial_velocity);
  Wall left  = make_wall(Vec2(-1, 0), 0, false, options.lateral_stress, 0);
  Wall right = make_wall(Vec2(1, 0),
                         w,
                         options.lateral_force_control,
                         options.lateral_stress,
                         -options.lateral_velocity);
  if (options.axial_force_control)
    {
      bottom.control    = WallControl::force;
      top.span_walls[0] = bottom.span_walls[0] = box_left;
      top.span_walls[1] = bottom.span_walls[1] = box_right;
    }
  if (options.lateral_force_control)
    {
      left.control       = WallControl::force;
      left.span_walls[0] = right.span_walls[0] = box_bottom;
      left.span_walls[1] = right.span_walls[1] = box_top;
    }
  a.add_wall(bottom);
  a.add_wall(top);
  a.add_wall(left);
  a.add_wall(right);
  return a;
}

std::vector<std::vector<Vec2>> jagged_cells(const VoronoiTessellation &tess)
{
  std::vector<std::vector<Vec2>> out;
  out.reserve(tess.cells.size());
  for (const std::vector<Vec2> &cell : tess.cells)
    {
      const Vec2        c  = centroid(cell);
      const Vec2        dk = Vec2(std::floor(c.x() / tess.width), std::floor(c.y() / tess.height));
      const Vec2        shift(-dk.x() * tess.width, -dk.y() * tess.height);
      std::vector<Vec2> v(cell);
      for (Vec2 &x : v)
        x += shift;
      out.push_back(std::move(v));
    }
  return out;
}

Assembly make_jagged_packing(const VoronoiTessellation  &tess,
                             const SimulationParameters &parameters)
{
  Assembly a(parameters);
  for (const std::vector<Vec2> &cell : jagged_cells(tess))
    a.add_grain(cell);
  return a;
}

Assembly make_periodic_packing(const VoronoiTessellation  &tess,
                               const SimulationParameters &parameters)
{
  Assembly a(parameters);
  for (const auto &cell : tess.cells)
    a.add_grain(cell);
  Mat2 h  = Mat2::Zero();
  h(0, 0) = tess.width;
  h(1, 1) = tess.height;
  a.set_periodic_cell(h);
  return a;
}
} // namespace dem
