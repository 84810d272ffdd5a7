#include "through_peak.h"

#include "study_output.h"

#include "coupling/condensed_tangent_record.h"
#include "coupling/parameters.h"
#include "fem/run_summary.h"
#include "util/atomic_file.h"
#include "util/json_writer.h"

#include <deal.II/base/parameter_handler.h>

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

/// The rejected attempts of a run's log: its lines "step K rejected: REASON; cutting ...".
std::vector<ThroughPeakRejection> rejections(const std::string &log)
{
  std::vector<ThroughPeakRejection> r;
  std::istringstream                in(log);
  const std::string                 mark = " rejected: ", tail = "; cutting the load step";
  for (std::string line; std::getline(in, line);)
    {
      const std::size_t m = line.find(mark);
      if (line.rfind("step ", 0) != 0 || m == std::string::npos)
        continue;
      ThroughPeakRejection x;
      try
        {
          x.step = static_cast<unsigned int>(std::stoul(line.substr(5, m - 5)));
        }
      catch (const std::exception &)
        {
          continue;
        }
      const std::size_t begin = m + mark.size(), end = line.rfind(tail);
      x.reason = line.substr(
          begin, end == std::string::npos || end < begin ? std::string::npos : end - begin);
      r.push_back(x);
    }
  return r;
}

std::string percent(const double x, const int precision = 2)
{
  if (!std::isfinite(x))
    return "—";
  std::ostringstream s;
  s.precision(precision);
  s << std::fixed << 100. * x << " %";
  return s.str();
}

std::string fixed(const double x, const int precision)
{
  if (!std::isfinite(x))
    return "—";
  std::ostringstream s;
  s.precision(precision);
  s << std::fixed << x;
  return s.str();
}

/// The RVE template's preparation that the .prm text of a run describes.
coupling::RvePreparationParameters template_preparation(const std::string &prm_text,
                                                        const double       initial_pressure)
{
  dealii::ParameterHandler prm;
  coupling::declare_dem_rve_parameters(prm);
  prm.parse_input_from_string(prm_text, "", true);
  return coupling::parse_dem_rve_parameters(prm, initial_pressure).preparation;
}

double median(std::vector<double> x)
{
  if (x.empty())
    return nan;
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 == 1 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

void write_state(util::JsonWriter &j, const char *key, const std::optional<PointState> &s)
{
  j.key(key);
  if (!s)
    {
      j.null();
      return;
    }
  j.begin_object();
  j.field("step", s->step);
  j.field("point", s->index);
  j.field("x_m", s->x);
  j.field("y_m", s->y);
  write_number(j, "p_Pa", s->p);
  write_number(j, "q_Pa", s->q);
  write_number(j, "q_over_p", s->q_over_p());
  write_number(j, "stress_increment_theta_deg", s->theta_deg);
  j.end_object();
}

/// "step K: q/p = R at p = P kPa" of a state, or "—".
std::string state_text(const std::optional<PointState> &s)
{
  if (!s)
    return "—";
  return std::to_string(s->step) + ": " + fixed(s->q_over_p(), 3) + " at " + fixed(1e-3 * s->p, 0);
}

/// The standalone map's state nearest below `ratio` (none if the map is empty or every state
/// lies above it).
const rve::StabilityMapState *map_state_below(const StandaloneResult &st, const double ratio)
{
  const rve::StabilityMapState *best = nullptr;
  for (const rve::StabilityMapState &m : st.map)
    if (m.ok && m.ratio <= ratio + 1e-9 && (!best || m.ratio > best->ratio))
      best = &m;
  return best;
}

void write_standalone(util::JsonWriter &j, const StandaloneResult &st)
{
  j.key("standalone");
  j.begin_object();
  j.field("ran", st.ran);
  j.field("status", st.status);
  j.field("boundary", "periodic cell, the sample prepared by the coupling's template route");
  write_number(j, "pressure_Pa", st.settings.pressure);
  j.field("cells", st.settings.search.cells);
  j.field("seed", static_cast<long long>(st.settings.search.seed));
  j.field("path_time_s", st.settings.search.path_time);
  j.field("rest_time_s", st.settings.search.rest_time);
  j.field("bisections", st.settings.search.bisections);
  j.field("directions", st.settings.directions);
  write_number(j, "stable_q_over_p", st.ran ? st.search.stable_ratio : nan);
  write_number(j, "unstable_q_over_p", st.ran ? st.search.unstable_ratio : nan);
  j.key("trials");
  j.begin_array();
  for (const rve::StabilityTrial &t : st.search.trials)
    {
      j.begin_object();
      j.field("q_over_p", t.ratio);
      j.field("stable", t.stable);
      j.field("steps", static_cast<long long>(t.steps));
      write_number(j, "axial_strain", t.axial_strain);
      j.end_object();
    }
  j.end_array();
  j.key("map");
  j.begin_array();
  for (const rve::StabilityMapState &m : st.map)
    {
      j.begin_object();
      j.field("q_over_p", m.ratio);
      j.field("status", m.ok ? std::string("ok") : m.message);
      write_number(j, "d2W_min", m.ok ? m.keys.d2w_min : nan);
      j.key("unstable_directions_deg");
      j.begin_array();
      if (m.ok)
        for (const double t : m.keys.unstable_directions_deg)
          j.value(t);
      j.end_array();
      j.end_object();
    }
  j.end_array();
  write_number(j, "cpu_s", st.cpu_seconds);
  j.end_object();
}
} // namespace

