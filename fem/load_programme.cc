#include "load_programme.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>

#include <cmath>

namespace fem
{
using dealii::Point;
using dealii::Tensor;

namespace
{
Tensor<1, 2> vec(const double x, const double y)
{
  Tensor<1, 2> t;
  t[0] = x;
  t[1] = y;
  return t;
}

LoadFunction zero()
{
  return [](const Point<2> &, double) { return Tensor<1, 2>(); };
}
} // namespace

LoadProgramme make_biaxial(const BiaxialSetup &s)
{
  LoadProgramme lp;
  lp.name             = "biaxial";
  lp.make_coarse_grid = [s](dealii::Triangulation<2, 2> &tria) {
    dealii::GridGenerator::subdivided_hyper_rectangle(
        tria, {s.cells_x, s.cells_y}, Point<2>(0., 0.), Point<2>(s.width, s.height), true);
  };
  lp.global_refinements = s.global_refinements;
  const double p0       = s.initial_pressure;
  lp.initial_stress     = [p0](const Point<2> &) { return Voigt{{-p0, -p0, 0.}}; };
  lp.initial_stress_zz  = [p0](const Point<2> &) { return -p0; };
  lp.reaction_boundary  = 3;
  lp.reaction_component = 1;

  auto platen = [&s](const dealii::types::boundary_id id, const bool constrain_y, LoadFunction u) {
    std::vector<DirichletCondition> c;
    if (s.rough_platens && s.sledge && id == 3)
      {
        if (constrain_y)
          c.push_back({id, std::nullopt, false, true, u});
      }
    else if (s.rough_platens)
      c.push_back({id, std::nullopt, true, constrain_y, u});
    else if (constrain_y)
      c.push_back({id, std::nullopt, false, true, u});
    return c;
  };
  auto pressure_on_sides = [](const std::function<double(double)> &p, const bool on_top) {
    std::vector<TractionCondition> t;
    t.push_back({0, [p](const Point<2> &, double l) { return vec(p(l), 0.); }});
    t.push_back({1, [p](const Point<2> &, double l) { return vec(-p(l), 0.); }});
    if (on_top)
      t.push_back({3, [p](const Point<2> &, double l) { return vec(0., -p(l)); }});
    return t;
  };
  const double gamma = s.unit_weight;

  if (s.confinement_steps > 0)
    {
      Stage st;
      st.name      = "confinement";
      st.n_steps   = s.confinement_steps;
      st.dirichlet = platen(2, true, zero());
      for (auto &c : platen(3, false, zero()))
        st.dirichlet.push_back(c);
      const double pc = s.confining_pressure;
      st.tractions    = pressure_on_sides([p0, pc](double l) { return p0 + l * (pc - p0); }, true);
      st.body_force   = [gamma](const Point<2> &, double l) { return vec(0., -gamma * l); };
      lp.stages.push_back(st);
    }
  {
    Stage st;
    st.name         = "axial";
    st.n_steps      = s.axial_steps;
    st.dirichlet    = platen(2, true, zero());
    const double du = -s.axial_strain * s.height;
    for (auto &c : platen(3, true, [du](const Point<2> &, double l) { return vec(0., l * du); }))
      st.dirichlet.push_back(c);
    const double pc = s.confining_pressure;
    st.tractions    = pressure_on_sides([pc](double) { return pc; }, false);
    const bool ramp = s.confinement_steps == 0;
    st.body_force   = [gamma, ramp](const Point<2> &, double l) {
      return vec(0., -gamma * (ramp ? l : 1.));
    };
    lp.stages.push_back(st);
  }
  if (!s.rough_platens)
    for (auto &st : lp.stages)
      st.dirichlet.push_back({2, Point<2>(0., 0.), true, false, zero()});
  if (s.rough_platens && s.sledge)
    for (auto &st : lp.stages)
      st.ties.push_back({3, 0, Point<2>(0., s.height)});
  return lp;
}

LoadProgramme make_footing(const FootingSetup &s)
{
  LoadProgramme lp;
  lp.name             = "footing";
  lp.make_coarse_grid = [s](dealii::Triangulation<2, 2> &tria) {
    dealii::GridGenerator::subdivided_hyper_rectangle(
        tria, {s.cells_x, s.cells_y}, Point<2>(0., 0.), Point<2>(s.width, s.height), true);
    for (const auto &cell : tria.active_cell_iterators())
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == 3 &&
            std::abs(cell->face(f)->center()[0] - 0.5 * s.width) < 0.5 * s.footing_width)
          cell->face(f)->set_boundary_id(4);
  };
  lp.global_refinements = s.global_refinements;
  const double q = s.surcharge, g = s.unit_weight, k0 = s.earth_pressure_coefficient, h = s.height;
  lp.initial_stress = [=](const Point<2> &x) {
    const double syy = -q - g * (h - x[1]);
    return Voigt{{k0 * syy, syy, 0.}};
  };
  lp.initial_stress_zz  = [=](const Point<2> &x) { return k0 * (-q - g * (h - x[1])); };
  lp.reaction_boundary  = 4;
  lp.reaction_component = 1;

  Stage st;
  st.name    = "footing";
  st.n_steps = s.steps;
  st.dirichlet.push_back({2, std::nullopt, true, true, zero()});
  st.dirichlet.push_back({0, std::nullopt, true, false, zero()});
  st.dirichlet.push_back({1, std::nullopt, true, false, zero()});
  const double d = -s.footing_displacement;
  st.dirichlet.push_back({4, std::nullopt, s.rough_footing, true, [d](const Point<2> &, double l) {
                            return vec(0., l * d);
                          }});
  st.tractions.push_back({3, [q](const Point<2> &, double) { return vec(0., -q); }});
  st.body_force = [g](const Point<2> &, double) { return vec(0., -g); };
  lp.stages.push_back(st);
  return lp;
}
} // namespace fem
