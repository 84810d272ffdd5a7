#include "apps/rve/experiment_options.h"

#include "apps/cli/plot.h"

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
  add_plot_options(p, "do not run the plot script");
}

ExperimentOptions read_experiment_options(const ArgumentParser &p)
{
  ExperimentOptions o;
  o.seed                  = p.get_uint64("seed");
  const long long samples = p.get_int("samples");
  if (samples < 1 || samples > 1000)
    throw UsageError("argument --samples: " + std::to_string(samples) +
                     " is outside the allowed range [1, 1000]");
  o.samples = static_cast<int>(samples);
  o.threads = read_thread_count(p);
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
