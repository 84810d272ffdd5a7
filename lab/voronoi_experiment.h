#pragma once
/// The tessellation experiment of `rve voronoi` (MODEL.md §1): periodic Voronoi
/// tessellations of a square lattice with one random seed per cell, their statistics pooled
/// over the samples, the cells and a drawing of the first.

#include "dem/voronoi_packing.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace rve
{
/// Tessellations with seeds parameters.seed, seed + 1, ... and their statistics.
struct VoronoiExperiment
{
  dem::VoronoiParameters              parameters;
  long long                           samples = 1;
  std::vector<dem::VoronoiStatistics> per_sample;
  std::vector<std::uint64_t>          seeds;
  std::size_t                         n_merged = 0; ///< merged vertices over all samples
  dem::VoronoiStatistics              pooled;
};

/// Generates the samples (progress on stderr when there are several) and writes DIR/cells.csv
/// and DIR/voronoi.svg of the first.
VoronoiExperiment run_voronoi_experiment(const dem::VoronoiParameters &parameters,
                                         long long                     samples,
                                         const std::filesystem::path  &dir);

/// CSV of the cells' vertices: cell, vertex, x, y.
void write_voronoi_cells_csv(const dem::VoronoiTessellation &t, const std::filesystem::path &path);

/// SVG of the cells coloured by their number of edges, with the periodic images that reach
/// into the domain, clipped to the domain; seeds as dots.
void write_voronoi_svg(const dem::VoronoiTessellation &t, const std::filesystem::path &path);

/// Writes DIR/summary.json: parameters, seeds, pooled statistics and, for several samples,
/// the means and standard errors over them.
void write_voronoi_summary(const VoronoiExperiment &e, const std::filesystem::path &dir);
} // namespace rve
