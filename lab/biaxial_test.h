#pragma once
/// The biaxial test of the thesis (MODEL.md §3 "Biaxial test", T4.2; TARGETS.md B1–B3):
/// a perfect Voronoi packing between frictionless walls (top/bottom) with a floppy membrane
/// on the sides, compressed isotropically to p0, then sheared by moving the top wall at a
/// constant speed while the membrane holds σ2 = p0. The packing tiles the box with flat
/// sides (the default) or is cut from a periodic tessellation with its jagged outline (the
/// thesis's; dem::BiaxialOutline, dem/biaxial_sample.h).
///
/// Measured quantities (compression positive, fixed axes 1 = y axial, 2 = x lateral):
/// - ε1 = (h0 − h)/h0 from the wall separation h (h0 at the start of the axial loading);
/// - εv: the contour strain of the whole sample (MODEL.md §6, thesis Eq. (5.18)), summed
///   over the records: between two records dεv = −tr sym F of the contour of all grains
///   built at the first (dem::whole_sample_gauge), so εv follows the grains and never
///   jumps. **Choice:** not the area enclosed by the membrane points (recorded beside it as
///   `eps_v_membrane`, (V0 − V)/V0): the membrane is re-detected every K steps, and on the
///   jagged outline a change of its point set bridges or follows a fjord, which moves V by
///   up to 0.6 % in one record, ten times the change of the initial slope's window;
///   the curves are recorded every `record_interval` steps;
/// - σ1 = top-wall load / sample width (dem::BiaxialSample::axial_stress), σ2 = p0.
///
/// Analysis of one curve:
/// - peak: the record of maximal σ1 − σ2; post-peak drop = 1 − (σ1 − σ2)_end/(σ1 − σ2)_peak;
/// - dilatancy onset: ε1 at the maximal compaction (largest εv);
/// - peak friction angle: sin φ = (σ1 − σ2)/(σ1 + σ2) at the peak;
/// - dilatancy angle (**choice**): sin ψ = −dεv/dγ with γ = ε1 − ε2 = 2ε1 − εv, from the
///   least-squares slope s = dεv/dε1 over the records with |ε1 − ε1_peak| ≤ ½ ε1_peak
///   ("the peak region"): dεv/dγ = s/(2 − s); ψ > 0 for dilation;
/// - initial Poisson ratio (TARGETS.md B5): the least-squares slope s0 = dεv/dε1 over the
///   records from the start with ε1 ≤ ε1_peak/10 (at least the first three records;
///   **choice**: the window of "the initial slope"), ν0 = 1 − s0 (the 2D reading,
///   ν0 = −dε2/dε1 with σ2 held, εv = ε1 + ε2 in 2D) and the plane-strain reading r/(1 + r)
///   with r = 1 − s0;
/// - shear band (estimate_shear_band): from the per-grain slip ξ accumulated from the peak
///   to ε1_peak + max(ε1_peak, 0.01) (**choice:** the band forms at the peak; at larger
///   strains the sample breaks up into blocks and the slip field shows their boundaries),
///   located in the configuration at the peak; grains without contacts at the end (escaped)
///   and the grains loaded by the membrane (they roll along the floppy boundary) excluded.

