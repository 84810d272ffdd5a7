#pragma once
/// The isotropic periodic sample of the envelope experiments (MODEL.md §5 periodic route);
/// its stress paths are dem/stress_path.h.
///
/// **Choice:** the envelopes are measured on a periodic cell with full stress control
/// instead of the thesis's membrane; strains are the cell strain E = sym(H H0⁻¹) − I, which
/// differs from the thesis's contour strain (MODEL.md §6) by −(1/V) ε S (lab/README.md).

#include "dem/sample_preparation.h"

#include <cstdint>
#include <limits>

namespace rve
{
/// The periodic sample of the tessellation `seed` prepared isotropically at `pressure`
/// [Pa, compressive] by the periodic route of MODEL.md §5 with the linear grain shrink
/// `shrink` (1: the perfect packing, unshrunk and unturned), the grains turned with
/// `turn_seed`, the preparation friction `preparation_friction` (NaN: μ_prep = μ) and the
/// default PeriodicPreparationParameters otherwise; its control is then given the default
/// (probe) servo and its strain reference is reset. Throws std::runtime_error when the
/// preparation does not relax.
dem::PreparedSample
prepare_isotropic_sample(int           cells,
                         double        shrink,
                         double        pressure,
                         std::uint64_t seed,
                         std::uint64_t turn_seed,
                         double preparation_friction = std::numeric_limits<double>::quiet_NaN());
/// The same with turn_seed = seed.
dem::PreparedSample
prepare_isotropic_sample(int cells, double shrink, double pressure, std::uint64_t seed);
} // namespace rve
