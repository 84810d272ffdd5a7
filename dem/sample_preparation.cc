#include "sample_preparation.h"

#include "homogenization.h"
#include "packing.h"
#include "polygon.h"
#include "rve_analysis.h"

#include <algorithm>
#include <random>
#include <sstream>

namespace dem
{
namespace
{
/// The cells of a tessellation shrunk about their centroids by `shrink` and turned by a
/// random angle in ±rotation (std::mt19937_64 of `seed`). A grain whose turn makes it overlap
/// a neighbour (or, periodic, a periodic image of one) or, in a box, leave [0, W] × [0, H]
/// is left unturned: the shrunk, unturned cells are disjoint and inside.
VoronoiTessellation shrunk_and_turned(const VoronoiTessellation &tess,
                                      double                     shrink,
                                      double                     rotation_range,
                                      std::uint64_t              seed,
                                      bool                       periodic)
{
  const int           n = static_cast<int>(tess.cells.size());
  std::vector<double> angle(n);
  std::mt19937_64     rng(seed);
  for (double &a : angle)
    a = rotation_range * (2 * (static_cast<double>(rng() >> 11) * 0x1.0p-53) - 1);
  auto shaped = [&](int i) {
    const Mat2        r = rotation(angle[i]);
    const Vec2        c = centroid(tess.cells[i]);
    std::vector<Vec2> v;
    for (const Vec2 &x : tess.cells[i])
      v.push_back(c + shrink * (r * (x - c)));
    return v;
  };
  auto outside = [&](const std::vector<Vec2> &v) {
    for (const Vec2 &x : v)
      if (x.x() < 0 || x.y() < 0 || x.x() > tess.width || x.y() > tess.height)
        return true;
    return false;
  };
  VoronoiTessellation out = tess;
  for (int i = 0; i < n; ++i)
    {
      out.cells[i] = shaped(i);
      if (!periodic && outside(out.cells[i]))
        {
          angle[i]     = 0;
          out.cells[i] = shaped(i);
        }
    }
  const int     images = periodic ? 1 : 0;
  ConvexOverlap ov;
  for (bool changed = true; changed;)
    {
      changed = false;
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
          for (int kx = -images; kx <= images; ++kx)
            for (int ky = -images; ky <= images; ++ky)
              {
                std::vector<Vec2> b = out.cells[j];
                for (Vec2 &x : b)
                  x += Vec2(kx * tess.width, ky * tess.height);
                const auto &a  = out.cells[i];
                const int   na = static_cast<int>(a.size()), nb = static_cast<int>(b.size());
                if (!bounding_boxes_overlap(a.data(), na, b.data(), nb) ||
                    !intersect_convex(a.data(), na, b.data(), nb, ov))
                  continue;
                for (int g : {i, j})
                  if (angle[g] != 0)
                    {
                      angle[g]     = 0;
                      out.cells[g] = shaped(g);
                      changed      = true;
                    }
              }
    }
  return out;
}
} // namespace

namespace
{
/// One relaxation stage of the periodic preparation (MODEL.md §5). When it ends in the
/// period-two chatter of a grain under Gear (RelaxationResult::chatter, README "Traps": a
/// light grain locked into an oscillation of two steps at a sliding contact, an artefact of
/// the integrator, not of the packing), the stage continues once from where it stopped with
/// velocity Verlet at the same dt (which does not chatter there, tests/dem/
/// test_relaxation_chatter.cc), and the integrator is then restored; the protocol text says
/// so. Any other failure, or one under Verlet, is returned as it is.
RelaxationResult relax_stage(Assembly                 &a,
                             PeriodicCellControl      &control,
                             const RelaxationCriteria &criteria,
                             const char               *stage,
                             std::ostringstream       &protocol)
{
  const RelaxationResult first = relax(a, control, criteria);
  if (first.converged || !first.chatter || a.parameters().integrator == "verlet")
    return first;
  SimulationParameters p          = a.parameters();
  const std::string    integrator = p.integrator;
  p.integrator                    = "verlet";
  a.set_parameters(p);
  RelaxationResult again = relax(a, control, criteria);
  // back to Gear: its higher derivatives (d[3] … d[5]) were not advanced by Verlet, so they
  // restart from zero, as when the update protocol changes the integrator (relaxation.cc)
  for (MotionState *m : {&a.grain_motion(), &a.wall_motion()})
    for (int j = 3; j < max_derivatives; ++j)
      std::fill(m->d[j].begin(), m->d[j].end(), 0.0);
  p.integrator = integrator;
  a.set_parameters(p);
  again.steps += first.steps;
  if (again.converged)
    protocol << " (" << stage << ": " << integrator << " chattered after " << first.steps
             << " steps, relaxed on with verlet at the same dt)";
  else
    again.message = first.message + "; continued with verlet: " + again.message;
  return again;
}
} // namespace

void PeriodicPreparationParameters::validate() const
{
  check_range("shrink_factor", shrink_factor, 0, 1, true, false);
  check_range("pressure", pressure, 0, std::numeric_limits<double>::infinity(), true, true);
  check_range("preparation_friction", preparation_friction, 0, max_preparation_friction);
  check_range("rotation_disorder", rotation_disorder, 0, M_PI);
  relaxation.validate();
  servo.validate();
}

PreparedSample prepare_periodic_sample(const VoronoiTessellation           &tess,
                                       const SimulationParameters          &parameters,
                                       const PeriodicPreparationParameters &prep)
{
  parameters.validate();
  prep.validate();

  const VoronoiTessellation shrunk =
      shrunk_and_turned(tess, prep.shrink_factor, prep.rotation_disorder, prep.seed, true);
  SimulationParameters p_prep = parameters;
  p_prep.contact.friction     = prep.preparation_friction;
  Assembly            a       = make_periodic_packing(shrunk, p_prep);
  PeriodicCellControl control(a, prep.servo);
  const Mat2          target = -prep.pressure * Mat2::Identity();
  control.set_stress_target(target);

  std::ostringstream protocol;
  protocol << "periodic route: " << tess.cells.size() << " Voronoi grains (cell size "
           << tess.cell_size << " m) shrunk by " << prep.shrink_factor << " and turned by up to "
           << prep.rotation_disorder << " rad (seed " << prep.seed
           << "), isotropic servo compression to " << prep.pressure
           << " Pa with mu_prep = " << prep.preparation_friction << ", relaxed";

  RelaxationResult r     = relax_stage(a, control, prep.relaxation, "compression", protocol);
  long             steps = r.steps;
  if (!r.converged)
    throw std::runtime_error("sample preparation (compression with mu_prep): " + r.message);
  if (prep.preparation_friction != parameters.contact.friction)
    {
      a.set_parameters(parameters);
      r = relax_stage(a, control, prep.relaxation, "mu restored", protocol);
      steps += r.steps;
      if (!r.converged)
        throw std::runtime_error("sample preparation (relaxation with mu restored): " + r.message);
      protocol << "; mu restored to " << parameters.contact.friction << ", relaxed";
    }
  control.reset_reference(a);
  PreparedSample s{
      a, control, cell_void_ratio(a).void_ratio, coordination_number(a), steps, true, ""};
  protocol << "; e = " << s.void_ratio << ", coordination " << s.coordination << " after " << steps
           << " steps";
  s.protocol = protocol.str();
  return s;
}

CentripetalGravity::CentripetalGravity(const Vec2 &centre, double g) : centre_(centre), g_(g)
{
  check_range("gravity", g, 0, std::numeric_limits<double>::infinity(), false, true);
}

void CentripetalGravity::add_forces(const Assembly &a, std::vector<double> &force)
{
  for (int i = 0; i < a.n_grains(); ++i)
    {
      const Vec2 f = -g_ * a.grain(i).mass * (a.position(i) - centre_);
      force[3 * i] += f.x();
      force[3 * i + 1] += f.y();
    }
}

ForceFieldState CentripetalGravity::state() const
{
  ForceFieldState s;
  s.type            = name();
  s.reals["centre"] = {centre_.x(), centre_.y()};
  s.reals["g"]      = {g_};
  return s;
}

void CentripetalGravity::restore(const ForceFieldState &s)
{
  const auto &c = state_reals(s, "centre");
  const auto &g = state_reals(s, "g");
  if (c.size() != 2 || g.size() != 1)
    throw std::runtime_error("malformed state of force field 'centripetal_gravity'");
  centre_ = Vec2(c[0], c[1]);
  g_      = g[0];
}

void BoxPreparationParameters::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("shrink_factor", shrink_factor, 0, 1, true, false);
  check_range("rotation_disorder", rotation_disorder, 0, M_PI);
  check_range("gravity", gravity, 0, inf, false, true);
  check_range("consolidation_time", consolidation_time, 0, inf, false, true);
  check_range("pressure", pressure, 0, inf, true, true);
  check_range("load_amplitude", load_amplitude, 0, 0.4 * pressure, false, true);
  check_range("cycle_time", cycle_time, 0, inf, true, true);
  check_range("target_void_ratio", target_void_ratio, 0, inf, false, true);
  check_range("max_cycles", max_cycles, 0, 1e9);
}

