/// `rve critical-state`: TARGETS.md B4, a dense and a loose periodic sample sheared at
/// constant lateral pressure to a large axial strain (critical_state.h); residual void
/// ratios and deviators compared per seed, judged over seeds.
#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "apps/rve/experiment_options.h"
#include "lab/critical_state.h"
#include "lab/experiment.h"

#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <iostream>
#include <limits>
#include <sstream>

namespace
{
using namespace rve;

/// One shear task: a sample of one seed, dense or loose, at one rate.
struct Task
{
  std::uint64_t seed  = 0;
  bool          dense = true;
  double        rate  = 0; ///< [1/s]
};

const char *kind(bool dense)
{
  return dense ? "dense" : "loose";
}

/// Turn seed of the retry of a loose preparation that does not relax.
constexpr std::uint64_t retry_turn_offset = 1000;

/// Prepares the sample of the task (perfect packing or the loose periodic route) at p0 and
/// shears it. **Choice:** a loose preparation that does not relax (e.g. the period-two
/// chatter of a grain at a sliding contact) is retried once with the grains turned by
/// another seed, seed + 1000, on the same tessellation (said in the run's message); a
/// second failure is a failed run.
CriticalStateRun run_task(const Task &t, const CriticalStateSettings &st)
{
  const double shrink = t.dense ? 1.0 : st.loose_shrink;
  std::string  first_failure;
  for (std::uint64_t turn_seed : {t.seed, t.seed + retry_turn_offset})
    {
      try
        {
          const dem::PreparedSample ps =
              prepare_isotropic_sample(st.cells, shrink, st.p0, t.seed, turn_seed);
          CriticalStateRun r =
              shear_to_critical_state(dem::rve_state_of(ps), ps.void_ratio, st, t.rate);
          if (!first_failure.empty())
            r.message = "prepared with turn seed " + std::to_string(turn_seed) + " (turn seed " +
                        std::to_string(t.seed) + ": " + first_failure + ")" +
                        (r.message.empty() ? "" : "; " + r.message);
          return r;
        }
      catch (const std::runtime_error &e)
        {
          if (!first_failure.empty() || t.dense)
            {
              CriticalStateRun r;
              r.initial_void_ratio  = std::numeric_limits<double>::quiet_NaN();
              r.residual_void_ratio = r.residual_q = r.peak_q = r.initial_void_ratio;
              r.message = std::string("preparation: ") + e.what() +
                          (first_failure.empty() ? ""
                                                 : " (turn seed " + std::to_string(t.seed) + ": " +
                                                       first_failure + ")");
              return r;
            }
          first_failure = e.what();
        }
    }
  return CriticalStateRun(); // not reached: the loop returns
}

void write_run(util::JsonWriter &j, const std::string &key, const CriticalStateRun &r)
{
  j.key(key);
  j.begin_object();
  j.field("initial_void_ratio", r.initial_void_ratio);
  j.field("residual_void_ratio", r.residual_void_ratio);
  j.field("residual_q_Pa", r.residual_q);
  j.field("residual_void_ratio_se", r.residual_void_ratio_error);
  j.field("residual_q_se_Pa", r.residual_q_error);
  j.field("peak_q_Pa", r.peak_q);
  j.field("lateral_stress_error_max_Pa", r.lateral_stress_error);
  j.field("lateral_stress_error_mean_Pa", r.mean_lateral_stress_error);
  j.field("steps", r.steps);
  j.field("ok", r.ok);
  j.field("message", r.message);
  j.end_object();
}

int run_critical_state(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve critical-state",
      "Critical state (TARGETS.md B4): per seed a dense sample (the perfect packing) and a loose\n"
      "one (periodic route of MODEL.md §5, grains shrunk by --loose-shrink, mu_prep = mu), both\n"
      "isotropic at p0, sheared on the periodic cell with mixed control (axial strain ramped at\n"
      "--rate, sigma2 = p0 and the shear stress servo-held) to eps1 = --strain. Residual void\n"
      "ratio and sigma1 - sigma2: means over eps1 in [2/3, 1] x strain; dense vs loose relative\n"
      "differences judged over the seeds (bands 10 % and 15 %). The quasi-static check repeats\n"
      "the first seed's runs at half the rate. Writes DIR/summary.json, DIR/curves.csv and\n"
      "DIR/critical_state.png. --quick: 6x6 cells, strain 0.06 at 0.2 /s, one sample.");
  add_experiment_options(p, 1, 5);
  p.add_int("cells", "grains along each side of the periodic sample", 10);
  p.add_double("p0", "confining pressure [Pa]", 160e3);
  p.add_double("strain", "final axial strain eps1 (compression positive)", 0.3);
  p.add_double("rate", "axial strain rate [1/s]", 0.1);
  p.add_int("record", "DEM steps between records of the curves", 1000);
  p.add_double("loose-shrink", "grain shrink factor of the loose sample's preparation", 0.6);
  if (!p.parse(args))
    return 0;
  ExperimentOptions     o = read_experiment_options(p);
  CriticalStateSettings st;
  st.cells           = static_cast<int>(p.get_int("cells"));
  st.p0              = p.get_double("p0");
  st.max_strain      = p.get_double("strain");
  st.strain_rate     = p.get_double("rate");
  st.record_interval = static_cast<long>(p.get_int("record"));
  st.loose_shrink    = p.get_double("loose-shrink");
  st.validate();
  if (o.quick)
    {
      st.cells       = 6;
      st.max_strain  = 0.06;
      st.strain_rate = 0.2;
      o.samples      = 1;
    }
  const std::clock_t               cpu0  = std::clock();
  const std::vector<std::uint64_t> seeds = o.sample_seeds();

