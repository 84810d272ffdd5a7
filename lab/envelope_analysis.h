#pragma once
/// Analysis of incremental response envelopes (MODEL.md §7): elastic constants from the
/// elastic envelope, the flow rule fitted to the plastic envelope, the two six-parameter
/// envelope laws, and the second-order work.
///
/// Axes and signs are those of MODEL.md §0, compression positive: stress increments
/// (dp, dq) in Pa, strain increments (de, dγ) dimensionless. A direction θ (rad) means
/// (dp, dq) = |dσ| (cos θ, sin θ).
///
/// **Choice:** every analysis uses the measured stress increment `dsigma` of a point, its
/// direction atan2(dq, dp) and its norm; θ̂|dσ| of MODEL.md §7 is that vector, so a
/// stress servo that misses its target direction slightly does not bias the fits.

#include "dem/stress_path.h"
#include "dem/types.h"

#include <functional>
#include <vector>

namespace rve
{
using dem::Mat2;
using dem::Vec2;

/// One probe of an envelope: the load from σ to σ + dσ(θ) and back to σ (dem/stress_path.h).
using EnvelopePoint = dem::ProbePoint;

/// n directions θ_k = 2πk/n, rad.
std::vector<double> uniform_directions(int n);

/// Angle reduced to [0, 2π), rad.
double wrap_angle(double angle);

/// Elastic constants of the isotropic-plus-coupling tensor (T6.14).
struct ElasticConstants
{
  double youngs_modulus = 0.0; ///< E, Pa
  double poisson_ratio  = 0.0; ///< ν
  double coupling       = 0.0; ///< α, compression–shear coupling

  /// (2/E)[[1−ν, −α], [−α, 1+ν]], 1/Pa: [de, dγ]ᵀ = C [dp, dq]ᵀ (MODEL.md §7).
  Mat2 compliance() const;
  /// R(θ) = (2/E)[1 − ν cos 2θ − α sin 2θ], 1/Pa (MODEL.md §7).
  double response(double theta) const;
  /// Inverse of compliance() for a symmetric C: 2/E = (C11 + C22)/2,
  /// ν = (C22 − C11)/(C11 + C22), α = −2 C12/(C11 + C22).
  static ElasticConstants from_compliance(const Mat2 &c);
};

/// Flow rule dεᵖ(θ) = ⟨cos(θ − φ)⟩ ψ̂ |dσ| / h, ψ̂ = (cos ψ, sin ψ) in (de, dγ), ⟨x⟩ = max(x, 0)
/// (MODEL.md §7).
struct FlowRule
{
  double yield_direction = 0.0; ///< φ, rad in [0, 2π)
  double flow_direction  = 0.0; ///< ψ, rad in [0, 2π)
  double plastic_modulus = 0.0; ///< h, Pa

  /// dεᵖ for the stress increment (dp, dq) in Pa.
  Vec2 plastic_strain(const Vec2 &dsigma) const;
};

/// Elasto-plastic envelope law (two half ellipses, MODEL.md §7):
/// dε = C dσ + ⟨cos(θ − φ)⟩ ψ̂ |dσ| / h with the symmetric compliance C of `elastic`.
/// Six parameters: E, ν, α, φ, ψ, h.
struct ElastoPlasticLaw
{
  ElasticConstants elastic;
  FlowRule         flow;

  Vec2 strain(const Vec2 &dsigma) const;
};

/// Hypoplastic envelope law (one shifted ellipse, MODEL.md §7): dε = M dσ + m |dσ|.
/// **Choice:** M is a general 2×2 matrix (4 parameters) and m a vector (2), six in all, the
/// same count as the elasto-plastic law.
struct HypoplasticLaw
{
  Mat2 linear = Mat2::Zero(); ///< M, 1/Pa
  Vec2 shift  = Vec2::Zero(); ///< m, 1/Pa

