#include "critical_state.h"

#include "dem/types.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rve
{
double
residual_mean(const std::vector<double> &x, const std::vector<double> &y, double lo, double hi)
{
  if (x.size() != y.size())
    throw std::invalid_argument("residual_mean: x and y differ in length");
  for (std::size_t k = 1; k < x.size(); ++k)
    if (!(x[k] > x[k - 1]))
      throw std::invalid_argument("residual_mean: x does not increase at index " +
                                  std::to_string(k));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (x.size() < 2 || !(lo < hi) || lo < x.front() || hi > x.back())
    return nan;
  const auto at = [&](std::size_t k, double xi) {
    return y[k] + (y[k + 1] - y[k]) * (xi - x[k]) / (x[k + 1] - x[k]);
  };
  double integral = 0;
  for (std::size_t k = 0; k + 1 < x.size(); ++k)
    {
      const double a = std::max(x[k], lo), b = std::min(x[k + 1], hi);
      if (a < b)
        integral += 0.5 * (at(k, a) + at(k, b)) * (b - a);
    }
  return std::isfinite(integral) ? integral / (hi - lo) : nan;
}

double residual_mean_error(
    const std::vector<double> &x, const std::vector<double> &y, double lo, double hi, int batches)
{
  if (batches < 2)
    throw std::invalid_argument("residual_mean_error: batches = " + std::to_string(batches) +
                                " < 2");
  std::vector<double> m;
  for (int b = 0; b < batches; ++b)
    m.push_back(
        residual_mean(x, y, lo + (hi - lo) * b / batches, lo + (hi - lo) * (b + 1) / batches));
  double mean = 0;
  for (double v : m)
    mean += v / batches;
  double var = 0;
  for (double v : m)
    var += (v - mean) * (v - mean) / (batches - 1);
  return std::sqrt(var / batches);
}

double relative_difference(double a, double b)
{
  return std::abs(a - b) / (0.5 * (a + b));
}

void CriticalStateSettings::validate() const
{
  dem::check_range("cells", cells, 3, 100);
  dem::check_range("p0", p0, 0, 1e12, true);
  dem::check_range("strain", max_strain, 0, 0.6, true);
  dem::check_range("rate", strain_rate, 0, 10, true);
  dem::check_range("record", static_cast<double>(record_interval), 1, 1e8);
  dem::check_range("loose-shrink", loose_shrink, 0, 1, true, false);
  dem::check_range("window_start", window_start, 0, 1, false, true);
}

CriticalStateRun shear_to_critical_state(const dem::PeriodicRveState &sample,
                                         double                       initial_void_ratio,
                                         const CriticalStateSettings &st,
                                         double                       strain_rate)
{
  st.validate();
  CriticalStateRun run;
  run.initial_void_ratio  = initial_void_ratio;
  dem::PeriodicRveState c = sample;
  c.control.set_servo(dem::mixed_control_servo());
  dem::AxialPathParameters ap;
  ap.pressure               = st.p0;
  ap.strain_rate            = strain_rate;
  ap.record_interval        = st.record_interval;
  ap.max_time               = 2.0 * st.max_strain / strain_rate;
  const dem::AxialPath path = dem::axial_path(
      c, ap, [&](const dem::AxialPathRecord &r) { return -r.strain(1, 1) >= st.max_strain; });
  run.steps = path.steps;
  std::vector<double> eps1, e, q;
  for (const dem::AxialPathRecord &r : path.records)
    {
      CriticalStateRecord k;
      k.eps1             = -r.strain(1, 1);
      k.eps_v            = -(r.strain(0, 0) + r.strain(1, 1));
      k.sigma1           = -r.stress(1, 1);
      k.sigma2           = -r.stress(0, 0);
      k.q                = k.sigma1 - k.sigma2;
      k.void_ratio       = r.void_ratio;
      k.coordination     = r.coordination;
      k.sliding_fraction = r.sliding_fraction;
      run.curve.push_back(k);
      eps1.push_back(k.eps1);
      e.push_back(k.void_ratio);
      q.push_back(k.q);
      run.lateral_stress_error = std::max(run.lateral_stress_error, std::abs(k.sigma2 - st.p0));
      run.mean_lateral_stress_error += std::abs(k.sigma2 - st.p0);
    }
  if (!run.curve.empty())
    run.mean_lateral_stress_error /= static_cast<double>(run.curve.size());
  run.peak_q                    = q.empty() ? std::nan("") : *std::max_element(q.begin(), q.end());
  run.residual_void_ratio       = residual_mean(eps1, e, st.window_lo(), st.window_hi());
  run.residual_q                = residual_mean(eps1, q, st.window_lo(), st.window_hi());
  run.residual_void_ratio_error = residual_mean_error(eps1, e, st.window_lo(), st.window_hi());
  run.residual_q_error          = residual_mean_error(eps1, q, st.window_lo(), st.window_hi());
  run.ok                        = path.ok;
  run.message                   = path.message;
  if (run.ok && !(std::isfinite(run.residual_void_ratio) && std::isfinite(run.residual_q)))
    {
      run.ok      = false;
      run.message = "the residual values are not finite";
    }
  return run;
}
} // namespace rve
