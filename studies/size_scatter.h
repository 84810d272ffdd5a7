#pragma once
/// `fedem size-scatter`: the table of the DEM RVE's stress scatter against its size for the
/// material of a problem's .prm file (coupling/size_scatter.h), with the machine and the
/// input in its summary.json.

#include "coupling/size_scatter.h"

#include <ostream>
#include <string>

namespace studies
{
/// The settings of `fedem size-scatter`: sizes 5, 7, 10, 14, 20 with the problem's template
/// pool size as the samples per size (16 without a pool), 20 levels of the peer's increment;
/// `quick`: sizes 3, 4, 5, 3 samples, 3 levels (the tests).
coupling::SizeScatterSettings size_scatter_settings(const coupling::DemRveSetup &setup, bool quick);

/// Reads `prm_file` (coupling::read_dem_rve_problem(); ProblemInputError when it cannot be
/// used), measures the table on the problem's material threads and writes it to `out`
/// (coupling::write_size_scatter() with `machine` and `provenance`: the .prm text).
coupling::SizeScatterTable run_size_scatter(const std::string &prm_file,
                                            const std::string &out,
                                            bool               quick,
                                            std::ostream      &log);
} // namespace studies