std::vector<std::string> through_peak_methods()
{
  return {"probe", "condensed", "elastic"};
}

std::string through_peak_quick_overrides()
{
  return "subsection DEM RVE\n  set Cells = 5\nend\n"
         "subsection Loading\n  set Axial strain = 0.01\n  set Axial steps = 5\nend\n";
}

double ThroughPeakRun::mean_iterations_before_peak() const
{
  return peak_step > 0 ? static_cast<double>(iterations_before_peak) / peak_step : nan;
}

double ThroughPeakRun::mean_iterations_after_peak() const
{
  const std::size_t n = steps.size() - std::min<std::size_t>(steps.size(), peak_step);
  return n > 0 ? static_cast<double>(iterations_after_peak) / static_cast<double>(n) : nan;
}

ThroughPeakRun
through_peak_run(const std::string &method, const ProblemRun &run, const std::string &log)
{
  const fem::RunSummary &s = run.summary;
  ThroughPeakRun         r;
  r.method       = method;
  r.ok           = s.ok;
  r.status       = s.status;
  r.cpu_seconds  = run.cpu_seconds;
  r.wall_seconds = s.wall_time;
  r.dem_steps    = static_cast<double>(s.material.work_units);
  r.rejections   = rejections(log);
  if (!s.ok)
    r.failed_step = static_cast<unsigned int>(s.steps.size()) + 1;
  for (const auto &[key, text] : s.material_entries.texts)
    if (key == "tangent_method" && text == "condensed")
      r.condensed = true;
  const std::vector<double> tangents  = material_list(s, "condensed_tangents_per_step");
  const std::vector<double> fallbacks = material_list(s, "condensed_fallbacks_per_step");
  const std::vector<double> sliding   = material_list(s, "condensed_sliding_fraction_per_step");
  const double              height    = run.parameters.biaxial.height;
  for (std::size_t k = 0; k < s.steps.size(); ++k)
    {
      const fem::StepRecord &x = s.steps[k];
      ThroughPeakStep        t;
      t.step                = static_cast<unsigned int>(k + 1);
      t.axial_strain        = -x.boundary_displacement / height;
      t.force               = x.reaction_force;
      t.newton_iterations   = x.newton_iterations;
      t.cuts                = x.cuts;
      t.condensed_tangents  = r.condensed && k < tangents.size() ? tangents[k] : nan;
      t.condensed_fallbacks = r.condensed && k < fallbacks.size() ? fallbacks[k] : nan;
      t.sliding_fraction    = r.condensed && k < sliding.size() ? sliding[k] : nan;
      r.steps.push_back(t);
      r.newton_iterations += t.newton_iterations;
      r.max_newton_iterations = std::max(r.max_newton_iterations, t.newton_iterations);
      r.cuts += t.cuts;
    }
  const fem::StepRecord *peak = fem::peak_record(s);
  r.peak_force = r.peak_axial_strain = r.post_peak_drop = nan;
  if (peak)
    {
      r.peak_step         = static_cast<unsigned int>(peak - s.steps.data()) + 1;
      r.peak_force        = peak->reaction_force;
      r.peak_axial_strain = r.steps[r.peak_step - 1].axial_strain;
      r.post_peak_drop    = 1. - std::abs(s.steps.back().reaction_force) / std::abs(r.peak_force);
    }
  for (const ThroughPeakStep &t : r.steps)
    (t.step <= r.peak_step ? r.iterations_before_peak : r.iterations_after_peak) +=
        t.newton_iterations;
  r.sliding_fraction_at_peak = r.max_sliding_fraction = nan;
  if (r.condensed)
    {
      r.condensed_tangents = material_number(s, "condensed_tangents");
      r.fallbacks          = material_number(s, "condensed_fallbacks");
      for (unsigned int k = 0; k < coupling::n_fallback_reasons; ++k)
        {
          const std::string reason = coupling::to_string(static_cast<coupling::FallbackReason>(k));
          r.fallbacks_by_reason.emplace_back(reason,
                                             material_number(s, "condensed_fallbacks_" + reason));
          for (const auto &[key, text] : s.material_entries.texts)
            if (key == "condensed_fallback_" + reason)
              r.fallback_messages.emplace_back(reason, text);
        }
      if (r.peak_step > 0)
        r.sliding_fraction_at_peak = r.steps[r.peak_step - 1].sliding_fraction;
      for (const ThroughPeakStep &t : r.steps)
        if (std::isfinite(t.sliding_fraction))
          r.max_sliding_fraction = std::isfinite(r.max_sliding_fraction)
                                       ? std::max(r.max_sliding_fraction, t.sliding_fraction)
                                       : t.sliding_fraction;
    }
  else
    r.condensed_tangents = r.fallbacks = nan;
  r.onset = run_onset(s);
  return r;
}

