#pragma once
/// The cyclic loading test of the thesis (MODEL.md §8, T7.3; TARGETS.md C1): a dense
/// sample in a frame of four frictionless servo walls, compressed isotropically to p0, then
/// σ1 = p0 held on the top/bottom walls (axis 1 = y) and
/// σ2(t) = p0 + Δσ [1 − cos(π t/t0)]/2 on the left/right walls (axis 2 = x); one cycle = 2 t0.
///
/// Preparation (**choice**, "documented faster preparation"): the thesis's box route of
/// MODEL.md §5 (dem::prepare_dense_box_sample: shrink 0.6, centripetal gravity, cyclic wall
/// loads at pc = 16 kPa, qc = 0.3 pc) with short preparation cycles (`prep_cycle_time`,
/// default 0.01 s instead of t0) and a fixed number of them (`prep_cycles`, default 20)
/// instead of the thousands needed for e = 0.15; then the wall stresses are ramped linearly
/// from pc to p0 over `ramp_time` and held for `settle_time`.
///
/// Strain (MODEL.md §6): the RVE is the set of grains whose centroids lie within
/// `rve_radius` × ℓg of the centre of the frame at the start of the cycles, ℓg = √(mean grain
/// area) (**choice:** the thesis's "10ℓ" with ℓ its grain size; the shrunk grains of the box
/// route are smaller than the Voronoi cell). Its strain is the contour strain
/// (dem::contour_strain) accumulated increment by increment: the contour and the reference
/// configuration are rebuilt at the start of every cycle (the formula is linear in the grain
/// rotations). Compression positive: ε1 = −ε_yy, ε2 = −ε_xx, γ = ε1 − ε2 (fixed axes).
/// Per cycle N (at its end, σ2 back at p0): γ_N, Φ_N = (Vp − V0)/Vbox = 1/(1 + e) of the
/// whole sample (dem::box_void_ratio), the sliding fraction averaged over the records of
/// the cycle (at the cycle end it is ≈ 0 since the load reverses there), the coordination.

