#include "biaxial_sample.h"

#include "packing.h"
#include "polygon.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

double fluctuation_kinetic_energy(const Assembly &a)
{
  double mass     = 0;
  Vec2   momentum = Vec2::Zero();
  for (int i = 0; i < a.n_grains(); ++i)
    {
      mass += a.grain(i).mass;
      momentum += a.grain(i).mass * a.velocity(i);
    }
  return mass > 0 ? a.kinetic_energy() - 0.5 * momentum.squaredNorm() / mass : 0.0;
}

void BiaxialOptions::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("confining_pressure", confining_pressure, 0, inf, false, true);
  check_range("wall_mass_factor", wall_mass_factor, 0, inf, true, true);
  check_range("wall_damping", wall_damping, 0, inf, false, true);
  membrane.validate();
}

void CompressionOptions::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("max_steps", static_cast<double>(max_steps), 1, inf, false, true);
  check_range("check_interval", static_cast<double>(check_interval), 1, inf, false, true);
  check_range("stress_tolerance", stress_tolerance, 0, 1, true, false);
  check_range("kinetic_tolerance", kinetic_tolerance, 0, inf, true, true);
}

Membrane &BiaxialSample::membrane()
{
  return dynamic_cast<Membrane &>(assembly.force_field(membrane_field));
}

const Membrane &BiaxialSample::membrane() const
{
  return dynamic_cast<const Membrane &>(assembly.force_field(membrane_field));
}

double BiaxialSample::width() const
{
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = 0; i < assembly.n_grains(); ++i)
    for (const Vec2 &v : assembly.vertices(i))
      {
        lo = std::min(lo, v.x());
        hi = std::max(hi, v.x());
      }
  return hi - lo;
}

double BiaxialSample::height() const
{
  return assembly.wall_position(biaxial_top) + assembly.wall_position(biaxial_bottom);
}

double BiaxialSample::axial_stress() const
{
  return assembly.wall_load(biaxial_top) / width();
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

BiaxialSample make_biaxial_sample(const VoronoiTessellation  &tess,
                                  const SimulationParameters &parameters,
                                  const BiaxialOptions       &options)
{
  options.validate();
  BiaxialSample s{Assembly(parameters), -1, options.confining_pressure};
  Assembly     &a = s.assembly;
  add_clipped_cells(a, tess);
  double mass = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    mass += a.grain(i).mass;
  const double row_mass = mass / std::sqrt(static_cast<double>(std::max(1, a.n_grains())));

  Wall bottom;
  bottom.normal     = Vec2(0, -1);
  bottom.position   = 0;
  bottom.control    = WallControl::velocity;
  bottom.mass       = options.wall_mass_factor * row_mass;
  bottom.damping    = options.wall_damping;
  Wall top          = bottom;
  top.normal        = Vec2(0, 1);
  top.position      = tess.height;
  top.control       = WallControl::force;
  top.target_stress = options.confining_pressure;
  top.target_force  = options.confining_pressure * tess.width;
  a.add_wall(bottom);
  a.add_wall(top);

  MembraneParameters mp = options.membrane;
  mp.axial_stress       = options.confining_pressure;
  mp.lateral_stress     = options.confining_pressure;
  mp.unloaded_walls     = {biaxial_bottom, biaxial_top};
  s.membrane_field      = a.add_force_field(std::make_unique<Membrane>(mp));
  return s;
}

CompressionResult compress_isotropically(BiaxialSample &s, const CompressionOptions &options)
{
  options.validate();
  Assembly         &a = s.assembly;
  CompressionResult r;
  double            mean_area = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    mean_area += a.grain(i).area;
  const int    n      = std::max(1, a.n_grains());
  const double p0     = s.confining_pressure;
  const double energy = n * p0 * p0 * (mean_area / n) / a.parameters().contact.normal_stiffness;
  for (long k = 1; k <= options.max_steps; ++k)
    {
      a.wall(biaxial_top).target_force = p0 * s.width();
      r.step                           = a.step();
      r.steps                          = k;
      if (!r.step.ok())
        {
          r.message = r.step.message;
          break;
        }
      r.membrane_status = s.membrane().status();
      if (r.membrane_status != MembraneStatus::ok && r.membrane_status != MembraneStatus::flipping)
        {
          r.message = s.membrane().message();
          break;
        }
      if (k % options.check_interval != 0)
        continue;
      r.axial_stress   = s.axial_stress();
      r.kinetic_energy = fluctuation_kinetic_energy(a);
      if (std::abs(r.axial_stress - p0) <= options.stress_tolerance * p0 &&
          r.kinetic_energy <= options.kinetic_tolerance * energy)
        {
          r.converged = true;
          r.message   = "isotropic state reached";
          return r;
        }
    }
  r.axial_stress   = s.axial_stress();
  r.kinetic_energy = fluctuation_kinetic_energy(a);
  if (r.message.empty() && r.membrane_status == MembraneStatus::flipping)
    r.message = s.membrane().message();
  if (r.message.empty())
    r.message = "no isotropic equilibrium within " + std::to_string(options.max_steps) +
                " steps: axial stress " + std::to_string(r.axial_stress) + " Pa";
  return r;
}

void start_axial_loading(BiaxialSample &s, double speed)
{
  Assembly &a             = s.assembly;
  Wall     &w             = a.wall(biaxial_top);
  w.control               = WallControl::velocity;
  w.velocity              = -speed;
  MotionState &m          = a.wall_motion();
  m.inv_mass[biaxial_top] = 0;
  m.d[1][biaxial_top]     = -speed;
  for (int k = 2; k < max_derivatives; ++k)
    m.d[k][biaxial_top] = 0;
}
} // namespace dem
