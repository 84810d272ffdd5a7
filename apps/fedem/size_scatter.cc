#include "size_scatter.h"

#include "study_command.h"

#include "studies/size_scatter.h"

#include <iostream>

namespace fedem
{
int size_scatter_command(const std::vector<std::string> &args)
{
  StudyCommand c;
  c.program = "fedem size-scatter";
  c.description =
      "Measures the scatter of the DEM RVE's stress response against its size for the\n"
      "material of PARAMS.prm (the first argument; Material/Type = dem rve): at 5 x 5, 7 x 7,\n"
      "10 x 10, 14 x 14 and 20 x 20 grains, the first N templates of the problem's template\n"
      "pool (N its pool size, 16 without a pool), each driven from its prepared state along\n"
      "20 levels of the strain increment (0.5e-3, -1e-3, 0) (xx, yy, xy; 2 % axial) with the\n"
      "problem's update protocol. The scatter of a size is that of one RVE's stress\n"
      "increment about the samples' mean along the path (coupling/size_scatter.h). Writes\n"
      "OUT/summary.json (the table a run reads with DEM RVE/Target scatter and DEM\n"
      "RVE/Scatter table), OUT/size_scatter.csv, OUT/size_scatter_samples.csv and, with\n"
      "matplotlib, OUT/size_scatter.png. --quick: sizes 3, 4, 5, 3 samples, 3 levels.";
  c.default_out = "size_scatter";
  c.quick_help  = "sizes 3, 4 and 5 with 3 samples and 3 levels (the tests)";
  c.plot_script = "plot_size_scatter.py";
  c.wrote       = {"summary.json", "size_scatter.csv", "size_scatter_samples.csv"};
  return run_study_command(
      c, args, [](const std::string &prm, const std::string &out, const bool quick) {
        std::vector<std::string> failures;
        for (const coupling::SizeScatterRow &r :
             studies::run_size_scatter(prm, out, quick, std::cerr).rows)
          if (r.failed > 0)
            failures.push_back(std::to_string(r.cells) + " x " + std::to_string(r.cells) +
                               " grains: " + std::to_string(r.failed) + " of " +
                               std::to_string(r.samples.size()) +
                               " samples did not reach the last level (summary.json, "
                               "'failures')");
        return failures;
      });
}
} // namespace fedem
