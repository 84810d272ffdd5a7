#include "update_pareto.h"

#include "experiment.h"

#include "dem/relaxation.h"
#include "dem/sample_preparation.h"
#include "dem/voronoi_packing.h"
#include "util/json_writer.h"
#include "util/resources.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <iostream>
#include <limits>
#include <numeric>
#include <sstream>

namespace rve
{
namespace
{
using util::thread_cpu_seconds;
/// The peer's increment, Voigt (ε_xx lateral, ε_yy axial, γ_xy).
const dem::Voigt3 increment(0.5e-3, -1e-3, 0.0);

const char *status_name(dem::RveStatus s)
{
  switch (s)
    {
    case dem::RveStatus::ok:
      return "ok";
    case dem::RveStatus::stagnated:
      return "stagnated";
    case dem::RveStatus::not_converged:
      return "not_converged";
    case dem::RveStatus::failed:
      return "failed";
    }
  return "unknown";
}

/// The coupling's template preparation (coupling/parameters.cc prepare_rve_template).
dem::PreparedSample prepare(int cells, std::uint64_t seed, double pressure)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = cells;
  vp.cell_size            = 0.01;
  vp.seed                 = seed;
  dem::PeriodicPreparationParameters prep;
  prep.pressure                = pressure;
  prep.relaxation.stress_scale = 1e-2 * pressure;
  return dem::prepare_periodic_sample(
      dem::generate_voronoi_tessellation(vp), dem::SimulationParameters(), prep);
}

struct Knobs
{
  std::string         label;
  bool                use_protocol = true;
  dem::UpdateProtocol protocol;
  double              sample_dt = 0; ///< dt set on the sample before the update (0: keep)
};

struct Run
{
  UpdateParetoPoint point;
  dem::Voigt3       stress = dem::Voigt3::Zero();
};

Run run_point(const dem::PeriodicRveState &base, const Knobs &k, int grains)
{
  dem::PeriodicRveState state = base;
  if (k.sample_dt > 0)
    {
      dem::SimulationParameters sp = state.assembly.parameters();
      sp.time_step                 = k.sample_dt;
      state.assembly.set_parameters(sp);
    }
  dem::RveUpdateParameters up;
  up.use_protocol = k.use_protocol;
  up.protocol     = k.protocol;
  // Legacy: the coupling's defaults (coupling/parameters.cc): 1 /s, σ_ref = 1e-4 p0.
  up.relaxation.stress_scale    = 1e-4 * std::abs(0.5 * (base.stress[0] + base.stress[1]));
  up.relaxation.max_steps       = 200000;
  const double               t0 = thread_cpu_seconds();
  const dem::RveUpdateResult r =
      dem::deform_rve(up, state, base.strain + increment, dem::rve_ramp_time(up, increment));
  Run                run;
  UpdateParetoPoint &p = run.point;
  run.stress           = state.stress;
  p.cpu_s              = thread_cpu_seconds() - t0;
  p.grains             = grains;
  p.label              = k.label;
  p.integrator         = k.use_protocol && !k.protocol.integrator.empty()
                             ? k.protocol.integrator
                             : base.assembly.parameters().integrator;
  p.dt_fraction        = k.use_protocol ? k.protocol.dt_fraction : 0;
  p.time_step          = state.assembly.parameters().time_step;
  p.inertial_number    = k.use_protocol ? k.protocol.inertial_number : 0;
  p.scheme             = k.use_protocol ? dem::to_string(k.protocol.scheme) : "legacy";
  p.stress_tolerance   = k.use_protocol ? k.protocol.stress_tolerance : 0;
  p.force_tolerance    = k.use_protocol ? k.protocol.force_tolerance : 0;
  p.steps              = r.steps;
  p.ramp_steps         = r.ramp_steps;
  p.status             = status_name(r.status);
  return run;
}

/// The knobs of the sweep. Full: velocity Verlet at dt = 0.4 and 0.8 of the critical dt ×
/// I = 1e-3, 3e-4, 1e-4, 3e-5 × viscous, local, FIRE × stress tolerance 1e-2, 1e-3 (48
/// points), and Gear at 0.8 × I = 3e-4, 1e-4 × viscous, FIRE at 1e-3 (4 points). Reduced:
/// Verlet at 0.8 × I = 1e-3, 1e-4 × the three schemes at 1e-3, and Gear at 0.8 × the same
/// I with FIRE (8 points).
std::vector<Knobs> sweep(bool reduced)
{
  std::vector<Knobs> out;
  auto               add = [&](const std::string    &integrator,
                 double                dt,
                 double                number,
                 dem::RelaxationScheme scheme,
                 double                tol) {
    Knobs k;
    k.label                     = "sweep";
    k.protocol                  = dem::protocol_preset("fast");
    k.protocol.integrator       = integrator;
    k.protocol.dt_fraction      = dt;
    k.protocol.inertial_number  = number;
    k.protocol.scheme           = scheme;
    k.protocol.stress_tolerance = tol;
    out.push_back(k);
  };
  const dem::RelaxationScheme schemes[] = {
      dem::RelaxationScheme::viscous, dem::RelaxationScheme::local, dem::RelaxationScheme::fire};
  if (reduced)
    {
      for (double number : {1e-3, 1e-4})
        {
          for (dem::RelaxationScheme scheme : schemes)
            add("verlet", 0.8, number, scheme, 1e-3);
          add("gear", 0.8, number, dem::RelaxationScheme::fire, 1e-3);
        }
      return out;
    }
  for (double dt : {0.4, 0.8})
    for (double number : {1e-3, 3e-4, 1e-4, 3e-5})
      for (dem::RelaxationScheme scheme : schemes)
        for (double tol : {1e-2, 1e-3})
          add("verlet", dt, number, scheme, tol);
  for (double number : {3e-4, 1e-4})
    for (dem::RelaxationScheme scheme :
         {dem::RelaxationScheme::viscous, dem::RelaxationScheme::fire})
      add("gear", 0.8, number, scheme, 1e-3);
  return out;
}
} // namespace

