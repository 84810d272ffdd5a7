#pragma once
/// summary.json of a run with the keys of a biaxial test: the peak of the platen reaction and
/// the shear band measured in a per-point field (fem/band_analysis.h).

#include "band_analysis.h"
#include "solver.h"

#include <optional>
#include <string>

namespace fem
{
/// What summary.json reports beyond the run itself for a biaxial test.
struct BiaxialSummary
{
  double height = 0.; ///< specimen height H [m]: axial strain = −u_top / H
  /// The band in `band_field` at the output step `band_group`; empty when not measured (the
  /// keys are then null and `band_reason` says why).
  std::optional<BandMeasurement> band;
  std::string                    band_field;  ///< the per-point field analysed
  std::string                    band_group;  ///< its output step (points.h5 group)
  std::string                    band_reason; ///< why no band was measured
};

/**
 * The BiaxialSummary of a run whose output directory is `directory`: height H, and the band
 * of the per-point field `field` at the run's last point output (the last record of
 * points.pvd, the group of that index in points.h5). Without per-point output or without
 * that field, `band` is empty and `band_reason` says why. Never throws for missing files.
 */
BiaxialSummary biaxial_summary(const std::string         &directory,
                               double                     height,
                               const std::string         &field,
                               const BandAnalysisOptions &options = BandAnalysisOptions());

/**
 * write_summary_json() of fem/solver.h followed, with `biaxial`, by the keys of the biaxial
 * test (fem/README.md): `peak_reaction_force_N_per_m` (the reaction of largest magnitude in
 * the last stage, as in load_displacement.csv), `peak_step` (1-based accepted step),
 * `peak_axial_strain`, `post_peak_drop` (1 − |R_last| / |R_peak|), `band_detected`,
 * `band_angle_deg`, `band_width_m`, `band_center_x_m`, `band_center_y_m`, `band_field`,
 * `band_output`, `band_reason`: null when not measurable, never NaN.
 */
void write_summary_json(const std::string      &filename,
                        const RunSummary       &summary,
                        const std::string      &material_name,
                        unsigned int            degree,
                        unsigned int            n_ranks,
                        const util::Provenance &provenance,
                        const BiaxialSummary   *biaxial);
} // namespace fem