#include "dem/assembly.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace rve
{
/// Parameters of the cyclic test (defaults: MODEL.md §4 and §8).
struct CyclicTestParameters
{
  int           cells             = 24; ///< Voronoi cells along each side
  std::uint64_t seed              = 1;
  double        p0                = 160e3; ///< σ1 and the base of σ2 [Pa]
  double        amplitude         = 0.6;   ///< Δσ/p0, in (0, 1]
  double        t0                = 0.25;  ///< half period [s] (MODEL.md §4 choice)
  int           cycles            = 10;
  double        friction          = 0.25; ///< μ of the cycles; +∞ for the control
  double        rve_radius        = 10;   ///< RVE radius in units of ℓg
  int           records_per_cycle = 40;   ///< points of the hysteresis loops per cycle
  // Preparation.
  double prep_cycle_time = 0.01; ///< period of the preparation's wall-load cycles [s]
  int    prep_cycles     = 20;   ///< number of preparation cycles
  double ramp_time       = 0.05; ///< ramp of the wall stresses from pc to p0 [s]
  double settle_time     = 0.05; ///< hold at p0 before the cycles [s]
  // Integration of the cycles (MODEL.md §4). The preparation always runs the thesis's Gear
  // (c0 = 3/16) at dt = 2.5 µs = ts/10 with the Sutherland–Hodgman clip; the cycles may
  // take another integrator, dt and clip (**choice**, cyclic_bench's comparison with the
  // thesis's integration on the same sample decides where that is allowed).
  std::string integrator = "gear";               ///< gear, gear-3/20 or verlet
  double      time_step  = 2.5e-6;               ///< dt of the cycles [s], (0, 1e-4]
  std::string clip       = "sutherland-hodgman"; ///< or "walk" (dem/polygon_intersection.h)

  /// Throws dem::ParameterError naming the first parameter outside its range.
  void validate() const;
};

/// A prepared frame sample at p0.
struct CyclicSample
{
  bool          ok = false;
  std::string   message;
  dem::Assembly assembly;
  double        void_ratio      = 0;
  double        volume_fraction = 0;
  long          steps           = 0;
  double        wall_time       = 0; ///< [s]
  std::string   protocol;
};

/// Prepares the sample (see the header comment). Never throws for numerical trouble.
CyclicSample prepare_cyclic_sample(const CyclicTestParameters &parameters);

/// One cycle's summary.
struct CycleRecord
{
  int    n                = 0; ///< cycle number, 1 …
  double gamma            = 0; ///< γ_N = ε1 − ε2, compression positive [-]
  double eps1             = 0;
  double eps2             = 0;
  double volume_fraction  = 0; ///< Φ_N
  double sliding_fraction = 0; ///< mean n_s over the cycle's records
  double coordination     = 0;
  /// Grain–grain contacts that appeared / disappeared between consecutive records of the
  /// cycle (records_per_cycle per cycle; a contact that opens and closes between two records
  /// is not seen). With μ = ∞ these are the only irreversible events left: a contact that
  /// opens loses its tangential spring (MODEL.md §2).
  int contacts_made = 0;
  int contacts_lost = 0;
};

/// A point of a hysteresis loop.
struct LoopPoint
{
  int    n      = 0; ///< cycle
  double time   = 0; ///< since the start of the cycles [s]
  double sigma2 = 0; ///< applied lateral stress [Pa]
  double q      = 0; ///< (σ1 − σ2), compression positive [Pa]
  double eps1 = 0, eps2 = 0, gamma = 0;
};

/// Result of the cycles.
struct CyclicRun
{
  bool                     ok = false;
  std::string              message;
  int                      rve_grains      = 0;
  double                   rve_diameter    = 0; ///< [m]
  double                   grain_size      = 0; ///< ℓg [m]
  long                     steps           = 0;
  double                   wall_time       = 0; ///< of the cycles only [s]
  double                   cycles_per_hour = 0;
  std::vector<CycleRecord> cycles;
  std::vector<LoopPoint>   loops;
};

/// The state of a run at the end of a cycle: everything run_cycles needs to continue
/// exactly as the uninterrupted run would (the cycles after it bit for bit).
struct CyclicRunState
{
  CyclicRun        run;            ///< the cycles and loop points so far (ok false, steps so far)
  dem::Assembly    assembly;       ///< at the end of cycle run.cycles.size()
  long             step       = 0; ///< steps of the cycles so far (the load's clock)
  double           eps1_total = 0; ///< accumulated contour strains
  double           eps2_total = 0;
  dem::Vec2        centre     = dem::Vec2::Zero(); ///< of the RVE, fixed at the start
  std::vector<int> grains;                         ///< of the RVE, fixed at the start

  int cycles_done() const { return static_cast<int>(run.cycles.size()); }
};

/// Mid-run states of run_cycles (for runs longer than a session).
struct CyclicCheckpoints
{
  int every = 0; ///< cycles between calls of `save` (0: none)
  /// Called with the state after every `every`-th cycle (not after the last one).
  std::function<void(const CyclicRunState &)> save;
  /// When set, the run continues from this state instead of starting from the sample. It
  /// must be a state of a run of the same sample and parameters (the caller's key decides
  /// that); the assembly's parameters are those of the run already.
  const CyclicRunState *resume = nullptr;
};

/// Runs parameters.cycles cycles on a copy of the prepared sample with μ = parameters.friction.
/// Never throws for numerical trouble (ok = false with the message and the cycles so far).
/// `on_cycle`, when set, is called after every cycle with its record (e.g. for a progress
/// line; it must not depend on the results for determinism). With `checkpoints`, states are
/// handed out every `every` cycles, and a run resumed from one continues bit for bit as the
/// run that saved it (its wall time is the sum over the sessions). Throws
/// std::invalid_argument for a resume state with as many cycles as asked or more.
CyclicRun run_cycles(const CyclicSample                             &sample,
                     const CyclicTestParameters                     &parameters,
                     const std::function<void(const CycleRecord &)> &on_cycle    = {},
                     const CyclicCheckpoints                        &checkpoints = {});

/// σ2(t) = p0 + Δσ [1 − cos(π t/t0)]/2 (MODEL.md §8) [Pa].
double cyclic_lateral_stress(double p0, double delta_sigma, double t0, double t);
} // namespace rve
