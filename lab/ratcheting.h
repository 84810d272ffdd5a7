#pragma once
/// Ratcheting regimes of a cyclic test (MODEL.md §8, TARGETS.md C1): long stretches where the
/// deviatoric strain γ_N grows by a constant increment per cycle, separated by short bursts.
///
/// Definition (TARGETS.md C1 read literally, plus two guards that are **choices**):
/// a regime is a stretch of cycles a..b, b − a + 1 ≥ `min_length`, such that
///  1. the least-squares line of γ_N over a..b has R² ≥ `min_r2` (0.95, TARGETS.md: "a
///     constant rate (linear fit of γ_N, R² > 0.95)");
///  2. (**choice**, constant rate) the slopes of the lines over its first and its second half
///     have the rate's sign and differ by at most a factor `max_half_rate_ratio` (1.5): a
///     rate that rises 2.5-fold at a kink is not constant even when one line still reaches
///     R² = 0.95 (the long stretch of the committed cyclic run has halves within 1.03–1.11);
///  3. (**choice**, bursts) no increment Δγ_N = γ_N − γ_{N−1} inside it is a burst: a
///     burst increment differs from the median of the increments of the `burst_window` cycles
///     around it by more than `burst_threshold` times the robust scale s of those
///     differences over the whole series (s = 1.4826 MAD; floor 1e-12 · range of γ_N) and
///     by more than that median itself (a burst is at least the local rate again, so a
///     smooth, noise-free change of the rate is not one).
/// Regimes are taken longest first (ties: the larger R²), each from the cycles not yet in a
/// regime, so they do not overlap; they are returned in cycle order. A burst is the stretch
/// between two consecutive regimes (from the last cycle of one to the first of the next).
/// Two regimes that touch with no burst increment in them (a kink of the rate, no burst)
/// get their common boundary where two lines fit best (least total SSE), if both pieces
/// still meet the criteria.
///
/// Why not a change-point segmentation at the noise level (the earlier detector): the
/// increments of γ_N are not a line plus white noise but a drift with slowly varying
/// amplitude (contact network evolving cycle by cycle); a segmentation at the noise level cuts
/// a stretch whose line has R² = 0.994 over 150 cycles into pieces of 20–30 cycles.
///
/// Cost: O(n²) windows, O(1) each (prefix sums), per regime found.

#include <cstddef>
#include <vector>

namespace rve
{
/// Least-squares line γ ≈ intercept + rate · (N − first) over cycles first..last.
struct LinearFit
{
  double rate         = 0.0; ///< slope, strain per cycle
  double intercept    = 0.0; ///< γ at N = first
  double r2           = 0.0; ///< coefficient of determination (0 when γ is constant)
  double rms_residual = 0.0; ///< sqrt(SSE / count), strain
};

/// Fits a line to values[first..last] (indices inclusive, last ≥ first).
LinearFit fit_line(const std::vector<double> &values, std::size_t first, std::size_t last);

struct RegimeOptions
{
  std::size_t min_length          = 20;   ///< cycles of the shortest regime
  double      min_r2              = 0.95; ///< R² a regime's line must reach (TARGETS.md C1)
  double      max_half_rate_ratio = 1.5;  ///< largest ratio of the two half slopes
  std::size_t burst_window        = 21;   ///< increments in the running median (odd)
  double      burst_threshold     = 10.0; ///< burst: deviation above this many s
};

/// A ratcheting regime: cycles first..last (indices into γ_N, inclusive).
struct Regime
{
  std::size_t first          = 0;
  std::size_t last           = 0;
  double      rate_per_cycle = 0.0; ///< Δγ per cycle of the line
  double      r2             = 0.0;
  double      rms_residual   = 0.0; ///< strain
};

/// A burst between two regimes: from the last cycle of one to the first of the next.
struct Burst
{
  std::size_t first       = 0;
  std::size_t last        = 0;
  double      delta_gamma = 0.0; ///< γ_last − γ_first
};

struct RatchetingAnalysis
{
  std::vector<Regime>      regimes;               ///< in cycle order
  std::vector<Burst>       bursts;                ///< one between each pair of consecutive regimes
  double                   increment_scale = 0.0; ///< s of the burst test, strain per cycle
  std::vector<std::size_t> burst_increments; ///< indices N of the burst increments γ_N − γ_{N−1}
};

/// Finds the ratcheting regimes of γ_N (one value per cycle, index = cycle).
RatchetingAnalysis detect_ratcheting(const std::vector<double> &gamma,
                                     const RegimeOptions       &options = RegimeOptions());

/// Longest regime (first in cycle order on ties), nullptr when there is none.
const Regime *longest_regime(const RatchetingAnalysis &analysis);
} // namespace rve