ThroughPeakResult run_through_peak(const std::string &prm_file,
                                   const std::string &out,
                                   const bool         quick,
                                   std::ostream      &log)
{
  const std::string base = util::read_file(prm_file);
  std::filesystem::create_directories(out + "/runs");
  ThroughPeakResult result;
  result.problem = prm_file;
  result.quick   = quick;
  std::optional<coupling::RvePreparationParameters> preparation;
  for (const std::string &method : through_peak_methods())
    {
      log << "fedem through-peak: tangent method '" << method << "'" << std::endl;
      const std::string dir = out + "/runs/" + method;
      // the same templates for every method (one preparation, cached)
      const ProblemRun run =
          run_with_overrides(base,
                             "fedem through-peak: DEM RVE/Tangent method = " + method,
                             (quick ? through_peak_quick_overrides() : std::string()) +
                                 "subsection DEM RVE\n  set Tangent method = " + method +
                                 "\nend\nsubsection Checkpoint and output\n  set Progress = "
                                 "true\nend\n",
                             dir,
                             out + "/templates.h5");
      bool dem_rve = false;
      for (const auto &[key, text] : run.summary.material_entries.texts)
        dem_rve = dem_rve || (key == "tangent_method" && text == method);
      if (!dem_rve)
        throw ProblemInputError("fedem through-peak compares the tangent methods of the DEM "
                                "RVE: entry 'Material/Type' of " +
                                prm_file + " must be 'dem rve'");
      if (!preparation)
        preparation = template_preparation(util::read_file(dir + ".prm"),
                                           run.parameters.biaxial.initial_pressure);
      ThroughPeakRun r = through_peak_run(method, run, util::read_file(dir + "/run.log"));
      log << "  " << r.status << "; " << r.steps.size() << " steps, peak at step " << r.peak_step
          << ", " << r.newton_iterations << " Newton iterations, " << r.cuts << " cuts, CPU "
          << r.cpu_seconds << " s";
      if (r.condensed)
        log << ", " << r.fallbacks << " fallbacks of " << r.condensed_tangents
            << " condensed tangents";
      log << std::endl;
      result.runs.push_back(std::move(r));
    }
  // the standalone RVE at the pressure of the onsets (of the peaks without any)
  std::vector<double> onset_p, peak_p, ratios;
  for (const ThroughPeakRun &r : result.runs)
    {
      if (const PointState *o = r.onset.first())
        {
          onset_p.push_back(o->p);
          ratios.push_back(o->q_over_p());
        }
      if (r.onset.peak)
        peak_p.push_back(r.onset.peak->p);
    }
  StandaloneSettings st = standalone_settings(median(onset_p.empty() ? peak_p : onset_p), quick);
  st.onset_ratios       = ratios;
  log << "fedem through-peak: the standalone RVE at p = " << st.pressure << " Pa" << std::endl;
  result.standalone = standalone_onset(*preparation, st);
  log << "  " << result.standalone.status << "; largest stable q/p "
      << result.standalone.search.stable_ratio << ", CPU " << result.standalone.cpu_seconds << " s"
      << std::endl;
  util::write_file_atomically(out + "/through_peak.csv", through_peak_csv(result));
  util::write_file_atomically(out + "/standalone_d2w.csv", standalone_d2w_csv(result));
  util::write_file_atomically(out + "/summary.json", through_peak_json(result));
  util::write_file_atomically(out + "/through_peak.md", through_peak_markdown(result));
  return result;
}