double box_void_ratio(const Assembly &a)
{
  const double width  = a.wall_position(box_left) + a.wall_position(box_right);
  const double height = a.wall_position(box_bottom) + a.wall_position(box_top);
  double       vf = 0, v0 = 0;
  for (int g = 0; g < a.n_grains(); ++g)
    vf += a.grain(g).area;
  for (const Contact &c : a.contacts())
    v0 += c.area;
  return void_ratio(width * height, vf, v0).void_ratio;
}

PreparedBoxSample consolidate_box_sample(const VoronoiTessellation      &tess,
                                         const SimulationParameters     &parameters,
                                         const BoxPreparationParameters &prep)
{
  parameters.validate();
  prep.validate();
  const VoronoiTessellation shrunk =
      shrunk_and_turned(tess, prep.shrink_factor, prep.rotation_disorder, prep.seed, false);
  BoxOptions box;
  box.axial_stress = box.lateral_stress = prep.pressure;
  PreparedBoxSample out{make_box_packing(shrunk, parameters, box), {}, 0, false, {}, ""};
  Assembly         &a = out.assembly;
  a.add_force_field(std::make_unique<CentripetalGravity>(Vec2(0.5 * tess.width, 0.5 * tess.height),
                                                         prep.gravity));
  out.step = a.run(std::lround(prep.consolidation_time / parameters.time_step));
  a.remove_force_fields();
  out.void_ratio = box_void_ratio(a);
  return out;
}

