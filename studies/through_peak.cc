#include "through_peak.h"

#include "study_output.h"

#include "coupling/condensed_tangent_record.h"
#include "fem/run_summary.h"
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
  util::write_file_atomically(out + "/through_peak.csv", through_peak_csv(result));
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
        j.end_object();
      }
    j.end_array();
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
  return md.str();
}
} // namespace studies
