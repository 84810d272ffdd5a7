#pragma once
/// The RVE sample the coupling's tests share: 5 × 5 Voronoi grains (seed 3, ℓ = 1 cm) prepared
/// by the default periodic route at p0 = 160 kPa (MODEL.md §5), once per test binary.
#include "dem/sample_preparation.h"
#include "dem/voronoi_packing.h"

#include <chrono>
#include <cstdio>

namespace coupling_test
{
inline const dem::PreparedSample &five_by_five_sample()
{
  static const dem::PreparedSample s = [] {
    dem::VoronoiParameters vp;
    vp.cells_x             = 5;
    vp.cells_y             = 5;
    vp.seed                = 3;
    const auto          t0 = std::chrono::steady_clock::now();
    dem::PreparedSample p  = dem::prepare_periodic_sample(dem::generate_voronoi_tessellation(vp),
                                                         dem::SimulationParameters(),
                                                         dem::PeriodicPreparationParameters());
    std::printf("prepared 5x5 sample: e = %.4f, coordination %.3f, %ld steps, %.2f s\n",
                p.void_ratio,
                p.coordination,
                p.steps,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return p;
  }();
  return s;
}
} // namespace coupling_test
