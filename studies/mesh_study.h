#pragma once
/// The mesh dependence of a biaxial boundary-value problem (`fedem mesh-study`, issue 16): the
/// problem of a .prm file on three meshes (its own cells × 1, √2 and 2 per side, so
/// h, h/√2 and h/2), each with its shear band measured in the last output's shear-strain
/// field (one band, or the arms of a conjugate pair), the band width against the element
/// size, and the largest shear strain of each output (where the small-strain theory stops
/// being meaningful). A local continuum has no length of its own: its band is as wide as the
/// mesh lets it be, which this study measures rather than hides.

#include "fem/band_analysis.h"

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace studies
{
/// The measured outcome of one mesh.
struct MeshPoint
{
  unsigned int                cells_x = 0, cells_y = 0;
  double                      h  = 0.; ///< element size W / cells_x [m]
  bool                        ok = false;
  std::string                 status;
  unsigned int                n_dofs = 0, n_points = 0, steps = 0;
  double                      cpu_seconds = 0., wall_seconds = 0.;
  std::optional<unsigned int> peak_step;       ///< 1-based, when the force peaked before the end
  double                      peak_force = 0.; ///< largest |F| of the platen [N/m]
  std::optional<unsigned int> localization_onset_step;
  fem::BandArms               band;                          ///< in the last output's shear strain
  double                      band_output_axial_strain = 0.; ///< of that output [-]
  /// Per output: the platen's axial strain [-] and the largest shear strain of the points
  std::vector<double> output_axial_strain, max_shear_strain;
  /// The axial strain at which the largest shear strain first reaches 0.05 and 0.1 (linear
  /// interpolation between outputs; NaN when never reached) [-]
  double axial_strain_at_shear_005 = 0., axial_strain_at_shear_010 = 0.;
};

/// What run_mesh_study() measured.
struct MeshStudyResult
{
  std::vector<MeshPoint> meshes; ///< h, h/√2, h/2
};

/// Runs the biaxial problem of `prm_file` on its own mesh and on √2 and 2 times as many cells
/// per side (`quick`: from a 2 × 4 mesh, 10 steps to 2 % axial strain), each into
/// `out`/runs/mesh_NXxNY (its .prm beside it, every step output), and writes
/// `out`/mesh_study.csv, `out`/mesh_study.md and `out`/summary.json (keys meshes, machine,
/// problem, quick). Throws ProblemInputError (studies/run_problem.h) when the problem cannot
/// be read or is not a biaxial test.
MeshStudyResult
run_mesh_study(const std::string &prm_file, const std::string &out, bool quick, std::ostream &log);
} // namespace studies
