#pragma once
/// Ratcheting regimes of a cyclic test (MODEL.md §8, TARGETS.md C1): long stretches where the
/// deviatoric strain γ_N grows by a constant increment per cycle, separated by short bursts.
///
/// Algorithm: γ_N is cut into the piecewise-linear segmentation that minimises
/// Σ_segments SSE(linear fit) + β · (number of segments), solved exactly by dynamic
/// programming with PELT pruning (Killick, Fearnhead & Eckley, JASA 107, 2012; valid because
/// the SSE of a least-squares line only grows when a segment is extended). The penalty is
/// β = penalty · σ², with σ the noise of γ_N: given, or estimated robustly from the second
/// differences (for a line plus white noise Var(Δ²γ) = 6σ²; σ = 1.4826 MAD(Δ²γ)/√6, so bursts
/// do not inflate it). A segment is a regime when it has at least `min_length` cycles, R² of
/// its line ≥ `min_r2` and an RMS residual ≤ `max_rms_over_noise` · σ. A burst is the stretch
/// between two consecutive regimes.
///
/// A smoothly curved stretch of γ_N is cut into linear pieces whose length is set by the
/// noise; such pieces appear as adjacent regimes with a burst of one cycle step between them.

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
  std::size_t min_length         = 20;   ///< cycles of the shortest regime
  double      min_r2             = 0.95; ///< R² a regime's line must reach (TARGETS.md C1)
  double      max_rms_over_noise = 3.0;  ///< RMS residual bound, in units of σ
  double      penalty            = 0.0;  ///< β/σ² per segment; 0 → 4 ln n (n = cycles)
  double      noise              = 0.0;  ///< σ of γ_N; 0 → estimated from the series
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
  std::vector<Regime> regimes;       ///< in cycle order
  std::vector<Burst>  bursts;        ///< one between each pair of consecutive regimes
  double              noise   = 0.0; ///< σ used, strain
  double              penalty = 0.0; ///< β/σ² used
  /// Breakpoints of the segmentation: first index of every segment, in order.
  std::vector<std::size_t> segment_starts;
};

/// Finds the ratcheting regimes of γ_N (one value per cycle, index = cycle). The floor of the
/// noise is 1e-9 times the range of γ_N (and 1e-300), so a noise-free series is cut only where
/// its slope changes.
RatchetingAnalysis detect_ratcheting(const std::vector<double> &gamma,
                                     const RegimeOptions       &options = RegimeOptions());

/// Longest regime (first in cycle order on ties), nullptr when there is none.
const Regime *longest_regime(const RatchetingAnalysis &analysis);

} // namespace rve
