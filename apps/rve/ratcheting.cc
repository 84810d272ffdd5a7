#include "apps/rve/ratcheting.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

/// σ = 1.4826 MAD(Δ²γ)/√6; 0 for fewer than 4 values.
double estimate_noise(const std::vector<double> &gamma)
{
  if (gamma.size() < 4)
    return 0.0;
  std::vector<double> d2;
  for (std::size_t i = 1; i + 1 < gamma.size(); ++i)
    d2.push_back(gamma[i + 1] - 2.0 * gamma[i] + gamma[i - 1]);
  const double m = median(d2);
  for (double &d : d2)
    d = std::abs(d - m);
  return 1.4826 * median(d2) / std::sqrt(6.0);
}

/// Prefix sums of centred (N, γ_N) giving the SSE of the least-squares line of any
/// segment in O(1); long double keeps the cancellation below the smallest penalty.
class SegmentCost
{
public:
  explicit SegmentCost(const std::vector<double> &gamma)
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

  /// SSE of the line through γ_i … γ_{end−1}.
  long double operator()(std::size_t begin, std::size_t end) const
  {
    const long double m   = static_cast<long double>(end - begin);
    const long double x   = sx[end] - sx[begin];
    const long double y   = sy[end] - sy[begin];
    const long double cxx = sxx[end] - sxx[begin] - x * x / m;
    const long double cxy = sxy[end] - sxy[begin] - x * y / m;
    const long double cyy = syy[end] - syy[begin] - y * y / m;
    const long double sse = end - begin > 2 ? cyy - cxy * cxy / cxx : 0.0L;
    return std::max(sse, 0.0L);
  }

private:
  std::vector<long double> sx, sy, sxx, sxy, syy;
};

/// Optimal penalised segmentation (PELT); returns the first index of every segment.
std::vector<std::size_t> segment(const std::vector<double> &gamma, long double beta)
{
  const std::size_t        n = gamma.size();
  const SegmentCost        cost(gamma);
  std::vector<long double> best(n + 1, 0.0L);
  std::vector<std::size_t> previous(n + 1, 0);
  std::vector<std::size_t> candidates{0};
  best[0] = -beta;
  std::vector<long double> value;
  for (std::size_t t = 1; t <= n; ++t)
    {
      value.resize(candidates.size());
      long double f   = std::numeric_limits<long double>::infinity();
      std::size_t arg = 0;
      for (std::size_t c = 0; c < candidates.size(); ++c)
        {
          value[c] = best[candidates[c]] + cost(candidates[c], t);
          if (value[c] + beta < f)
            {
              f   = value[c] + beta;
              arg = candidates[c];
            }
        }
      best[t]          = f;
      previous[t]      = arg;
      std::size_t kept = 0;
      for (std::size_t c = 0; c < candidates.size(); ++c)
        if (value[c] <= f)
          candidates[kept++] = candidates[c];
      candidates.resize(kept);
      candidates.push_back(t);
    }
  std::vector<std::size_t> starts;
  for (std::size_t t = n; t > 0; t = previous[t])
    starts.push_back(previous[t]);
  std::reverse(starts.begin(), starts.end());
  return starts;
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

RatchetingAnalysis detect_ratcheting(const std::vector<double> &gamma, const RegimeOptions &options)
{
  RatchetingAnalysis a;
  if (gamma.empty())
    return a;
  const auto [lo, hi] = std::minmax_element(gamma.begin(), gamma.end());
  const double floor  = std::max(1e-9 * (*hi - *lo), 1e-300);
  a.noise   = std::max(options.noise > 0.0 ? options.noise : estimate_noise(gamma), floor);
  a.penalty = options.penalty > 0.0
                  ? options.penalty
                  : 4.0 * std::log(std::max<double>(2.0, static_cast<double>(gamma.size())));
  const long double beta =
      static_cast<long double>(a.penalty) * static_cast<long double>(a.noise) * a.noise;
  a.segment_starts = segment(gamma, beta);

  for (std::size_t s = 0; s < a.segment_starts.size(); ++s)
    {
      const std::size_t first = a.segment_starts[s];
      const std::size_t last =
          s + 1 < a.segment_starts.size() ? a.segment_starts[s + 1] - 1 : gamma.size() - 1;
      if (last - first + 1 < options.min_length)
        continue;
      const LinearFit line = fit_line(gamma, first, last);
      if (line.r2 >= options.min_r2 && line.rms_residual <= options.max_rms_over_noise * a.noise)
        a.regimes.push_back({first, last, line.rate, line.r2, line.rms_residual});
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
