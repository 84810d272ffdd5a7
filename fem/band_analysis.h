#pragma once
/// Shear-band measurement from a scalar field sampled at points (quadrature points): the
/// band's angle, width and position, or that no band is detectable. A pure function of the
/// points and values; fem knows nothing of what the field is made of.

#include <string>
#include <vector>

namespace fem
{
/// Thresholds of measure_band().
struct BandAnalysisOptions
{
  /// A band is detectable only when max / median of the field is at least this [-].
  double minimum_contrast = 1.5;
  /// Points in the band: value > median + threshold_fraction (max − median) [-].
  double threshold_fraction = 0.5;
  /// ... and the band points must be elongated: the ratio of the principal standard
  /// deviations of their positions (along / across) at least this [-].
  double minimum_elongation = 2.;
  /// ... and at least this many points lie in the band.
  unsigned int minimum_points = 3;
  /// The axis is refitted to the band points whose along-axis coordinate lies within this
  /// fraction of the band's half-length of their median (the clipped ends left out) [-].
  double trim_fraction = 0.6;
};

/// The band of a field (measure_band()).
struct BandMeasurement
{
  bool detected = false; ///< false: no band (the numbers below are then not set)
  /// Why no band was detected (empty when detected).
  std::string reason;
  /// Angle of the band's axis from the +x axis, counter-clockwise, in [0°, 180°) [deg].
  double angle_deg = 0.;
  /// Width across the band: sqrt(12) × the standard deviation of the band points' distances
  /// from its axis (the width of a top-hat band; the full width at the threshold of a band
  /// with a single-hump profile) [m].
  double       width    = 0.;
  double       center_x = 0., center_y = 0.; ///< centroid of the band points [m]
  double       background = 0.;              ///< median of the field (its background)
  double       maximum    = 0.;              ///< largest value of the field
  double       elongation = 0.; ///< along / across standard deviation of the band points
  unsigned int n_points   = 0;  ///< points in the band
};

/**
 * Measures the band of the scalar field `values` at the points (x[i], y[i]) [m].
 * Background b = median, band points: value > b + threshold_fraction (max − b); the band's
 * axis is the principal axis of the band points' positions (unweighted covariance), refitted
 * twice to the central part of the band (trim_fraction: the specimen's edges clip the band's
 * ends obliquely, which tilts the axis of all points), its position the centroid of that
 * part, its width sqrt(12) × the standard deviation of all band points' distances from the
 * axis. Not detected (with the reason) when the field has fewer than
 * minimum_points points, a non-positive or non-finite median or maximum, max / median below
 * minimum_contrast, fewer than minimum_points band points, or band points less elongated
 * than minimum_elongation (e.g. two crossing bands, or a blob). One band only: crossing
 * (conjugate) bands are reported as not detected rather than averaged.
 * Throws std::invalid_argument when the three vectors differ in length.
 */
BandMeasurement measure_band(const std::vector<double> &x,
                             const std::vector<double> &y,
                             const std::vector<double> &values,
                             const BandAnalysisOptions &options = BandAnalysisOptions());

/// The band of a field: a single band (measure_band on all points) or, when the field holds
/// crossing bands (a conjugate pair from a symmetric specimen), the arms measured one by one,
/// each in one quadrant about the specimen's centre.
struct BandArms
{
  bool single = false; ///< one band across the whole field
  /// measure_band on all points: the single band when `single`, else why there is none; its
  /// background and maximum are those of the whole field
  BandMeasurement              whole;
  std::vector<BandMeasurement> arms;   ///< the detected band(s) or arms
  std::string                  reason; ///< why nothing was detected (empty when something was)
  /// Mean over `arms` of the inclination from the x axis folded into [0°, 90°] [deg], of the
  /// width [m]; NaN without arms
  double inclination_deg = 0., width = 0.;
};

/// Measures the band(s) of the field `values` at the points (x, y) of a W × H specimen whose
/// lower-left corner is the origin: measure_band on all points, and measure_band on the points
/// of each quadrant about (W/2, H/2), less a disk of radius `core_fraction` × W about the
/// centre (where the arms cross, the field's maximum there would set every arm's threshold).
/// One band when measure_band on all points finds one and the quadrants' arms do not hold
/// both an arm rising to the right and one falling to the right (each 10°–80° from the x
/// axis): a crossing pair whose one arm is the stronger can pass for one band. Otherwise the
/// quadrants' arms.
BandArms measure_band_arms(const std::vector<double> &x,
                           const std::vector<double> &y,
                           const std::vector<double> &values,
                           double                     width,
                           double                     height,
                           double                     core_fraction = 0.15);

} // namespace fem
