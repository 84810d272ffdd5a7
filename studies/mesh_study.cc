#include "mesh_study.h"

#include "run_problem.h"
#include "study_output.h"

#include "bench/bench_common.h"
#include "fem/hdf5_io.h"
#include "fem/parameters.h"
#include "fem/run_summary.h"
#include "util/atomic_file.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>

namespace studies
{
namespace
{
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// The axial strain at which `v` first reaches `level` along `e` (linear interpolation); NaN
/// when never.
double
first_reaching(const std::vector<double> &e, const std::vector<double> &v, const double level)
{
  for (std::size_t k = 0; k < v.size(); ++k)
    if (v[k] >= level)
      {
        if (k == 0)
          return e[0];
        const double t = (level - v[k - 1]) / (v[k] - v[k - 1]);
        return e[k - 1] + t * (e[k] - e[k - 1]);
      }
  return nan;
}

void write_mesh(util::JsonWriter &j, const MeshPoint &m)
{
  j.begin_object();
  j.field("cells_x", m.cells_x);
  j.field("cells_y", m.cells_y);
  j.field("h_m", m.h);
  j.field("ok", m.ok);
  j.field("status", m.status);
  j.field("n_dofs", m.n_dofs);
  j.field("n_quadrature_points", m.n_points);
  j.field("steps", m.steps);
  j.field("cpu_s", m.cpu_seconds);
  j.field("wall_s", m.wall_seconds);
  j.key("peak_step");
  m.peak_step ? j.value(*m.peak_step) : j.null();
  j.field("peak_reaction_force_N_per_m", m.peak_force);
  j.key("localization_onset_step");
  m.localization_onset_step ? j.value(*m.localization_onset_step) : j.null();
  const bool found = !m.band.arms.empty();
  j.field("band_detected", found);
  j.field("band_kind", !found ? "none" : m.band.single ? "single" : "conjugate arms");
  j.field("band_arms", static_cast<unsigned int>(m.band.arms.size()));
  j.field("band_inclination_deg", found ? m.band.inclination_deg : nan);
  j.field("band_width_m", found ? m.band.width : nan);
  j.field("band_width_over_h", found ? m.band.width / m.h : nan);
  j.field("band_reason", m.band.reason);
  j.key("band_arm_measurements");
  fem::write_band_measurements(j, m.band.arms);
  j.field("band_output_axial_strain", m.band_output_axial_strain);
  j.field("max_shear_strain", m.max_shear_strain.empty() ? nan : m.max_shear_strain.back());
  j.field("axial_strain_at_max_shear_strain_0.05", m.axial_strain_at_shear_005);
  j.field("axial_strain_at_max_shear_strain_0.10", m.axial_strain_at_shear_010);
  j.key("output_axial_strain");
  j.begin_array();
  for (const double e : m.output_axial_strain)
    j.value(e);
  j.end_array();
  j.key("output_max_shear_strain");
  j.begin_array();
  for (const double v : m.max_shear_strain)
    j.value(v);
  j.end_array();
  j.end_object();
}
} // namespace

MeshStudyResult run_mesh_study(const std::string &prm_file,
                               const std::string &out,
                               const bool         quick,
                               std::ostream      &log)
{
  std::ostringstream parse_log;
  fem::RunParameters base;
  try
    {
      base = fem::read_parameters(prm_file, material_plugins(parse_log));
    }
  catch (const std::exception &e)
    {
      throw ProblemInputError(e.what());
    }
  if (base.problem != "biaxial")
    throw ProblemInputError("Problem/Type = '" + base.problem + "' in " + prm_file +
                            ": the mesh study measures a biaxial test's band (Type = biaxial)");
  const unsigned int nx0  = quick ? 2 : base.biaxial.cells_x;
  const unsigned int ny0  = quick ? 4 : base.biaxial.cells_y;
  const std::string  text = util::read_file(prm_file);
  std::filesystem::create_directories(out + "/runs");
  MeshStudyResult result;
  for (const double f : {1., std::sqrt(2.), 2.})
    {
      MeshPoint m;
      m.cells_x = static_cast<unsigned int>(std::lround(nx0 * f));
      m.cells_y = static_cast<unsigned int>(std::lround(ny0 * f));
      m.h       = base.biaxial.width / m.cells_x;
      const std::string name =
          "mesh_" + std::to_string(m.cells_x) + "x" + std::to_string(m.cells_y);
      const std::string  dir = out + "/runs/" + name;
      std::ostringstream overrides;
      overrides << "subsection Geometry\n  set Cells x = " << m.cells_x
                << "\n  set Cells y = " << m.cells_y << "\nend\n"
                << "subsection Problem\n  set Output interval = 1\nend\n";
      if (quick)
        overrides << "subsection Loading\n  set Axial strain = 0.02\n  set Axial steps = 10\nend\n";
      if (!base.response_table.empty()) // resolved against the problem's directory
        overrides << "subsection Material\n  set Response table = "
                  << std::filesystem::absolute(base.response_table).string() << "\nend\n";
      log << "fedem mesh-study: mesh " << m.cells_x << " x " << m.cells_y << " (h = " << m.h
          << " m; its progress: " << dir << "/run.log)" << std::endl;
      // one template cache for all meshes (a DEM RVE problem prepares its templates once)
      const ProblemRun run = run_with_overrides(
          text,
          "fedem mesh-study: mesh " + std::to_string(m.cells_x) + " x " + std::to_string(m.cells_y),
          overrides.str(),
          dir,
          out + "/templates.h5");
      m.ok           = run.summary.ok;
      m.status       = run.summary.status;
      m.n_dofs       = run.summary.n_dofs;
      m.n_points     = run.summary.n_quadrature_points;
      m.steps        = static_cast<unsigned int>(run.summary.steps.size());
      m.cpu_seconds  = run.cpu_seconds;
      m.wall_seconds = run.summary.wall_time;
      if (const fem::StepRecord *peak = fem::peak_record(run.summary))
        {
          m.peak_force = std::abs(peak->reaction_force);
          if (peak != &run.summary.steps.back())
            m.peak_step = static_cast<unsigned int>(1 + (peak - run.summary.steps.data()));
        }
      for (std::size_t k = 0; k < run.summary.steps.size(); ++k)
        if (run.summary.steps[k].min_normalized_det_acoustic <= 0.)
          {
            m.localization_onset_step = static_cast<unsigned int>(k + 1);
            break;
          }
      // the shear strain of every output: its largest value, and the band of the last one
      const double axial_stage = run.parameters.biaxial.confinement_steps > 0 ? 1. : 0.;
      const double axial       = run.parameters.biaxial.axial_strain;
      try
        {
          const std::string              h5     = dir + "/points.h5";
          const std::vector<std::string> groups = fem::point_output_groups(h5);
          for (std::size_t g = 0; g < groups.size(); ++g)
            {
              const fem::PointOutputStep s = fem::read_point_output(h5, groups[g], "shear_strain");
              m.output_axial_strain.push_back(std::max(0., s.time - axial_stage) * axial);
              m.max_shear_strain.push_back(
                  s.values.empty() ? nan : *std::max_element(s.values.begin(), s.values.end()));
              if (g + 1 == groups.size())
                {
                  std::vector<double> x, y;
                  for (std::size_t i = 0; i + 1 < s.coordinates.size(); i += 2)
                    {
                      x.push_back(s.coordinates[i]);
                      y.push_back(s.coordinates[i + 1]);
                    }
                  m.band = fem::measure_band_arms(
                      x, y, s.values, run.parameters.biaxial.width, run.parameters.biaxial.height);
                  m.band_output_axial_strain = m.output_axial_strain.back();
                }
            }
        }
      catch (const std::exception &e)
        {
          m.band.reason          = std::string("no per-point shear strain: ") + e.what();
          m.band.inclination_deg = m.band.width = nan;
        }
      m.axial_strain_at_shear_005 = first_reaching(m.output_axial_strain, m.max_shear_strain, 0.05);
      m.axial_strain_at_shear_010 = first_reaching(m.output_axial_strain, m.max_shear_strain, 0.10);
      log << "  " << m.status << "; " << m.steps << " steps, CPU " << m.cpu_seconds << " s; band: "
          << (m.band.arms.empty()
                  ? m.band.reason
                  : std::to_string(m.band.arms.size()) + (m.band.single ? " band" : " arms") +
                        ", inclination " + csv_number(m.band.inclination_deg) + " deg, width " +
                        csv_number(m.band.width) + " m = " + csv_number(m.band.width / m.h) + " h")
          << std::endl;
      result.meshes.push_back(m);
    }

  std::ostringstream csv;
  csv << "# fedem mesh-study of " << prm_file << (quick ? " (--quick)" : "")
      << ": the band in the last output's shear strain (one band, or the mean of a conjugate "
         "pair's arms); max_shear_strain of the last output\n"
      << "cells_x,cells_y,h_m,ok,n_dofs,n_quadrature_points,steps,cpu_s,peak_step,"
         "peak_reaction_force_N_per_m,localization_onset_step,band_arms,band_inclination_deg,"
         "band_width_m,band_width_over_h,max_shear_strain,axial_strain_at_max_shear_0.05,"
         "axial_strain_at_max_shear_0.10\n";
  for (const MeshPoint &m : result.meshes)
    csv << m.cells_x << ',' << m.cells_y << ',' << csv_number(m.h) << ',' << (m.ok ? 1 : 0) << ','
        << m.n_dofs << ',' << m.n_points << ',' << m.steps << ',' << csv_number(m.cpu_seconds)
        << ',' << (m.peak_step ? std::to_string(*m.peak_step) : "") << ','
        << csv_number(m.peak_force) << ','
        << (m.localization_onset_step ? std::to_string(*m.localization_onset_step) : "") << ','
        << m.band.arms.size() << ',' << csv_number(m.band.inclination_deg) << ','
        << csv_number(m.band.width) << ',' << csv_number(m.band.width / m.h) << ','
        << csv_number(m.max_shear_strain.empty() ? nan : m.max_shear_strain.back()) << ','
        << csv_number(m.axial_strain_at_shear_005) << ',' << csv_number(m.axial_strain_at_shear_010)
        << '\n';
  util::write_file_atomically(out + "/mesh_study.csv", csv.str());

  std::ostringstream md;
  md << "# Mesh dependence of " << std::filesystem::path(prm_file).filename().string()
     << (quick ? " (--quick)" : "") << "\n\n"
     << "Written by `fedem mesh-study` (" << bench::utc_now() << ", " << bench::cpu_model()
     << ", load " << bench::load_average() << "). The band is measured in the shear strain "
     << "sqrt((e_xx - e_yy)^2 + g_xy^2) of the last output: one band over the whole specimen, "
     << "or the arms of a conjugate pair, one per quadrant about the centre (inclination from "
     << "the x axis folded into 0-90 deg, width sqrt(12) x the standard deviation across the "
     << "arm).\n\n"
     << "| mesh | h [mm] | status | steps | CPU [s] | band | inclination [deg] | width [mm] | "
        "width / h | max shear strain | axial strain at max shear 0.05 / 0.10 |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  const auto fixed = [](const double x, const int digits) {
    if (!std::isfinite(x))
      return std::string("–");
    std::ostringstream s;
    s << std::fixed << std::setprecision(digits) << x;
    return s.str();
  };
  for (const MeshPoint &m : result.meshes)
    md << "| " << m.cells_x << " × " << m.cells_y << " | " << fixed(1e3 * m.h, 2) << " | "
       << (m.ok ? "ok" : "failed") << " | " << m.steps << " | " << fixed(m.cpu_seconds, 1) << " | "
       << (m.band.arms.empty()
               ? "none"
               : (m.band.single ? "single" : std::to_string(m.band.arms.size()) + " arms"))
       << " | " << fixed(m.band.inclination_deg, 1) << " | " << fixed(1e3 * m.band.width, 2)
       << " | " << fixed(m.band.width / m.h, 2) << " | "
       << fixed(m.max_shear_strain.empty() ? nan : m.max_shear_strain.back(), 3) << " | "
       << fixed(m.axial_strain_at_shear_005, 4) << " / " << fixed(m.axial_strain_at_shear_010, 4)
       << " |\n";
  util::write_file_atomically(out + "/mesh_study.md", md.str());

  std::ostringstream json;
  {
    util::JsonWriter j(json);
    j.begin_object();
    j.field("problem", prm_file);
    j.field("quick", quick);
    write_machine(j);
    j.key("meshes");
    j.begin_array();
    for (const MeshPoint &m : result.meshes)
      write_mesh(j, m);
    j.end_array();
    j.end_object();
  }
  json << '\n';
  util::write_file_atomically(out + "/summary.json", json.str());
  return result;
}
} // namespace studies
