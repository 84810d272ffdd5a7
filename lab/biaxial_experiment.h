#pragma once
/// The biaxial experiment of `rve biaxial` (MODEL.md §3, TARGETS.md B1–B3): one biaxial test
/// (biaxial_test.h) per pressure and sample, the quasi-static check at half the rate, the
/// statistics over the samples and the verdicts.

#include "lab/biaxial_test.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rve
{
/// What to run.
struct BiaxialExperimentSettings
{
  BiaxialTestParameters      base;        ///< parameters of every run but p0 and the seed
  std::vector<double>        pressures;   ///< confining pressures p0 [Pa]
  std::vector<std::uint64_t> seeds;       ///< one sample per seed
  int                        threads = 1; ///< results do not depend on it
};

/// Results: runs[k · n_seeds + s] for pressure k and sample s, then the half-rate run.
struct BiaxialExperiment
{
  BiaxialExperimentSettings settings;
  std::vector<BiaxialRun>   runs;
  std::size_t               check_p    = 0; ///< pressure of the quasi-static check (160 kPa)
  double                    run_time_s = 0;

  std::size_t n_runs() const { return settings.pressures.size() * settings.seeds.size(); }
};

/// Runs every job on settings.threads threads (a progress line on stderr).
BiaxialExperiment run_biaxial_experiment(const BiaxialExperimentSettings &settings);

/// Writes DIR/curves.csv, peaks.csv and the snapshot of the highest pressure of the first
/// sample (snapshot_*.svg, snapshot grains, grain_stress.csv).
void write_biaxial_tables(const BiaxialExperiment &e, const std::filesystem::path &dir);

/// Headline numbers of the statistics (for the command's last line).
struct BiaxialHeadline
{
  double phi_deg = 0, psi_deg = 0, beta = 0, band_deg = 0, quasi_static_change = 0;
  int    failed = 0;
};

/// The summary.json document (statistics over the samples and the TARGETS.md verdicts);
/// `seed` and `samples` are the command's options.
std::string biaxial_summary_json(const BiaxialExperiment &e,
                                 std::uint64_t            seed,
                                 int                      samples,
                                 BiaxialHeadline         *headline = nullptr);
} // namespace rve
