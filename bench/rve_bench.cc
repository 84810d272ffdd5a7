// RVE machinery figures (PERFORMANCE.md): time to prepare dense periodic samples by the
// periodic route (MODEL.md §5), and steps and seconds to relax a strain increment of 1e-4
// on a periodic 10×10 RVE to the envelope tolerance (MODEL.md §4). Prints one JSON document.
#include "dem/json_writer.h"
#include "dem/sample_preparation.h"

#include "bench_common.h"

#include <chrono>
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
  auto       s = dem::prepare_periodic_sample(dem::generate_voronoi_tessellation(vp),
                                        dem::SimulationParameters(),
                                        dem::PeriodicPreparationParameters());
  seconds                 = seconds_since(t0);
  return s;
}
} // namespace

int main(int argc, char **argv)
{
  std::string out;
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--out" && k + 1 < argc)
      out = argv[++k];
    else
      {
        std::cerr << "usage: rve_bench [--out FILE]\n";
        return 2;
      }

  std::ostringstream json;
  dem::JsonWriter    j(json);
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
  crit.stress_scale          = 16.0;
  const auto             t0 = Clock::now();
  const dem::RelaxationResult r = dem::relax(a, c, crit);
  const double           t  = seconds_since(t0);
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
