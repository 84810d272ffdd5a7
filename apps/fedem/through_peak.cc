#include "through_peak.h"

#include "study_command.h"

#include "studies/through_peak.h"

#include <iostream>

namespace fedem
{
int through_peak_command(const std::vector<std::string> &args)
{
  StudyCommand c;
  c.program = "fedem through-peak";
  c.description =
      "Runs the boundary-value problem of PARAMS.prm (the first argument; a DEM RVE\n"
      "material) once per DEM RVE tangent method: probe, condensed and elastic\n"
      "(`DEM RVE/Tangent method`, MODEL.md 9), the same templates for all three. Per\n"
      "accepted step it records the axial strain, the platen force, the Newton\n"
      "iterations and the cuts; per method the peak (the step of the largest platen\n"
      "force), the iterations before and after it, the cuts and rejected attempts,\n"
      "where the run failed and why, CPU and DEM steps, and for the condensed tangent\n"
      "its fallbacks to the probe tangent by reason and the sliding contacts of its\n"
      "networks. Writes OUT/through_peak.csv, OUT/summary.json, OUT/through_peak.md (the\n"
      "table), OUT/runs/METHOD/ (each run's outputs, .prm and log) and, with matplotlib,\n"
      "OUT/through_peak.png. --quick runs RVEs of 5 x 5 grains and 5 steps of 2e-3 (the\n"
      "tests).";
  c.default_out = "through_peak";
  c.quick_help  = "RVEs of 5 x 5 grains and 5 steps of 2e-3";
  c.plot_script = "plot_through_peak.py";
  c.wrote       = {"through_peak.csv", "summary.json", "through_peak.md"};
  return run_study_command(
      c, args, [](const std::string &prm, const std::string &out, const bool quick) {
        std::vector<std::string> failures;
        for (const studies::ThroughPeakRun &q :
             studies::run_through_peak(prm, out, quick, std::cerr).runs)
          if (!q.ok)
            failures.push_back("method '" + q.method + "': " + q.status);
        return failures;
      });
}
} // namespace fedem
