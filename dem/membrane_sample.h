#pragma once
/// The sample and boundary of the thesis's envelopes (MODEL.md §7, thesis §6.2): a perfect
/// packing cut from a periodic tessellation with its jagged outline (make_jagged_packing),
/// held by the floppy membrane on all sides (MODEL.md §3, no walls), under stress control
/// throughout: σ1ᶜ (axial, y) and σ2ᶜ (lateral, x) are the membrane's applied stresses.
/// The rigid-body motion of the sample is free; strains are contour strains of the whole
/// sample (MODEL.md §6), whose symmetric part does not see translations and infinitesimal
/// rotations.
///
/// Stresses and strains in the thesis variables of MODEL.md §0 (stress_path.h): p, q, de, dγ
/// compression positive, axis 1 = y.

#include "contour_strain.h"
#include "membrane.h"
#include "stress_path.h"
#include "voronoi_packing.h"

namespace dem
{
/// A jagged perfect packing inside a floppy membrane loaded all around.
struct MembraneSample
{
  Assembly assembly;
  int      membrane_field = -1; ///< index of the membrane in the assembly's force fields

  Membrane       &membrane();
  const Membrane &membrane() const;
  /// Applied (p, q) = ((σ1ᶜ + σ2ᶜ)/2, (σ1ᶜ − σ2ᶜ)/2) of the membrane, compression positive [Pa].
  Vec2 applied_pq() const;
  /// Sets σ1ᶜ = p + q, σ2ᶜ = p − q [Pa].
  void set_applied_pq(const Vec2 &pq);
};

/// The sample of a tessellation: make_jagged_packing and a membrane with `membrane`
/// (default θth = π/4, MODEL.md §4), loaded all around (no unloaded walls).
MembraneSample make_membrane_sample(const VoronoiTessellation  &tessellation,
                                    const SimulationParameters &parameters,
                                    const MembraneParameters   &membrane = MembraneParameters());

/// The same state with friction μ = +∞ (MODEL.md §7 cross-check).
MembraneSample frictionless_clone(const MembraneSample &base);

/// Branch-vector stress of the whole sample (thesis Eq. (5.9), MODEL.md §6) with the
/// membrane loads as its boundary forces: σ = (1/V) [Σ_grains Σ_contacts ℓ ⊗ f +
/// Σ_b (x_b − x_g) ⊗ f_b], V = the area enclosed by the membrane [Pa], tension positive.
/// At equilibrium it equals the applied diag(−σ2ᶜ, −σ1ᶜ); the difference is the moment
/// −(1/V) Σ_g x_g ⊗ F_g of the unbalanced grain forces.
Mat2 membrane_sample_stress(const MembraneSample &sample);

/// Relaxes the sample at its applied stresses (MODEL.md §4) until, at a check every
/// check_interval steps, (i) the fluctuation kinetic energy of the grains in contact is
/// below kinetic_tolerance · V σ_ref²/kn, (ii) the unbalanced-force ratio is below its
/// tolerance and (iii) the stress error max over xx, yy, xy of |σ − σ_applied| of
/// membrane_sample_stress() is below stress_tolerance · σ_ref. **Choice:** the criteria of
/// the periodic cell (periodic_cell.h) with the cell's servo error replaced by (iii), the
/// one measure of equilibrium a stress-controlled sample without a servo has; the
/// fluctuation energy leaves out the free translation of the sample (its free rotation is
/// damped by γb and carries no strain). A membrane status other than ok or flipping
/// (detached, degenerate, trace_failed) ends it unconverged with the membrane's message; a
/// flipping membrane may still converge (as in dem/biaxial_sample.h). **Choice:** a membrane
/// that is re-detected and still reports flipping after flip_hold_steps of the relaxation
/// is held (frozen) at its current point set from there to the end of the relaxation, then
/// released: re-detected for ever, a flipping membrane can keep a sample from settling;
/// held from the start, it cannot follow a rearrangement after a ramp (the runs behind this
/// are in lab/README.md, `rve envelope`).
RelaxationResult relax(MembraneSample &sample, const RelaxationCriteria &criteria);

/// Relaxation steps after which relax() holds a membrane that still flips: 4·10⁵ (1 s, 4 t0),
/// beyond the rearrangements after an axial ramp of the 10×10 samples.
constexpr long flip_hold_steps = 400000;

/// Ramps the applied stresses linearly from the current ones to `target` (p, q) [Pa] over
/// `ramp_time` [s], updating them every `update_interval` steps, then relaxes with
/// `criteria`. The membrane is re-detected as its parameters say (unless it is frozen, as in
/// a probe).
StressRampResult ramp_stress(MembraneSample           &sample,
                             const Vec2               &target,
                             double                    ramp_time,
                             const RelaxationCriteria &criteria,
                             long                      update_interval = 10);

/// The strain gauge of an envelope (MODEL.md §6, §7): the contour of an RVE that takes in
/// every grain of the sample, and the configuration it was built at.
struct ContourGauge
{
  RveContour         contour;
  GrainConfiguration reference;
};

/// The gauge of all grains of `a` at its current configuration.
ContourGauge whole_sample_gauge(const Assembly &a);

/// (de, dγ) of the contour strain dε = sym F from the gauge's reference to the current
/// state of a (MODEL.md §6, compression positive).
Vec2 gauge_strain(const ContourGauge &gauge, const Assembly &a);

/// One probe of an envelope on the membrane sample (MODEL.md §7 steps 2–3, Bardet): a clone
/// of `base` with its membrane point set frozen (MODEL.md §3) is loaded by (dp, dq) =
/// |dσ|(cos θ, sin θ) of applied membrane stresses over ramp_time, relaxed, and dε recorded;
/// then unloaded to the base stresses over ramp_time, relaxed, and dεᵖ recorded; strains by
/// `gauge` (built at the base state). The recorded dσ is the applied increment (exact by
/// construction, no servo); stress_error_load/unload are the stress errors (iii) of relax().
/// theta = NaN gives the null probe (dσ = 0, same ramps), whose strains are the drift of
/// the base state.
ProbeResult probe_direction(const MembraneSample  &base,
                            const ContourGauge    &gauge,
                            double                 theta,
                            const ProbeParameters &p);
} // namespace dem
