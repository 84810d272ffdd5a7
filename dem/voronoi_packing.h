#pragma once
/// Periodic Voronoi tessellations as grain packings (MODEL.md §1): a square lattice
/// of side ℓ with one random seed per lattice cell, uniform in a centred square of
/// side a; the Voronoi cells of the seeds on the torus [0, W) × [0, H) are the grains
/// (volume fraction exactly 1, "perfect packing").
///
/// Construction (STACK.md, CGAL 5.5): the seeds are wrapped into the domain and
/// replicated periodically in a band around it; a plain CGAL Delaunay_triangulation_2
/// of the band gives the Voronoi cells of the central seeds as the circumcentres of
/// their incident Delaunay triangles. The band is widened until the circumcircle of
/// every triangle incident to a central seed lies inside it, so any a (also a ≫ ℓ)
/// and any nx, ny ≥ 1 give the exact periodic cells.
///
/// Degeneracies: periodic Voronoi vertices at most merge_tolerance·ℓ apart are merged
/// into one vertex (their mean) in every cell that uses them, so the cells still tile
/// the torus exactly. For a = 0 the four seeds around each lattice corner are
/// co-circular and the cells become exact squares with 4 edges; for 0 < a ≪ ℓ the
/// near-duplicate vertices (a few a apart) merge as long as a ≲ merge_tolerance·ℓ.

#include "types.h"

#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

namespace dem
{
/// Parameters of the Voronoi packing generator (MODEL.md §1 and its Table T3.1 default ℓ).
struct VoronoiParameters
{
  int    cells_x   = 10;   ///< lattice cells along x, nx (domain width W = nx ℓ)
  int    cells_y   = 10;   ///< lattice cells along y, ny (domain height H = ny ℓ)
  double cell_size = 0.01; ///< lattice spacing ℓ [m] (MODEL.md table: 1 cm)
  double disorder = 1.0; ///< a/ℓ: side of the square of random seed positions (0 = square lattice)
  std::uint64_t seed = 1; ///< seed of the std::mt19937_64 drawing the positions
  /// Distance, in units of ℓ, up to which two Voronoi vertices are merged. The default
  /// 1e-9 is far above the rounding error of the circumcentres (≈ 1e-16 W) and far below
  /// the shortest edges of random tessellations (at a = ℓ an edge shorter than 1e-9 ℓ
  /// has probability ≈ 1e-9). 0 merges only identical vertices, so a = 0, whose
  /// co-circular circumcentres differ by rounding, then throws.
  double merge_tolerance = 1e-9;

  /// Throws ParameterError naming the first parameter outside its range:
  /// cells_x, cells_y in [1, 10⁵], cell_size in (0, ∞), disorder in [0, ∞),
  /// merge_tolerance in [0, 10⁻³].
  void validate() const;
};

/// A periodic tessellation of the rectangle [0, W) × [0, H).
struct VoronoiTessellation
{
  double            width     = 0; ///< W [m]
  double            height    = 0; ///< H [m]
  double            cell_size = 0; ///< ℓ [m], the length unit of the statistics
  std::vector<Vec2> seeds;         ///< seed of each cell, wrapped into [0, W) × [0, H) [m]
  /// cells[i]: convex counter-clockwise polygon of seeds[i] in absolute coordinates [m],
  /// unwrapped around the seed (it may reach outside the domain).
  std::vector<std::vector<Vec2>> cells;
  std::size_t n_vertices        = 0; ///< distinct Voronoi vertices on the torus, after merging
  std::size_t n_merged_vertices = 0; ///< Voronoi vertices removed by merging
};

/// Seed positions of MODEL.md §1: seed j·nx + i is ((i + ½)ℓ + (u − ½)a, (j + ½)ℓ + (v − ½)a)
/// wrapped into the domain, with u then v drawn for i fastest, j slowest, each from one
/// std::mt19937_64 output x as (x >> 11)·2⁻⁵³ (bit-identical on every platform) [m].
std::vector<Vec2> voronoi_seeds(const VoronoiParameters &parameters);

/// Periodic Voronoi tessellation of the seed lattice of `parameters` (validated first).
/// Throws std::runtime_error when a cell is not strictly convex and counter-clockwise or
/// has more than max_polygon_vertices vertices (polygon_intersection.h).
VoronoiTessellation generate_voronoi_tessellation(const VoronoiParameters &parameters);

/// Periodic Voronoi tessellation of arbitrary distinct seeds on the torus
/// [0, width) × [0, height) (seeds outside are wrapped). `length_unit` is ℓ, the unit of
/// merge_tolerance and of the statistics. Same checks and exceptions as above; seeds that
/// coincide on the torus throw std::runtime_error.
VoronoiTessellation periodic_voronoi(double                   width,
                                     double                   height,
                                     const std::vector<Vec2> &seeds,
                                     double                   length_unit,
                                     double                   merge_tolerance = 1e-9);

/// Statistics of one tessellation or of several pooled ones (MODEL.md §1, TARGETS.md V1).
struct VoronoiStatistics
{
  std::size_t                n_polygons = 0;  ///< number of cells
  std::size_t                n_vertices = 0;  ///< Σ distinct Voronoi vertices on the torus
  std::map<int, std::size_t> edge_count;      ///< number of cells with k edges
  std::map<int, double>      edge_frequency;  ///< fraction of cells with k edges
  long long                  sum_edges   = 0; ///< Σ edges over the cells
  double                     mean_edges  = 0; ///< Σ edges / n_polygons (6 without merged vertices)
  double                     sum_areas   = 0; ///< Σ cell areas [m²]
  double                     domain_area = 0; ///< Σ W·H [m²]
  double                     area_mean   = 0; ///< mean cell area [ℓ²]
  double area_variance = 0; ///< population variance (1/N) of the cell area [ℓ⁴]

  /// Σ edges required by Euler's formula on the torus, 2 (n_vertices + n_polygons);
  /// equal to 6 n_polygons when no vertex has more than three cells.
  long long expected_sum_edges() const
  {
    return 2 * static_cast<long long>(n_vertices + n_polygons);
  }
};

/// Statistics of one tessellation; the areas are taken in units of its cell_size.
VoronoiStatistics voronoi_statistics(const VoronoiTessellation &tessellation);

/// Pools statistics (edge counts and sums add; area mean and variance combine exactly
/// as if computed over all cells together).
VoronoiStatistics pool_statistics(const std::vector<VoronoiStatistics> &samples);

} // namespace dem
