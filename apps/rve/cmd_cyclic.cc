/// `rve cyclic`: the cyclic loading test of MODEL.md §8 (TARGETS.md C1) on dense frame
/// samples; definitions of the measured quantities in cyclic_test.h.
#include "cli.h"
#include "lab/cyclic_test.h"
#include "lab/experiment.h"
#include "lab/ratcheting.h"

#include "dem/json_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using namespace rve;

double nan() { return std::numeric_limits<double>::quiet_NaN(); }

/// γ amplitude (max − min) over the loop points of cycle n.
double loop_amplitude(const CyclicRun &r, int n)
{
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const LoopPoint &p : r.loops)
    if (p.n == n)
      {
        lo = std::min(lo, p.gamma);
        hi = std::max(hi, p.gamma);
      }
  return hi >= lo ? hi - lo : nan();
}

int run_cyclic(const std::vector<std::string> &args)
{
  ArgumentParser p(
    "rve cyclic",
    "Cyclic loading (MODEL.md §8, TARGETS.md C1): dense sample in four walls (box route with "
    "short\npreparation cycles), isotropic compression to p0, sigma1 = p0 held, sigma2 = p0 + "
    "dsigma[1 - cos(pi t/t0)]/2.\nStrain of the RVE within --rve-radius grain sizes of the "
    "centre (contour strain). Also runs the\nmu = infinity control (--control-cycles) on every "
    "sample and the quasi-static check (three cycles at 2 t0)\non the first sample. Writes DIR/summary.json, "
    "cycles.csv, loops.csv, control.csv and PNG plots. Compression\npositive, gamma = eps1 - "
    "eps2, axis 1 = y. --quick: 3 cycles of t0 = 0.02 s, 5 preparation cycles.");
  add_experiment_options(p);
  p.add_int("cells", "Voronoi cells along each side (>= 24 for the RVE of radius 10)", 24);
  p.add_int("cycles", "load cycles (one cycle = 2 t0)", 10);
  p.add_double("amplitude", "dsigma / p0", 0.6);
  p.add_double("t0", "half period t0 [s] (MODEL.md §4 choice)", 0.25);
  p.add_double("p0", "confining pressure [Pa]", 160e3);
  p.add_double("rve-radius", "RVE radius in grain sizes sqrt(mean grain area)", 10);
  p.add_int("records", "points per cycle of the hysteresis loops", 40);
  p.add_int("prep-cycles", "wall-load cycles of the box preparation", 20);
  p.add_double("prep-cycle-time", "period of the preparation cycles [s]", 0.01);
  p.add_double("settle", "hold at p0 before the cycles [s]", 0.05);
  p.add_int("control-cycles", "cycles of the mu = infinity control run of every sample (0: none)",
            6);
  p.add_flag("mu-infinite", "run the main cycles with mu = infinity as well");
  p.add_flag("no-rate-check", "skip the quasi-static check (three cycles at 2 t0)");
  if (!p.parse(args))
    return 0;
  const ExperimentOptions o = read_experiment_options(p);
  CyclicTestParameters    base;
  base.cells             = static_cast<int>(p.get_int("cells"));
  base.cycles            = static_cast<int>(p.get_int("cycles"));
  base.amplitude         = p.get_double("amplitude");
  base.t0                = p.get_double("t0");
  base.p0                = p.get_double("p0");
  base.rve_radius        = p.get_double("rve-radius");
  base.records_per_cycle = static_cast<int>(p.get_int("records"));
  base.prep_cycles       = static_cast<int>(p.get_int("prep-cycles"));
  base.prep_cycle_time   = p.get_double("prep-cycle-time");
  base.settle_time       = p.get_double("settle");
  if (p.get_flag("mu-infinite"))
    base.friction = std::numeric_limits<double>::infinity();
  const long long control_cycles = p.get_int("control-cycles");
  if (control_cycles < 0 || control_cycles > 1000000)
    throw UsageError("argument --control-cycles: " + std::to_string(control_cycles) +
                     " is outside the allowed range [0, 1000000]");
  const bool rate_check = !p.get_flag("no-rate-check");
  if (o.quick)
    {
      base.cycles      = 3;
      base.t0          = 0.02;
      base.prep_cycles = 5;
    }
  base.validate();

  const std::vector<std::uint64_t> seeds = o.sample_seeds();
  Progress prep_progress("rve cyclic: preparation", seeds.size(), "samples");
  const std::vector<CyclicSample> samples = parallel_map<CyclicSample>(
    seeds.size(), o.threads,
    [&](std::size_t i) {
      CyclicTestParameters q = base;
      q.seed                 = seeds[i];
      return prepare_cyclic_sample(q);
    },
    &prep_progress);
  prep_progress.finish();

  // Jobs: the main cycles of every sample, then the μ = ∞ control of every sample and the
  // half-rate check on the first sample (short, so they fill the threads at the end).
  const std::size_t n_main       = seeds.size();
  const bool        with_control = control_cycles > 0;
  const std::size_t n_ctrl       = with_control ? n_main : 0;
  const std::size_t i_ctrl       = n_main;          // first control job
  const std::size_t i_rate       = n_main + n_ctrl; // when rate_check
  const std::size_t n_jobs       = n_main + n_ctrl + rate_check;
  const int         rate_cycles  = std::min(3, base.cycles);
  Progress          progress("rve cyclic", n_jobs, "runs");
  // A line per cycle of the main run of the first sample (at most one every 10 s): the runs
  // are long (one cycle is 2 t0 / dt steps).
  const auto cycles_start = std::chrono::steady_clock::now();
  auto       last_line    = cycles_start;
  auto       cycle_line   = [&](const CycleRecord &c) {
    const auto now = std::chrono::steady_clock::now();
    if (c.n < base.cycles && std::chrono::duration<double>(now - last_line).count() < 10)
      return;
    last_line            = now;
    const double elapsed = std::chrono::duration<double>(now - cycles_start).count();
    std::cerr << "[rve cyclic] sample 1: cycle " << c.n << '/' << base.cycles << ", gamma "
              << c.gamma << ", Phi " << c.volume_fraction << ", " << std::lround(elapsed)
              << " s, ETA " << std::lround(elapsed / c.n * (base.cycles - c.n)) << " s\n";
  };
  const std::vector<CyclicRun> runs = parallel_map<CyclicRun>(
    n_jobs, o.threads,
    [&](std::size_t i) {
      CyclicTestParameters q = base;
      if (i == 0)
        return run_cycles(samples[i], q, cycle_line);
      if (i < n_main)
        return run_cycles(samples[i], q);
      if (i < n_main + n_ctrl)
        {
          q.friction = std::numeric_limits<double>::infinity();
          q.cycles   = static_cast<int>(control_cycles);
          return run_cycles(samples[i - n_main], q);
        }
      q.t0     = 2 * base.t0;
      q.cycles = rate_cycles;
      return run_cycles(samples[0], q);
    },
    &progress);
  progress.finish();

  {
  CsvWriter cyc(o.out / "cycles.csv",
                {"seed", "n", "gamma", "eps1", "eps2", "volume_fraction", "sliding_fraction",
                 "coordination", "contacts_made", "contacts_lost"},
                "per cycle, at its end (sigma2 = p0); compression positive, gamma = eps1 - eps2 "
                "of the RVE contour strain; sliding fraction averaged over the cycle; contacts "
                "made/lost between the cycle's records");
  CsvWriter loops(o.out / "loops.csv",
                  {"seed", "n", "time_s", "sigma2_Pa", "q_Pa", "eps1", "eps2", "gamma"},
                  "hysteresis loops; q = sigma1 - sigma2 (compression positive)");
  for (std::size_t s = 0; s < n_main; ++s)
    {
      for (const CycleRecord &c : runs[s].cycles)
        {
          cyc.add(static_cast<long long>(seeds[s])).add(c.n).add(c.gamma).add(c.eps1).add(c.eps2);
          cyc.add(c.volume_fraction).add(c.sliding_fraction).add(c.coordination);
          cyc.add(c.contacts_made).add(c.contacts_lost).end_row();
        }
      for (const LoopPoint &l : runs[s].loops)
        {
          loops.add(static_cast<long long>(seeds[s])).add(l.n).add(l.time).add(l.sigma2);
          loops.add(l.q).add(l.eps1).add(l.eps2).add(l.gamma).end_row();
        }
    }
  }

  // μ = ∞ control of every sample: |γ_N − γ_{N−1}| for N ≥ 2, and its mean over the second
  // half of the control cycles (after the shakedown), the number C1 compares with 1e-12.
  struct ControlStats
  {
    double mean = nan(), max = nan(), late = nan(), made = nan(), lost = nan();
  };
  std::vector<ControlStats> control(n_main);
  if (with_control)
    {
      CsvWriter ctl(o.out / "control.csv",
                    {"seed", "n", "gamma", "increment", "contacts_made", "contacts_lost"},
                    "mu = infinity control of every sample; increment = gamma_N - gamma_{N-1}");
      for (std::size_t s = 0; s < n_main; ++s)
        {
          const CyclicRun &c = runs[i_ctrl + s];
          double           sum = 0, mx = 0, late = 0, made = 0, lost = 0;
          int              count = 0, n_late = 0;
          const std::size_t from = std::max<std::size_t>(1, c.cycles.size() / 2);
          for (std::size_t k = 0; k < c.cycles.size(); ++k)
            {
              const double inc = k ? c.cycles[k].gamma - c.cycles[k - 1].gamma : c.cycles[k].gamma;
              ctl.add(static_cast<long long>(seeds[s])).add(c.cycles[k].n).add(c.cycles[k].gamma);
              ctl.add(inc).add(c.cycles[k].contacts_made).add(c.cycles[k].contacts_lost).end_row();
              if (k)
                {
                  sum += std::abs(inc);
                  mx = std::max(mx, std::abs(inc));
                  ++count;
                }
              if (k >= from)
                {
                  late += std::abs(inc);
                  made += c.cycles[k].contacts_made;
                  lost += c.cycles[k].contacts_lost;
                  ++n_late;
                }
            }
          if (count)
            {
              control[s].mean = sum / count;
              control[s].max  = mx;
            }
          if (n_late)
            {
              control[s].late = late / n_late;
              control[s].made = made / n_late;
              control[s].lost = lost / n_late;
            }
        }
    }

  // Regimes of every sample; the first sample's are also written at the top level.
  RegimeOptions ro;
  ro.min_length = static_cast<std::size_t>(std::min(20, std::max(4, base.cycles / 2)));
  std::vector<RatchetingAnalysis> analysis(n_main);
  std::vector<double>             rates;
  std::vector<std::string>        rate_source;
  for (std::size_t s = 0; s < n_main; ++s)
    {
      std::vector<double> gamma;
      for (const CycleRecord &c : runs[s].cycles)
        gamma.push_back(c.gamma);
      if (gamma.size() < 3)
        {
          rates.push_back(nan());
          rate_source.push_back("too few cycles");
          continue;
        }
      analysis[s] = detect_ratcheting(gamma, ro);
      if (const Regime *r = longest_regime(analysis[s]))
        {
          rates.push_back(r->rate_per_cycle);
          rate_source.push_back("longest regime");
        }
      else
        {
          rates.push_back(fit_line(gamma, 1, gamma.size() - 1).rate);
          rate_source.push_back("no regime: line fit over cycles 2..N");
        }
    }
  const MeanSe rate = mean_se(rates);
  std::vector<double> cph;
  for (std::size_t s = 0; s < n_main; ++s)
    cph.push_back(runs[s].ok ? runs[s].cycles_per_hour : nan());
  const MeanSe cycles_per_hour = mean_se(cph);
  // Quasi-static check on the first sample: the γ amplitude of cycle 1 and the ratchet
  // γ_3 − γ_1 of cycles 2–3, at t0 and 2 t0; the larger relative change is reported.
  QuasiStaticCheck qs, qs_amplitude, qs_ratchet;
  qs.relative_change = qs_amplitude.relative_change = qs_ratchet.relative_change = nan();
  if (rate_check)
    {
      qs_amplitude = quasi_static_check(loop_amplitude(runs[0], 1), loop_amplitude(runs[i_rate], 1));
      const auto &a = runs[0].cycles, &b = runs[i_rate].cycles;
      if (rate_cycles >= 3 && a.size() >= 3 && b.size() >= 3)
        qs_ratchet = quasi_static_check(a[2].gamma - a[0].gamma, b[2].gamma - b[0].gamma);
      qs = qs_amplitude;
      if (std::isfinite(qs_ratchet.relative_change) &&
          !(qs_ratchet.relative_change <= qs.relative_change))
        qs = qs_ratchet;
    }

  std::ostringstream json;
  dem::JsonWriter    j(json);
  const auto         regime_object = [&](std::size_t s, const Regime &r) {
    j.begin_object();
    j.field("first", static_cast<long long>(runs[s].cycles[r.first].n));
    j.field("last", static_cast<long long>(runs[s].cycles[r.last].n));
    j.field("cycles", static_cast<long long>(r.last - r.first + 1));
    j.field("rate_per_cycle", r.rate_per_cycle);
    j.field("r2", r.r2);
    j.end_object();
  };
  const auto burst_array = [&](std::size_t s) {
    j.begin_array();
    for (const Burst &b : analysis[s].bursts)
      {
        j.begin_object();
        j.field("first", static_cast<long long>(runs[s].cycles[b.first].n));
        j.field("last", static_cast<long long>(runs[s].cycles[b.last].n));
        j.field("delta_gamma", b.delta_gamma);
        j.end_object();
      }
    j.end_array();
  };
  j.begin_object();
  j.field("program", "rve cyclic");
  j.field("sign_convention",
          "compression positive; axis 1 = y (sigma1 = p0, top/bottom walls), axis 2 = x "
          "(sigma2 cycled, left/right walls); gamma = eps1 - eps2");
  j.field("cells", base.cells);
  j.field("n_grains", samples[0].assembly.n_grains());
  j.field("samples", o.samples);
  j.field("seed", static_cast<unsigned long long>(o.seed));
  j.field("p0_Pa", base.p0);
  j.field("amplitude", base.amplitude);
  j.field("t0_s", base.t0);
  j.field("friction", base.friction);
  j.field("preparation", samples[0].protocol);
  j.field("preparation_time_s", samples[0].wall_time);
  j.field("initial_volume_fraction", samples[0].volume_fraction);
  j.field("rve_grains", runs[0].rve_grains);
  j.field("rve_diameter_m", runs[0].rve_diameter);
  j.field("grain_size_m", runs[0].grain_size);
  j.key("cycles");
  j.begin_array();
  for (const CycleRecord &c : runs[0].cycles)
    {
      j.begin_object();
      j.field("n", c.n);
      j.field("gamma", c.gamma);
      j.field("volume_fraction", c.volume_fraction);
      j.field("sliding_fraction", c.sliding_fraction);
      j.field("coordination", c.coordination);
      j.field("contacts_made", c.contacts_made);
      j.field("contacts_lost", c.contacts_lost);
      j.end_object();
    }
  j.end_array();
  j.key("regimes");
  j.begin_array();
  for (const Regime &r : analysis[0].regimes)
    regime_object(0, r);
  j.end_array();
  j.key("bursts");
  burst_array(0);
  j.field("regime_min_length", static_cast<long long>(ro.min_length));
  j.field("regime_definition",
          "R^2 >= 0.95 of the line of gamma_N, half slopes within a factor 1.5, no burst "
          "increment (apps/rve/ratcheting.h)");
  j.field("ratchet_rate_per_cycle", rates.empty() ? nan() : rates[0]);
  j.field("ratchet_rate_source", rate_source.empty() ? "none" : rate_source[0]);
  write_mean_se(j, "ratchet_rate_over_samples", rate);
  j.key("per_sample");
  j.begin_array();
  for (std::size_t s = 0; s < n_main; ++s)
    {
      const CyclicRun &r = runs[s];
      j.begin_object();
      j.field("seed", static_cast<unsigned long long>(seeds[s]));
      j.field("ok", r.ok);
      j.field("message", r.message);
      j.field("cycles_run", static_cast<long long>(r.cycles.size()));
      j.field("initial_volume_fraction", samples[s].volume_fraction);
      j.field("volume_fraction_first", r.cycles.empty() ? nan() : r.cycles.front().volume_fraction);
      j.field("volume_fraction_last", r.cycles.empty() ? nan() : r.cycles.back().volume_fraction);
      j.field("gamma_last", r.cycles.empty() ? nan() : r.cycles.back().gamma);
      j.key("longest_regime");
      if (const Regime *g = longest_regime(analysis[s]))
        regime_object(s, *g);
      else
        j.null();
      j.field("regimes", static_cast<long long>(analysis[s].regimes.size()));
      j.key("bursts");
      burst_array(s);
      j.field("ratchet_rate_per_cycle", rates[s]);
      j.field("ratchet_rate_source", rate_source[s]);
      j.field("cycles_per_hour", r.cycles_per_hour);
      j.key("mu_infinite_control");
      j.begin_object();
      j.field("cycles", with_control ? static_cast<long long>(runs[i_ctrl + s].cycles.size()) : 0LL);
      j.field("mean_abs_accumulation_per_cycle", control[s].mean);
      j.field("max_abs_accumulation_per_cycle", control[s].max);
      j.field("mean_abs_accumulation_second_half", control[s].late);
      j.field("contacts_made_per_cycle_second_half", control[s].made);
      j.field("contacts_lost_per_cycle_second_half", control[s].lost);
      j.field("status", with_control ? runs[i_ctrl + s].message : std::string("not run"));
      j.end_object();
      j.end_object();
    }
  j.end_array();
  j.field("cycles_per_hour", runs[0].cycles_per_hour);
  write_mean_se(j, "cycles_per_hour_over_samples", cycles_per_hour);
  j.field("thesis_cycles_per_hour", 20.0);
  j.field("quasi_static_change", qs.relative_change);
  if (rate_check)
    {
      write_quasi_static(j, "quasi_static", qs);
      write_quasi_static(j, "quasi_static_amplitude", qs_amplitude);
      write_quasi_static(j, "quasi_static_ratchet", qs_ratchet);
    }
  j.field("quasi_static_quantity",
          "largest of the relative changes of the gamma amplitude of cycle 1 and of the ratchet "
          "gamma_3 - gamma_1, t0 vs 2 t0, first sample");
  // The first sample's control at the top level (as before), the statistics over the
  // samples next to it.
  std::vector<double> late;
  for (const ControlStats &c : control)
    late.push_back(c.late);
  j.key("mu_infinite_control");
  j.begin_object();
  j.field("cycles", control_cycles);
  j.field("mean_abs_accumulation_per_cycle", control[0].mean);
  j.field("max_abs_accumulation_per_cycle", control[0].max);
  j.field("mean_abs_accumulation_second_half", control[0].late);
  j.field("below_1e-12", control[0].late < 1e-12);
  write_mean_se(j, "second_half_over_samples", mean_se(late));
  j.field("status", with_control ? runs[i_ctrl].message : std::string("not run"));
  j.end_object();
  int failed = 0;
  j.key("failures");
  j.begin_array();
  for (const CyclicRun &r : runs)
    if (!r.ok)
      {
        ++failed;
        j.value(r.message);
      }
  j.end_array();
  j.field("run_time_s", prep_progress.elapsed_s());
  j.end_object();
  write_summary(o.out, json.str());
  std::cerr << "rve cyclic: " << runs[0].cycles.size() << " cycles, gamma_N = "
            << (runs[0].cycles.empty() ? nan() : runs[0].cycles.back().gamma)
            << ", rate/cycle " << (rates.empty() ? nan() : rates[0]) << ", "
            << runs[0].cycles_per_hour << " cycles/hour, mu=inf accumulation " << control[0].late
            << ", " << failed << " failed runs\n";
  if (o.plot)
    run_plot_script("rve cyclic", "plot_cyclic.py", o.out);
  return runs[0].ok ? 0 : 1;
}
} // namespace

RVE_COMMAND(cyclic, "cyclic loading in a wall frame, ratcheting regimes (MODEL.md §8)",
            run_cyclic);
