// The thesis's cyclic test (PERFORMANCE.md, MODEL.md §8): cycles per hour at the thesis
// parameters (24×24 dense frame sample, p0 = 160 kPa, Δσ = 0.6 p0, t0 = 0.25 s, dt = 2.5 µs,
// one thread) against the thesis's 20 cycles per hour on a 2.4 GHz processor. The sample is
// prepared by the faster box route of `rve cyclic` (lab/cyclic_test.h); its time is
// reported separately. Prints one JSON document.
#include "lab/cyclic_test.h"
#include "util/json_writer.h"

#include "bench_common.h"

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

int main(int argc, char **argv)
{
  using namespace bench;
  std::string out;
  int         cycles = 1;
  for (int k = 1; k < argc; ++k)
    {
      const std::string a = argv[k];
      if (a == "--out" && k + 1 < argc)
        out = argv[++k];
      else if (a == "--cycles" && k + 1 < argc)
        cycles = std::atoi(argv[++k]);
      else
        {
          std::cerr << "usage: cyclic_bench [--cycles N] [--out FILE]\n";
          return 2;
        }
    }
  if (cycles < 1)
    {
      std::cerr << "cyclic_bench: argument --cycles must be >= 1\n";
      return 2;
    }
  rve::CyclicTestParameters p;
  p.cycles = cycles;
  std::cerr << "cyclic_bench: preparing the " << p.cells << "x" << p.cells << " frame sample\n";
  const rve::CyclicSample s = rve::prepare_cyclic_sample(p);
  if (!s.ok)
    {
      std::cerr << "cyclic_bench: " << s.message << "\n";
      return 1;
    }
  std::cerr << "cyclic_bench: " << cycles << " cycle(s) of 2 t0 = " << 2 * p.t0 << " s\n";
  const std::clock_t   c0 = std::clock();
  const rve::CyclicRun r  = rve::run_cycles(s, p);
  // Process CPU time: on a shared machine the wall-clock rate depends on the load.
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  if (!r.ok)
    {
      std::cerr << "cyclic_bench: " << r.message << "\n";
      return 1;
    }
  // Contacts of the prepared sample × steps: an estimate of the work.
  const long contact_steps = static_cast<long>(s.assembly.contacts().size()) * r.steps;

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("benchmark", "cyclic");
  j.field("cpu", cpu_model());
  j.field("date", utc_now());
  j.field("build_type", build_type());
  j.field("load_average", load_average());
  j.field("threads", 1);
  j.field("cells", p.cells);
  j.field("n_grains", s.assembly.n_grains());
  j.field("t0_s", p.t0);
  j.field("time_step_s", s.assembly.parameters().time_step);
  j.field("amplitude", p.amplitude);
  j.field("p0_Pa", p.p0);
  j.field("preparation_s", s.wall_time);
  j.field("preparation_steps", s.steps);
  j.field("volume_fraction", s.volume_fraction);
  j.field("rve_grains", r.rve_grains);
  j.field("cycles", cycles);
  j.field("steps", r.steps);
  j.field("cycle_seconds", r.wall_time / cycles);
  j.field("steps_per_second", r.steps / r.wall_time);
  j.field("ns_per_contact_step_estimate", 1e9 * r.wall_time / std::max(1L, contact_steps));
  j.field("cycles_per_hour", r.cycles_per_hour);
  j.field("cpu_seconds_per_cycle", cpu / cycles);
  j.field("cycles_per_cpu_hour", 3600.0 * cycles / cpu);
  j.field("thesis_cycles_per_hour", 20.0);
  j.field("ratio_to_thesis", r.cycles_per_hour / 20.0);
  j.field("ratio_to_thesis_cpu_time", 3600.0 * cycles / cpu / 20.0);
  j.field("gamma_last_cycle", r.cycles.back().gamma);
  j.end_object();
  std::cout << json.str() << "\n";
  std::cerr << "cyclic_bench: " << r.cycles_per_hour << " cycles per hour, "
            << r.cycles_per_hour / 20.0 << " x the thesis's 20 (" << 3600.0 * cycles / cpu / 20.0
            << " x per CPU hour)\n";
  if (!out.empty())
    std::ofstream(out) << json.str() << "\n";
  return 0;
}
