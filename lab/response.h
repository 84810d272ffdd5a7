#pragma once
/// The response experiment of `rve response` (MODEL.md §7, TARGETS.md E2–E5): the envelope
/// experiment over a grid of pressures and stress ratios, E, ν, α, φ, ψ, h vs q/p, the linear
/// fits of φ and ψ vs q/p, and the parameter table of the FE elasto-plastic law
/// (fem/response_table.h).

#include "lab/envelope_experiment.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace rve
{
/// What to run: the envelope settings `base` at every (p, q/p) of the grid.
struct ResponseSettings
{
  EnvelopeSettings           base;
  std::vector<double>        pressures; ///< p [Pa]
  std::vector<double>        ratios;    ///< q/p, kept exactly as given (the table is a grid)
  std::vector<std::uint64_t> seeds;     ///< the samples
  int                        threads = 1;
};

/// One state of the grid.
struct ResponseState
{
  double                      p = 0, ratio = 0;
  EnvelopeKeys                keys; ///< the mean over the successful samples
  bool                        ok = false;
  std::string                 message;
  int                         samples_ok = 0;
  std::vector<EnvelopeKeys>   per_sample;    ///< by sample index (NaN keys for a failed sample)
  std::vector<std::string>    sample_status; ///< "ok" or the failure message, by sample index
  std::vector<SampleEnvelope> samples;       ///< the measured envelopes
};

/// The states and the flow-rule fits over them.
struct ResponseExperiment
{
  ResponseSettings           settings;
  std::vector<ResponseState> states; ///< pressure-major, ratios within
  /// φ, ψ = a + b q/p [°] over the states with a resolved plastic envelope.
  std::pair<double, double>          phi_fit, psi_fit;
  int                                states_used = 0;
  std::vector<std::array<double, 4>> sample_fits; ///< (φ0, φ1, ψ0, ψ1) per sample
  int                                failed_states() const;
};

/// Measures every state (one parallel map) and fits the flow rule; a failed state is named
/// on stderr.
ResponseExperiment run_response_experiment(const ResponseSettings &settings);

/// Writes DIR/states/<i>/ (envelope.csv, fits.csv), i = 1, 2, ... in grid order.
void write_response_states(const ResponseExperiment &e, const std::filesystem::path &dir);

/// Writes DIR/table.csv, the parameter table of the FE elasto-plastic law: a failed state
/// takes the nearest successful ratio at its pressure, an unresolved plastic envelope the
/// φ and ψ of the fits (both listed in its comment lines).
void write_response_table(const ResponseExperiment &e, const std::filesystem::path &dir);

/// The summary.json document; `seed` is the first sample's.
std::string response_summary_json(const ResponseExperiment &e, std::uint64_t seed);
} // namespace rve
