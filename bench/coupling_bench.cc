// FE × DEM figures (PERFORMANCE.md): RVE updates per second per core for 25, 100, 400 grains
// (a strain increment of 1e-4 relaxed to the criterion of the coupling, MODEL.md §9), the
// cost of one material evaluation (update + tangent), and the YADE + escript biaxial problem
// (512 RVEs of 400 grains, 1e-3 strain per step) measured on a reduced number of RVEs and
// extrapolated, with the accuracy of the RVE update against a slow, tightly relaxed
// reference for Δε = diag(−1e-3, +0.5e-3) (axis 1 = y). Prints one JSON document. Medians of
// --repetitions for 25 and 100 grains; the 400-grain figures are single runs and the
// 512-RVE figure is extrapolated from one update (time budget: each 400-grain update costs
// about a minute on this machine).
#include "coupling/dem_rve_material.h"

#include "dem/periodic_rve.h"
#include "dem/sample_preparation.h"
#include "dem/voronoi_packing.h"
#include "util/json_writer.h"

#include "bench_common.h"

#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace
{
using namespace bench;

constexpr double p0 = 160e3; ///< preparation pressure [Pa] (MODEL.md)

dem::PreparedSample prepare(int n, double &seconds)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = n;
  dem::PeriodicPreparationParameters prep;
  prep.pressure = p0;
  const auto t0 = Clock::now();
  auto       s  = dem::prepare_periodic_sample(
      dem::generate_voronoi_tessellation(vp), dem::SimulationParameters(), prep);
  seconds = seconds_since(t0);
  return s;
}

struct Timed
{
  double      seconds = 0; ///< median [s]
  long        steps   = 0; ///< DEM steps of the last repetition
  dem::Voigt3 stress;      ///< stress after the last repetition [Pa]
  bool        ok = true;
};

/// One RVE update (ramp + relaxation) of `increment` from `base`, median of `reps`.
Timed time_update(const dem::RveUpdateParameters &p,
                  const dem::PeriodicRveState    &base,
                  const dem::Voigt3              &increment,
                  int                             reps)
{
  Timed               t;
  std::vector<double> s;
  for (int r = 0; r < reps; ++r)
    {
      dem::PeriodicRveState trial = base;
      const auto            t0    = Clock::now();
      const auto            res =
          dem::deform_rve(p, trial, base.strain + increment, dem::rve_ramp_time(p, increment));
      s.push_back(seconds_since(t0));
      t.steps  = res.steps;
      t.stress = trial.stress;
      t.ok     = t.ok && res.status == dem::RveStatus::ok;
    }
  t.seconds = median(s);
  return t;
}

/// One DemRveMaterial::evaluate() (update + tangent of `kind`), median of `reps`; for the
/// elastic tangent the cached case (second call of a step) is timed.
double time_evaluate(const dem::PreparedSample        &sample,
                     const coupling::DemRveParameters &p,
                     const fem::Voigt                 &increment,
                     fem::TangentKind                  kind,
                     int                               reps)
{
  coupling::DemRveMaterial m(sample, p);
  if (kind == fem::TangentKind::elastic)
    m.evaluate(increment, kind);
  std::vector<double> s;
  for (int r = 0; r < reps; ++r)
    {
      const auto t0 = Clock::now();
      m.evaluate(increment, kind);
      s.push_back(seconds_since(t0));
      m.rollback();
    }
  return median(s);
}

void write_voigt(util::JsonWriter &j, const std::string &key, const dem::Voigt3 &v)
{
  j.key(key);
  j.begin_array();
  for (int i = 0; i < 3; ++i)
    j.value(v[i]);
  j.end_array();
}
} // namespace

