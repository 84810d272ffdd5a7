#pragma once
// The sheared block of the sledge tests (test_patch.cc, test_rank_agreement.cc).
#include "load_programme.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>

#include <optional>

namespace fem
{
/// A 1 m × 1 m elastic block under a horizontal body force b_x (λ-ramped), bottom fixed, top
/// u_y = 0 and, with `top_x`: u_x = top_x prescribed uniformly, otherwise with `sledge` its
/// u_x tied to the top-left corner's (TieCondition), otherwise u_x = 0. The reaction reported
/// is the x-force on the top.
inline LoadProgramme sheared_block(const bool sledge, const std::optional<double> top_x)
{
  LoadProgramme lp;
  lp.name             = "sheared block";
  lp.make_coarse_grid = [](dealii::Triangulation<2, 2> &tria) {
    dealii::GridGenerator::subdivided_hyper_rectangle(
        tria, {4, 5}, dealii::Point<2>(0., 0.), dealii::Point<2>(1., 1.), true);
  };
  lp.reaction_boundary  = 3;
  lp.reaction_component = 0;
  Stage st;
  st.name = "shear";
  st.dirichlet.push_back({2, std::nullopt, true, true, [](const dealii::Point<2> &, double) {
                            return dealii::Tensor<1, 2>();
                          }});
  const double ux = top_x.value_or(0.);
  st.dirichlet.push_back({3,
                          std::nullopt,
                          !sledge || top_x.has_value(),
                          true,
                          [ux](const dealii::Point<2> &, double l) {
                            dealii::Tensor<1, 2> u;
                            u[0] = l * ux;
                            return u;
                          }});
  if (sledge && !top_x)
    st.ties.push_back({3, 0, dealii::Point<2>(0., 1.)});
  st.body_force = [](const dealii::Point<2> &, double l) {
    dealii::Tensor<1, 2> b;
    b[0] = l * 1e5;
    return b;
  };
  lp.stages.push_back(st);
  return lp;
}
} // namespace fem