std::string through_peak_csv(const ThroughPeakResult &result)
{
  std::ostringstream csv;
  csv << "# fedem through-peak of " << result.problem << (result.quick ? " (--quick)" : "")
      << ": one row per accepted step and DEM RVE tangent method; axial_strain = -u_top / H, "
         "platen force tension positive; newton_iterations of the accepted attempt, cuts "
         "before it; condensed_*: the condensed tangent's condensations and fallbacks to the "
         "probe tangent in the step (its rejected attempts included) and the fraction of "
         "their contacts that slide (empty for the other methods); method_ok: the method's "
         "run ended ok (its status: summary.json)\n"
      << "method,step,axial_strain,platen_force_N_per_m,newton_iterations,cuts,"
         "condensed_tangents,condensed_fallbacks,condensed_sliding_fraction,method_ok\n";
  for (const ThroughPeakRun &r : result.runs)
    for (const ThroughPeakStep &t : r.steps)
      csv << r.method << ',' << t.step << ',' << csv_number(t.axial_strain) << ','
          << csv_number(t.force) << ',' << t.newton_iterations << ',' << t.cuts << ','
          << csv_number(t.condensed_tangents) << ',' << csv_number(t.condensed_fallbacks) << ','
          << csv_number(t.sliding_fraction) << ',' << (r.ok ? 1 : 0) << '\n';
  return csv.str();
}

std::string standalone_d2w_csv(const ThroughPeakResult &result)
{
  const StandaloneResult &st = result.standalone;
  std::ostringstream      csv;
  csv << "# fedem through-peak of " << result.problem << (result.quick ? " (--quick)" : "")
      << ": the d2W map of the standalone RVE (the run's template on the periodic cell) at p = "
      << csv_number(st.settings.pressure)
      << " Pa; theta: direction of the stress probe in the (dp, dq) plane, d2W = "
         "dsigma.deps/|dsigma|^2 [1/Pa] measured and of the fitted elasto-plastic model "
         "(MODEL.md 7)\n"
      << "p_Pa,q_over_p,theta_deg,d2W_measured,d2W_model\n";
  for (const rve::StabilityMapState &m : st.map)
    if (m.ok)
      for (std::size_t k = 0; k < m.keys.d2w_measured.size(); ++k)
        csv << csv_number(m.p) << ',' << csv_number(m.ratio) << ','
            << csv_number(m.keys.d2w_theta_deg[k]) << ',' << csv_number(m.keys.d2w_measured[k])
            << ',' << csv_number(m.keys.d2w_model[k]) << '\n';
  return csv.str();
}

