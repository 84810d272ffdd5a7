#include "run_summary.h"
#include "hdf5_io.h"
#include "localization.h"
#include "solver.h"
#include "util/atomic_file.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace fem
{
namespace
{
/// A point's committed stress as p = −(σxx + σyy)/2 and q = −(σyy − σxx)/2 (compression
/// positive, axis 1 = y, the axial axis of the biaxial test: the convention of pq_path.csv and
/// of MODEL.md §7's (p, q)), its shear σxy and the stress itself.
void write_point_stress(util::JsonWriter &j, const Voigt &stress)
{
  j.field("p_Pa", biaxial_p(stress));
  j.field("q_Pa", biaxial_q(stress));
  j.field("sigma_xy_Pa", stress[2]);
}
} // namespace

void write_band_measurements(util::JsonWriter &j, const std::vector<BandMeasurement> &bands)
{
  j.begin_array();
  for (const BandMeasurement &b : bands)
    {
      j.begin_object();
      j.field("angle_deg", b.angle_deg);
      j.field("width_m", b.width);
      j.field("center_x_m", b.center_x);
      j.field("center_y_m", b.center_y);
      j.field("elongation", b.elongation);
      j.field("points", b.n_points);
      j.end_object();
    }
  j.end_array();
}

const StepRecord *peak_record(const RunSummary &summary)
{
  const StepRecord *peak = nullptr;
  for (const StepRecord &r : summary.steps)
    if (r.stage == summary.steps.back().stage &&
        (!peak || std::abs(r.reaction_force) > std::abs(peak->reaction_force)))
      peak = &r;
  return peak;
}

BiaxialSummary biaxial_summary(const std::string &directory,
                               const double       width,
                               const double       height,
                               const std::string &field,
                               const RunSummary  &summary)
{
  BiaxialSummary b;
  b.width      = width;
  b.height     = height;
  b.band_field = field;
  try
    {
      // the records of this run: points.pvd lists them (a restart rewrites it), while
      // points.h5 may hold groups of an earlier, longer run in the same directory
      const std::string   pvd = util::read_file(directory + "/points.pvd");
      std::vector<double> times;
      for (std::size_t k = 0; (k = pvd.find("<DataSet", k)) != std::string::npos; ++k)
        {
          const std::size_t t = pvd.find("timestep=\"", k);
          times.push_back(t == std::string::npos ? std::nan("") : std::atof(pvd.c_str() + t + 10));
        }
      if (times.empty())
        throw std::runtime_error("points.pvd lists no output");
      const auto group_name = [](const std::size_t index) {
        std::ostringstream group;
        group << "output_" << std::setw(4) << std::setfill('0') << index;
        return group.str();
      };
      b.band_group         = group_name(times.size() - 1);
      PointOutputStep step = read_point_output(directory + "/points.h5", b.band_group, field);
      // the peak's output, when it is not the last: the pvd writes the time with 12 digits
      if (const StepRecord *peak = peak_record(summary))
        {
          const double t_peak = peak->stage + peak->lambda;
          for (std::size_t i = 0; i + 1 < times.size(); ++i)
            if (std::abs(times[i] - t_peak) <= 1e-9 * std::max(1., std::abs(t_peak)))
              {
                b.band_reference_group = group_name(i);
                const PointOutputStep ref =
                    read_point_output(directory + "/points.h5", b.band_reference_group, field);
                if (ref.values.size() != step.values.size())
                  throw std::runtime_error(b.band_reference_group + " has " +
                                           std::to_string(ref.values.size()) + " points, " +
                                           b.band_group + " " + std::to_string(step.values.size()));
                for (std::size_t k = 0; k < step.values.size(); ++k)
                  step.values[k] -= ref.values[k];
                break;
              }
        }
      std::vector<double> x, y;
      for (std::size_t i = 0; i + 1 < step.coordinates.size(); i += 2)
        {
          x.push_back(step.coordinates[i]);
          y.push_back(step.coordinates[i + 1]);
        }
      b.band = measure_band_arms(x, y, step.values, width, height);
    }
  catch (const std::exception &e)
    {
      // the reason names files relative to the output directory, so that the summary does
      // not depend on where the run was written
      std::string what = e.what();
      for (std::size_t k; !directory.empty() && (k = what.find(directory)) != std::string::npos;)
        what.replace(k, directory.size(), "<output directory>");
      b.band.reset();
      b.band_reference_group.clear();
      b.band_reason = "no per-point field measured: " + what;
    }
  return b;
}

void write_summary_json(const std::string      &filename,
                        const RunSummary       &s,
                        const std::string      &material_name,
                        const unsigned int      degree,
                        const unsigned int      n_ranks,
                        const util::Provenance &provenance)
{
  write_summary_json(filename, s, material_name, degree, n_ranks, provenance, nullptr);
}

void write_summary_json(const std::string      &filename,
                        const RunSummary       &s,
                        const std::string      &material_name,
                        const unsigned int      degree,
                        const unsigned int      n_ranks,
                        const util::Provenance &provenance,
                        const BiaxialSummary   *biaxial)
{
  std::ostringstream out;
  util::JsonWriter   j(out);
  j.begin_object();
  j.field("status", s.status);
  j.field("material", material_name);
  j.field("degree", degree);
  j.field("volumetric_strain", s.mean_dilatation ? "mean dilatation" : "full");
  j.field("material_points_per_cell", s.one_point_per_cell ? "one" : "gauss");
  j.field("n_ranks", n_ranks);
  j.field("n_dofs", s.n_dofs);
  j.field("n_cells", s.n_cells);
  j.field("n_quadrature_points", s.n_quadrature_points);
  j.field("n_steps", s.steps.size());
  auto list = [&j, &s](const char *key, auto get) {
    j.key(key);
    j.begin_array();
    for (const StepRecord &r : s.steps)
      j.value(get(r));
    j.end_array();
  };
  list("newton_iterations", [](const StepRecord &r) { return r.newton_iterations; });
  list("step_cuts", [](const StepRecord &r) { return r.cuts; });
  // the steps (1-based) accepted at the noise floor (SolverSettings::noise_floor_tolerance)
  j.key("noise_floor_steps");
  j.begin_array();
  for (std::size_t k = 0; k < s.steps.size(); ++k)
    if (s.steps[k].noise_floor)
      j.value(k + 1);
  j.end_array();
  list("linear_iterations", [](const StepRecord &r) { return r.linear_iterations; });
  list("reaction_force_history_N_per_m", [](const StepRecord &r) { return r.reaction_force; });
  list("boundary_displacement_history_m",
       [](const StepRecord &r) { return r.boundary_displacement; });
  list("step_wall_time_s", [](const StepRecord &r) { return r.wall_time; });
  j.field("reaction_force_N_per_m", s.steps.empty() ? 0. : s.steps.back().reaction_force);
  j.field("boundary_displacement_m", s.steps.empty() ? 0. : s.steps.back().boundary_displacement);
  j.field("solution_l2_norm", s.solution_l2_norm);
  j.field("min_normalized_det_acoustic", s.min_normalized_det_acoustic);
  j.field("negative_second_order_work_qps", s.negative_second_order_work);
  // localisation per step (MODEL.md §7): onset = the first accepted step (1-based) where the
  // acoustic tensor of some point loses its positive determinant in some direction, or where
  // some point's second-order work is negative; null when it never happens
  list("negative_second_order_work_qps_per_step",
       [](const StepRecord &r) { return r.negative_second_order_work_qps; });
  list("min_normalized_det_acoustic_per_step",
       [](const StepRecord &r) { return r.min_normalized_det_acoustic; });
  const auto first_step_where = [&s](auto condition) -> const StepRecord * {
    for (const StepRecord &r : s.steps)
      if (condition(r))
        return &r;
    return nullptr;
  };
  const auto        step_number = [&s](const StepRecord *r) { return 1 + (r - s.steps.data()); };
  const StepRecord *onset =
      first_step_where([](const StepRecord &r) { return r.min_normalized_det_acoustic <= 0.; });
  const StepRecord *negative =
      first_step_where([](const StepRecord &r) { return r.negative_second_order_work_qps > 0; });
  j.key("localization_onset_step");
  onset ? j.value(static_cast<long>(step_number(onset))) : j.null();
  j.key("localization_onset_point");
  if (onset)
    {
      j.begin_object();
      j.field("index", onset->min_det_point);
      j.field("x_m", onset->min_det_x);
      j.field("y_m", onset->min_det_y);
      j.field("normal_angle_deg", onset->min_det_angle * 180. / M_PI);
      j.field("normalized_det_acoustic", onset->min_normalized_det_acoustic);
      write_point_stress(j, onset->min_det_stress);
      j.end_object();
    }
  else
    j.null();
  j.key("negative_second_order_work_onset_step");
  negative ? j.value(static_cast<long>(step_number(negative))) : j.null();
  // the point of the most negative d²W / (|Δσ| |Δε|) in that step, its stress and the direction
  // θ of its stress increment in the (dp, dq) plane of MODEL.md §7, (dp, dq) = |dσ|(cos θ, sin θ)
  j.key("negative_second_order_work_onset_point");
  if (negative)
    {
      j.begin_object();
      j.field("index", negative->min_d2w_point);
      j.field("x_m", negative->min_d2w_x);
      j.field("y_m", negative->min_d2w_y);
      j.field("normalized_second_order_work", negative->min_d2w_normalized);
      write_point_stress(j, negative->min_d2w_stress);
      j.field("stress_increment_theta_deg",
              stress_increment_direction_deg(negative->min_d2w_stress_increment));
      j.end_object();
    }
  else
    j.null();
  j.field("continuation", continuation_name(s.continuation));
  const StepRecord *arc = first_step_where([](const StepRecord &r) { return r.arc_length; });
  j.key("continuation_start_step");
  arc ? j.value(static_cast<long>(step_number(arc))) : j.null();
  list("load_factor_history", [](const StepRecord &r) { return r.lambda; });
  list("arc_length_step", [](const StepRecord &r) { return r.arc_length; });
  j.field("newton_tolerance", s.newton_tolerance);
  j.field("newton_absolute_tolerance_N_per_m", s.newton_absolute_tolerance);
  j.field("first_step", s.first_step);
  j.field("material_evaluations", s.material_evaluations);
  j.field("material_time_s", s.material_time);
  j.field("material_evaluations_per_s",
          s.material_time > 0. ? s.material_evaluations / s.material_time : 0.);
  j.field("material_noise_Pa", s.material.noise_level);
  const SummaryEntries &m = s.material_entries;
  for (const auto &[key, text] : m.texts)
    j.field(key, text);
  for (const auto &[key, x] : m.numbers)
    j.field(key, x);
  for (const auto &[key, values] : m.lists)
    {
      j.key(key);
      j.begin_array();
      for (const double x : values)
        j.value(x);
      j.end_array();
    }
  if (biaxial)
    {
      // biaxial test: the peak of the platen reaction in the last (axial) stage and the shear
      // band of the per-point field (fem/band_analysis.h); null when not measurable
      const StepRecord *peak           = peak_record(s);
      const auto        number_or_null = [&j](const char *key, const bool known, const double x) {
        j.key(key);
        if (known && std::isfinite(x))
          j.value(x);
        else
          j.null();
      };
      const bool strain = peak && biaxial->height > 0.;
      number_or_null(
          "peak_reaction_force_N_per_m", peak != nullptr, peak ? peak->reaction_force : 0.);
      j.key("peak_step");
      peak ? j.value(static_cast<long>(1 + (peak - s.steps.data()))) : j.null();
      number_or_null("peak_axial_strain",
                     strain,
                     strain ? -peak->boundary_displacement / biaxial->height : 0.);
      number_or_null("post_peak_drop",
                     peak != nullptr && peak->reaction_force != 0.,
                     peak && peak->reaction_force != 0.
                         ? 1. - std::abs(s.steps.back().reaction_force / peak->reaction_force)
                         : 0.);
      // one band, or the arms of a crossing pair (measure_band_arms), as `fedem mesh-study`
      const std::optional<BandArms> &b     = biaxial->band;
      const bool                     found = b && !b->arms.empty(), single = found && b->single;
      j.key("band_detected");
      b ? j.value(found) : j.null();
      j.key("band_kind");
      b ? j.value(!found ? "none" : single ? "single" : "conjugate arms") : j.null();
      j.key("band_arms");
      b ? j.value(static_cast<unsigned int>(b->arms.size())) : j.null();
      number_or_null("band_inclination_deg", found, found ? b->inclination_deg : 0.);
      number_or_null("band_width_m", found, found ? b->width : 0.);
      number_or_null("band_angle_deg", single, single ? b->whole.angle_deg : 0.);
      number_or_null("band_center_x_m", single, single ? b->whole.center_x : 0.);
      number_or_null("band_center_y_m", single, single ? b->whole.center_y : 0.);
      j.key("band_arm_measurements");
      if (b)
        write_band_measurements(j, b->arms);
      else
        j.null();
      number_or_null("band_field_median", b.has_value(), b ? b->whole.background : 0.);
      number_or_null("band_field_max", b.has_value(), b ? b->whole.maximum : 0.);
      j.field("band_field", biaxial->band_field);
      j.field("band_output", biaxial->band_group);
      j.key("band_reference_output");
      biaxial->band_reference_group.empty() ? j.null() : j.value(biaxial->band_reference_group);
      // why there is no single band (and, without arms either, why no arm)
      const std::string pair =
          !b || !found || single ? std::string()
          : b->whole.detected
              ? "the whole field passes for one band, but the quadrants hold arms on both "
                "diagonals: the arms of a crossing pair"
              : "no single band (" + b->whole.reason + "): the arms of a crossing pair";
      j.field("band_reason", !b ? biaxial->band_reason : found ? pair : b->reason);
    }
  j.field("peak_rss_MiB", s.peak_rss_mib);
  j.field("wall_time_s", s.wall_time);
  util::Provenance p = provenance;
  p.seeds.insert(p.seeds.end(), m.seeds.begin(), m.seeds.end());
  util::write_provenance(j, p);
  j.end_object();
  out << '\n';
  // atomically: a summary.json is complete or absent (it marks a finished run)
  util::write_file_atomically(filename, out.str());
}
} // namespace fem
