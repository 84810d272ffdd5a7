/// `rve strain-path`: one periodic RVE driven along a prescribed path of total strains
/// (MODEL.md §9), with the same RVE update as the FE coupling (dem/periodic_rve.h), so that
/// a homogeneous FE problem along the same path can be compared with it.
#include "apps/cli/cli.h"

#include "dem/rve_analysis.h"
#include "lab/strain_path.h"

#include <filesystem>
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

int strain_path_command(const std::vector<std::string> &args)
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

  StrainPathSettings settings;
  settings.cells   = static_cast<int>(cells);
  settings.seed    = p.get_uint64("seed");
  settings.p0      = p0;
  settings.path    = path;
  settings.tangent = with_tangent;
  std::cerr << "rve strain-path: preparing " << cells << "x" << cells << " RVE at " << p0
            << " Pa\n";
  const dem::PreparedSample sample = strain_path_sample(settings);
  const StrainPathRun       run    = rve::run_strain_path(settings, sample, std::cerr);
  write_strain_path(run, sample, dir);
  return run.ok() ? 0 : 1;
}
} // namespace

// A name with a hyphen cannot go through RVE_COMMAND (it pastes the name into an identifier).
static const rve::CommandRegistration
    strain_path_registration("strain-path",
                             "one periodic RVE along a prescribed strain path (MODEL.md §9)",
                             strain_path_command);
