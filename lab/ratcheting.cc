#include "lab/ratcheting.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rve
{
namespace
{
double median(std::vector<double> v)
{
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1)
    return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
}

/// Prefix sums of centred (N, γ_N): the least-squares line of any window in O(1). Long
/// double keeps the cancellation of a window's small variance against its offset from the
/// series mean far below the R² resolution.
class WindowLines
{
public:
  explicit WindowLines(const std::vector<double> &gamma)
      : sx(gamma.size() + 1, 0.0L), sy(gamma.size() + 1, 0.0L), sxx(gamma.size() + 1, 0.0L),
        sxy(gamma.size() + 1, 0.0L), syy(gamma.size() + 1, 0.0L)
  {
    const std::size_t n      = gamma.size();
    long double       y_mean = 0.0L;
    for (double g : gamma)
      y_mean += g;
    y_mean /= static_cast<long double>(n);
    const long double x_mean = 0.5L * static_cast<long double>(n - 1);
    for (std::size_t i = 0; i < n; ++i)
      {
        const long double x = static_cast<long double>(i) - x_mean;
        const long double y = static_cast<long double>(gamma[i]) - y_mean;
        sx[i + 1]           = sx[i] + x;
        sy[i + 1]           = sy[i] + y;
        sxx[i + 1]          = sxx[i] + x * x;
        sxy[i + 1]          = sxy[i] + x * y;
        syy[i + 1]          = syy[i] + y * y;
      }
  }

  /// SSE of the least-squares line over γ_first … γ_last.
  long double sse(std::size_t first, std::size_t last) const
  {
    const Moments c = moments(first, last);
    return std::max(0.0L, c.xx > 0 ? c.yy - c.xy * c.xy / c.xx : c.yy);
  }

  struct Line
  {
    long double slope = 0, r2 = 0;
  };

  /// Line over γ_first … γ_last (inclusive, at least two values).
  Line operator()(std::size_t first, std::size_t last) const
  {
    const Moments c = moments(first, last);
    Line          l;
    l.slope = c.xx > 0 ? c.xy / c.xx : 0.0L;
    l.r2    = c.xx > 0 && c.yy > 0 ? std::min(1.0L, c.xy * c.xy / (c.xx * c.yy)) : 0.0L;
    return l;
  }

private:
  /// Centred second moments of the window: Σ(x − x̄)², Σ(x − x̄)(y − ȳ), Σ(y − ȳ)².
  struct Moments
  {
    long double xx = 0, xy = 0, yy = 0;
  };
  Moments moments(std::size_t first, std::size_t last) const
  {
    const std::size_t b = first, e = last + 1;
    const long double m = static_cast<long double>(e - b);
    const long double x = sx[e] - sx[b];
    const long double y = sy[e] - sy[b];
    return {sxx[e] - sxx[b] - x * x / m, sxy[e] - sxy[b] - x * y / m, syy[e] - syy[b] - y * y / m};
  }

  std::vector<long double> sx, sy, sxx, sxy, syy;
};

/// Criteria 1 and 2 of the header for the window first..last.
bool constant_rate(const WindowLines   &lines,
                   std::size_t          first,
                   std::size_t          last,
                   const RegimeOptions &o,
                   long double         &r2)
{
  const WindowLines::Line whole = lines(first, last);
  if (!(whole.r2 >= o.min_r2) || whole.slope == 0)
    return false;
  const std::size_t half = (last - first + 1) / 2;
  const long double s1   = lines(first, first + half - 1).slope;
  const long double s2   = lines(first + half, last).slope;
  if (!(s1 * whole.slope > 0 && s2 * whole.slope > 0))
    return false;
  const long double ratio = std::abs(s1) > std::abs(s2) ? s1 / s2 : s2 / s1;
  if (!(ratio <= o.max_half_rate_ratio))
    return false;
  r2 = whole.r2;
  return true;
}
} // namespace

LinearFit fit_line(const std::vector<double> &values, std::size_t first, std::size_t last)
{
  if (last < first || last >= values.size())
    throw std::invalid_argument("fit_line: segment " + std::to_string(first) + ".." +
                                std::to_string(last) + " outside 0.." +
                                std::to_string(values.size()) + " values");
  const std::size_t m      = last - first + 1;
  const double      x_mean = 0.5 * static_cast<double>(m - 1);
  double            y_mean = 0.0;
  for (std::size_t i = first; i <= last; ++i)
    y_mean += values[i];
  y_mean /= static_cast<double>(m);
  double cxx = 0.0, cxy = 0.0, cyy = 0.0;
  for (std::size_t i = first; i <= last; ++i)
    {
      const double x = static_cast<double>(i - first) - x_mean, y = values[i] - y_mean;
      cxx += x * x;
      cxy += x * y;
      cyy += y * y;
    }
  LinearFit fit;
  fit.rate      = cxx > 0.0 ? cxy / cxx : 0.0;
  fit.intercept = y_mean - fit.rate * x_mean;
  double sse    = 0.0;
  for (std::size_t i = first; i <= last; ++i)
    {
      const double r = values[i] - fit.intercept - fit.rate * static_cast<double>(i - first);
      sse += r * r;
    }
  fit.r2           = cyy > 0.0 ? 1.0 - sse / cyy : 0.0;
  fit.rms_residual = std::sqrt(sse / static_cast<double>(m));
  return fit;
}