int main(int argc, char **argv)
{
  std::string out;
  int         reps = 3;
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--out" && k + 1 < argc)
      out = argv[++k];
    else if (std::string(argv[k]) == "--repetitions" && k + 1 < argc)
      reps = std::max(1, std::stoi(argv[++k]));
    else
      {
        std::cerr << "usage: coupling_bench [--out FILE] [--repetitions N]\n";
        return 2;
      }

  coupling::DemRveParameters up; // the coupling defaults: σ_ref = 1e-4 p0 = 16 Pa
  up.relaxation.stress_scale = 1e-4 * p0;

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("benchmark", "coupling");
  j.field("cpu", cpu_model());
  j.field("nproc", static_cast<int>(std::thread::hardware_concurrency()));
  j.field("date", utc_now());
  j.field("build_type", build_type());
  j.field("load_average_start", load_average());
  j.field("repetitions", reps);
  j.field("relaxation_stress_scale_Pa", up.relaxation.stress_scale);
  j.field("strain_rate_per_s", up.strain_rate);

  // RVE updates per second per core, and the cost of one material evaluation.
  j.key("rve_updates");
  j.begin_array();
  std::optional<dem::PreparedSample> sample400;
  const dem::Voigt3                  d4(0., -1e-4, 0.);
  fem::Voigt                         d4f;
  d4f[1] = -1e-4;
  for (int n : {5, 10, 20})
    {
      double                    prep_s;
      const dem::PreparedSample sample = prepare(n, prep_s);
      const int                 r      = n < 20 ? reps : 1; // 400 grains: one repetition
      const auto                base   = dem::initial_rve_state(sample);
      const Timed               u      = time_update(up, base, d4, r);
      std::cerr << "coupling_bench: " << n * n << " grains prepared in " << prep_s << " s, update "
                << u.seconds << " s, " << u.steps << " steps, " << (u.ok ? "ok" : "not converged")
                << "\n";
      // The evaluate() timings (update + 3 probe relaxations) are left out for 400 grains:
      // each relaxation costs about one update (time budget of the benchmark).
      const double probe =
          n < 20 ? time_evaluate(sample, up, d4f, fem::TangentKind::consistent, r) : -1;
      const double elastic =
          n < 20 ? time_evaluate(sample, up, d4f, fem::TangentKind::elastic, r) : -1;
      std::cerr << "coupling_bench: " << n * n << " grains: update " << u.seconds << " s ("
                << u.steps << " steps), evaluate with probe tangent " << probe << " s\n";
      j.begin_object();
      j.field("grains", n * n);
      j.field("repetitions", r);
      j.field("preparation_s", prep_s);
      j.field("void_ratio", sample.void_ratio);
      j.field("update_s", u.seconds);
      j.field("update_steps", u.steps);
      j.field("updates_per_s_per_core", 1.0 / u.seconds);
      j.field("steps_per_s", u.steps / u.seconds);
      if (probe >= 0)
        {
          j.field("evaluate_probe_tangent_s", probe);
          j.field("evaluate_elastic_tangent_cached_s", elastic);
        }
      j.field("status", u.ok ? "ok" : "not converged");
      j.end_object();
      if (n == 20)
        sample400 = sample;
    }
  j.end_array();

  // The YADE + escript problem: 400-grain RVEs, Δε = diag(−1e-3, +0.5e-3) (axial y).
  const dem::Voigt3 d(0.5e-3, -1e-3, 0.);
  const auto        base = dem::initial_rve_state(*sample400);
  const Timed       u    = time_update(up, base, d, 1);

  dem::RveUpdateParameters ref        = up; // slow ramp, tight relaxation
  ref.strain_rate                     = 0.05;
  ref.relaxation.stress_scale         = 1e-6 * p0;
  ref.relaxation.kinetic_tolerance    = 1e-3;
  ref.relaxation.unbalanced_tolerance = 1e-5;
  ref.relaxation.max_steps            = 400000;
  const Timed r                       = time_update(ref, base, d, 1);
  std::cerr << "coupling_bench: 400 grains, 1e-3: update " << u.seconds << " s, reference "
            << r.seconds << " s (" << r.steps << " steps)\n";

  // Accuracy of faster and slower updates against the reference.
  j.key("accuracy_400_grains");
  j.begin_object();
  j.field("increment", "diag(-1e-3 axial, +0.5e-3 lateral)");
  write_voigt(j, "initial_stress_Pa", base.stress);
  write_voigt(j, "reference_stress_Pa", r.stress);
  j.field("reference_steps", r.steps);
  j.field("reference_s", r.seconds);
  j.field("reference_status", r.ok ? "ok" : "not converged");
  const double dsig = (r.stress - base.stress).norm();
  // Step budgets (ramp at the default rate + relaxation capped at max_steps; a capped update
  // reports not_converged, its state is still measured), as the peer's fixed step counts.
  j.key("budgets");
  j.begin_array();
  double budget_for_peer_accuracy = -1, seconds_for_peer_accuracy = -1;
  for (long budget : {500L, 2000L, 8000L, 32000L, up.relaxation.max_steps})
    {
      dem::RveUpdateParameters v = up;
      v.relaxation.max_steps     = budget;
      const Timed  t   = budget == up.relaxation.max_steps ? u : time_update(v, base, d, 1);
      const double err = (t.stress - r.stress).norm();
      j.begin_object();
      j.field("max_steps", budget);
      j.field("steps", t.steps);
      j.field("update_s", t.seconds);
      j.field("converged", t.ok);
      j.field("error_of_stress_increment", err / dsig);
      j.field("error_of_stress", err / r.stress.norm());
      j.end_object();
      std::cerr << "coupling_bench: budget " << budget << ": " << t.steps << " steps, " << t.seconds
                << " s, error " << err / dsig << " of the increment\n";
      if (budget_for_peer_accuracy < 0 && err / dsig <= 0.0085)
        {
          budget_for_peer_accuracy  = static_cast<double>(budget);
          seconds_for_peer_accuracy = t.seconds;
        }
    }
  j.end_array();

  // Ramp rates (slower ramps, relaxation capped 2000 steps after the ramp): the error that
  // remains with the budget is the rate dependence of the update, not the relaxation.
  j.key("ramp_rates");
  j.begin_array();
  const double dt = base.assembly.parameters().time_step;
  for (double rate : {1.0, 0.25, 0.1})
    {
      dem::RveUpdateParameters v = up;
      v.strain_rate              = rate;
      v.relaxation.max_steps     = static_cast<long>(dem::rve_ramp_time(v, d) / dt) + 2000;
      const Timed  t             = time_update(v, base, d, 1);
      const double err           = (t.stress - r.stress).norm();
      j.begin_object();
      j.field("strain_rate_per_s", rate);
      j.field("max_steps", v.relaxation.max_steps);
      j.field("steps", t.steps);
      j.field("update_s", t.seconds);
      j.field("converged", t.ok);
      j.field("error_of_stress_increment", err / dsig);
      j.field("error_of_stress", err / r.stress.norm());
      j.end_object();
      std::cerr << "coupling_bench: rate " << rate << ": " << t.steps << " steps, " << t.seconds
                << " s, error " << err / dsig << " of the increment\n";
      if (budget_for_peer_accuracy < 0 && err / dsig <= 0.0085)
        {
          budget_for_peer_accuracy  = static_cast<double>(v.relaxation.max_steps);
          seconds_for_peer_accuracy = t.seconds;
        }
    }
  j.end_array();
  j.field("peer_error_of_stress_increment", 0.0085);
  j.field("smallest_budget_at_peer_accuracy", budget_for_peer_accuracy);
  j.field("update_s_at_peer_accuracy", seconds_for_peer_accuracy);
  j.end_object();

  // Material pass of 512 RVEs extrapolated from one update on one core, assuming the
  // two threads of a 2-core machine scale perfectly (the RVEs are independent).
  const double pass_512 = u.seconds * 512.0 / 2.0;
  j.key("yade_escript_problem");
  j.begin_object();
  j.field("rves", 512);
  j.field("grains_per_rve", 400);
  j.field("strain_per_step", 1e-3);
  j.field("update_1e-3_s", u.seconds);
  j.field("update_1e-3_steps", u.steps);
  j.field("update_1e-3_status", u.ok ? "ok" : "not converged");
  j.field("material_pass_512_on_2_cores_s", pass_512);
  j.key("seconds_per_load_step");
  j.begin_array();
  for (int iterations : {2, 3, 10, 20})
    {
      j.begin_object();
      j.field("newton_iterations", iterations);
      j.field("seconds", iterations * pass_512);
      j.end_object();
    }
  j.end_array();
  if (seconds_for_peer_accuracy > 0)
    {
      j.key("seconds_per_load_step_at_peer_accuracy");
      j.begin_array();
      for (int iterations : {2, 3})
        {
          j.begin_object();
          j.field("newton_iterations", iterations);
          j.field("seconds", iterations * seconds_for_peer_accuracy * 512.0 / 2.0);
          j.end_object();
        }
      j.end_array();
    }
  j.field("extrapolation",
          "seconds per step = iterations x 512 x (one 400-grain update of the step's strain on "
          "one core) / 2 cores; assumes perfect scaling over the 2 threads; the tangent (elastic "
          "probes once per step, or probes every iteration) and the FE assembly and solve "
          "(8x16 Q2, 4290 dofs: < 0.03 s per iteration, fem/README.md) are not included");
  j.field("peer_seconds_per_load_step", "82-104 (2-3 iterations, 2 processes)");
  j.end_object();
  j.field("load_average_end", load_average());
  j.end_object();

  std::cout << json.str() << '\n';
  if (!out.empty())
    std::ofstream(out) << json.str() << '\n';
  return 0;
}