  // Tasks 0, 1: the first seed at half the rate (the longest, handed out first); then the
  // dense and loose run of every seed at the rate.
  std::vector<Task> tasks;
  for (bool dense : {true, false})
    tasks.push_back({seeds.front(), dense, 0.5 * st.strain_rate});
  for (std::uint64_t seed : seeds)
    for (bool dense : {true, false})
      tasks.push_back({seed, dense, st.strain_rate});
  Progress                            progress("critical-state", tasks.size(), "shear runs");
  const std::vector<CriticalStateRun> runs = parallel_map<CriticalStateRun>(
      tasks.size(), o.threads, [&](std::size_t i) { return run_task(tasks[i], st); }, &progress);
  progress.finish();
  const auto run_of = [&](std::size_t sample, bool dense) -> const CriticalStateRun & {
    return runs[2 + 2 * sample + (dense ? 0 : 1)];
  };

  const double        nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> de, dq;
  for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      const CriticalStateRun &d = run_of(s, true), &l = run_of(s, false);
      const bool              ok = d.ok && l.ok;
      de.push_back(ok ? relative_difference(d.residual_void_ratio, l.residual_void_ratio) : nan);
      dq.push_back(ok ? relative_difference(d.residual_q, l.residual_q) : nan);
    }
  const MeanSe de_m = mean_se(de), dq_m = mean_se(dq);
  // Quasi-static check: residual e and q of the first seed, rate vs half rate.
  // Next to the largest change, its statistical error: the batch-means errors of the two
  // window means compared, √(se_r² + se_r/2²) / |x(r/2)| — a change below it is not a
  // resolved rate effect (the residual state of a small cell fluctuates).
  double      qs = nan, qs_noise = nan;
  std::string qs_quantity;
  {
    std::vector<double>      changes, noise;
    std::vector<std::string> names;
    for (bool dense : {true, false})
      {
        const CriticalStateRun &full = run_of(0, dense), &half = runs[dense ? 0 : 1];
        if (!(full.ok && half.ok))
          continue;
        changes.push_back(
            quasi_static_check(full.residual_void_ratio, half.residual_void_ratio).relative_change);
        noise.push_back(std::hypot(full.residual_void_ratio_error, half.residual_void_ratio_error) /
                        std::abs(half.residual_void_ratio));
        names.push_back(std::string("residual e, ") + (dense ? "dense" : "loose"));
        changes.push_back(quasi_static_check(full.residual_q, half.residual_q).relative_change);
        noise.push_back(std::hypot(full.residual_q_error, half.residual_q_error) /
                        std::abs(half.residual_q));
        names.push_back(std::string("residual q, ") + (dense ? "dense" : "loose"));
      }
    if (changes.size() == 4)
      {
        const std::size_t k = static_cast<std::size_t>(
            std::max_element(changes.begin(), changes.end()) - changes.begin());
        qs          = changes[k];
        qs_noise    = noise[k];
        qs_quantity = names[k];
      }
  }
  const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;

  {
    CsvWriter                csv(o.out / "curves.csv",
                  {"seed",
                                  "sample",
                                  "rate_per_s",
                                  "eps1",
                                  "eps_v",
                                  "sigma1_Pa",
                                  "sigma2_Pa",
                                  "q_Pa",
                                  "void_ratio",
                                  "coordination",
                                  "sliding_fraction"},
                  "critical-state curves (TARGETS.md B4); compression positive, axis 1 = axial "
                                 "(y); q = sigma1 - sigma2;\nsample = dense or loose; rows at half the rate are "
                                 "the quasi-static check of the first seed");
    std::vector<std::size_t> order;
    for (std::size_t i = 2; i < tasks.size(); ++i)
      order.push_back(i);
    order.push_back(0);
    order.push_back(1);
    for (std::size_t i : order)
      for (const CriticalStateRecord &r : runs[i].curve)
        {
          csv.add(static_cast<long long>(tasks[i].seed))
              .add(kind(tasks[i].dense))
              .add(tasks[i].rate);
          csv.add(r.eps1).add(r.eps_v).add(r.sigma1).add(r.sigma2).add(r.q).add(r.void_ratio);
          csv.add(r.coordination).add(r.sliding_fraction);
          csv.end_row();
        }
  }

  int failed = 0;
  for (const CriticalStateRun &r : runs)
    failed += !r.ok;
  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", "rve critical-state");
  j.field("sign_convention", "compression positive; axis 1 = axial (y); q = sigma1 - sigma2");
  j.field("p0_Pa", st.p0);
  j.field("cells", st.cells);
  j.field("strain_rate_per_s", st.strain_rate);
  j.field("max_strain", st.max_strain);
  j.key("residual_window");
  j.begin_array();
  j.value(st.window_lo());
  j.value(st.window_hi());
  j.end_array();
  j.field("loose_shrink", st.loose_shrink);
  j.field("record_interval_steps", st.record_interval);
  j.key("samples");
  j.begin_array();
  for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      j.begin_object();
      j.field("seed", static_cast<unsigned long long>(seeds[s]));
      write_run(j, "dense", run_of(s, true));
      write_run(j, "loose", run_of(s, false));
      j.field("void_ratio_difference", de[s]);
      j.field("q_difference", dq[s]);
      j.end_object();
    }
  j.end_array();
  write_mean_se(j, "void_ratio_difference", de_m);
  write_mean_se(j, "q_difference", dq_m);
  j.key("targets");
  j.begin_object();
  j.field("B4_void_ratio", to_string(judge(de_m, {0.0, 0.10})));
  j.field("B4_residual_q", to_string(judge(dq_m, {0.0, 0.15})));
  j.end_object();
  j.field("quasi_static_change", qs);
  j.field("quasi_static_quantity", qs_quantity);
  j.field("quasi_static_noise", qs_noise);
  j.key("half_rate");
  j.begin_object();
  j.field("strain_rate_per_s", 0.5 * st.strain_rate);
  write_run(j, "dense", runs[0]);
  write_run(j, "loose", runs[1]);
  j.end_object();
  j.field("cpu_time_s", cpu);
  j.field("wall_time_s", progress.elapsed_s());
  j.field("failed_runs", failed);
  j.field("status", failed == 0 ? "ok" : "failed");
  j.end_object();
  write_summary(o.out, json.str());
  if (o.plot)
    run_plot_script("rve critical-state", "plot_critical_state.py", o.out, o.python);

  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!runs[i].ok)
      std::cerr << "rve critical-state: seed " << tasks[i].seed << " " << kind(tasks[i].dense)
                << " at " << tasks[i].rate << " /s: " << runs[i].message << "\n";
  std::cerr << "rve critical-state: |de|/e = " << de_m.mean << " +- " << de_m.se
            << ", |dq|/q = " << dq_m.mean << " +- " << dq_m.se << " (" << de_m.n
            << " samples); quasi-static change " << qs << "; " << cpu << " s CPU\n";
  return failed == 0 ? 0 : 1;
}
} // namespace

// A name with a hyphen cannot go through RVE_COMMAND (it pastes the name into an identifier).
static const rve::CommandRegistration critical_state_registration(
    "critical-state", "dense vs loose sample at large strain (TARGETS.md B4)", run_critical_state);