void UpdateParetoOptions::validate() const
{
  if (grains.empty())
    throw dem::ParameterError("grains: no grain count given");
  for (int n : grains)
    {
      const int c = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
      if (c * c != n || c < 3 || c > 40)
        throw dem::ParameterError("grains = " + std::to_string(n) +
                                  " is not a square c × c with 3 ≤ c ≤ 40");
    }
  dem::check_range("pressure", pressure, 0, std::numeric_limits<double>::infinity(), true, true);
  dem::check_range("threads", threads, 1, 256);
}

std::vector<std::size_t> pareto_front(const std::vector<double> &cost,
                                      const std::vector<double> &error)
{
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < cost.size(); ++i)
    if (std::isfinite(error[i]) && std::isfinite(cost[i]))
      order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return cost[a] != cost[b] ? cost[a] < cost[b] : error[a] < error[b];
  });
  std::vector<std::size_t> front;
  double                   best = std::numeric_limits<double>::infinity();
  for (std::size_t i : order)
    if (error[i] < best)
      {
        front.push_back(i);
        best = error[i];
      }
  return front;
}

long cheapest_below(const std::vector<std::size_t> &front,
                    const std::vector<double>      &cost,
                    const std::vector<double>      &error,
                    double                          max_error)
{
  long best = -1;
  for (std::size_t i : front)
    if (error[i] <= max_error && (best < 0 || cost[i] < cost[static_cast<std::size_t>(best)]))
      best = static_cast<long>(i);
  return best;
}

UpdateParetoResult run_update_pareto(const UpdateParetoOptions &o)
{
  o.validate();
  UpdateParetoResult out;
  for (int n : o.grains)
    {
      const int c = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
      std::cerr << "rve update-pareto: preparing " << n << " grains\n";
      const dem::PreparedSample   sample = prepare(c, o.seed, o.pressure);
      const dem::PeriodicRveState base   = dem::initial_rve_state(sample);
      const double                ts     = std::sqrt(sample.assembly.parameters().density * 1e-4 /
                                  sample.assembly.parameters().contact.normal_stiffness);
      out.critical_dt_over_ts.push_back(dem::critical_time_step(base.assembly, "verlet") / ts);

      std::vector<Knobs> knobs;
      Knobs              ref;
      ref.label     = "reference";
      ref.protocol  = dem::protocol_preset("reference");
      ref.sample_dt = 0.05 * ts;
      knobs.push_back(ref);
      Knobs def;
      def.label    = "default";
      def.protocol = dem::protocol_preset("fast");
      knobs.push_back(def);
      if (o.legacy)
        {
          Knobs legacy;
          legacy.label        = "legacy";
          legacy.use_protocol = false;
          knobs.push_back(legacy);
        }
      for (const Knobs &k : sweep(o.reduced))
        knobs.push_back(k);

      Progress progress(
          "rve update-pareto " + std::to_string(n) + " grains", knobs.size(), "updates");
      const std::vector<Run> runs = parallel_map<Run>(
          knobs.size(),
          o.threads,
          [&](std::size_t i) { return run_point(base, knobs[i], n); },
          &progress);
      progress.finish();
      const dem::Voigt3 &sigma_ref = runs[0].stress;
      const double       dsig      = dem::voigt_stress_norm(sigma_ref - base.stress);
      out.start_stress_norm.push_back(dem::voigt_stress_norm(base.stress));
      out.increment_norm.push_back(dsig);
      const std::size_t first = out.points.size();
      for (std::size_t i = 0; i < runs.size(); ++i)
        {
          UpdateParetoPoint p  = runs[i].point;
          p.error_of_increment = dem::voigt_stress_norm(runs[i].stress - sigma_ref) / dsig;
          if (i == 0)
            out.references.push_back(p);
          else
            out.points.push_back(p);
        }
      // The front of this grain count, by steps (deterministic; CPU time follows steps
      // within a grain count), over every point that is not a failure.
      std::vector<double> cost, error;
      for (std::size_t i = first; i < out.points.size(); ++i)
        {
          const UpdateParetoPoint &p = out.points[i];
          cost.push_back(static_cast<double>(p.steps));
          error.push_back(p.status == "failed" ? std::numeric_limits<double>::quiet_NaN()
                                               : p.error_of_increment);
        }
      const std::vector<std::size_t> front = pareto_front(cost, error);
      for (std::size_t i : front)
        out.points[first + i].on_front = true;
      const long best = cheapest_below(front, cost, error, 0.005);
      out.best_below_half_percent.push_back(best < 0 ? -1 : static_cast<long>(first) + best);
    }
  return out;
}
namespace
{
void write_point(util::JsonWriter &j, const UpdateParetoPoint &p)
{
  j.begin_object();
  j.field("grains", p.grains);
  j.field("label", p.label);
  j.field("integrator", p.integrator);
  j.field("dt_fraction", p.dt_fraction);
  j.field("time_step_s", p.time_step);
  j.field("inertial_number", p.inertial_number);
  j.field("scheme", p.scheme);
  j.field("stress_tolerance", p.stress_tolerance);
  j.field("force_tolerance", p.force_tolerance);
  j.field("steps", p.steps);
  j.field("ramp_steps", p.ramp_steps);
  j.field("cpu_s", p.cpu_s);
  j.field("error_of_increment", p.error_of_increment);
  j.field("status", p.status);
  j.field("on_front", p.on_front);
  j.end_object();
}
} // namespace

