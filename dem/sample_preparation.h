#pragma once
/// Sample preparation by the periodic route (MODEL.md §5, our choice for RVEs): shrink
/// each Voronoi grain about its centroid, servo-compress the periodic cell isotropically to
/// p0 with a preparation friction μ_prep ≤ μ, relax, restore μ, relax again.

#include "periodic_cell.h"
#include "voronoi_packing.h"

#include <cstdint>
#include <string>

namespace dem
{
struct PeriodicPreparationParameters
{
  double shrink_factor        = 0.6;   ///< linear scale of each grain about its centroid, (0, 1]
  /// Each grain is also turned about its centroid by an angle uniform in ±rotation_disorder
  /// [rad], so that the compressed grains cannot re-tile the perfect packing.
  double        rotation_disorder = M_PI;
  std::uint64_t seed              = 1; ///< seed of the rotations (std::mt19937_64)
  double pressure             = 160e3; ///< p0, compressive [Pa]
  double preparation_friction = 0.25;  ///< μ_prep during the compression, ≤ μ
  /// Relaxation at p0; stress_scale is the tolerance unit (default 1 % of p0 = 1.6 kPa).
  RelaxationCriteria  relaxation{1600.0, 0.01, 0.01, 2e-3, 100, 1000000};
  CellServoParameters servo{160e6, 5e-4, 2.0, 0.0};

  void validate(double friction) const;
};

/// Void ratio of a periodic assembly, e = Vt/(Vf − V0) − 1 with Vt = |det H|, Vf the sum of
/// grain areas and V0 the sum of the overlap areas (MODEL.md §5).
double periodic_void_ratio(const Assembly &a);

/// A prepared periodic sample with its cell control (isotropic stress control at p0) and
/// the record of how it was made.
struct PreparedSample
{
  Assembly            assembly;
  PeriodicCellControl control;
  double              void_ratio   = 0;
  double              coordination = 0;
  long                steps        = 0;
  bool                converged    = false;
  std::string         protocol; ///< human-readable description of the preparation
};

/// Prepares a periodic sample from a tessellation. Throws std::runtime_error with the
/// relaxation message when a stage does not converge.
PreparedSample prepare_periodic_sample(const VoronoiTessellation          &tessellation,
                                       const SimulationParameters         &parameters,
                                       const PeriodicPreparationParameters &preparation);
} // namespace dem
