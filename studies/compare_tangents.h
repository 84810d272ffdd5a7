#pragma once
/// The tangent comparison of `fedem compare-tangents` (issue 6): at one periodic RVE state,
/// the probe, condensed and elastic tangents of MODEL.md §9, the fitted envelope laws of
/// MODEL.md §7 (fits.csv of `rve envelope`), their differences (Frobenius and per loading
/// direction in the (dp, dq) plane) and the Newton iterations each needs in the same small
/// FE problem (one Q1 element of a biaxial test).

#include "dem/condensed_tangent.h"
#include "dem/periodic_rve.h"
#include "dem/sample_preparation.h"
#include "fem/material.h"
#include "lab/envelope_experiment.h"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace studies
{
/// A setting that cannot be used (a missing or damaged checkpoint, a point out of range);
/// `setting` names it (e.g. "checkpoint", "point").
class SettingError : public std::runtime_error
{
public:
  SettingError(std::string setting, const std::string &message)
      : std::runtime_error(message), setting(std::move(setting))
  {
  }
  std::string setting;
};

/// The comparison fails at run time (the state, a strain ramp or a probe).
class StudyError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Strain response (de, dγ) [-] of a Voigt tangent C to the thesis stress increment
/// (dp, dq) [Pa] (MODEL.md §0: σ_yy = −(p + q), σ_xx = −(p − q), de = −(dε_xx + dε_yy),
/// dγ = −(dε_yy − dε_xx)), with C restricted to the xx/yy subspace (γ_xy = 0: the 2×2
/// block). **choice:** the shear strain is held, not the shear stress, as in a biaxial test
/// with fixed principal axes. Returns NaN when the block is singular.
Eigen::Vector2d voigt_strain_response(const dem::Matrix3 &tangent, const Eigen::Vector2d &dsigma);

/// The committed RVE state of one point of a `fedem run` checkpoint.
struct CheckpointPoint
{
  dem::PeriodicRveState state;
  long long             point    = 0; ///< K, global numbering
  unsigned int          n_points = 0; ///< quadrature points of the checkpoint
  unsigned int          step     = 0; ///< accepted steps before the checkpoint
  fem::Voigt            strain;       ///< the point's committed FE strain [-]
};

/// Reads point K of checkpoint `path` (fem::read_checkpoint,
/// coupling::DemRveMaterial::read_committed_state); throws SettingError naming "checkpoint"
/// (missing, damaged, no DEM RVE states) or "point" (out of range).
CheckpointPoint read_checkpoint_point(const std::string &path, long long point);

/// What the comparison does. The state is a prepared sample (cells, seed, shrink, p0,
/// optionally strained first) or, when `checkpoint` is set, point `point` of it.
struct CompareTangentsSettings
{
  int           cells  = 5;     ///< grains along each side of the RVE
  std::uint64_t seed   = 1;     ///< seed of the Voronoi tessellation
  double        shrink = 0.6;   ///< shrink factor of the periodic preparation (1: perfect packing)
  double        p0     = 160e3; ///< confining pressure of the preparation [Pa]
  std::optional<dem::Voigt3> strain; ///< total strain applied before the comparison
  std::string                checkpoint;
  long long                  point = 0;
  rve::EnvelopeFits          fits;               ///< fitted laws to compare with (none by default)
  int                        directions = 36;    ///< loading directions in the (dp, dq) plane
  dem::RveUpdateParameters   update;             ///< probe size; stress scale set from p0
  double                     fe_strain = 2.5e-4; ///< axial strain of the FE problem [-]
  unsigned int               fe_steps  = 1;
  bool                       run_fe    = true;
  /// Progress lines (none when empty).
  std::function<void(const std::string &)> progress;
};

/// Newton iterations of one FE problem.
struct NewtonRecord
{
  bool                      ok = false;
  std::string               status;
  std::vector<unsigned int> iterations; ///< per accepted step
  unsigned int              cuts    = 0;
  double                    seconds = 0;
  unsigned int              total() const;
};

/// Everything the comparison measured.
struct CompareTangentsResult
{
  CompareTangentsSettings        settings;
  std::optional<CheckpointPoint> point;  ///< the checkpoint's point, when used
  double                         p0 = 0; ///< the state's p (checkpoint) or the preparation's [Pa]
  // the compared state
  int                         grains           = 0;
  long                        contacts         = 0;
  double                      sliding_fraction = 0, void_ratio = 0;
  dem::Voigt3                 strain = dem::Voigt3::Zero(), stress = dem::Voigt3::Zero();
  dem::Matrix3                probe, condensed, elastic, condensed_elastic;
  dem::CondensedTangentResult condensed_result, condensed_elastic_result;
  long                        probe_steps = 0, elastic_steps = 0;
  double              t_probe = 0, t_condensed = 0, t_elastic = 0, t_condensed_elastic = 0; ///< [s]
  double              dsigma = 0; ///< |(dp, dq)| of the direction responses [Pa]
  std::vector<double> theta;      ///< directions [rad]
  std::vector<std::pair<std::string, std::vector<Eigen::Vector2d>>> responses; ///< (de, dγ)
  dem::Voigt3                                                       fe_initial_stress;
  std::vector<std::pair<std::string, NewtonRecord>>                 newton;
  std::string hypoplastic_not_run; ///< why the fitted hypoplastic law was not run

  /// sqrt(Σ_θ |dε_a − dε_b|² / Σ_θ |dε_b|²) of two responses, by name.
  double direction_difference(const std::string &a, const std::string &b) const;
};

/// Runs the comparison; throws SettingError for unusable settings and StudyError when the
/// state cannot be prepared, strained or probed. FE failures are in `newton`.
CompareTangentsResult compare_tangents(const CompareTangentsSettings &settings);

/// Writes DIR/summary.json and DIR/direction_response.csv.
void write_compare_tangents(const CompareTangentsResult &r, const std::filesystem::path &dir);
} // namespace studies
