#include "pareto.h"

#include "study_command.h"

#include "studies/pareto.h"

#include <iostream>

namespace fedem
{
int pareto_command(const std::vector<std::string> &args)
{
  StudyCommand c;
  c.program = "fedem pareto";
  c.description =
      "Runs the boundary-value problem of PARAMS.prm (the first argument) at a sweep of\n"
      "settings: the reference (the file's own settings, every point in the DEM),\n"
      "adaptive model choice with the secant surrogate at tolerances 0.4 and 0.8 (audit\n"
      "1/8; 0.2 and 0.4 with --quick), the staggered setting (the default: every point's\n"
      "DEM once per step on the last step's strain, the surrogate in the Newton\n"
      "iterations), the corrected setting (the surrogate until Newton converges, then\n"
      "every point's DEM once at the converged strain and Newton on), the elastic surrogate,\n"
      "and fewer grains per RVE without and with adaptivity. Each is measured against\n"
      "the reference: the\n"
      "load-displacement error (L2 of the platen force increment over the curve, before\n"
      "and after the reference's peak), the peak load error, the band angle error, the\n"
      "DEM steps (dem_fraction) and the CPU time. Writes OUT/pareto.csv,\n"
      "OUT/summary.json (points, front, reference, default, machine), OUT/runs/NAME/ (each\n"
      "run's outputs, .prm and log) and, with matplotlib, OUT/pareto.png. --quick runs\n"
      "the problem at 2 x 2 elements with RVEs of 5 x 5 grains, a pool of 4 templates and\n"
      "4 steps of 2e-3, and a shorter sweep (the tests).";
  c.default_out = "pareto";
  c.quick_help  = "the 2 x 2-element version and a shorter sweep";
  c.plot_script = "plot_pareto.py";
  c.wrote       = {"pareto.csv", "summary.json"};
  return run_study_command(
      c, args, [](const std::string &prm, const std::string &out, const bool quick) {
        std::vector<std::string> failures;
        for (const studies::ParetoPoint &q : studies::run_pareto(prm, out, quick, std::cerr).points)
          if (!q.ok)
            failures.push_back("setting '" + q.setting.name + "': " + q.status);
        return failures;
      });
}
} // namespace fedem
