#include "apps/rve/experiment_options.h"

#include <system_error>

namespace rve
{
std::vector<std::uint64_t> ExperimentOptions::sample_seeds() const
{
  std::vector<std::uint64_t> s;
  for (int i = 0; i < samples; ++i)
    s.push_back(seed + static_cast<std::uint64_t>(i));
  return s;
}

void add_experiment_options(ArgumentParser &p, std::uint64_t default_seed, int default_samples)
{
  p.add_uint64("seed", "seed of the first sample (samples use seed, seed+1, ...)", default_seed);
  p.add_int("samples", "number of independent samples", default_samples);
  p.add_string("out", "output directory (created if missing)", std::nullopt);
  p.add_int("threads", "worker threads (results are identical for any count)", 1);
  p.add_flag("quick", "reduced run (see the command's description)");
  p.add_flag("no-plot", "do not run the plot script");
  p.add_string("python",
               "Python interpreter of the plot script (default: $FEDEM_PYTHON, else "
               "/usr/bin/python3 when it exists)",
               "");
}

ExperimentOptions read_experiment_options(const ArgumentParser &p)
{
  ExperimentOptions o;
  o.seed                  = p.get_uint64("seed");
  const long long samples = p.get_int("samples");
  if (samples < 1 || samples > 1000)
    throw UsageError("argument --samples: " + std::to_string(samples) +
                     " is outside the allowed range [1, 1000]");
  o.samples               = static_cast<int>(samples);
  const long long threads = p.get_int("threads");
  if (threads < 1 || threads > 256)
    throw UsageError("argument --threads: " + std::to_string(threads) +
                     " is outside the allowed range [1, 256]");
  o.threads = static_cast<int>(threads);
  o.out     = p.get_string("out");
  if (o.out.empty())
    throw UsageError("argument --out: empty directory name");
  o.quick  = p.get_flag("quick");
  o.plot   = !p.get_flag("no-plot");
  o.python = p.get_string("python");
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec || !std::filesystem::is_directory(o.out))
    throw UsageError("argument --out: cannot create directory '" + o.out.string() + "'");
  return o;
}
} // namespace rve