void write_update_pareto(const std::filesystem::path &dir,
                         const UpdateParetoOptions   &o,
                         const UpdateParetoResult    &r)
{
  std::filesystem::create_directories(dir);
  {
    CsvWriter csv(dir / "pareto.csv",
                  {"grains",
                   "label",
                   "integrator",
                   "dt_fraction",
                   "time_step_s",
                   "inertial_number",
                   "scheme",
                   "stress_tolerance",
                   "force_tolerance",
                   "steps",
                   "ramp_steps",
                   "cpu_s",
                   "error_of_increment",
                   "status",
                   "on_front"},
                  "error_of_increment = |sigma - sigma_ref| / |sigma_ref - sigma0| (Frobenius); "
                  "increment diag(-1e-3 axial, +0.5e-3 lateral)");
    auto      row = [&](const UpdateParetoPoint &p) {
      csv.add(p.grains).add(p.label).add(p.integrator).add(p.dt_fraction).add(p.time_step);
      csv.add(p.inertial_number).add(p.scheme).add(p.stress_tolerance).add(p.force_tolerance);
      csv.add(static_cast<long long>(p.steps)).add(static_cast<long long>(p.ramp_steps));
      csv.add(p.cpu_s).add(p.error_of_increment).add(p.status).add(p.on_front ? 1 : 0);
      csv.end_row();
    };
    for (const UpdateParetoPoint &p : r.references)
      row(p);
    for (const UpdateParetoPoint &p : r.points)
      row(p);
  }
  std::ostringstream text;
  util::JsonWriter   j(text);
  j.begin_object();
  j.field("increment", "diag(-1e-3 axial, +0.5e-3 lateral)");
  j.field("seed", static_cast<unsigned long long>(o.seed));
  j.field("pressure_Pa", o.pressure);
  j.field("peer_steps", 100);
  j.field("peer_error_of_increment", 0.0085);
  j.field("default_protocol", "fast");
  j.key("grains");
  j.begin_array();
  for (int n : o.grains)
    j.value(n);
  j.end_array();
  j.key("critical_dt_over_ts_verlet_estimate");
  j.begin_array();
  for (double x : r.critical_dt_over_ts)
    j.value(x);
  j.end_array();
  j.key("increment_norm_Pa");
  j.begin_array();
  for (double x : r.increment_norm)
    j.value(x);
  j.end_array();
  j.key("points");
  j.begin_array();
  for (const UpdateParetoPoint &p : r.points)
    write_point(j, p);
  j.end_array();
  j.key("front");
  j.begin_array();
  for (const UpdateParetoPoint &p : r.points)
    if (p.on_front)
      write_point(j, p);
  j.end_array();
  j.key("reference");
  j.begin_array();
  for (const UpdateParetoPoint &p : r.references)
    write_point(j, p);
  j.end_array();
  // `default`: the coupling's default protocol on the largest grain count.
  const UpdateParetoPoint *def = nullptr;
  for (const UpdateParetoPoint &p : r.points)
    if (p.label == "default")
      def = &p;
  j.key("default");
  if (def != nullptr)
    write_point(j, *def);
  else
    j.null();
  j.key("cheapest_front_point_below_half_percent");
  j.begin_array();
  for (long i : r.best_below_half_percent)
    if (i >= 0)
      write_point(j, r.points[static_cast<std::size_t>(i)]);
    else
      j.null();
  j.end_array();
  j.end_object();
  write_summary(dir, text.str());
}
} // namespace rve
