#pragma once
/// Representative volume elements inside an assembly (MODEL.md §6, thesis Sect. 5.1):
/// the grains whose centroids lie within d/2 of a point x0, and their contour.
///
/// Contour (**choice**): the outer boundary of the union of the RVE polygons. Each edge
/// of an RVE grain is cut into the pieces not covered by any other RVE polygon. Whether a
/// part is covered is decided with the other polygon enlarged by a tolerance τ
/// (`ContourOptions::tolerance` times the mean equal-area radius), so that edges shared
/// by two grains of a perfect packing (equal up to rounding) disappear from both grains;
/// the cuts themselves are placed at the exact vertices and boundary crossings. A piece
/// of boundary along which two grains have collinear edges of the same direction (both
/// outer) is kept by the grain listed first. The pieces are chained end to start into
/// closed loops; at every junction both pieces are snapped to one point (the intersection
/// of their lines, or the midpoint of the gap when they are nearly parallel), so each loop
/// is an exactly closed polygon. Counter-clockwise loops are outer boundaries; clockwise
/// loops bound pores inside the RVE and are dropped, so V is the area enclosed by the
/// contour, pores included (as Vt of MODEL.md §5). Since every loop is closed,
/// Σ_β x^β ⊗ N^β = V I holds to rounding (x^β the segment midpoint), the property behind
/// the identity of MODEL.md §6.

#include "assembly.h"

#include <vector>

namespace dem
{
/// One straight piece β of the contour, at the configuration it was built for.
struct ContourSegment
{
  int  owner  = 0;            ///< grain α owning the segment (assembly index)
  Vec2 start  = Vec2::Zero(); ///< first end point, counter-clockwise along the loop [m]
  Vec2 end    = Vec2::Zero(); ///< second end point [m]
  Vec2 arm    = Vec2::Zero(); ///< ℓ^β = midpoint − x^α [m]
  Vec2 normal = Vec2::Zero(); ///< N^β: outward unit normal times the length [m]
};

/// Contour of a set of grains (thesis Sect. 5.1). Coordinates are unwrapped: in a
/// periodic cell every grain is taken at its image nearest to the RVE centre.
struct RveContour
{
  std::vector<int>            grains;      ///< assembly indices of the RVE grains, ascending
  std::vector<Vec2>           positions;   ///< centroid x^α of each RVE grain (unwrapped) [m]
  std::vector<ContourSegment> segments;    ///< pieces of the outer loops, loop by loop
  double                      volume  = 0; ///< V, area enclosed by the outer loops [m²]
  int                         n_loops = 0; ///< outer loops (1 for a connected RVE)
  int                         n_holes = 0; ///< clockwise loops (pores) dropped
};

/// Tolerances of the contour construction, relative to the mean equal-area radius R of
/// the RVE grains.
struct ContourOptions
{
  double tolerance = 1e-9; ///< τ/R: distance within which an edge counts as covered
  double max_gap   = 1e-4; ///< largest end-to-start gap closed when chaining, in units of R
};

/// Contour of the given polygons (convex, counter-clockwise, world coordinates as they
/// should appear in the contour) with centroids `centroids`; `grains` are the indices
/// stored as owners. Throws std::runtime_error when a piece finds no successor within
/// max_gap (an open contour) and std::invalid_argument for inconsistent sizes.
RveContour build_rve_contour(const std::vector<int>               &grains,
                             const std::vector<std::vector<Vec2>> &polygons,
                             const std::vector<Vec2>              &centroids,
                             const ContourOptions                 &options = ContourOptions());

/// Contour of the grains `grains` of an assembly at its current configuration. In a
/// periodic cell each grain is unwrapped to its image nearest to `center` [m].
RveContour rve_contour(const Assembly         &a,
                       const std::vector<int> &grains,
                       const Vec2             &center,
                       const ContourOptions   &options = ContourOptions());

/// Grains whose centroids lie within diameter/2 of center (minimum image in a periodic
/// cell), ascending (MODEL.md §6) [m].
std::vector<int> grains_within(const Assembly &a, const Vec2 &center, double diameter);

/// RVE of MODEL.md §6 at the current configuration: grains_within and their contour.
RveContour select_rve(const Assembly       &a,
                      const Vec2           &center,
                      double                diameter,
                      const ContourOptions &options = ContourOptions());

/// Image of the point x nearest to `center` in the periodic cell (x itself otherwise) [m].
Vec2 nearest_image(const Assembly &a, const Vec2 &x, const Vec2 &center);
} // namespace dem
