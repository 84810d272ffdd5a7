#pragma once
/// Void ratio of a sample or an RVE (MODEL.md §5) and the homogenised state of an RVE
/// (MODEL.md §6): stress, contour strain, fabric, coordination, sliding, void ratio.

#include "contour_strain.h"
#include "fabric.h"
#include "rve_selection.h"

#include <vector>

namespace dem
{
/// Areas entering the void ratio e = Vt/(Vf − V0) − 1 (MODEL.md §5).
struct VoidRatio
{
  double enclosed_area   = 0; ///< Vt [m²]
  double grain_area      = 0; ///< Vf, Σ particle areas [m²]
  double overlap_area    = 0; ///< V0, Σ overlap areas of the counted contacts [m²]
  double void_ratio      = 0; ///< e = Vt/(Vf − V0) − 1 [-]
  double volume_fraction = 0; ///< (Vf − V0)/Vt = 1/(1 + e) [-]
};

/// e from its three areas; throws std::invalid_argument unless Vt > 0 and Vf > V0.
VoidRatio void_ratio(double enclosed_area, double grain_area, double overlap_area);

/// Void ratio of a periodic cell: Vt = |det H|, Vf over all grains, V0 over all contacts.
/// Throws std::logic_error for a non-periodic assembly.
VoidRatio cell_void_ratio(const Assembly &a);

/// Void ratio of the grains `grains` of a inside the area enclosed_area (e.g. the volume
/// of their contour): Vf over those grains, V0 over the contacts between two of them
/// (**choice**: overlaps with grains outside the set are not inside their union and are
/// not subtracted).
VoidRatio void_ratio(const Assembly &a, const std::vector<int> &grains, double enclosed_area);

/// A fixed RVE: its grains, centre and the contour and configuration at the reference
/// instant from which strains are measured.
struct RveReference
{
  Vec2               center   = Vec2::Zero(); ///< x0 [m]
  double             diameter = 0;            ///< d [m]
  RveContour         contour;                 ///< at the reference configuration
  GrainConfiguration configuration;           ///< all grains at the reference instant
};

/// RVE of diameter d around center at the current state of a (MODEL.md §6).
RveReference make_rve_reference(const Assembly       &a,
                                const Vec2           &center,
                                double                diameter,
                                const ContourOptions &options = ContourOptions());

/// Homogenised state of an RVE at the current configuration.
struct RveState
{
  double volume = 0; ///< current V, area enclosed by the contour of the same grains [m²]
  /// σ = (1/V) Σ_grains Σ_contacts ℓ ⊗ f over the RVE grains, wall contacts included
  /// (thesis Eq. (5.9)), tension positive [Pa].
  Mat2 stress = Mat2::Zero();
  /// F of the reference contour from the reference configuration (thesis Eq. (5.18)) [-].
  Mat2      displacement_gradient = Mat2::Zero();
  Mat2      strain                = Mat2::Zero(); ///< sym F, tension positive [-]
  Fabric    fabric;                               ///< over the contacts of the RVE grains
  double    coordination     = 0;                 ///< N, contact ends per RVE grain [-]
  double    sliding_fraction = 0; ///< n_s, sliding fraction of those contact ends [-]
  VoidRatio void_ratio;           ///< of the RVE grains inside the current contour
  double    mean_slip = 0;        ///< mean accumulated slip ξ of the RVE grains [m]
};

/// State of the RVE `reference` at the current state of a; N0 = initial_coordination.
RveState rve_state(const Assembly       &a,
                   const RveReference   &reference,
                   double                initial_coordination,
                   const ContourOptions &options = ContourOptions());
} // namespace dem