std::string through_peak_json(const ThroughPeakResult &result)
{
  std::ostringstream json;
  {
    util::JsonWriter j(json);
    j.begin_object();
    j.field("problem", result.problem);
    j.field("quick", result.quick);
    write_machine(j);
    j.key("methods");
    j.begin_array();
    for (const ThroughPeakRun &r : result.runs)
      {
        j.begin_object();
        j.field("method", r.method);
        j.field("ok", r.ok);
        j.field("status", r.status);
        j.field("steps_accepted", static_cast<unsigned int>(r.steps.size()));
        j.key("peak_step");
        r.peak_step > 0 ? j.value(r.peak_step) : j.null();
        write_number(j, "peak_reaction_force_N_per_m", r.peak_force);
        write_number(j, "peak_axial_strain", r.peak_axial_strain);
        write_number(j, "post_peak_drop", r.post_peak_drop);
        j.field("peak_before_last_step", r.peak_step > 0 && r.peak_step < r.steps.size());
        j.field("newton_iterations", r.newton_iterations);
        j.field("max_newton_iterations", r.max_newton_iterations);
        j.field("newton_iterations_before_peak", r.iterations_before_peak);
        j.field("newton_iterations_after_peak", r.iterations_after_peak);
        write_number(j, "mean_newton_iterations_before_peak", r.mean_iterations_before_peak());
        write_number(j, "mean_newton_iterations_after_peak", r.mean_iterations_after_peak());
        j.field("cuts", r.cuts);
        j.key("failed_step");
        r.failed_step ? j.value(*r.failed_step) : j.null();
        j.key("rejections");
        j.begin_array();
        for (const ThroughPeakRejection &x : r.rejections)
          {
            j.begin_object();
            j.field("step", x.step);
            j.field("reason", x.reason);
            j.end_object();
          }
        j.end_array();
        write_number(j, "cpu_s", r.cpu_seconds);
        write_number(j, "wall_s", r.wall_seconds);
        write_number(j, "dem_steps", r.dem_steps);
        j.key("condensed");
        if (!r.condensed)
          j.null();
        else
          {
            j.begin_object();
            write_number(j, "tangents", r.condensed_tangents);
            write_number(j, "fallbacks", r.fallbacks);
            j.key("fallbacks_by_reason");
            j.begin_object();
            for (const auto &[reason, n] : r.fallbacks_by_reason)
              write_number(j, reason.c_str(), n);
            j.end_object();
            j.key("fallback_messages");
            j.begin_object();
            for (const auto &[reason, text] : r.fallback_messages)
              j.field(reason, text);
            j.end_object();
            write_number(j, "sliding_fraction_at_peak", r.sliding_fraction_at_peak);
            write_number(j, "max_sliding_fraction", r.max_sliding_fraction);
            j.end_object();
          }
        write_state(j, "loss_of_ellipticity", r.onset.loss_of_ellipticity);
        write_state(j, "negative_second_order_work", r.onset.negative_second_order);
        write_state(j, "peak_state", r.onset.peak);
        // the first indicator against the standalone RVE: its q/p over the largest stable q/p
        // of the search, and whether its stress increment points into the d2W < 0 cone of the
        // map state nearest below it
        const PointState       *o  = r.onset.first();
        const StandaloneResult &st = result.standalone;
        write_number(j,
                     "onset_q_over_p_over_standalone_failure",
                     o && st.ran ? o->q_over_p() / st.search.stable_ratio : nan);
        const rve::StabilityMapState *m =
            o && st.ran ? map_state_below(st, o->q_over_p()) : nullptr;
        write_number(j, "standalone_map_q_over_p", m ? m->ratio : nan);
        j.key("onset_direction_in_standalone_cone");
        if (m && std::isfinite(o->theta_deg))
          j.value(inside_unstable_cone(*m, o->theta_deg, st.settings.directions));
        else
          j.null();
        j.end_object();
      }
    j.end_array();
    write_standalone(j, result.standalone);
    j.end_object();
  }
  json << '\n';
  return json.str();
}

