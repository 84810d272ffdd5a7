/// `rve strain-path`: one periodic RVE driven along a prescribed path of total strains
/// (MODEL.md §9), with the same RVE update as the FE coupling (dem/periodic_rve.h), so that
/// a homogeneous FE problem along the same path can be compared with it.
#include "apps/cli/cli.h"

#include "dem/homogenization.h"
#include "dem/periodic_rve.h"
#include "dem/rve_analysis.h"
#include "util/json_writer.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace
{
using namespace rve;

/// Parses "exx,eyy,gxy;exx,eyy,gxy;…" (Voigt total strains) into points.
std::vector<dem::Voigt3> parse_path(const std::string &text)
{
  std::vector<dem::Voigt3> path;
  std::stringstream        points(text);
  std::string              point;
  while (std::getline(points, point, ';'))
    {
      std::stringstream   comps(point);
      std::string         c;
      std::vector<double> v;
      while (std::getline(comps, c, ','))
        v.push_back(parse_double("--path", c));
      if (v.size() != 3)
        throw UsageError("argument --path: point '" + point +
                         "' must have three components exx,eyy,gxy");
      path.emplace_back(v[0], v[1], v[2]);
    }
  if (path.empty())
    throw UsageError("argument --path: no strain point given");
  return path;
}

int run_strain_path(const std::vector<std::string> &args)
{
  ArgumentParser p("rve strain-path",
                   "Drives one periodic RVE (prepared by the periodic route of MODEL.md §5) along "
                   "a path of total\nstrains, committing after each point; writes "
                   "DIR/summary.json and DIR/history.csv. Voigt order\n(exx, eyy, gxy = 2 exy), "
                   "tension positive, stresses in Pa (MODEL.md §0).");
  p.add_int("cells", "grains along each side of the RVE", 5);
  p.add_uint64("seed", "seed of the Voronoi tessellation", 1);
  p.add_double("p0", "confining pressure of the preparation [Pa]", 160e3);
  p.add_string("path", "total strain points 'exx,eyy,gxy;exx,eyy,gxy;...'", std::nullopt);
  p.add_flag("tangent", "also compute the probe tangent at every point");
  p.add_string("out", "output directory (created if missing)", std::nullopt);
  if (!p.parse(args))
    return 0;
  const long long cells = p.get_int("cells");
  dem::check_range("cells", static_cast<double>(cells), 3, 100);
  const double p0 = p.get_double("p0");
  dem::check_range("p0", p0, 0, 1e9, true, false);
  const std::vector<dem::Voigt3> path         = parse_path(p.get_string("path"));
  const bool                     with_tangent = p.get_flag("tangent");
  const std::filesystem::path    dir          = p.get_string("out");
  std::filesystem::create_directories(dir);

  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = static_cast<int>(cells);
  vp.seed                 = p.get_uint64("seed");
  dem::PeriodicPreparationParameters prep;
  prep.pressure = p0;
  std::cerr << "rve strain-path: preparing " << cells << "x" << cells << " RVE at " << p0
            << " Pa\n";
  const auto                t0     = std::chrono::steady_clock::now();
  const dem::PreparedSample sample = dem::prepare_periodic_sample(
      dem::generate_voronoi_tessellation(vp), dem::SimulationParameters(), prep);
  dem::RveUpdateParameters up;
  up.relaxation.stress_scale      = 1e-4 * p0;
  dem::PeriodicRveState committed = dem::initial_rve_state(sample);

  std::ofstream csv(dir / "history.csv");
  csv << "# total strain (Voigt, tension positive) and RVE stress [Pa]\n"
         "point,exx,eyy,gxy,sxx,syy,sxy,steps,status\n";
  std::ostringstream json;
  util::JsonWriter   j(json);
  int                status = 0;
  j.begin_object();
  j.field("program", "rve strain-path");
  j.field("sign_convention", "tension positive; Voigt (xx, yy, xy), gxy = 2 exy; axis 1 = y");
  j.field("n_grains", sample.assembly.n_grains());
  j.field("p0_Pa", p0);
  j.field("seed", static_cast<unsigned long long>(vp.seed));
  j.field("void_ratio", sample.void_ratio);
  j.field("preparation", sample.protocol);
  j.field("relaxation_stress_scale_Pa", up.relaxation.stress_scale);
  j.key("initial_stress_Pa");
  j.begin_array();
  for (int i = 0; i < 3; ++i)
    j.value(committed.stress[i]);
  j.end_array();
  j.key("points");
  j.begin_array();
  for (std::size_t k = 0; k < path.size(); ++k)
    {
      dem::PeriodicRveState      trial = committed;
      const dem::RveUpdateResult r =
          dem::deform_rve(up, trial, path[k], dem::rve_ramp_time(up, path[k] - committed.strain));
      j.begin_object();
      j.key("strain");
      j.begin_array();
      for (int i = 0; i < 3; ++i)
        j.value(path[k][i]);
      j.end_array();
      j.key("stress_Pa");
      j.begin_array();
      for (int i = 0; i < 3; ++i)
        j.value(trial.stress[i]);
      j.end_array();
      j.field("steps", r.steps);
      j.field("status", r.status == dem::RveStatus::ok ? "ok" : r.message);
      if (with_tangent && r.status == dem::RveStatus::ok)
        {
          dem::Matrix3               c;
          const dem::RveUpdateResult t = dem::probe_rve_tangent(up, trial, c);
          j.key("tangent_Pa");
          j.matrix(c);
          j.field("tangent_status", t.status == dem::RveStatus::ok ? "ok" : t.message);
        }
      j.end_object();
      csv << k << ',' << path[k][0] << ',' << path[k][1] << ',' << path[k][2] << ','
          << trial.stress[0] << ',' << trial.stress[1] << ',' << trial.stress[2] << ',' << r.steps
          << ',' << (r.status == dem::RveStatus::ok ? "ok" : "failed") << '\n';
      std::cerr << "rve strain-path: point " << k + 1 << "/" << path.size() << ", " << r.steps
                << " steps, stress (" << trial.stress.transpose() << ") Pa\n";
      if (r.status != dem::RveStatus::ok)
        {
          std::cerr << "rve strain-path: " << r.message << "\n";
          status = 1;
          break;
        }
      committed = std::move(trial);
    }
  j.end_array();
  j.field("wall_time_s",
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  j.field("status", status == 0 ? "ok" : "failed");
  j.end_object();
  std::ofstream(dir / "summary.json") << json.str() << "\n";
  return status;
}
} // namespace

// A name with a hyphen cannot go through RVE_COMMAND (it pastes the name into an identifier).
static const rve::CommandRegistration
    strain_path_registration("strain-path",
                             "one periodic RVE along a prescribed strain path (MODEL.md §9)",
                             run_strain_path);
