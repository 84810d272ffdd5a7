#pragma once

#include "material.h"

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <deal.II/base/types.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace dealii
{
template <int dim, int spacedim> class Triangulation;
}

namespace fem
{
/// A vector field of position x [m] and the load factor λ ∈ [0, 1] of a stage.
using LoadFunction = std::function<dealii::Tensor<1, 2>(const dealii::Point<2> &x, double lambda)>;

/// Prescribed displacement on a boundary (or at one vertex) during a stage.
struct DirichletCondition
{
  dealii::types::boundary_id      boundary_id = 0;    ///< boundary indicator of the faces
  std::optional<dealii::Point<2>> vertex;             ///< if set: only the vertex at this point [m]
  bool                            constrain_x = true; ///< constrain u_x
  bool                            constrain_y = true; ///< constrain u_y
  LoadFunction                    displacement; ///< displacement since the start of the stage [m]
};

/// Traction on a boundary: total value at load factor λ [Pa].
struct TractionCondition
{
  dealii::types::boundary_id boundary_id = 0;
  LoadFunction               traction;
};

/// Equal displacement along one component on a boundary: every dof of `component` on the
/// faces of `boundary_id` follows the dof of the vertex at `master`, which is free. A rigid
/// platen that translates freely in that direction (a platen on a sledge) ties its u_x.
struct TieCondition
{
  dealii::types::boundary_id boundary_id = 0;
  unsigned int               component   = 0; ///< 0 = x, 1 = y
  dealii::Point<2>           master;          ///< vertex whose dof the others follow [m]
};

/// One stage of a staged loading programme (e.g. confinement, then axial).
struct Stage
{
  std::string                     name;        ///< for logs and CSV
  unsigned int                    n_steps = 1; ///< nominal number of load steps
  std::vector<DirichletCondition> dirichlet;   ///< the constrained boundaries of the stage
  std::vector<TieCondition>       ties;        ///< boundaries moving as one in a component
  std::vector<TractionCondition>  tractions;   ///< total tractions at λ
  LoadFunction                    body_force;  ///< total body force at λ [N/m³]; empty = none
};

/// A boundary-value problem: coarse mesh, initial stress and stages.
struct LoadProgramme
{
  std::string name;
  /// Fills a serial coarse mesh (not refined); boundary ids as the stages use them.
  std::function<void(dealii::Triangulation<2, 2> &)> make_coarse_grid;
  unsigned int                                       global_refinements = 0;
  /// Initial stress at x [Pa] (in equilibrium with the initial loads); empty = zero.
  std::function<Voigt(const dealii::Point<2> &)> initial_stress;
  /// Initial σ_zz at x [Pa] for laws that carry it; empty = zero.
  std::function<double(const dealii::Point<2> &)> initial_stress_zz;
  std::vector<Stage>                              stages;
  dealii::types::boundary_id                      reaction_boundary =
      0;                               ///< boundary whose force and displacement are reported
  unsigned int reaction_component = 1; ///< 0 = x, 1 = y
};

/// Biaxial compression of a W × H specimen (MODEL.md §0: y axial).
struct BiaxialSetup
{
  double       width = 0.05, height = 0.1; ///< [m]
  unsigned int cells_x = 4, cells_y = 8;   ///< coarse cells
  unsigned int global_refinements = 0;
  bool         rough_platens      = true; ///< rough: u_x = 0 on platens; smooth: one point fixed
  /// With rough platens: the top platen rests on a sledge, so it translates sideways as one
  /// rigid body (its u_x equal on the whole platen and free, no horizontal force on it): a
  /// single shear band can then cross the specimen and shift its upper part, as in the
  /// biaxial apparatus of Vardoulakis, Goldscheider & Gudehus (1978), whose sledge is under
  /// the lower platen.
  bool         sledge             = false;
  double       initial_pressure   = 160e3; ///< isotropic initial stress −p0 I [Pa]
  double       confining_pressure = 160e3; ///< confinement of stage 1 [Pa]
  unsigned int confinement_steps  = 0;     ///< 0: no confinement stage
  double       axial_strain       = 0.01;  ///< platen shortening / H, compression positive [-]
  unsigned int axial_steps        = 10;
  double       unit_weight        = 0.; ///< body force −γ e_y [N/m³], ramped in the first stage
};

/// Stage 1 (if confinement_steps > 0): all four sides under pressure ramping
/// from the initial to the confining value, bottom u_y = 0. Stage 2: top
/// platen displaced by −axial_strain·H, lateral pressure held; with `sledge`, the top
/// platen's u_x is tied to that of its left corner in both stages.
/// Boundary ids: 0 left, 1 right, 2 bottom, 3 top (reaction boundary).
LoadProgramme make_biaxial(const BiaxialSetup &setup);

/// Strip footing on a layer: W × H layer, rigid footing of width B centred on top.
struct FootingSetup
{
  double       width = 4., height = 2., footing_width = 1.; ///< [m]
  unsigned int cells_x = 16, cells_y = 8;
  unsigned int global_refinements = 0;
  bool         rough_footing      = true;
  double       unit_weight        = 18e3; ///< γ [N/m³]
  double       surcharge = 10e3; ///< pressure on the surface (and initially on the footing) [Pa]
  double       earth_pressure_coefficient = 1.;   ///< K0 = σ_xx/σ_yy of the geostatic state [-]
  double       footing_displacement       = 0.02; ///< settlement, downward positive [m]
  unsigned int steps                      = 10;
};

/// Geostatic initial stress σ_yy = −q − γ(H − y), σ_xx = K0 σ_yy, in
/// equilibrium with gravity and the surcharge; bottom fixed, sides u_x = 0,
/// footing (boundary id 4) settles. Boundary ids: 0 left, 1 right, 2 bottom,
/// 3 free surface, 4 footing (reaction boundary).
LoadProgramme make_footing(const FootingSetup &setup);
} // namespace fem
