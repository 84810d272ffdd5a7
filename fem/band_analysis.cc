#include "band_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fem
{
namespace
{
double median(std::vector<double> v)
{
  const std::size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double upper = v[n / 2];
  if (n % 2 == 1)
    return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + n / 2));
}

BandMeasurement not_detected(BandMeasurement m, const std::string &reason)
{
  m.detected = false;
  m.reason   = reason;
  return m;
}
} // namespace

BandMeasurement measure_band(const std::vector<double> &x,
                             const std::vector<double> &y,
                             const std::vector<double> &values,
                             const BandAnalysisOptions &options)
{
  if (x.size() != y.size() || x.size() != values.size())
    throw std::invalid_argument("measure_band: " + std::to_string(x.size()) + " x, " +
                                std::to_string(y.size()) + " y and " +
                                std::to_string(values.size()) + " values differ in number");
  BandMeasurement m;
  if (values.size() < std::max(options.minimum_points, 1u))
    return not_detected(m, "too few points (" + std::to_string(values.size()) + ")");
  for (const double v : values)
    if (!std::isfinite(v))
      return not_detected(m, "non-finite value in the field");
  m.background = median(values);
  m.maximum    = *std::max_element(values.begin(), values.end());
  std::ostringstream why;
  if (!(m.background > 0.))
    {
      why << "median of the field " << m.background << " is not positive";
      return not_detected(m, why.str());
    }
  if (m.maximum < options.minimum_contrast * m.background)
    {
      why << "max / median = " << m.maximum / m.background << " < " << options.minimum_contrast;
      return not_detected(m, why.str());
    }
  const double threshold = m.background + options.threshold_fraction * (m.maximum - m.background);
  std::vector<double> bx, by;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i] > threshold)
      {
        bx.push_back(x[i]);
        by.push_back(y[i]);
      }
  m.n_points = static_cast<unsigned int>(bx.size());
  if (m.n_points < options.minimum_points)
    return not_detected(m, std::to_string(m.n_points) + " points above the threshold");
  // axis = principal axis of the band points; the specimen's edges clip the band's ends
  // obliquely, which tilts that axis, so it is refitted to the points of the central part
  // of the band (along-axis coordinate within trim_fraction of the band's half-length of
  // the median), twice
  const auto fit = [&m](const std::vector<std::size_t> &use,
                        const std::vector<double>      &px,
                        const std::vector<double>      &py) {
    const double n  = static_cast<double>(use.size());
    double       mx = 0., my = 0.;
    for (const std::size_t i : use)
      {
        mx += px[i] / n;
        my += py[i] / n;
      }
    double cxx = 0., cyy = 0., cxy = 0.;
    for (const std::size_t i : use)
      {
        const double dx = px[i] - mx, dy = py[i] - my;
        cxx += dx * dx / n;
        cyy += dy * dy / n;
        cxy += dx * dy / n;
      }
    // principal axes of the 2 × 2 covariance: the larger eigenvalue is along the band
    const double mean  = 0.5 * (cxx + cyy);
    const double r     = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
    const double along = mean + r, across = std::max(mean - r, 0.);
    m.center_x   = mx;
    m.center_y   = my;
    m.elongation = across > 0. ? std::sqrt(along / across) : HUGE_VAL;
    return 0.5 * std::atan2(2. * cxy, cxx - cyy);
  };
  std::vector<std::size_t> all(bx.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = i;
  double       theta      = fit(all, bx, by);
  const double elongation = m.elongation;
  for (int pass = 0; pass < 2; ++pass)
    {
      std::vector<double> t(bx.size());
      for (std::size_t i = 0; i < bx.size(); ++i)
        t[i] = (bx[i] - m.center_x) * std::cos(theta) + (by[i] - m.center_y) * std::sin(theta);
      const double t_mid = median(t);
      const double half =
          0.5 * (*std::max_element(t.begin(), t.end()) - *std::min_element(t.begin(), t.end()));
      std::vector<std::size_t> central;
      for (std::size_t i = 0; i < bx.size(); ++i)
        if (std::abs(t[i] - t_mid) <= options.trim_fraction * half)
          central.push_back(i);
      if (central.size() < options.minimum_points)
        break;
      theta = fit(central, bx, by);
    }
  m.elongation   = elongation; // of all band points (the detection criterion)
  const double n = static_cast<double>(bx.size());
  // distances from the axis, measured directly (not from the eigenvalue, which rounds)
  const double nx = -std::sin(theta), ny = std::cos(theta);
  double       s2 = 0.;
  for (std::size_t i = 0; i < bx.size(); ++i)
    {
      const double d = (bx[i] - m.center_x) * nx + (by[i] - m.center_y) * ny;
      s2 += d * d / n;
    }
  m.width     = std::sqrt(12. * s2);
  double deg  = theta * 180. / M_PI;
  deg         = std::fmod(deg + 360., 180.);
  m.angle_deg = deg >= 180. ? deg - 180. : deg;
  if (m.elongation < options.minimum_elongation)
    {
      why << "band points not elongated: along / across = " << m.elongation << " < "
          << options.minimum_elongation;
      return not_detected(m, why.str());
    }
  m.detected = true;
  return m;
}
namespace
{
/// The inclination of a band axis from the x axis folded into [0°, 90°] [deg].
double inclination(const double angle_deg)
{
  const double a = std::fmod(std::fmod(angle_deg, 180.) + 180., 180.);
  return a <= 90. ? a : 180. - a;
}

} // namespace

