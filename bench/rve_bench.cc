// RVE machinery figures (PERFORMANCE.md): time to prepare dense periodic samples by the
// periodic route (MODEL.md §5), and steps and seconds to relax a strain increment of 1e-4
// on a periodic 10×10 RVE to the envelope tolerance (MODEL.md §4). Prints one JSON document.
// With --box-route (opt-in) it instead runs the thesis's box route (MODEL.md §5) at t0 for a
// stated number of wall-load cycles and reports its compaction speed.
#include "dem/sample_preparation.h"
#include "util/json_writer.h"

#include "bench_common.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

namespace
{
using namespace bench;

dem::PreparedSample prepare(int n, double &seconds)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = n;
  const auto t0           = Clock::now();
  auto       s            = dem::prepare_periodic_sample(dem::generate_voronoi_tessellation(vp),
                                        dem::SimulationParameters(),
                                        dem::PeriodicPreparationParameters());
  seconds                 = seconds_since(t0);
  return s;
}
/// Least-squares line y = a + b x.
void fit_line(const std::vector<double> &x, const std::vector<double> &y, double &a, double &b)
{
  const double n  = static_cast<double>(x.size());
  double       sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    {
      sx += x[i];
      sy += y[i];
      sxx += x[i] * x[i];
      sxy += x[i] * y[i];
    }
  b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  a = (sy - b * sx) / n;
}

/// The box route (MODEL.md §5, thesis protocol at t0 = 0.25 s) on an n×n box tessellation:
/// consolidation, then `cycles` load cycles in batches of `batch`; e after each batch, cycles
/// per hour, and the cycles still needed to reach e = 0.15 extrapolated two ways from the
/// second half of the cycles: the linear trend in n and the trend in ln n.
int box_route(int n, int cycles, int batch, const std::string &out)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = n;
  dem::BoxPreparationParameters prep;
  prep.max_cycles                = cycles;
  const auto             t_start = Clock::now();
  dem::PreparedBoxSample s       = dem::consolidate_box_sample(
      dem::box_voronoi_tessellation(vp), dem::SimulationParameters(), prep);
  const double consolidation_seconds = seconds_since(t_start);
  std::cerr << "rve_bench: box route " << n << "x" << n << ", e = " << s.void_ratio
            << " after consolidation (" << consolidation_seconds << " s)\n";

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("benchmark", "rve_box_route");
  j.field("cpu", cpu_model());
  j.field("date", utc_now());
  j.field("build_type", build_type());
  j.field("load_average_start", load_average());
  j.field("threads", 1);
  j.field("grains", s.assembly.n_grains());
  j.field("cycle_time", prep.cycle_time);
  j.field("steps_per_cycle", std::lround(prep.cycle_time / s.assembly.parameters().time_step));
  j.field("pressure", prep.pressure);
  j.field("load_amplitude", prep.load_amplitude);
  j.field("target_void_ratio", prep.target_void_ratio);
  j.field("consolidation_seconds", consolidation_seconds);
  j.field("void_ratio_after_consolidation", s.void_ratio);
  j.key("batches");
  j.begin_array();
  double             cycle_seconds = 0;
  const std::clock_t cpu_start     = std::clock();
  while (static_cast<int>(s.void_ratio_per_cycle.size()) < cycles && s.step.ok() &&
         !s.reached_target)
    {
      const int in_batch =
          std::min(batch, cycles - static_cast<int>(s.void_ratio_per_cycle.size()));
      const auto t0 = Clock::now();
      dem::cycle_box_loads(s, prep, in_batch);
      const double t = seconds_since(t0);
      cycle_seconds += t;
      j.begin_object();
      j.field("cycles", static_cast<long>(s.void_ratio_per_cycle.size()));
      j.field("void_ratio", s.void_ratio_per_cycle.back());
      j.field("seconds", t);
      j.end_object();
      std::cerr << "rve_bench: cycle " << s.void_ratio_per_cycle.size()
                << ", e = " << s.void_ratio_per_cycle.back() << ", " << t << " s\n";
    }
  j.end_array();
  const std::vector<double> &e = s.void_ratio_per_cycle;
  const int                  m = static_cast<int>(e.size());
  j.field("cycles", m);
  j.field("step_ok", s.step.ok());
  j.field("reached_target", s.reached_target);
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  j.field("cycle_seconds", cycle_seconds);
  j.field("cycle_cpu_seconds", cpu_seconds);
  j.field("cycles_per_hour", m > 0 ? 3600.0 * m / cycle_seconds : 0.0);
  j.field("cycles_per_cpu_hour", m > 0 ? 3600.0 * m / cpu_seconds : 0.0);
  if (m >= 4)
    {
      std::vector<double> x, lx, y;
      for (int k = m / 2; k < m; ++k)
        {
          x.push_back(k + 1);
          lx.push_back(std::log(k + 1.0));
          y.push_back(e[k]);
        }
      double a, b, al, bl;
      fit_line(x, y, a, b);
      fit_line(lx, y, al, bl);
      j.field("compaction_per_cycle_second_half", b);
      j.field("compaction_per_ln_cycle_second_half", bl);
      // Cycles from now to e = 0.15 (negative or non-finite: no compaction trend).
      const double target = prep.target_void_ratio;
      j.field("cycles_to_target_linear", b < 0 ? (target - a) / b - m : -1.0);
      j.field("cycles_to_target_log", bl < 0 ? std::exp((target - al) / bl) - m : -1.0);
    }
  j.field("load_average_end", load_average());
  j.field("protocol", s.protocol);
  j.end_object();
  std::cout << json.str() << "\n";
  if (!out.empty())
    std::ofstream(out) << json.str() << "\n";
  return s.step.ok() ? 0 : 1;
}
} // namespace

