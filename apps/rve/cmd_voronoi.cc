/// `rve voronoi`: periodic Voronoi tessellations and their statistics (MODEL.md §1).
#include "apps/cli/cli.h"
#include "lab/voronoi_experiment.h"

namespace rve
{
namespace
{
int run_voronoi(const std::vector<std::string> &args)
{
  ArgumentParser p("rve voronoi",
                   "Periodic Voronoi tessellation of a square lattice with one random seed per "
                   "cell (MODEL.md §1).\nWrites DIR/summary.json (statistics, pooled over the "
                   "samples), DIR/cells.csv and DIR/voronoi.svg\n(the tessellation of the first "
                   "seed).");
  p.add_int("cells", "lattice cells along x, nx (also along y unless --cells-y)", std::nullopt);
  p.add_optional_int("cells-y", "lattice cells along y, ny (default: nx)");
  p.add_double("a",
               "disorder a/l: side of the square of random seed positions in units of the "
               "cell size (0 = square lattice, 1 = MODEL.md default)",
               std::nullopt);
  p.add_uint64("seed", "seed of the first tessellation; sample k uses seed + k", std::nullopt);
  p.add_string("out", "output directory (created if missing)", std::nullopt);
  p.add_double("cell-size", "lattice spacing l [m]", dem::VoronoiParameters{}.cell_size);
  p.add_int("samples", "number of tessellations pooled in the statistics", 1);
  p.add_double("merge-tolerance",
               "Voronoi vertices closer than this (in units of l) are merged",
               dem::VoronoiParameters{}.merge_tolerance);
  if (!p.parse(args))
    return 0;

  const long long cells_x = p.get_int("cells");
  const long long cells_y = p.has("cells-y") ? p.get_int("cells-y") : cells_x;
  const long long samples = p.get_int("samples");
  dem::check_range("cells", static_cast<double>(cells_x), 1, 1e5);
  dem::check_range("cells-y", static_cast<double>(cells_y), 1, 1e5);
  dem::check_range("samples", static_cast<double>(samples), 1, 1e6);

  dem::VoronoiParameters prm;
  prm.cells_x         = static_cast<int>(cells_x);
  prm.cells_y         = static_cast<int>(cells_y);
  prm.cell_size       = p.get_double("cell-size");
  prm.disorder        = p.get_double("a");
  prm.seed            = p.get_uint64("seed");
  prm.merge_tolerance = p.get_double("merge-tolerance");
  prm.validate();

  const std::filesystem::path dir = p.get_string("out");
  std::filesystem::create_directories(dir);

  write_voronoi_summary(run_voronoi_experiment(prm, samples, dir), dir);
  return 0;
}
} // namespace

RVE_COMMAND(voronoi, "periodic Voronoi tessellation and its statistics (MODEL.md §1)", run_voronoi);
} // namespace rve
