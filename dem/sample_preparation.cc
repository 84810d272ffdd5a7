#include "sample_preparation.h"

#include "homogenization.h"
#include "packing.h"
#include "polygon.h"

#include <random>
#include <sstream>

namespace dem
{
void PeriodicPreparationParameters::validate(double friction) const
{
  check_range("shrink_factor", shrink_factor, 0, 1, true, false);
  check_range("pressure", pressure, 0, std::numeric_limits<double>::infinity(), true, true);
  check_range("preparation_friction", preparation_friction, 0, friction);
  check_range("rotation_disorder", rotation_disorder, 0, M_PI);
  relaxation.validate();
  servo.validate();
}

double periodic_void_ratio(const Assembly &a)
{
  double solid = 0, overlap = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    solid += a.grain(i).area;
  for (const Contact &c : a.contacts())
    overlap += c.area;
  return std::abs(a.cell().determinant()) / (solid - overlap) - 1;
}

PreparedSample prepare_periodic_sample(const VoronoiTessellation          &tess,
                                       const SimulationParameters         &parameters,
                                       const PeriodicPreparationParameters &prep)
{
  parameters.validate();
  prep.validate(parameters.contact.friction);

  // Shrink and turn every grain; a grain whose turn makes it overlap a neighbour (or a
  // periodic image of one) is left unturned, which cannot overlap since the shrunk,
  // unturned cells are disjoint.
  const int           n = static_cast<int>(tess.cells.size());
  std::vector<double> angle(n);
  std::mt19937_64     rng(prep.seed);
  for (double &a : angle)
    a = prep.rotation_disorder * (2 * (static_cast<double>(rng() >> 11) * 0x1.0p-53) - 1);
  auto shaped = [&](int i) {
    const Mat2        r = rotation(angle[i]);
    const Vec2        c = centroid(tess.cells[i]);
    std::vector<Vec2> v;
    for (const Vec2 &x : tess.cells[i])
      v.push_back(c + prep.shrink_factor * (r * (x - c)));
    return v;
  };
  VoronoiTessellation shrunk = tess;
  for (int i = 0; i < n; ++i)
    shrunk.cells[i] = shaped(i);
  ConvexOverlap ov;
  for (bool changed = true; changed;)
    {
      changed = false;
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
          for (int kx = -1; kx <= 1; ++kx)
            for (int ky = -1; ky <= 1; ++ky)
              {
                std::vector<Vec2> b = shrunk.cells[j];
                for (Vec2 &x : b)
                  x += Vec2(kx * tess.width, ky * tess.height);
                const auto &a = shrunk.cells[i];
                const int   na = static_cast<int>(a.size()), nb = static_cast<int>(b.size());
                if (!bounding_boxes_overlap(a.data(), na, b.data(), nb) ||
                    !intersect_convex(a.data(), na, b.data(), nb, ov))
                  continue;
                for (int g : {i, j})
                  if (angle[g] != 0)
                    {
                      angle[g]        = 0;
                      shrunk.cells[g] = shaped(g);
                      changed         = true;
                    }
              }
    }
  SimulationParameters p_prep  = parameters;
  p_prep.contact.friction      = prep.preparation_friction;
  Assembly            a        = make_periodic_packing(shrunk, p_prep);
  PeriodicCellControl control(a, prep.servo);
  const Mat2          target = -prep.pressure * Mat2::Identity();
  control.set_stress_target(target);

  std::ostringstream protocol;
  protocol << "periodic route: " << tess.cells.size() << " Voronoi grains (cell size "
           << tess.cell_size << " m) shrunk by " << prep.shrink_factor
           << " and turned by up to " << prep.rotation_disorder << " rad (seed " << prep.seed
           << "), isotropic servo compression to " << prep.pressure << " Pa with mu_prep = "
           << prep.preparation_friction << ", relaxed";

  RelaxationResult r = relax(a, control, prep.relaxation);
  long             steps = r.steps;
  if (!r.converged)
    throw std::runtime_error("sample preparation (compression with mu_prep): " + r.message);
  if (prep.preparation_friction != parameters.contact.friction)
    {
      a.set_parameters(parameters);
      r = relax(a, control, prep.relaxation);
      steps += r.steps;
      if (!r.converged)
        throw std::runtime_error("sample preparation (relaxation with mu restored): " + r.message);
      protocol << "; mu restored to " << parameters.contact.friction << ", relaxed";
    }
  control.reset_reference(a);
  PreparedSample s{a, control, periodic_void_ratio(a), coordination_number(a), steps, true, ""};
  protocol << "; e = " << s.void_ratio << ", coordination " << s.coordination << " after "
           << steps << " steps";
  s.protocol = protocol.str();
  return s;
}
} // namespace dem
