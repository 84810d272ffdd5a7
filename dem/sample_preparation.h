#pragma once
/// Sample preparation by the periodic route (MODEL.md §5, our choice for RVEs): shrink
/// each Voronoi grain about its centroid, servo-compress the periodic cell isotropically to
/// p0 with a preparation friction μ_prep, relax, restore μ, relax again. μ_prep ≤ μ is
/// MODEL.md §5's route (lower gives denser); μ_prep > μ gives a looser sample (a stated
/// choice beyond MODEL.md, used for the loose sample of TARGETS.md B4, lab/critical_state.h).

#include "packing.h"
#include "periodic_cell.h"
#include "voronoi_packing.h"

#include <cstdint>
#include <string>

namespace dem
{
struct PeriodicPreparationParameters
{
  double shrink_factor = 0.6; ///< linear scale of each grain about its centroid, (0, 1]
  /// Each grain is also turned about its centroid by an angle uniform in ±rotation_disorder
  /// [rad], so that the compressed grains cannot re-tile the perfect packing.
  double        rotation_disorder = M_PI;
  std::uint64_t seed              = 1;     ///< seed of the rotations (std::mt19937_64)
  double        pressure          = 160e3; ///< p0, compressive [Pa]
  /// μ_prep during the compression, in [0, 10]; ≤ μ is MODEL.md §5's route, above μ a
  /// looser sample (header note).
  double preparation_friction = 0.25;
  /// Relaxation at p0; stress_scale is the tolerance unit (default 1 % of p0 = 1.6 kPa).
  RelaxationCriteria  relaxation{1600.0, 0.01, 0.01, 2e-3, 100, 1000000};
  CellServoParameters servo{160e6, 5e-4, 2.0, 4.0};

  /// Throws ParameterError naming the entry and its range.
  void validate() const;
};

/// The largest accepted preparation friction (an upper bound of the range check only).
constexpr double max_preparation_friction = 10.0;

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
PreparedSample prepare_periodic_sample(const VoronoiTessellation           &tessellation,
                                       const SimulationParameters          &parameters,
                                       const PeriodicPreparationParameters &preparation);
/// Centripetal "gravity" of the thesis's preparation (MODEL.md §5): an acceleration −g r
/// towards a centre, force −g m (x − centre) on every grain.
class CentripetalGravity final : public ForceField
{
public:
  CentripetalGravity(const Vec2 &centre, double g);
  std::unique_ptr<ForceField> clone() const override
  {
    return std::make_unique<CentripetalGravity>(*this);
  }
  std::string     name() const override { return "centripetal_gravity"; }
  void            add_forces(const Assembly &assembly, std::vector<double> &force) override;
  ForceFieldState state() const override;
  void            restore(const ForceFieldState &state) override;

private:
  Vec2   centre_;
  double g_; ///< [1/s²]
};

/// The thesis's porous dense samples in walls (MODEL.md §5): grains shrunk about their
/// centroids and turned as in the periodic route, consolidated by centripetal gravity inside four
/// servo walls at pc, then the wall loads cycled, [pc + qc sin(2πt/t0)] on the horizontal and [pc +
/// qc cos(2πt/t0)] on the vertical walls, until the void ratio reaches its target or max_cycles is
/// reached.
struct BoxPreparationParameters
{
  double shrink_factor     = 0.6;  ///< linear scale of each grain about its centroid
  double rotation_disorder = M_PI; ///< grains turned by up to ± this [rad] (undone on overlap)
  std::uint64_t seed       = 1;    ///< seed of the turns
  double        gravity    = 1e4;  ///< g of the consolidation [1/s²]
  double        consolidation_time = 0.02;  ///< duration of the gravity consolidation [s]
  double        pressure           = 16e3;  ///< pc [Pa]
  double        load_amplitude     = 4.8e3; ///< qc < 0.4 pc [Pa]
  double        cycle_time         = 0.25;  ///< t0 [s] (MODEL.md §4 choice)
  double        target_void_ratio  = 0.15;
  int           max_cycles         = 1000;

  void validate() const;
};

/// A box sample with its per-cycle record.
struct PreparedBoxSample
{
  Assembly            assembly;
  std::vector<double> void_ratio_per_cycle; ///< e after each load cycle
  double              void_ratio     = 0;   ///< final e
  bool                reached_target = false;
  StepResult          step; ///< failure of the integration, if any
  std::string         protocol;
};

/// Void ratio of a box sample: Vt = the area between its four walls (packing.h order).
double box_void_ratio(const Assembly &a);

/// First stage of the box preparation: the shrunk and turned grains in four force-controlled
/// walls at pc, consolidated by centripetal gravity for consolidation_time (no load cycles).
PreparedBoxSample consolidate_box_sample(const VoronoiTessellation      &tessellation,
                                         const SimulationParameters     &parameters,
                                         const BoxPreparationParameters &preparation);

/// Second stage: up to `cycles` more wall-load cycles on `sample` (appending to its
/// void_ratio_per_cycle), stopping early at the target void ratio or a failed step; the
/// walls end at pc and the protocol is updated. Returns the number of cycles run.
int cycle_box_loads(PreparedBoxSample              &sample,
                    const BoxPreparationParameters &preparation,
                    int                             cycles);

/// Runs the thesis's box preparation from a tessellation tiling the box
/// (box_voronoi_tessellation): consolidate_box_sample(), then cycle_box_loads() with
/// max_cycles. Walls are force-controlled (packing.h BoxOptions defaults).
PreparedBoxSample prepare_dense_box_sample(const VoronoiTessellation      &tessellation,
                                           const SimulationParameters     &parameters,
                                           const BoxPreparationParameters &preparation);
} // namespace dem
