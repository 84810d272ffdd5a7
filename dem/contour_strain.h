#pragma once
/// Contour strain of an RVE (MODEL.md §6, thesis Eqs. (5.18) and (6.2)):
/// F = (1/V) Σ_β u^β ⊗ N^β with u^β = Δx^α + Δφ^α (−ℓ_y^β, ℓ_x^β) the displacement of
/// the midpoint of segment β under the rigid motion of its grain α, and dε = sym F.
/// The formula is linear in the grain rotations, so it measures increments (small Δφ).
///
/// Identity (MODEL.md §6): when the centroids move affinely, Δx^α = G x^α, and every
/// grain turns by the spin ω = (G₂₁ − G₁₂)/2 of G (here in x, y components), then
/// u^β = G x^β − ε ℓ^β with ε = sym G, and since Σ_β x^β ⊗ N^β = V I on a closed
/// contour, F = G − (1/V) ε S with S = Σ_β ℓ^β ⊗ N^β: rigid grains do not deform.

#include "rve_selection.h"

#include <vector>

namespace dem
{
/// Positions and orientations of all grains of an assembly at one instant, with its
/// periodic cell: the reference of a strain increment.
struct GrainConfiguration
{
  std::vector<Vec2>   positions;    ///< centroids [m]
  std::vector<double> orientations; ///< φ [rad]
  bool                periodic = false;
  Mat2                cell     = Mat2::Identity(); ///< H [m]
};

/// The current configuration of a.
GrainConfiguration grain_configuration(const Assembly &a);

/// F of the contour for grain displacements Δx and rotations Δφ indexed by assembly grain
/// (only the owners of the segments are read) [-].
Mat2 contour_displacement_gradient(const RveContour          &contour,
                                   const std::vector<Vec2>   &displacement,
                                   const std::vector<double> &rotation);

/// F of the contour between the configuration `reference` and the current state of a.
/// In a periodic cell Δx is taken to the nearest image in the current cell, so each grain
/// must have moved less than half a cell [-].
Mat2 contour_displacement_gradient(const RveContour         &contour,
                                   const GrainConfiguration &reference,
                                   const Assembly           &current);

/// dε = sym F between `reference` and the current state of a (tension positive) [-].
Mat2 contour_strain(const RveContour         &contour,
                    const GrainConfiguration &reference,
                    const Assembly           &current);

/// S = Σ_β ℓ^β ⊗ N^β of the contour [m²].
Mat2 contour_arm_moment(const RveContour &contour);

/// Σ_β x^β ⊗ N^β with x^β the segment midpoints; equals V I for a closed contour [m²].
Mat2 contour_position_moment(const RveContour &contour);

/// Displacements Δx (nearest image in the current cell when periodic) and rotations Δφ
/// of every grain from `reference` to the current state of a [m], [rad].
void grain_increments(const GrainConfiguration &reference,
                      const Assembly           &current,
                      std::vector<Vec2>        &displacement,
                      std::vector<double>      &rotation);
} // namespace dem
