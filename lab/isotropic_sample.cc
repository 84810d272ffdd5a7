#include "lab/isotropic_sample.h"

#include "dem/voronoi_packing.h"

#include <cmath>

namespace rve
{
dem::PreparedSample
prepare_isotropic_sample(int cells, double shrink, double pressure, std::uint64_t seed)
{
  return prepare_isotropic_sample(cells, shrink, pressure, seed, seed);
}

dem::PreparedSample prepare_isotropic_sample(int           cells,
                                             double        shrink,
                                             double        pressure,
                                             std::uint64_t seed,
                                             std::uint64_t turn_seed,
                                             double        preparation_friction)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = cells;
  vp.seed                 = seed;
  dem::PeriodicPreparationParameters prep;
  prep.pressure      = pressure;
  prep.seed          = turn_seed;
  prep.shrink_factor = shrink;
  const dem::SimulationParameters parameters;
  prep.preparation_friction =
      std::isnan(preparation_friction) ? parameters.contact.friction : preparation_friction;
  if (shrink >= 1.0)
    prep.rotation_disorder = 0.0;
  dem::PreparedSample ps =
      dem::prepare_periodic_sample(dem::generate_voronoi_tessellation(vp), parameters, prep);
  ps.control.set_servo(dem::CellServoParameters());
  ps.control.reset_reference(ps.assembly);
  return ps;
}
} // namespace rve