int cycle_box_loads(PreparedBoxSample &out, const BoxPreparationParameters &prep, int cycles)
{
  prep.validate();
  Assembly  &a = out.assembly;
  const long steps_per_cycle =
      std::max(1L, std::lround(prep.cycle_time / a.parameters().time_step));
  int done = 0;
  for (; done < cycles && out.step.ok() && !out.reached_target; ++done)
    {
      for (long k = 0; k < steps_per_cycle && out.step.ok(); ++k)
        {
          const double phase               = 2 * M_PI * (k + 1) / steps_per_cycle;
          const double axial               = prep.pressure + prep.load_amplitude * std::sin(phase);
          const double lateral             = prep.pressure + prep.load_amplitude * std::cos(phase);
          a.wall(box_bottom).target_stress = a.wall(box_top).target_stress = axial;
          a.wall(box_left).target_stress = a.wall(box_right).target_stress = lateral;
          out.step                                                         = a.step();
        }
      out.void_ratio_per_cycle.push_back(box_void_ratio(a));
      out.reached_target = out.void_ratio_per_cycle.back() <= prep.target_void_ratio;
    }
  for (int w : {box_bottom, box_top, box_left, box_right})
    a.wall(w).target_stress = prep.pressure;
  out.void_ratio = box_void_ratio(a);
  std::ostringstream protocol;
  protocol << "box route: " << a.n_grains() << " grains shrunk by " << prep.shrink_factor
           << " and turned by up to " << prep.rotation_disorder << " rad (seed " << prep.seed
           << "), centripetal gravity g = " << prep.gravity << " 1/s^2 for "
           << prep.consolidation_time << " s, " << out.void_ratio_per_cycle.size()
           << " wall-load cycles pc = " << prep.pressure << " Pa, qc = " << prep.load_amplitude
           << " Pa, t0 = " << prep.cycle_time << " s; e = " << out.void_ratio
           << (out.reached_target ? " (target reached)" : " (target not reached)");
  out.protocol = protocol.str();
  return done;
}

PreparedBoxSample prepare_dense_box_sample(const VoronoiTessellation      &tess,
                                           const SimulationParameters     &parameters,
                                           const BoxPreparationParameters &prep)
{
  PreparedBoxSample out = consolidate_box_sample(tess, parameters, prep);
  cycle_box_loads(out, prep, prep.max_cycles);
  return out;
}
} // namespace dem