#include "dem/biaxial_sample.h"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace rve
{
/// Parameters of one biaxial run.
struct BiaxialTestParameters
{
  int           cells                 = 20;       ///< Voronoi cells along each side of the sample
  std::uint64_t seed                  = 1;        ///< seed of the tessellation
  double        confining_pressure    = 160e3;    ///< p0 = σ2 [Pa]
  double        strain_rate           = 0.5;      ///< axial strain rate dε1/dt of the wall [1/s]
  double        max_strain            = 0.08;     ///< the axial loading stops at this ε1
  long          record_interval       = 200;      ///< steps between two records of the curves
  double        threshold_angle       = M_PI / 4; ///< θth of the membrane [rad]
  long          max_compression_steps = 400000;   ///< budget of the isotropic compression
  /// Steps of the isotropic compression after which a membrane that still flips is held at
  /// its point set until the compression ends (dem::CompressionOptions; 0: never).
  long compression_flip_hold_steps = 0;
  /// Outline of the sample (dem::BiaxialOutline). **Choice:** box by default although the
  /// thesis's is jagged: on 20×20 samples the jagged one's isotropic compression does not
  /// settle in half the runs (lab/README.md, `rve biaxial`).
  dem::BiaxialOutline outline = dem::BiaxialOutline::box;
  /// Contact law, integration and walls (MODEL.md §4 defaults; `rve contact-readings`
  /// changes kt and the reading of Lc).
  dem::SimulationParameters simulation;

  /// Throws dem::ParameterError naming the first parameter outside its range.
  void validate() const;
};

/// One record of a biaxial curve (compression positive).
struct BiaxialRecord
{
  double eps1             = 0; ///< axial strain ε1 [-]
  double eps_v            = 0; ///< volumetric strain εv (contour strain), compaction positive [-]
  double eps_v_membrane   = 0; ///< (V0 − V)/V0 of the area enclosed by the membrane [-]
  double sigma1           = 0; ///< axial stress [Pa]
  double sigma2           = 0; ///< lateral stress [Pa]
  double sliding_fraction = 0; ///< fraction of sliding contacts n_s
  double coordination     = 0; ///< mean coordination number
};

/// Analysis of one curve (see the header comment for the definitions).
struct BiaxialPeak
{
  std::size_t index                 = 0;
  double      eps1_peak             = 0;
  double      sigma1_peak           = 0; ///< [Pa]
  double      sigma2_peak           = 0; ///< [Pa]
  double      friction_angle        = 0; ///< φ [rad]
  double      dilatancy_angle       = 0; ///< ψ [rad]
  double      post_peak_drop        = 0; ///< relative drop of σ1 − σ2 from the peak to the end
  double      dilatancy_onset       = 0; ///< ε1 of the maximal compaction
  bool        peak_is_last          = false;          ///< no softening within the loading
  double      initial_slope         = 0;              ///< s0 = dεv/dε1 at the start [-]
  double      initial_poisson_ratio = 0;              ///< ν0 = 1 − s0 (2D reading) [-]
  double      initial_poisson_ratio_plane_strain = 0; ///< r/(1 + r), r = 1 − s0 [-]
};

/// Shear band from a slip field (see estimate_shear_band).
struct ShearBand
{
  bool      found     = false;
  double    angle     = 0; ///< band direction from the lateral axis 2 (x), in [0, π/2] [rad]
  double    width     = 0; ///< √12 × weighted r.m.s. distance across the band [m]
  double    length    = 0; ///< √12 × weighted r.m.s. distance along the band [m]
  double    error     = 0; ///< measurement error atan(width/length) [rad]
  double    raw_angle = 0; ///< direction in [0, π) before folding [rad]
  dem::Vec2 centre    = dem::Vec2::Zero(); ///< centroid of the band's high-slip grains [m]
};

/// Shear band of a per-grain slip field ξ at centroids x (line fit of the Radon type,
/// **choice**). Grains with a non-finite ξ are ignored. The "high-slip" grains are the
/// fraction `high_fraction` with the largest ξ (weight 1, others 0; binary weights so that a
/// few grains with very large slip do not decide). For every direction θ of a 0.25° grid in
/// [0°, 180°) the grains are projected on the band normal n = (−sin θ, cos θ) and the strip
/// of width `strip_width` with the largest excess Σ (w − w̄) of high-slip grains over a
/// uniform field is found (the excess grows with the band length, so short strips across a
/// corner do not win); the best θ (the first on ties) defines the strip. The high-slip
/// grains inside it give the final direction as the major principal axis of their second
/// moment, the width and length as √12 × the r.m.s. extents across and along it (a uniform
/// band of width b has r.m.s. b/√12). The angle is folded to [0, π/2] from axis 2 (a band and
/// its mirror image have the same inclination). found = false without contrast in ξ or
/// with fewer than 3 high-slip grains in the strip.
ShearBand estimate_shear_band(const std::vector<dem::Vec2> &centroids,
                              const std::vector<double>    &slip,
                              double                        strip_width,
                              double                        high_fraction = 0.25);

/// Result of a biaxial run.
struct BiaxialRun
{
  bool                       ok = false;
  std::string                message;
  double                     p0                = 0;
  int                        n_grains          = 0;
  long                       steps             = 0;
  long                       compression_steps = 0;
  double                     wall_speed        = 0; ///< [m/s]
  double                     h0 = 0, v0 = 0;        ///< initial height [m] and area [m²]
  double                     wall_time = 0;         ///< [s]
  std::vector<BiaxialRecord> curve;
  BiaxialPeak                peak;
  ShearBand                  band;
  double                     band_eps1_end    = 0; ///< end of the slip window of the band
  long                       membrane_changes = 0;
  /// The membrane failed after the peak: the test ended there (ok, with the message); the
  /// post-peak drop is then measured to that strain.
  bool ended_early = false;
  /// Final state: centroids, slip after the peak ξ(band_eps1_end) − ξ(ε1_peak) [m], total
  /// slip [m], and
  /// per-grain principal stresses (compression positive) with the major direction [Pa, rad].
  std::vector<dem::Vec2> centroids;
  std::vector<double>    slip_after_peak, slip_total;
  std::vector<double>    stress_major, stress_minor, stress_angle;
  dem::Assembly          final_state;
};

/// Runs one biaxial test: dem::make_biaxial_sample of the outline, isotropic
/// compression (dem::compress_isotropically), axial loading to max_strain, analysis.
/// Failures (integration, membrane, compression) give ok = false with the message and the
/// curve recorded so far; never throws for numerical trouble.
BiaxialRun run_biaxial_test(const BiaxialTestParameters &parameters);

/// Peak analysis of a curve (empty curve: all zeros).
BiaxialPeak analyse_biaxial_curve(const std::vector<BiaxialRecord> &curve);

/// Least-squares exponent β and prefactor of y = c x^β (log-log fit); needs ≥ 2 points with
/// x, y > 0, otherwise returns β = 0.
struct PowerLaw
{
  double exponent  = 0;
  double prefactor = 0;
};
PowerLaw fit_power_law(const std::vector<double> &x, const std::vector<double> &y);

/// The failure line of TARGETS.md B2 in the thesis's variables (Eq. 4.5, read with p and q
/// in the order that keeps σ2 compressive, **choice** of TARGETS.md):
/// q/p_r = c (p/p_r)^β with p = (σ1 + σ2)/2, q = (σ1 − σ2)/2 at the peak, p_r = 1 MPa.
struct FailureLine
{
  double exponent    = std::numeric_limits<double>::quiet_NaN(); ///< β [-]
  double coefficient = std::numeric_limits<double>::quiet_NaN(); ///< c [-]
  /// Tangent friction angle of the line at p (Eq. 4.4): sin φ_t = dq/dp = c β (p/p_r)^(β−1)
  /// [rad]; NaN when dq/dp is outside [0, 1] or the line is not fitted.
  double tangent_friction_angle(double p) const;
};

/// Least-squares fit of the failure line to the peak stresses σ1, σ2 (compression
/// positive) [Pa] of the runs of one sample; NaN fields with fewer than two runs with
/// q > 0.
FailureLine fit_failure_line(const std::vector<double> &sigma1_peak,
                             const std::vector<double> &sigma2_peak);
} // namespace rve