std::string through_peak_markdown(const ThroughPeakResult &result)
{
  std::ostringstream md;
  md << "# fedem through-peak: " << result.problem << (result.quick ? " (--quick)" : "")
     << "\n\nThe same problem once per DEM RVE tangent method (`DEM RVE/Tangent method`). "
        "Peak: the step of the largest platen force; iterations per step are those of the "
        "accepted attempts, up to and including the peak step and after it.\n\n"
     << "| method | status | steps | peak step (axial strain) | peak force [kN/m] | "
        "post-peak drop | Newton iterations (max) | per step before / after the peak | "
        "cuts | failed at step | condensed fallbacks / tangents | CPU [s] | DEM steps |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ThroughPeakRun &r : result.runs)
    {
      md << "| " << r.method << " | " << (r.ok ? "ok" : "failed") << " | " << r.steps.size()
         << " | ";
      if (r.peak_step > 0)
        md << r.peak_step << " (" << percent(r.peak_axial_strain) << ")"
           << (r.peak_step == r.steps.size() ? ", the last step" : "");
      else
        md << "—";
      md << " | " << fixed(1e-3 * r.peak_force, 3) << " | " << percent(r.post_peak_drop, 1) << " | "
         << r.newton_iterations << " (" << r.max_newton_iterations << ") | "
         << fixed(r.mean_iterations_before_peak(), 1) << " / "
         << fixed(r.mean_iterations_after_peak(), 1) << " | " << r.cuts << " | "
         << (r.failed_step ? std::to_string(*r.failed_step) : std::string("—")) << " | ";
      if (r.condensed)
        md << fixed(r.fallbacks, 0) << " / " << fixed(r.condensed_tangents, 0);
      else
        md << "—";
      std::ostringstream dem;
      dem.precision(3);
      dem << r.dem_steps;
      md << " | " << fixed(r.cpu_seconds, 1) << " | " << dem.str() << " |\n";
    }
  md << "\n";
  for (const ThroughPeakRun &r : result.runs)
    {
      md << "- **" << r.method << "**: " << r.status;
      if (!r.rejections.empty())
        {
          md << "; rejected attempts:";
          for (const ThroughPeakRejection &x : r.rejections)
            md << " step " << x.step << " (" << x.reason << ");";
        }
      if (r.condensed)
        {
          md << "; fallbacks by reason:";
          for (const auto &[reason, n] : r.fallbacks_by_reason)
            md << ' ' << reason << ' ' << fixed(n, 0);
          for (const auto &[reason, text] : r.fallback_messages)
            md << "; " << reason << ", e.g. \"" << text << "\"";
          md << "; sliding contacts of the condensed networks: "
             << percent(r.sliding_fraction_at_peak, 1) << " in the peak step, at most "
             << percent(r.max_sliding_fraction, 1);
        }
      md << "\n";
    }
  const StandaloneResult &st = result.standalone;
  md << "\n## Onset of localisation against the standalone RVE\n\n"
     << "The point where each indicator first fires (step: q/p at p [kPa]; p = −(σxx + σyy)/2, "
        "q = −(σyy − σxx)/2, MODEL.md §7), against the standalone RVE: the run's template on "
        "the periodic cell (`rve stability`'s search and d2W map, each trial's sample prepared "
        "by the coupling's route at p − q) at the pressure of the onsets. θ: direction of the "
        "point's stress increment in the (dp, dq) plane.\n\n"
     << "| method | peak state | loss of ellipticity | negative d²W (θ) | onset q/p over the "
        "standalone failure q/p | d2W < 0 cone of the map state below the onset |\n"
     << "|---|---|---|---|---|---|\n";
  for (const ThroughPeakRun &r : result.runs)
    {
      const auto &neg = r.onset.negative_second_order;
      md << "| " << r.method << " | " << state_text(r.onset.peak) << " | "
         << state_text(r.onset.loss_of_ellipticity) << " | " << state_text(neg)
         << (neg ? " (" + fixed(neg->theta_deg, 0) + "°)" : std::string()) << " | ";
      const PointState *o = r.onset.first();
      md << (o && st.ran ? fixed(o->q_over_p() / st.search.stable_ratio, 3) : std::string("—"))
         << " | ";
      const rve::StabilityMapState *m = o && st.ran ? map_state_below(st, o->q_over_p()) : nullptr;
      if (!m)
        md << "—";
      else
        {
          md << "q/p = " << fixed(m->ratio, 3) << ": "
             << (m->keys.unstable_directions_deg.empty() ? std::string("no unstable direction")
                                                         : std::string("unstable at"));
          for (const double t : m->keys.unstable_directions_deg)
            md << ' ' << fixed(t, 0) << "°";
          if (std::isfinite(o->theta_deg))
            md << "; θ "
               << (inside_unstable_cone(*m, o->theta_deg, st.settings.directions) ? "inside"
                                                                                  : "outside");
        }
      md << " |\n";
    }
  md << "\n**Standalone RVE**: " << st.status;
  if (st.ran)
    {
      md << "; at p = " << fixed(1e-3 * st.settings.pressure, 1) << " kPa ("
         << st.settings.search.cells << " × " << st.settings.search.cells << " grains, seed "
         << st.settings.search.seed << "), largest stable q/p " << fixed(st.search.stable_ratio, 4)
         << ", first unstable " << fixed(st.search.unstable_ratio, 4) << " (rest time "
         << st.settings.search.rest_time << " s); trials:";
      for (const rve::StabilityTrial &t : st.search.trials)
        md << ' ' << fixed(t.ratio, 4) << (t.stable ? " at rest," : " not at rest,");
      md << " CPU " << fixed(st.cpu_seconds, 0) << " s.\n\n"
         << "| map state q/p | d2W_min [1/Pa] | unstable directions (of " << st.settings.directions
         << ") |\n|---|---|---|\n";
      for (const rve::StabilityMapState &m : st.map)
        {
          md << "| " << fixed(m.ratio, 4) << " | ";
          if (!m.ok)
            md << "— | " << m.message << " |\n";
          else
            {
              std::ostringstream d;
              d.precision(3);
              d << m.keys.d2w_min;
              md << d.str() << " | ";
              if (m.keys.unstable_directions_deg.empty())
                md << "none";
              for (const double t : m.keys.unstable_directions_deg)
                md << fixed(t, 0) << "° ";
              md << " |\n";
            }
        }
    }
  md << "\n";
  return md.str();
}
} // namespace studies
