#pragma once
/// Options every experiment subcommand of `rve` takes: `--seed`, `--samples`, `--out`,
/// `--threads`, `--quick`, `--no-plot`, `--python`.

#include "apps/cli/cli.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rve
{
struct ExperimentOptions
{
  std::uint64_t         seed    = 1; ///< seed of the first sample
  int                   samples = 1; ///< independent samples, seeds seed … seed + samples − 1
  std::filesystem::path out;         ///< output directory (created)
  int                   threads = 1; ///< worker threads (results do not depend on it)
  bool                  quick   = false; ///< reduced run (the command says what it reduces)
  bool                  plot    = true;  ///< run the plot script when matplotlib is available
  std::string           python;          ///< --python (empty: FEDEM_PYTHON or /usr/bin/python3)

  /// Seeds of the independent samples, in order.
  std::vector<std::uint64_t> sample_seeds() const;
};

/// Declares the common options on `p` (`--out` is required).
void add_experiment_options(ArgumentParser &p,
                            std::uint64_t   default_seed    = 1,
                            int             default_samples = 1);

/// Reads and checks the common options (UsageError naming the argument) and creates `out`.
ExperimentOptions read_experiment_options(const ArgumentParser &p);
} // namespace rve
