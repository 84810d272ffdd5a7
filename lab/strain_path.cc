#include "strain_path.h"

#include "dem/voronoi_packing.h"
#include "util/json_writer.h"

#include <chrono>
#include <fstream>
#include <sstream>

namespace rve
{
dem::PreparedSample strain_path_sample(const StrainPathSettings &settings)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = settings.cells;
  vp.seed                 = settings.seed;
  dem::PeriodicPreparationParameters prep;
  prep.pressure = settings.p0;
  return dem::prepare_periodic_sample(
      dem::generate_voronoi_tessellation(vp), dem::SimulationParameters(), prep);
}

dem::RveUpdateParameters strain_path_update(const StrainPathSettings &settings)
{
  dem::RveUpdateParameters up;
  up.relaxation.stress_scale = 1e-4 * settings.p0;
  return up;
}

StrainPathRun run_strain_path(const StrainPathSettings  &settings,
                              const dem::PreparedSample &sample,
                              std::ostream              &progress)
{
  const auto    t0 = std::chrono::steady_clock::now();
  StrainPathRun run;
  run.settings                    = settings;
  run.update                      = strain_path_update(settings);
  dem::PeriodicRveState committed = dem::initial_rve_state(sample);
  run.initial_stress              = committed.stress;
  for (std::size_t k = 0; k < settings.path.size(); ++k)
    {
      const dem::Voigt3         &target = settings.path[k];
      dem::PeriodicRveState      trial  = committed;
      const dem::RveUpdateResult r      = dem::deform_rve(
          run.update, trial, target, dem::rve_ramp_time(run.update, target - committed.strain));
      StrainPathPoint point;
      point.strain  = target;
      point.stress  = trial.stress;
      point.steps   = r.steps;
      point.status  = r.status;
      point.message = r.message;
      if (settings.tangent && r.status == dem::RveStatus::ok)
        {
          dem::Matrix3               c;
          const dem::RveUpdateResult t = dem::probe_rve_tangent(run.update, trial, c);
          point.tangent                = c;
          point.tangent_status         = t.status == dem::RveStatus::ok ? "ok" : t.message;
        }
      run.points.push_back(point);
      progress << "rve strain-path: point " << k + 1 << "/" << settings.path.size() << ", "
               << r.steps << " steps, stress (" << trial.stress.transpose() << ") Pa\n";
      if (r.status != dem::RveStatus::ok)
        {
          progress << "rve strain-path: " << r.message << "\n";
          break;
        }
      committed = std::move(trial);
    }
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

void write_strain_path(const StrainPathRun         &run,
                       const dem::PreparedSample   &sample,
                       const std::filesystem::path &dir)
{
  std::ofstream csv(dir / "history.csv");
  csv << "# total strain (Voigt, tension positive) and RVE stress [Pa]\n"
         "point,exx,eyy,gxy,sxx,syy,sxy,steps,status\n";
  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", "rve strain-path");
  j.field("sign_convention", "tension positive; Voigt (xx, yy, xy), gxy = 2 exy; axis 1 = y");
  j.field("n_grains", sample.assembly.n_grains());
  j.field("p0_Pa", run.settings.p0);
  j.field("seed", static_cast<unsigned long long>(run.settings.seed));
  j.field("void_ratio", sample.void_ratio);
  j.field("preparation", sample.protocol);
  j.field("relaxation_stress_scale_Pa", run.update.relaxation.stress_scale);
  j.key("initial_stress_Pa");
  j.vector(run.initial_stress);
  j.key("points");
  j.begin_array();
  for (std::size_t k = 0; k < run.points.size(); ++k)
    {
      const StrainPathPoint &p  = run.points[k];
      const bool             ok = p.status == dem::RveStatus::ok;
      j.begin_object();
      j.key("strain");
      j.vector(p.strain);
      j.key("stress_Pa");
      j.vector(p.stress);
      j.field("steps", p.steps);
      j.field("status", ok ? "ok" : p.message);
      if (p.tangent)
        {
          j.key("tangent_Pa");
          j.matrix(*p.tangent);
          j.field("tangent_status", p.tangent_status);
        }
      j.end_object();
      csv << k << ',' << p.strain[0] << ',' << p.strain[1] << ',' << p.strain[2] << ','
          << p.stress[0] << ',' << p.stress[1] << ',' << p.stress[2] << ',' << p.steps << ','
          << (ok ? "ok" : "failed") << '\n';
    }
  j.end_array();
  j.field("wall_time_s", run.wall_time_s);
  j.field("status", run.ok() ? "ok" : "failed");
  j.end_object();
  std::ofstream(dir / "summary.json") << json.str() << "\n";
}
} // namespace rve
