#include "solver.h"
#include "util/atomic_file.h"
#include "util/json_writer.h"

#include <cmath>
#include <sstream>

namespace fem
{
void write_summary_json(const std::string      &filename,
                        const RunSummary       &s,
                        const std::string      &material_name,
                        const unsigned int      degree,
                        const unsigned int      n_ranks,
                        const util::Provenance &provenance)
{
  std::ostringstream out;
  util::JsonWriter   j(out);
  j.begin_object();
  j.field("status", s.status);
  j.field("material", material_name);
  j.field("degree", degree);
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
      j.end_object();
    }
  else
    j.null();
  j.key("negative_second_order_work_onset_step");
  negative ? j.value(static_cast<long>(step_number(negative))) : j.null();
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
