#include "pareto.h"

#include "run_problem.h"
#include "study_output.h"

#include "util/atomic_file.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

namespace studies
{
namespace
{
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::string adaptivity(const std::string &surrogate,
                       const double       tolerance,
                       const double       audit_fraction         = 0.125,
                       const double       maximum_skipped_strain = 5e-3)
{
  std::ostringstream s;
  s << "subsection Adaptivity\n  set Model = adaptive\n  set Surrogate = " << surrogate
    << "\n  set Tolerance = " << tolerance << "\n  set Audit fraction = " << audit_fraction
    << "\n  set Maximum skipped strain = " << maximum_skipped_strain << "\nend\n";
  return s.str();
}

/// Every surrogate point audited at every step's start (its DEM runs once per step, on the
/// strain of the last step, and the FE re-equilibrates its stress), the surrogate in the
/// Newton iterations; tolerance 10: the audit never sends a point back.
std::string staggered()
{
  return adaptivity("secant", 10., 1., 0.05);
}

/// The surrogate in Newton, then, once Newton has converged, every surrogate point's DEM once
/// at the converged strain and Newton on with the surrogate for the correction only; an error
/// of the surrogate above `tolerance` at that DEM run sends the point to the DEM.
std::string corrected(const double tolerance, const std::string &correction = "surrogate")
{
  return adaptivity("secant", tolerance, 0., 0.05) +
         "subsection Adaptivity\n  set Correction = " + correction + "\nend\n";
}

/// The secant surrogate in Newton (the direction indicator off), then every surrogate point's
/// DEM at the converged strain, repeated (at most `maximum` per step) while Newton moves a point
/// by more than `threshold` of its ramp, each run's tangent the stiffness of the correction
/// after it (the plain coupling's Newton on the points that move; the secant's quasi-Newton
/// diverged at the main job's peak); a rejected attempt retried with every point in the DEM.
std::string repeated(const double threshold, const unsigned int maximum = 4)
{
  std::ostringstream s;
  s << corrected(10.) << "subsection Adaptivity\n  set Minimum direction cosine = -1\n"
    << "  set Correction stiffness = tangent\n  set Retry in DEM = true\n"
    << "  set Maximum corrections = " << maximum << "\n  set Correction threshold = " << threshold
    << "\nend\n";
  return s.str();
}

std::string rve_cells(const int cells)
{
  return "subsection DEM RVE\n  set Cells = " + std::to_string(cells) + "\nend\n";
}

/// The platen force at displacement u on the curve (u_i, F_i) (linear; NaN outside it).
double force_at(const std::vector<double> &u, const std::vector<double> &f, const double x)
{
  for (std::size_t i = 0; i + 1 < u.size(); ++i)
    {
      const double a = u[i], b = u[i + 1];
      if ((x - a) * (x - b) <= 0. && a != b)
        return f[i] + (f[i + 1] - f[i]) * (x - a) / (b - a);
    }
  return nan;
}

/// The initial platen force F0 = σ0_yy · width of the material (0 when the law does not
/// report its initial stress).
double initial_force(const ProblemRun &run)
{
  for (const auto &[key, x] : run.summary.material_entries.numbers)
    if (key == "rve_initial_stress_yy_Pa")
      return x * run.parameters.biaxial.width;
  return 0.;
}

struct Curve
{
  std::vector<double> u, f;
};

Curve curve(const ProblemRun &run)
{
  Curve c;
  c.u.push_back(0.);
  c.f.push_back(initial_force(run));
  for (const auto &s : run.summary.steps)
    {
      c.u.push_back(s.boundary_displacement);
      c.f.push_back(s.reaction_force);
    }
  return c;
}

double sum_of(const fem::RunSummary &s, const std::string &key)
{
  double t = 0.;
  for (const double x : material_list(s, key))
    t += x;
  return t;
}

/// The errors of `p`'s curve against the reference's (ParetoPoint's definitions).
void measure(ParetoPoint &p, const Curve &ref, const Curve &c, const std::size_t ref_peak)
{
  const double f0    = ref.f[0];
  double       e_all = 0, r_all = 0, e_pre = 0, r_pre = 0, e_post = 0, r_post = 0;
  bool         any_post = false;
  for (std::size_t i = 1; i < ref.u.size(); ++i)
    {
      const double fi = force_at(c.u, c.f, ref.u[i]);
      if (!std::isfinite(fi))
        {
          p.load_displacement_error = p.pre_peak_error = p.post_peak_error = nan;
          return;
        }
      const double d = (fi - c.f[0]) - (ref.f[i] - f0), r = ref.f[i] - f0;
      e_all += d * d, r_all += r * r;
      if (i <= ref_peak)
        e_pre += d * d, r_pre += r * r;
      else
        e_post += d * d, r_post += r * r, any_post = true;
    }
  p.load_displacement_error = r_all > 0 ? std::sqrt(e_all / r_all) : nan;
  p.pre_peak_error          = r_pre > 0 ? std::sqrt(e_pre / r_pre) : nan;
  p.post_peak_error         = any_post && r_post > 0 ? std::sqrt(e_post / r_post) : nan;
}

/// Index (into the curve, 0 = start) of the force of largest magnitude.
std::size_t peak_index(const Curve &c)
{
  std::size_t k = 0;
  for (std::size_t i = 1; i < c.f.size(); ++i)
    if (std::abs(c.f[i]) > std::abs(c.f[k]))
      k = i;
  return k;
}

void write_point(util::JsonWriter &j, const ParetoPoint &p)
{
  j.begin_object();
  j.field("name", p.setting.name);
  j.field("description", p.setting.description);
  j.field("ok", p.ok);
  j.field("status", p.status);
  write_number(j, "cpu_s", p.cpu_seconds);
  write_number(j, "wall_s", p.wall_seconds);
  write_number(j, "dem_steps", p.dem_steps);
  write_number(j, "dem_fraction", p.dem_fraction);
  write_number(j, "load_displacement_error", p.load_displacement_error);
  write_number(j, "load_displacement_error_pre_peak", p.pre_peak_error);
  write_number(j, "load_displacement_error_post_peak", p.post_peak_error);
  write_number(j, "peak_error", p.peak_error);
  write_number(j, "peak_reaction_force_N_per_m", p.peak_force);
  write_number(j, "band_angle_deg", p.band_angle_deg ? *p.band_angle_deg : nan);
  write_number(j, "band_angle_error_deg", p.band_angle_error_deg ? *p.band_angle_error_deg : nan);
  write_number(j, "surrogate_point_steps", p.surrogate_point_steps);
  write_number(j, "audits", p.audits);
  write_number(j, "audit_failures", p.audit_failures);
  write_number(j, "audit_max_error", p.audits > 0 ? p.audit_max_error : nan);
  j.field("on_front", p.on_front);
  j.end_object();
}

} // namespace

std::string quick_overrides()
{
  return "subsection Geometry\n  set Cells x = 2\n  set Cells y = 2\nend\n"
         "subsection DEM RVE\n  set Cells = 5\n  set Template pool size = 4\nend\n"
         "subsection Loading\n  set Axial strain = 0.008\n  set Axial steps = 4\nend\n";
}

std::vector<ParetoSetting> pareto_settings(const bool quick)
{
  std::vector<ParetoSetting> s;
  s.push_back({"reference", "full DEM at the problem's settings", "", true, false, 0});
  // secant_0.1 and secant_0.2 ran (2026-12-18) at dem_fraction 0.77-0.83 for 1.8-2.0 % and
  // staggered_0.4 at 0.77 for 2.4 %: beaten by secant_0.4 and left out of the full sweep
  for (const double t : {0.2, 0.4, 0.8})
    {
      if (quick ? t == 0.8 : t == 0.2)
        continue;
      std::ostringstream name, description;
      name << "secant_" << t;
      description << "adaptive, secant surrogate, tolerance " << t << ", audit 1/8";
      s.push_back({name.str(), description.str(), adaptivity("secant", t), false, false, 0});
    }
  s.push_back({"staggered",
               "adaptive, secant surrogate in Newton, every point's DEM once per step (audit "
               "1, tolerance 10)",
               staggered(),
               false,
               true,
               0});
  s.push_back({"corrected",
               "adaptive, secant surrogate in Newton, then every surrogate point's DEM once at "
               "the converged strain and Newton on (tolerance 10)",
               corrected(10.),
               false,
               false,
               0});
  s.push_back({"corrected_0.5",
               "as corrected, but a surrogate error above 0.5 at the DEM run sends the point to "
               "the DEM",
               corrected(0.5),
               false,
               false,
               0});
  s.push_back({"corrected_dem",
               "as corrected, but every surrogate point runs its DEM from the converged strain "
               "to the end of the step",
               corrected(10., "dem"),
               false,
               false,
               0});
  for (const double t : {0.1, 0.3})
    {
      if (quick && t != 0.1)
        continue;
      std::ostringstream name, description;
      name << "repeated_" << t;
      description << "adaptive, secant surrogate in Newton, then the DEM at the converged "
                     "strain, repeated (at most 4 per step, each run's tangent for the "
                     "correction after it) while Newton moves a point by more than "
                  << t << " of its ramp; a cut step retried in DEM";
      s.push_back({name.str(), description.str(), repeated(t), false, false, 0});
    }
  if (!quick)
    s.push_back({"tangent_0.1",
                 "as repeated_0.1, but the surrogate in Newton is each point's last DEM tangent "
                 "(tangent reuse)",
                 repeated(0.1) + "subsection Adaptivity\n  set Surrogate = tangent\nend\n",
                 false,
                 false,
                 0});
  s.push_back({"elastic_0.4",
               "adaptive, elastic surrogate (mu = infinity), tolerance 0.4, audit 1/8",
               adaptivity("elastic", 0.4),
               false,
               false,
               0});
  const int cells = quick ? 4 : 7;
  s.push_back({"cells_" + std::to_string(cells),
               "full DEM with " + std::to_string(cells * cells) + " grains per RVE",
               rve_cells(cells),
               false,
               false,
               cells});
  s.push_back({"cells_" + std::to_string(cells) + "_staggered",
               "staggered with " + std::to_string(cells * cells) + " grains per RVE",
               rve_cells(cells) + staggered(),
               false,
               false,
               cells});
  return s;
}

ParetoResult
run_pareto(const std::string &prm_file, const std::string &out, const bool quick, std::ostream &log)
{
  const std::string base = util::read_file(prm_file);
  std::filesystem::create_directories(out + "/runs");
  ParetoResult result;
  Curve        ref_curve;
  std::size_t  ref_peak = 0;
  for (const ParetoSetting &setting : pareto_settings(quick))
    {
      // one cache of templates per preparation (a cache holds one)
      const std::string cache =
          out + "/templates" +
          (setting.rve_cells > 0 ? "_cells_" + std::to_string(setting.rve_cells) : "") + ".h5";
      log << "fedem pareto: setting '" << setting.name << "' (" << setting.description << ")"
          << std::endl;
      const ProblemRun run =
          run_with_overrides(base,
                             "fedem pareto: setting '" + setting.name + "'",
                             (quick ? quick_overrides() : std::string()) + setting.overrides,
                             out + "/runs/" + setting.name,
                             cache);
      ParetoPoint p;
      p.setting               = setting;
      p.ok                    = run.summary.ok;
      p.status                = run.summary.status;
      p.cpu_seconds           = run.cpu_seconds;
      p.wall_seconds          = run.summary.wall_time;
      p.dem_steps             = static_cast<double>(run.summary.material.work_units);
      p.surrogate_point_steps = sum_of(run.summary, "surrogate_points");
      p.audits                = material_number(run.summary, "audits");
      p.audit_failures        = material_number(run.summary, "audit_failures");
      p.audit_max_error       = material_number(run.summary, "audit_max_error");
      if (!std::isfinite(p.audits))
        p.audits = p.audit_failures = 0.;
      const Curve c = curve(run);
      p.peak_force  = c.f[peak_index(c)];
      if (run.biaxial && run.biaxial->band && !run.biaxial->band->arms.empty())
        p.band_angle_deg = run.biaxial->band->inclination_deg;
      if (setting.reference)
        {
          ref_curve = c;
          ref_peak  = peak_index(c);
        }
      const ParetoPoint *ref       = result.points.empty() ? nullptr : &result.points.front();
      const double       ref_steps = ref ? ref->dem_steps : p.dem_steps;
      p.dem_fraction               = ref_steps > 0 ? p.dem_steps / ref_steps : nan;
      measure(p, ref_curve, c, ref_peak);
      const double ref_force = ref ? ref->peak_force : p.peak_force;
      p.peak_error           = std::abs(p.peak_force - ref_force) / std::abs(ref_force);
      const std::optional<double> ref_angle = ref ? ref->band_angle_deg : p.band_angle_deg;
      if (p.band_angle_deg && ref_angle)
        p.band_angle_error_deg = std::abs(*p.band_angle_deg - *ref_angle);
      log << "  " << p.status << "; CPU " << p.cpu_seconds << " s, DEM fraction " << p.dem_fraction
          << ", load-displacement error " << p.load_displacement_error << ", peak error "
          << p.peak_error << std::endl;
      result.points.push_back(p);
    }
  // the front: no other point is both cheaper (CPU) and more accurate (load-displacement)
  for (ParetoPoint &p : result.points)
    {
      p.on_front = p.ok && std::isfinite(p.load_displacement_error);
      for (const ParetoPoint &q : result.points)
        if (&q != &p && q.ok && q.cpu_seconds <= p.cpu_seconds &&
            q.load_displacement_error <= p.load_displacement_error &&
            (q.cpu_seconds < p.cpu_seconds ||
             q.load_displacement_error < p.load_displacement_error))
          p.on_front = false;
    }

  std::ostringstream csv;
  csv << "# fedem pareto of " << prm_file << (quick ? " (--quick)" : "")
      << ": errors against the reference (full DEM); load_displacement_error = |dF - dF_ref| / "
         "|dF_ref| (L2 over the curve, dF = F - F0)\n"
      << "name,description,ok,cpu_s,wall_s,dem_steps,dem_fraction,load_displacement_error,"
         "load_displacement_error_pre_peak,load_displacement_error_post_peak,peak_error,"
         "peak_reaction_force_N_per_m,band_angle_deg,band_angle_error_deg,"
         "surrogate_point_steps,audits,audit_failures,audit_max_error,on_front\n";
  for (const ParetoPoint &p : result.points)
    csv << p.setting.name << ",\"" << p.setting.description << "\"," << (p.ok ? 1 : 0) << ','
        << csv_number(p.cpu_seconds) << ',' << csv_number(p.wall_seconds) << ','
        << csv_number(p.dem_steps) << ',' << csv_number(p.dem_fraction) << ','
        << csv_number(p.load_displacement_error) << ',' << csv_number(p.pre_peak_error) << ','
        << csv_number(p.post_peak_error) << ',' << csv_number(p.peak_error) << ','
        << csv_number(p.peak_force) << ',' << csv_number(p.band_angle_deg ? *p.band_angle_deg : nan)
        << ',' << csv_number(p.band_angle_error_deg ? *p.band_angle_error_deg : nan) << ','
        << csv_number(p.surrogate_point_steps) << ',' << csv_number(p.audits) << ','
        << csv_number(p.audit_failures) << ',' << csv_number(p.audits > 0 ? p.audit_max_error : nan)
        << ',' << (p.on_front ? 1 : 0) << '\n';
  util::write_file_atomically(out + "/pareto.csv", csv.str());

  std::ostringstream json;
  {
    util::JsonWriter j(json);
    j.begin_object();
    j.field("problem", prm_file);
    j.field("quick", quick);
    write_machine(j);
    j.key("points");
    j.begin_array();
    for (const ParetoPoint &p : result.points)
      write_point(j, p);
    j.end_array();
    j.key("front");
    j.begin_array();
    for (const ParetoPoint &p : result.points)
      if (p.on_front)
        j.value(p.setting.name);
    j.end_array();
    j.key("reference");
    write_point(j, result.points.front());
    j.key("default");
    bool found = false;
    for (const ParetoPoint &p : result.points)
      if (p.setting.is_default)
        {
          write_point(j, p);
          found = true;
        }
    if (!found)
      j.null();
    j.end_object();
  }
  json << '\n';
  util::write_file_atomically(out + "/summary.json", json.str());
  return result;
}
} // namespace studies