int main(int argc, char **argv)
{
  std::string out;
  bool        box        = false;
  int         box_grains = 20, box_cycles = 8, box_batch = 1;
  auto        integer = [&](int &k) {
    if (k + 1 >= argc)
      throw std::invalid_argument(argv[k]);
    const int v = std::stoi(argv[++k]);
    if (v < 1)
      throw std::invalid_argument(argv[k - 1]);
    return v;
  };
  try
    {
      for (int k = 1; k < argc; ++k)
        {
          const std::string arg = argv[k];
          if (arg == "--out" && k + 1 < argc)
            out = argv[++k];
          else if (arg == "--box-route")
            box = true;
          else if (arg == "--box-grains")
            box_grains = integer(k);
          else if (arg == "--box-cycles")
            box_cycles = integer(k);
          else if (arg == "--box-batch")
            box_batch = integer(k);
          else
            throw std::invalid_argument(arg);
        }
    }
  catch (const std::exception &e)
    {
      std::cerr << "rve_bench: bad argument " << e.what() << "\nusage: rve_bench [--out FILE] "
                << "[--box-route [--box-grains N (N×N, default 20)] [--box-cycles C (default 8)] "
                << "[--box-batch B (default 1)]]\n";
      return 2;
    }
  if (box)
    return box_route(box_grains, box_cycles, box_batch, out);

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("benchmark", "rve");
  j.field("cpu", cpu_model());
  j.field("date", utc_now());
  j.field("build_type", build_type());
  j.field("load_average", load_average());
  j.field("threads", 1);
  j.key("preparation");
  j.begin_array();
  std::optional<dem::PreparedSample> sample10;
  for (int n : {10, 20})
    {
      double                    t;
      const dem::PreparedSample s = prepare(n, t);
      if (n == 10)
        sample10 = s;
      std::cerr << "rve_bench: prepared " << n << "x" << n << " in " << t << " s\n";
      j.begin_object();
      j.field("grains", n * n);
      j.field("seconds", t);
      j.field("steps", s.steps);
      j.field("void_ratio", s.void_ratio);
      j.field("coordination", s.coordination);
      j.end_object();
    }
  j.end_array();

  // Strain increment dε_yy = −1e-4 ramped over 1000 steps, all components strain-controlled,
  // then relaxed to the envelope tolerance (σ_ref = |dσ| = 1e-4 p0 = 16 Pa).
  dem::Assembly            a = sample10->assembly;
  dem::PeriodicCellControl c = sample10->control;
  c.set_strain_target(dem::cell_xx, 0.0, 0);
  c.set_strain_target(dem::cell_xy, 0.0, 0);
  c.set_strain_target(dem::cell_yy, -1e-4, 1000 * a.parameters().time_step);
  dem::RelaxationCriteria crit;
  crit.stress_scale              = 16.0;
  const auto                  t0 = Clock::now();
  const dem::RelaxationResult r  = dem::relax(a, c, crit);
  const double                t  = seconds_since(t0);
  j.key("strain_increment");
  j.begin_object();
  j.field("grains", a.n_grains());
  j.field("increment", -1e-4);
  j.field("ramp_steps", 1000);
  j.field("converged", r.converged);
  j.field("steps", r.steps);
  j.field("seconds", t);
  j.field("rve_updates_per_second", 1.0 / t);
  j.field("steps_per_second", r.steps / t);
  j.end_object();
  j.end_object();
  std::cout << json.str() << "\n";
  if (!out.empty())
    std::ofstream(out) << json.str() << "\n";
  return r.converged ? 0 : 1;
}
