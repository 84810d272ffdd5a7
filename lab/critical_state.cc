#include "critical_state.h"

#include "dem/types.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rve
{
double
residual_mean(const std::vector<double> &x, const std::vector<double> &y, double lo, double hi)
{
  if (x.size() != y.size())
    throw std::invalid_argument("residual_mean: x and y differ in length");
  for (std::size_t k = 1; k < x.size(); ++k)
    if (!(x[k] > x[k - 1]))
      throw std::invalid_argument("residual_mean: x does not increase at index " +
                                  std::to_string(k));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (x.size() < 2 || !(lo < hi) || lo < x.front() || hi > x.back())
    return nan;
  const auto at = [&](std::size_t k, double xi) {
    return y[k] + (y[k + 1] - y[k]) * (xi - x[k]) / (x[k + 1] - x[k]);
  };
  double integral = 0;
  for (std::size_t k = 0; k + 1 < x.size(); ++k)
    {
      const double a = std::max(x[k], lo), b = std::min(x[k + 1], hi);
      if (a < b)
        integral += 0.5 * (at(k, a) + at(k, b)) * (b - a);
    }
  return std::isfinite(integral) ? integral / (hi - lo) : nan;
}

double residual_mean_error(
    const std::vector<double> &x, const std::vector<double> &y, double lo, double hi, int batches)
{
  if (batches < 2)
    throw std::invalid_argument("residual_mean_error: batches = " + std::to_string(batches) +
                                " < 2");
  std::vector<double> m;
  for (int b = 0; b < batches; ++b)
    m.push_back(
        residual_mean(x, y, lo + (hi - lo) * b / batches, lo + (hi - lo) * (b + 1) / batches));
  double mean = 0;
  for (double v : m)
    mean += v / batches;
  double var = 0;
  for (double v : m)
    var += (v - mean) * (v - mean) / (batches - 1);
  return std::sqrt(var / batches);
}

double relative_difference(double a, double b)
{
  return std::abs(a - b) / (0.5 * (a + b));
}

void CriticalStateSettings::validate() const
{
  dem::check_range("cells", cells, 3, 100);
  dem::check_range("p0", p0, 0, 1e12, true);
  dem::check_range("strain", max_strain, 0, 0.6, true);
  dem::check_range("rate", strain_rate, 0, 10, true);
  dem::check_range("record", static_cast<double>(record_interval), 1, 1e8);
  dem::check_range("loose-shrink", loose_shrink, 0, 1, true, false);
  dem::check_range("loose-friction", loose_friction, 0, dem::max_preparation_friction);
  dem::check_range("window_start", window_start, 0, 1, false, true);
}

CriticalStateRun shear_to_critical_state(const dem::PeriodicRveState &sample,
                                         double                       initial_void_ratio,
                                         const CriticalStateSettings &st,
                                         double                       strain_rate)
{
  st.validate();
  CriticalStateRun run;
  run.initial_void_ratio  = initial_void_ratio;
  dem::PeriodicRveState c = sample;
  c.control.set_servo(dem::mixed_control_servo());
  dem::AxialPathParameters ap;
  ap.pressure               = st.p0;
  ap.strain_rate            = strain_rate;
  ap.record_interval        = st.record_interval;
  ap.max_time               = 2.0 * st.max_strain / strain_rate;
  const dem::AxialPath path = dem::axial_path(
      c, ap, [&](const dem::AxialPathRecord &r) { return -r.strain(1, 1) >= st.max_strain; });
  run.steps = path.steps;
  std::vector<double> eps1, e, q;
  for (const dem::AxialPathRecord &r : path.records)
    {
      CriticalStateRecord k;
      k.eps1             = -r.strain(1, 1);
      k.eps_v            = -(r.strain(0, 0) + r.strain(1, 1));
      k.sigma1           = -r.stress(1, 1);
      k.sigma2           = -r.stress(0, 0);
      k.q                = k.sigma1 - k.sigma2;
      k.void_ratio       = r.void_ratio;
      k.coordination     = r.coordination;
      k.sliding_fraction = r.sliding_fraction;
      run.curve.push_back(k);
      eps1.push_back(k.eps1);
      e.push_back(k.void_ratio);
      q.push_back(k.q);
      run.lateral_stress_error = std::max(run.lateral_stress_error, std::abs(k.sigma2 - st.p0));
      run.mean_lateral_stress_error += std::abs(k.sigma2 - st.p0);
    }
  if (!run.curve.empty())
    run.mean_lateral_stress_error /= static_cast<double>(run.curve.size());
  run.peak_q                    = q.empty() ? std::nan("") : *std::max_element(q.begin(), q.end());
  run.residual_void_ratio       = residual_mean(eps1, e, st.window_lo(), st.window_hi());
  run.residual_q                = residual_mean(eps1, q, st.window_lo(), st.window_hi());
  run.residual_void_ratio_error = residual_mean_error(eps1, e, st.window_lo(), st.window_hi());
  run.residual_q_error          = residual_mean_error(eps1, q, st.window_lo(), st.window_hi());
  run.ok                        = path.ok;
  run.message                   = path.message;
  if (run.ok && !(std::isfinite(run.residual_void_ratio) && std::isfinite(run.residual_q)))
    {
      run.ok      = false;
      run.message = "the residual values are not finite";
    }
  return run;
}

namespace
{
/// Turn seed of the retry of a loose preparation that does not relax.
constexpr std::uint64_t retry_turn_offset = 1000;

/// Prepares the sample of the task (perfect packing or the loose periodic route) at p0 and
/// shears it, retrying a loose preparation once (run_critical_state_experiment).
CriticalStateRun run_task(const CriticalStateTask &t, const CriticalStateSettings &st)
{
  const double shrink = t.dense ? 1.0 : st.loose_shrink;
  std::string  first_failure;
  for (std::uint64_t turn_seed : {t.seed, t.seed + retry_turn_offset})
    {
      try
        {
          const dem::PreparedSample ps = prepare_isotropic_sample(
              st.cells,
              shrink,
              st.p0,
              t.seed,
              turn_seed,
              t.dense ? std::numeric_limits<double>::quiet_NaN() : st.loose_friction);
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

} // namespace

const char *sample_kind(bool dense)
{
  return dense ? "dense" : "loose";
}

int CriticalStateExperiment::failed_runs() const
{
  int failed = 0;
  for (const CriticalStateRun &r : runs)
    failed += !r.ok;
  return failed;
}

CriticalStateExperiment run_critical_state_experiment(const CriticalStateSettings      &st,
                                                      const std::vector<std::uint64_t> &seeds,
                                                      int                               threads)
{
  CriticalStateExperiment e;
  e.settings              = st;
  e.seeds                 = seeds;
  const std::clock_t cpu0 = std::clock();

  // Tasks 0, 1: the first seed at half the rate (the longest, handed out first); then the
  // dense and loose run of every seed at the rate.
  std::vector<CriticalStateTask> &tasks = e.tasks;
  for (bool dense : {true, false})
    tasks.push_back({seeds.front(), dense, 0.5 * st.strain_rate});
  for (std::uint64_t seed : seeds)
    for (bool dense : {true, false})
      tasks.push_back({seed, dense, st.strain_rate});
  Progress progress("critical-state", tasks.size(), "shear runs");
  e.runs = parallel_map<CriticalStateRun>(
      tasks.size(), threads, [&](std::size_t i) { return run_task(tasks[i], st); }, &progress);
  progress.finish();
  const std::vector<CriticalStateRun> &runs = e.runs;
  const auto run_of = [&e](std::size_t sample, bool dense) -> const CriticalStateRun & {
    return e.run(sample, dense);
  };

  const double         nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> &de = e.void_ratio_difference, &dq = e.q_difference;
  for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      const CriticalStateRun &d = run_of(s, true), &l = run_of(s, false);
      const bool              ok = d.ok && l.ok;
      de.push_back(ok ? relative_difference(d.residual_void_ratio, l.residual_void_ratio) : nan);
      dq.push_back(ok ? relative_difference(d.residual_q, l.residual_q) : nan);
    }
  e.void_ratio_difference_mean = mean_se(de);
  e.q_difference_mean          = mean_se(dq);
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
  e.quasi_static_change   = qs;
  e.quasi_static_noise    = qs_noise;
  e.quasi_static_quantity = qs_quantity;
  e.cpu_s                 = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  e.wall_s                = progress.elapsed_s();
  return e;
}

void write_critical_state_curves(const CriticalStateExperiment &e, const std::filesystem::path &dir)
{
  const std::vector<CriticalStateTask> &tasks = e.tasks;
  const std::vector<CriticalStateRun>  &runs  = e.runs;
  {
    CsvWriter                csv(dir / "curves.csv",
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
              .add(sample_kind(tasks[i].dense))
              .add(tasks[i].rate);
          csv.add(r.eps1).add(r.eps_v).add(r.sigma1).add(r.sigma2).add(r.q).add(r.void_ratio);
          csv.add(r.coordination).add(r.sliding_fraction);
          csv.end_row();
        }
  }
}

std::string critical_state_summary_json(const CriticalStateExperiment &e)
{
  const CriticalStateSettings         &st     = e.settings;
  const std::vector<std::uint64_t>    &seeds  = e.seeds;
  const std::vector<CriticalStateRun> &runs   = e.runs;
  const MeanSe                        &de_m   = e.void_ratio_difference_mean;
  const MeanSe                        &dq_m   = e.q_difference_mean;
  const std::vector<double>           &de     = e.void_ratio_difference;
  const std::vector<double>           &dq     = e.q_difference;
  const int                            failed = e.failed_runs();
  std::ostringstream                   json;
  util::JsonWriter                     j(json);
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
  j.field("loose_preparation_friction", st.loose_friction);
  j.field("record_interval_steps", st.record_interval);
  j.key("samples");
  j.begin_array();
  for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      j.begin_object();
      j.field("seed", static_cast<unsigned long long>(seeds[s]));
      write_run(j, "dense", e.run(s, true));
      write_run(j, "loose", e.run(s, false));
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
  j.field("quasi_static_change", e.quasi_static_change);
  j.field("quasi_static_quantity", e.quasi_static_quantity);
  j.field("quasi_static_noise", e.quasi_static_noise);
  j.key("half_rate");
  j.begin_object();
  j.field("strain_rate_per_s", 0.5 * st.strain_rate);
  write_run(j, "dense", runs[0]);
  write_run(j, "loose", runs[1]);
  j.end_object();
  j.field("cpu_time_s", e.cpu_s);
  j.field("wall_time_s", e.wall_s);
  j.field("failed_runs", failed);
  j.field("status", failed == 0 ? "ok" : "failed");
  j.end_object();
  return json.str();
}
} // namespace rve
