// The thesis's cyclic test (PERFORMANCE.md, MODEL.md §8): cycles per CPU hour at the thesis
// parameters (24×24 dense frame sample, p0 = 160 kPa, Δσ = 0.6 p0, t0 = 0.25 s, one thread)
// against the thesis's 20 cycles per hour on a 2.4 GHz processor.
//
// One sample (the box route of `rve cyclic`, lab/cyclic_test.h; its time is reported
// separately) takes the same cycles three times:
//   1. `thesis`: the thesis's integration, Gear c0 = 3/16 at dt = 2.5 µs = ts/10, the
//      Sutherland–Hodgman clip (the baseline, timed in the same run);
//   2. `thesis_half_dt`: the same Gear at dt = 1.25 µs = ts/20 (the dt convergence of the
//      thesis's own integration);
//   3. `candidate`: the integration of --integrator, --time-step, --clip (default velocity
//      Verlet at 5 µs = ts/5 with the walk clip);
//   4. `candidate_half_rate`: the candidate at 2 t0 (the thesis's quasi-static check:
//      halving the rate changes the result < 5 %; --no-rate-check skips it).
// The result compared (as `rve cyclic`'s quasi-static check): the γ amplitude of cycle 1 and
// the ratchet γ_N − γ_1 over the cycles, each as |x − x_ref| / |x_ref|. Prints one JSON
// document.
#include "dem/relaxation.h"
#include "lab/cyclic_experiment.h"
#include "lab/cyclic_test.h"
#include "lab/experiment.h"
#include "util/json_writer.h"
#include "util/resources.h"

#include "bench_common.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace
{
struct Timed
{
  rve::CyclicRun run;
  double         cpu_s = 0;
};

Timed timed_cycles(const rve::CyclicSample         &s,
                   const rve::CyclicTestParameters &p,
                   const std::string               &label)
{
  std::cerr << "cyclic_bench: " << label << ": " << p.cycles << " cycle(s) of 2 t0 = " << 2 * p.t0
            << " s, " << p.integrator << " at dt = " << p.time_step << " s, " << p.clip
            << " clip\n";
  Timed        t;
  const double c0 = util::thread_cpu_seconds();
  t.run           = rve::run_cycles(s, p, [&](const rve::CycleRecord &c) {
    std::cerr << "cyclic_bench:   cycle " << c.n << " gamma_N = " << c.gamma << "\n";
  });
  t.cpu_s         = util::thread_cpu_seconds() - c0;
  return t;
}

double ratchet(const rve::CyclicRun &r)
{
  return r.cycles.back().gamma - r.cycles.front().gamma;
}

void write_run(util::JsonWriter                &j,
               const std::string               &key,
               const rve::CyclicTestParameters &p,
               const Timed                     &t,
               long                             contacts)
{
  j.key(key);
  j.begin_object();
  j.field("integrator", p.integrator);
  j.field("time_step_s", p.time_step);
  j.field("clip", p.clip);
  j.field("t0_s", p.t0);
  j.field("cycles", p.cycles);
  j.field("steps", t.run.steps);
  j.field("cpu_seconds_per_cycle", t.cpu_s / p.cycles);
  j.field("cycles_per_cpu_hour", 3600.0 * p.cycles / t.cpu_s);
  j.field("ratio_to_thesis_cpu_time", 3600.0 * p.cycles / t.cpu_s / 20.0);
  j.field("ns_per_contact_step_estimate",
          1e9 * t.cpu_s / std::max(1L, contacts * std::max(1L, t.run.steps)));
  j.field("gamma_amplitude_cycle_1", rve::loop_amplitude(t.run, 1));
  j.field("ratchet_gamma_N_minus_gamma_1", ratchet(t.run));
  j.field("gamma_last_cycle", t.run.cycles.back().gamma);
  j.field("volume_fraction_last_cycle", t.run.cycles.back().volume_fraction);
  j.end_object();
}

int usage(const std::string &why)
{
  std::cerr << "cyclic_bench: " << why
            << "\nusage: cyclic_bench [--cycles N] [--integrator gear|gear-3/20|verlet] "
               "[--time-step DT] [--clip walk|sutherland-hodgman] [--no-rate-check] [--out "
               "FILE]\n";
  return 2;
}
} // namespace