BandArms measure_band_arms(const std::vector<double> &x,
                           const std::vector<double> &y,
                           const std::vector<double> &values,
                           const double               width,
                           const double               height,
                           const double               core_fraction)
{
  BandArms r;
  r.whole                    = measure_band(x, y, values);
  const BandMeasurement &all = r.whole;
  // the arms, quadrant by quadrant about the centre
  const double                 cx = 0.5 * width, cy = 0.5 * height, core = core_fraction * width;
  std::vector<BandMeasurement> arms;
  std::string                  reasons;
  for (int q = 0; q < 4; ++q)
    {
      std::vector<double> qx, qy, qv;
      for (std::size_t i = 0; i < x.size(); ++i)
        {
          const double dx = x[i] - cx, dy = y[i] - cy;
          const bool   in = (q % 2 == 0 ? dx < 0. : dx >= 0.) && (q < 2 ? dy < 0. : dy >= 0.);
          if (in && std::hypot(dx, dy) > core)
            {
              qx.push_back(x[i]);
              qy.push_back(y[i]);
              qv.push_back(values[i]);
            }
        }
      const BandMeasurement b = measure_band(qx, qy, qv);
      if (b.detected)
        arms.push_back(b);
      else
        reasons += std::string(reasons.empty() ? "" : "; ") + "quadrant " + std::to_string(q) +
                   ": " + b.reason;
    }
  // a crossing pair whose one arm is the stronger can pass for one band (its points elongated
  // along that arm, or along the specimen): an arm rising to the right and one falling to the
  // right, each at least 10° from the axes, say it is a pair
  const auto rising = [](const BandMeasurement &b) {
    return b.angle_deg > 10. && b.angle_deg < 80.;
  };
  const auto falling = [](const BandMeasurement &b) {
    return b.angle_deg > 100. && b.angle_deg < 170.;
  };
  const bool crossed = std::any_of(arms.begin(), arms.end(), rising) &&
                       std::any_of(arms.begin(), arms.end(), falling);
  if (all.detected && !crossed)
    {
      r.single = true;
      r.arms.push_back(all);
    }
  else
    {
      r.arms = arms;
      if (r.arms.empty())
        r.reason = "no single band (" + all.reason + ") and no arm in a quadrant (" + reasons + ")";
    }
  if (r.arms.empty())
    {
      r.inclination_deg = r.width = std::numeric_limits<double>::quiet_NaN();
      return r;
    }
  for (const BandMeasurement &b : r.arms)
    {
      r.inclination_deg += inclination(b.angle_deg) / static_cast<double>(r.arms.size());
      r.width += b.width / static_cast<double>(r.arms.size());
    }
  return r;
}

} // namespace fem