  Vec2 strain(const Vec2 &dsigma) const;
};

/// R(θ_k) = dσ_k·dεᵉ_k / |dσ_k|², 1/Pa, one per point (MODEL.md §7).
std::vector<double> elastic_response(const std::vector<EnvelopePoint> &points);

/// Elastic constants of an elastic envelope by three routes (MODEL.md §7).
struct ElasticFit
{
  /// Least-squares fit R(θ) ≈ a0 + a1 cos 2θ + b1 sin 2θ over the (possibly non-uniform)
  /// directions; E = 2/a0, ν = −a1/a0, α = −b1/a0. On a uniform grid these are the
  /// Fourier coefficients.
  ElasticConstants fourier;
  /// Direct check: E = 4/(R(0°) + R(90°)), ν = (R(90°) − R(0°))/(R(0°) + R(90°)); α is not
  /// determined by R(0°), R(90°) and is set to 0.
  ElasticConstants direct;
  /// Least-squares fit of the symmetric compliance C to dεᵉ_k = C dσ_k, then from_compliance().
  ElasticConstants compliance;
  double           r0  = 0.0; ///< R(0°), 1/Pa, interpolated when 0° is not probed
  double           r90 = 0.0; ///< R(90°), 1/Pa, interpolated when 90° is not probed
  /// sqrt(Σ (R_fit − R)² / Σ R²) of the Fourier fit.
  double fourier_residual = 0.0;
  /// sqrt(Σ |C dσ − dεᵉ|² / Σ |dεᵉ|²) of the compliance fit.
  double compliance_residual = 0.0;
};

/// Fits the elastic envelope dεᵉ = dε − dεᵖ of the points. Needs at least three directions
/// distinct modulo π; throws std::invalid_argument otherwise.
ElasticFit fit_elastic(const std::vector<EnvelopePoint> &points);

/// Periodic interpolation of samples f(θ_k) at θ (rad): quadratic through the three samples
/// nearest θ (exact at a sample). Needs at least three samples.
double interpolate_periodic(const std::vector<double> &theta,
                            const std::vector<double> &values,
                            double                     at);

struct FlowRuleFit
{
  FlowRule rule;
  /// sqrt(Σ |dεᵖ_fit − dεᵖ|² / Σ |dεᵖ|²).
  double residual = 0.0;
};

/// Fits φ, ψ, h to the plastic envelope (MODEL.md §7), not picked on the grid. For a fixed φ
/// the model dεᵖ_k = w_k g, w_k = ⟨cos(θ_k − φ)⟩ |dσ_k|, is linear in g = ψ̂/h, whose
/// least-squares value is g = Σ w_k dεᵖ_k / Σ w_k². The residual S(φ) of that projection is
/// scanned on 1440 values of φ and minimised by golden section in the bracket around the best
/// one; then ψ = atan2(g_γ, g_e), h = 1/|g|. Throws std::invalid_argument for fewer than three
/// points or a zero plastic envelope.
FlowRuleFit fit_flow_rule(const std::vector<EnvelopePoint> &points);

struct ElastoPlasticFit
{
  ElastoPlasticLaw law;
  /// sqrt(Σ |dε_fit − dε|² / Σ |dε|²), total strains.
  double residual = 0.0;
};

/// Six-parameter elasto-plastic fit to the total envelope (MODEL.md §7): for fixed φ the law
/// is linear in (C11, C12, C22, g_e, g_γ), solved by least squares; φ by the scan and golden
/// section of fit_flow_rule(). With an associated flow (ψ = φ mod π) the law with φ + π and
/// C + n̂n̂ᵀ/h gives the same envelope; the fit returns the one with the smaller residual.
ElastoPlasticFit fit_elastoplastic(const std::vector<EnvelopePoint> &points);

struct HypoplasticFit
{
  HypoplasticLaw law;
  /// sqrt(Σ |dε_fit − dε|² / Σ |dε|²), total strains.
  double residual = 0.0;
};

/// Six-parameter hypoplastic fit to the total envelope (MODEL.md §7): linear least squares of
/// dε_k = M dσ_k + m |dσ_k|, one 3-parameter problem per strain component.
HypoplasticFit fit_hypoplastic(const std::vector<EnvelopePoint> &points);

/// An interval of directions [from, to] (rad, counter-clockwise from `from`; `to` may exceed
/// 2π when the interval wraps through 0).
struct AngleInterval
{
  double from = 0.0;
  double to   = 0.0;
};

/// Intervals where periodic samples are negative: the samples are sorted by direction and
/// zero crossings interpolated linearly between neighbours. All negative → [0, 2π].
std::vector<AngleInterval> negative_intervals(const std::vector<double> &theta,
                                              const std::vector<double> &values);

/// Intervals where the 2π-periodic f is negative: sampled at `samples` uniform directions,
/// zero crossings refined by bisection to 1e-13 rad.
std::vector<AngleInterval> negative_intervals(const std::function<double(double)> &f,
                                              int                                  samples = 3600);

/// Model second-order work R(θ) + ⟨cos(θ − φ)⟩ cos(θ − ψ)/h, 1/Pa (MODEL.md §7; the thesis's
/// Eq. 6.38 misprints θ + φ).
double second_order_work_model(double theta, const ElasticConstants &elastic, const FlowRule &flow);

/// Second-order work of an envelope (T6.37, MODEL.md §7).
struct SecondOrderWork
{
  std::vector<double>        theta;    ///< measured directions, rad, in the order of the points
  std::vector<double>        measured; ///< dσ·dε/|dσ|², 1/Pa
  std::vector<double>        model;    ///< second_order_work_model at theta, 1/Pa
  double                     min_measured = 0.0;  ///< d2W_min over the probes, 1/Pa
  double                     min_model    = 0.0;  ///< minimum of the model over all θ, 1/Pa
  std::vector<double>        unstable_directions; ///< probed θ with measured d2W < 0, rad
  std::vector<AngleInterval> unstable_measured;   ///< negative_intervals of the samples
  std::vector<AngleInterval> unstable_model;      ///< negative_intervals of the model
};

SecondOrderWork second_order_work(const std::vector<EnvelopePoint> &points,
                                  const ElasticConstants           &elastic,
                                  const FlowRule                   &flow);

/// Everything MODEL.md §7 reports for one envelope. The d2W model uses the Fourier elastic
/// constants and the fitted flow rule.
struct EnvelopeAnalysis
{
  ElasticFit       elastic;
  FlowRuleFit      flow;
  ElastoPlasticFit elastoplastic;
  HypoplasticFit   hypoplastic;
  SecondOrderWork  d2w;
};

EnvelopeAnalysis analyse_envelope(const std::vector<EnvelopePoint> &points);

} // namespace rve
