#include "mesh_study.h"

#include "study_command.h"

#include "studies/mesh_study.h"

#include <iostream>

namespace fedem
{
int mesh_study_command(const std::vector<std::string> &args)
{
  StudyCommand c;
  c.program = "fedem mesh-study";
  c.description =
      "Runs the biaxial problem of PARAMS.prm (the first argument) on its own mesh and on\n"
      "sqrt(2) and 2 times as many cells per side (element sizes h, h/sqrt(2), h/2), every\n"
      "step written, and measures on each: the shear band in the last output's shear strain\n"
      "(one band over the specimen, or the arms of a conjugate pair, one per quadrant about\n"
      "the centre): its inclination and width, the width against h; the largest shear strain\n"
      "of every output and the axial strain at which it reaches 0.05 and 0.1 (where the\n"
      "small-strain theory stops being meaningful); the peak, the localisation onset, CPU.\n"
      "Writes OUT/mesh_study.csv, OUT/mesh_study.md, OUT/summary.json (meshes, machine),\n"
      "OUT/runs/mesh_NXxNY/ (each run's outputs, .prm and log) and, with matplotlib,\n"
      "OUT/mesh_study.png. --quick starts from a 2 x 4 mesh, 10 steps to 2 % (the tests).";
  c.default_out = "mesh_study";
  c.quick_help  = "from a 2 x 4 mesh, 10 steps to 2 % axial strain";
  c.plot_script = "plot_mesh_study.py";
  c.wrote       = {"mesh_study.csv", "mesh_study.md", "summary.json"};
  return run_study_command(
      c, args, [](const std::string &prm, const std::string &out, const bool quick) {
        std::vector<std::string> failures;
        for (const studies::MeshPoint &m :
             studies::run_mesh_study(prm, out, quick, std::cerr).meshes)
          if (!m.ok)
            failures.push_back("mesh " + std::to_string(m.cells_x) + " x " +
                               std::to_string(m.cells_y) + ": " + m.status);
        return failures;
      });
}
} // namespace fedem
