#pragma once
/// Assemblies built from Voronoi tessellations (MODEL.md §1, §3, §5): the perfect packing
/// in a box of four walls, and the periodic packing.

#include "assembly.h"
#include "voronoi_packing.h"

namespace dem
{
/// Indices of the four walls of a box, in the order they are added.
enum BoxWall
{
  box_bottom = 0,
  box_top    = 1,
  box_left   = 2,
  box_right  = 3
};

/// How the four walls of a box are driven.
struct BoxOptions
{
  /// Compressive stresses on the walls [Pa]: axial (top/bottom, axis 1 = y) and lateral
  /// (left/right, axis 2 = x). Used by the walls under force control.
  double axial_stress          = 160e3;
  double lateral_stress        = 160e3;
  bool   axial_force_control   = true; ///< false: top/bottom walls at prescribed velocity
  bool   lateral_force_control = true;
  double axial_velocity   = 0; ///< speed of the top wall towards the sample (bottom fixed) [m/s]
  double lateral_velocity = 0; ///< speed of the right wall towards the sample (left fixed) [m/s]
  /// Servo mass of each force-controlled wall as a multiple of the mass of one row of
  /// grains along it (Σ m / √N); the wall then moves like a boundary layer of grains.
  double wall_mass_factor = 1.0;
  /// Viscous damping of the wall motion [1/s]; default: the normal contact damping γn.
  double wall_damping = 4e3;
  /// Clipped pieces smaller than this fraction of ℓ² are dropped (their time scale is far
  /// below dt); 0 keeps every piece. Use box_voronoi_tessellation for a box tiled by whole
  /// cells without slivers.
  double min_area_fraction = 0;

  void validate() const;
};

/// Perfect packing in a box (MODEL.md §5): the cells of the tessellation clipped to
/// [0, W] × [0, H] become the grains (add_clipped_cells); four frictionless walls on the
/// box sides.
Assembly make_box_packing(const VoronoiTessellation  &tessellation,
                          const SimulationParameters &parameters,
                          const BoxOptions           &options);

/// Periodic perfect packing: the cells as grains in the periodic cell diag(W, H).
Assembly make_periodic_packing(const VoronoiTessellation  &tessellation,
                               const SimulationParameters &parameters);

/// Cells of a periodic tessellation each taken once and unwrapped to the image whose
/// centroid lies in [0, W) × [0, H) (MODEL.md §7, thesis §6.2 and Fig. 3.1): a perfect
/// packing of area exactly W·H whose outline is jagged (cells on the sides reach out of the
/// box and leave notches), neither clipped nor walled [m].
std::vector<std::vector<Vec2>> jagged_cells(const VoronoiTessellation &tessellation);

/// The thesis's envelope sample before loading (MODEL.md §7): the jagged_cells as grains,
/// no walls, no periodic cell.
Assembly make_jagged_packing(const VoronoiTessellation  &tessellation,
                             const SimulationParameters &parameters);

/// Clips a convex counter-clockwise polygon to the rectangle [x0, x1] × [y0, y1].
std::vector<Vec2>
clip_to_rectangle(const std::vector<Vec2> &polygon, double x0, double y0, double x1, double y1);

/// Adds the cells of a tessellation clipped to [0, W] × [0, H] as grains (MODEL.md §5 perfect
/// packing, no walls); pieces smaller than min_area_fraction ℓ² are dropped. Returns the
/// number of grains added.
int add_clipped_cells(Assembly                  &assembly,
                      const VoronoiTessellation &tessellation,
                      double                     min_area_fraction = 0);

/// Voronoi tessellation of the seed lattice of `parameters` restricted to the box
/// [0, W] × [0, H] (MODEL.md §1 seeds): the periodic tessellation of the seeds and their
/// mirror images in the box sides on the torus [0, 2W) × [0, 2H), of which the cells of the
/// original seeds are kept; they tile the box exactly with edges on its sides. **Choice**
/// for the biaxial samples: clipping the periodic tessellation to the box leaves slivers
/// (pieces down to 10⁻⁴ ℓ²) whose time scale is far below dt; here every boundary cell is
/// a whole Voronoi cell of its seed.
VoronoiTessellation box_voronoi_tessellation(const VoronoiParameters &parameters);

} // namespace dem
