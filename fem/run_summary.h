#pragma once
/// summary.json of a run with the keys of a biaxial test: the peak of the platen reaction and
/// the shear band measured in a per-point field (fem/band_analysis.h).

#include "band_analysis.h"
#include "solver.h"
#include "util/json_writer.h"

#include <optional>
#include <string>
#include <vector>

namespace fem
{
/// What summary.json reports beyond the run itself for a biaxial test.
struct BiaxialSummary
{
  double width  = 0.; ///< specimen width W [m] (the quadrants of measure_band_arms)
  double height = 0.; ///< specimen height H [m]: axial strain = −u_top / H
  /// The band(s) in `band_field` at the output step `band_group` (measure_band_arms: one band,
  /// or the arms of a crossing pair); empty when not measured (the keys are then null and
  /// `band_reason` says why).
  std::optional<BandArms> band;
  std::string             band_field; ///< the per-point field analysed
  std::string             band_group; ///< its output step (points.h5 group)
  /// The output step whose field is subtracted (the peak's): the band is measured in what
  /// accumulated after the peak. Empty: in the field itself (no output after the peak).
  std::string band_reference_group;
  std::string band_reason; ///< why no band was measured
};

/// A JSON array of bands or arms: per band angle_deg, width_m, center_x_m, center_y_m,
/// elongation and points (the `band_arm_measurements` of summary.json).
void write_band_measurements(util::JsonWriter &j, const std::vector<BandMeasurement> &bands);

/// The record of largest |reaction| in the last stage of `summary` (the peak of a
/// displacement-controlled test), nullptr when the run has no step.
const StepRecord *peak_record(const RunSummary &summary);

/**
 * The BiaxialSummary of the run `summary` whose output directory is `directory`: the W × H
 * specimen, and the band(s) (measure_band_arms() with `options`' core fraction: one band, or
 * the arms of a crossing pair quadrant by quadrant) of the per-point field `field` at the
 * run's last point output (the last record
 * of points.pvd, the group of that index in points.h5). When an earlier output is that of the
 * peak (peak_record(), matched by its time stage + λ), the band is measured in the field's
 * change since the peak (the band is where the deformation goes after the peak; before it,
 * the whole specimen hardens), otherwise in the field itself. Without per-point output or
 * without that field, `band` is empty and `band_reason` says why. Never throws for missing
 * files.
 */
BiaxialSummary biaxial_summary(const std::string &directory,
                               double             width,
                               double             height,
                               const std::string &field,
                               const RunSummary  &summary);

/**
 * write_summary_json() of fem/solver.h followed, with `biaxial`, by the keys of the biaxial
 * test (fem/README.md): `peak_reaction_force_N_per_m` (the reaction of largest magnitude in
 * the last stage, as in load_displacement.csv), `peak_step` (1-based accepted step),
 * `peak_axial_strain`, `post_peak_drop` (1 − |R_last| / |R_peak|), `band_detected` (a
 * single band or at least one arm), `band_kind` (`none`, `single`, `conjugate arms`),
 * `band_arms` (their number), `band_inclination_deg` (the mean inclination from the x axis
 * folded into 0–90°), `band_width_m` (the mean width), `band_angle_deg`, `band_center_x_m`,
 * `band_center_y_m` (the single band's axis; null for arms), `band_arm_measurements` (each
 * band or arm: angle_deg, width_m, center_x_m, center_y_m, elongation, points),
 * `band_field`, `band_output`, `band_reference_output` (the output subtracted, null: none),
 * `band_reason` (why there is no single band): null when not measurable, never NaN.
 */
void write_summary_json(const std::string      &filename,
                        const RunSummary       &summary,
                        const std::string      &material_name,
                        unsigned int            degree,
                        unsigned int            n_ranks,
                        const util::Provenance &provenance,
                        const BiaxialSummary   *biaxial);
} // namespace fem