int main(int argc, char **argv)
{
  using namespace bench;
  std::string               out;
  bool                      rate_check = true;
  rve::CyclicTestParameters thesis;
  thesis.cycles                       = 3;
  rve::CyclicTestParameters candidate = thesis;
  candidate.integrator                = "verlet";
  candidate.time_step                 = 5e-6;
  candidate.clip                      = "walk";
  try
    {
      for (int k = 1; k < argc; ++k)
        {
          const std::string a    = argv[k];
          auto              next = [&]() -> std::string {
            if (k + 1 >= argc)
              throw std::invalid_argument("argument " + a + " needs a value");
            return argv[++k];
          };
          if (a == "--out")
            out = next();
          else if (a == "--cycles")
            thesis.cycles = candidate.cycles = std::stoi(next());
          else if (a == "--integrator")
            candidate.integrator = next();
          else if (a == "--time-step")
            candidate.time_step = std::stod(next());
          else if (a == "--clip")
            candidate.clip = next();
          else if (a == "--no-rate-check")
            rate_check = false;
          else
            return usage("unknown argument " + a);
        }
      if (thesis.cycles < 2)
        return usage("argument --cycles: " + std::to_string(thesis.cycles) +
                     " is outside [2, 1e7] (the ratchet needs two cycles)");
      candidate.validate();
    }
  catch (const std::exception &e)
    {
      return usage(e.what());
    }
  rve::CyclicTestParameters half_rate = candidate;
  half_rate.t0                        = 2 * candidate.t0;

  const std::string load_start = load_average(), date = utc_now();
  std::cerr << "cyclic_bench: preparing the " << thesis.cells << "x" << thesis.cells
            << " frame sample\n";
  const rve::CyclicSample s = rve::prepare_cyclic_sample(thesis);
  if (!s.ok)
    {
      std::cerr << "cyclic_bench: " << s.message << "\n";
      return 1;
    }
  rve::CyclicTestParameters thesis_half_dt = thesis;
  thesis_half_dt.time_step                 = 0.5 * thesis.time_step;
  const Timed base                         = timed_cycles(s, thesis, "thesis");
  const Timed fine = timed_cycles(s, thesis_half_dt, "thesis at half its dt");
  const Timed cand = timed_cycles(s, candidate, "candidate");
  Timed       half;
  if (rate_check)
    half = timed_cycles(s, half_rate, "candidate at half the rate");
  for (const Timed *t : std::vector<const Timed *>{&base, &fine, &cand, &half})
    if ((t != &half || rate_check) && !t->run.ok)
      {
        std::cerr << "cyclic_bench: " << t->run.message << "\n";
        return 1;
      }
  const long contacts = static_cast<long>(s.assembly.contacts().size());

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("benchmark", "cyclic");
  j.field("cpu", cpu_model());
  j.field("date", date);
  j.field("build_type", build_type());
  j.field("load_average_start", load_start);
  j.field("load_average_end", load_average());
  j.field("threads", 1);
  j.field("cells", thesis.cells);
  j.field("n_grains", s.assembly.n_grains());
  j.field("contacts_at_start", contacts);
  j.field("t0_s", thesis.t0);
  j.field("amplitude", thesis.amplitude);
  j.field("p0_Pa", thesis.p0);
  j.field("preparation_s", s.wall_time);
  j.field("preparation_steps", s.steps);
  j.field("volume_fraction", s.volume_fraction);
  j.field("rve_grains", base.run.rve_grains);
  j.field("thesis_cycles_per_hour", 20.0);
  write_run(j, "thesis", thesis, base, contacts);
  write_run(j, "thesis_half_dt", thesis_half_dt, fine, contacts);
  write_run(j, "candidate", candidate, cand, contacts);
  // the linear estimate of the critical dt on the prepared sample (dem/relaxation.h)
  j.field("critical_time_step_estimate_s",
          dem::critical_time_step(s.assembly, candidate.integrator));
  if (rate_check)
    write_run(j, "candidate_half_rate", half_rate, half, contacts);
  j.field("speedup_candidate_over_thesis",
          base.cpu_s / thesis.cycles / (cand.cpu_s / candidate.cycles));
  // the candidate against the thesis's integration on the same sample, and its own rate check
  auto compare = [&](const std::string &key, const Timed &x, const Timed &ref) {
    const rve::QuasiStaticCheck amplitude =
        rve::quasi_static_check(rve::loop_amplitude(x.run, 1), rve::loop_amplitude(ref.run, 1));
    const rve::QuasiStaticCheck ratchets =
        rve::quasi_static_check(ratchet(x.run), ratchet(ref.run));
    rve::write_quasi_static(j, key + "_amplitude", amplitude);
    rve::write_quasi_static(j, key + "_ratchet", ratchets);
    return std::pair{amplitude, ratchets};
  };
  compare("candidate_vs_thesis", cand, base);
  const auto [amplitude, ratchets] = compare("candidate_vs_thesis_half_dt", cand, fine);
  compare("thesis_vs_thesis_half_dt", base, fine);
  if (rate_check)
    compare("quasi_static", cand, half);
  j.end_object();
  std::cout << json.str() << "\n";
  std::cerr << "cyclic_bench: thesis " << 3600.0 * thesis.cycles / base.cpu_s
            << " cycles per CPU hour, candidate " << 3600.0 * candidate.cycles / cand.cpu_s << " ("
            << base.cpu_s / cand.cpu_s << "x); against the thesis's Gear at half its dt: "
            << "amplitude difference " << amplitude.relative_change << ", ratchet difference "
            << ratchets.relative_change << "\n";
  if (!out.empty())
    std::ofstream(out) << json.str() << "\n";
  return 0;
}
