#pragma once
/// The strain-path experiment of `rve strain-path` (MODEL.md §9): one periodic RVE driven along
/// a path of total strains with the RVE update of the FE coupling (dem/periodic_rve.h),
/// committing after each point, so that a homogeneous FE problem along the same path can be
/// compared with it (tests/coupling/test_cross_check.cc runs this very code).

#include "dem/periodic_rve.h"
#include "dem/sample_preparation.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace rve
{
/// The sample and the path.
struct StrainPathSettings
{
  int                      cells = 5;       ///< grains along each side of the RVE
  std::uint64_t            seed  = 1;       ///< seed of the Voronoi tessellation
  double                   p0    = 160e3;   ///< confining pressure of the preparation [Pa]
  std::vector<dem::Voigt3> path;            ///< total strains (Voigt, tension positive)
  bool                     tangent = false; ///< also probe the tangent at every point
};

/// The RVE after one point of the path.
struct StrainPathPoint
{
  dem::Voigt3                 strain;
  dem::Voigt3                 stress; ///< [Pa]
  long                        steps  = 0;
  dem::RveStatus              status = dem::RveStatus::ok;
  std::string                 message;
  std::optional<dem::Matrix3> tangent; ///< [Pa], when asked for and the update succeeded
  std::string                 tangent_status;
};

struct StrainPathRun
{
  StrainPathSettings           settings;
  dem::RveUpdateParameters     update; ///< the legacy relaxation at 1e-4 p0
  dem::Voigt3                  initial_stress;
  std::vector<StrainPathPoint> points; ///< up to and including the first failed point
  double                       wall_time_s = 0;
  bool ok() const { return !points.empty() && points.back().status == dem::RveStatus::ok; }
};

/// The sample of `rve strain-path`: the periodic route of MODEL.md §5 at p0.
dem::PreparedSample strain_path_sample(const StrainPathSettings &settings);

/// The update parameters of `rve strain-path`: the legacy relaxation with stress scale 1e-4 p0.
dem::RveUpdateParameters strain_path_update(const StrainPathSettings &settings);

/// Drives the initial RVE state of `sample` along settings.path (each point from the
/// committed state with dem::deform_rve over rve_ramp_time of the increment, then the probe
/// tangent when asked), stopping at the first failure; one progress line per point.
StrainPathRun run_strain_path(const StrainPathSettings  &settings,
                              const dem::PreparedSample &sample,
                              std::ostream              &progress);

/// Writes DIR/history.csv and DIR/summary.json (with the sample's description).
void write_strain_path(const StrainPathRun         &run,
                       const dem::PreparedSample   &sample,
                       const std::filesystem::path &dir);
} // namespace rve