RatchetingAnalysis detect_ratcheting(const std::vector<double> &gamma, const RegimeOptions &o)
{
  if (o.min_length < 4)
    throw std::invalid_argument("detect_ratcheting: min_length " + std::to_string(o.min_length) +
                                " < 4 (each half of a regime needs a line)");
  if (o.burst_window < 3 || o.burst_window % 2 == 0)
    throw std::invalid_argument("detect_ratcheting: burst_window " +
                                std::to_string(o.burst_window) + " must be odd and ≥ 3");
  RatchetingAnalysis a;
  const std::size_t  n = gamma.size();
  if (n < o.min_length)
    return a;

  // Burst increments (criterion 3).
  std::vector<double> deviation(n, 0.0);  // deviation[i] of the increment γ_i − γ_{i−1}
  std::vector<double> local_rate(n, 0.0); // median increment around i
  const std::size_t   w = o.burst_window / 2;
  for (std::size_t i = 1; i < n; ++i)
    {
      const std::size_t   lo = i > w ? i - w : 1, hi = std::min(n - 1, i + w);
      std::vector<double> local;
      for (std::size_t k = lo; k <= hi; ++k)
        local.push_back(gamma[k] - gamma[k - 1]);
      local_rate[i] = median(local);
      deviation[i]  = std::abs(gamma[i] - gamma[i - 1] - local_rate[i]);
    }
  const auto [lo, hi] = std::minmax_element(gamma.begin(), gamma.end());
  a.increment_scale =
      std::max(1.4826 * median(std::vector<double>(deviation.begin() + 1, deviation.end())),
               std::max(1e-12 * (*hi - *lo), 1e-300));
  std::vector<std::size_t> bursts_before(n + 1, 0); // burst increments with index < i
  for (std::size_t i = 0; i < n; ++i)
    {
      const bool burst = i > 0 && deviation[i] > o.burst_threshold * a.increment_scale &&
                         deviation[i] > std::abs(local_rate[i]);
      if (burst)
        a.burst_increments.push_back(i);
      bursts_before[i + 1] = bursts_before[i] + burst;
    }
  // No burst increment among γ_{first+1} − γ_first … γ_last − γ_{last−1}.
  const auto burst_free = [&](std::size_t first, std::size_t last) {
    return bursts_before[last + 1] == bursts_before[first + 1];
  };

  // Longest windows first, in the free stretches of cycles.
  const WindowLines                                lines(gamma);
  std::vector<std::pair<std::size_t, std::size_t>> free{{0, n - 1}};
  while (!free.empty())
    {
      const auto [f0, f1] = free.back();
      free.pop_back();
      if (f1 < f0 || f1 - f0 + 1 < o.min_length)
        continue;
      std::size_t best_first = 0, best_last = 0, best_len = 0;
      long double best_r2 = -1;
      for (std::size_t first = f0; first + o.min_length - 1 <= f1; ++first)
        {
          if (f1 - first + 1 < best_len)
            break;
          for (std::size_t last = f1; last >= first + o.min_length - 1; --last)
            {
              const std::size_t len = last - first + 1;
              if (len < best_len)
                break;
              long double r2 = 0;
              if (!burst_free(first, last) || !constant_rate(lines, first, last, o, r2))
                continue;
              if (len > best_len || r2 > best_r2)
                {
                  best_first = first;
                  best_last  = last;
                  best_len   = len;
                  best_r2    = r2;
                }
              break; // the longest window starting at `first`
            }
        }
      if (best_len == 0)
        continue;
      const LinearFit line = fit_line(gamma, best_first, best_last);
      a.regimes.push_back({best_first, best_last, line.rate, line.r2, line.rms_residual});
      if (best_first > f0)
        free.emplace_back(f0, best_first - 1);
      free.emplace_back(best_last + 1, f1);
    }
  std::sort(a.regimes.begin(), a.regimes.end(), [](const Regime &x, const Regime &y) {
    return x.first < y.first;
  });
  // Two regimes that touch with no burst increment in either or between them: their common boundary
  // moves to where two lines fit best, e.g. onto a kink of the rate, if both pieces still
  // pass the criteria.
  for (std::size_t k = 0; k + 1 < a.regimes.size(); ++k)
    {
      Regime &r = a.regimes[k], &s = a.regimes[k + 1];
      if (r.last + 1 != s.first || !burst_free(r.first, s.last))
        continue;
      std::size_t best_t = r.last;
      long double best   = lines.sse(r.first, r.last) + lines.sse(s.first, s.last);
      for (std::size_t t = r.first + o.min_length - 1; t + o.min_length <= s.last; ++t)
        {
          long double       r2a = 0, r2b = 0;
          const long double e = lines.sse(r.first, t) + lines.sse(t + 1, s.last);
          if (e < best && constant_rate(lines, r.first, t, o, r2a) &&
              constant_rate(lines, t + 1, s.last, o, r2b))
            {
              best   = e;
              best_t = t;
            }
        }
      if (best_t == r.last)
        continue;
      const std::size_t r_first = r.first, s_last = s.last;
      const LinearFit   a_line = fit_line(gamma, r_first, best_t);
      const LinearFit   b_line = fit_line(gamma, best_t + 1, s_last);
      r                        = {r_first, best_t, a_line.rate, a_line.r2, a_line.rms_residual};
      s                        = {best_t + 1, s_last, b_line.rate, b_line.r2, b_line.rms_residual};
    }
  for (std::size_t k = 0; k + 1 < a.regimes.size(); ++k)
    {
      const std::size_t first = a.regimes[k].last, last = a.regimes[k + 1].first;
      a.bursts.push_back({first, last, gamma[last] - gamma[first]});
    }
  return a;
}

const Regime *longest_regime(const RatchetingAnalysis &analysis)
{
  const Regime *best = nullptr;
  for (const Regime &r : analysis.regimes)
    if (!best || r.last - r.first > best->last - best->first)
      best = &r;
  return best;
}

} // namespace rve
