#pragma once
/// The prepared RVE templates of a run (the shared template and the pool of
/// SeedPolicy::template_pool) stored in one HDF5 file with the parameters that produced them,
/// so that a later run with the same preparation reads them instead of preparing them again.

#include "parameters.h"

#include "dem/sample_preparation.h"

#include <ostream>
#include <string>
#include <vector>

namespace coupling
{
/// The templates of a run: the shared template (seed `Seed`; its stress is the programme's
/// initial stress) and, for SeedPolicy::template_pool, template k of seed point_seed(seed, k).
struct RveTemplates
{
  dem::PreparedSample              prototype;
  std::vector<dem::PreparedSample> pool; ///< empty unless the seed policy is template_pool
  bool                             from_cache = false; ///< read from the cache file
};

/// The bytes of a prepared sample: the assembly as dem::save_state_bytes, the cell control
/// (PeriodicCellControl::save_state), void ratio, coordination, preparation steps, the
/// converged flag and the protocol text.
std::string prepared_sample_bytes(const dem::PreparedSample &sample);

/// The sample of prepared_sample_bytes(). Throws std::runtime_error when the bytes are damaged.
dem::PreparedSample read_prepared_sample(const std::string &bytes);

/// "key value" lines of everything the templates depend on: the format, the cells, grain
/// size, seed, seed policy, pool size, pressure, and the preparation protocol (the
/// dem::PeriodicPreparationParameters and dem::SimulationParameters of
/// prepare_rve_template(), every number in full precision). Two runs may share a cache file
/// exactly when these lines are equal.
std::string template_cache_header(const RvePreparationParameters &p);

/// The first line where two texts of "key value" lines differ, as "'mine' (LABEL: 'theirs')"
/// ("none" when they are equal): what a cache or table written for other parameters names.
std::string
first_differing_line(const std::string &mine, const std::string &theirs, const std::string &label);

/**
 * The templates of `p`. With an empty `cache` they are prepared. Otherwise, when the file
 * `cache` exists and its header equals template_cache_header(p), they are read from it
 * (bit-identical to prepared ones, so the run's results do not depend on the cache);
 * when it is missing, damaged or was written for other parameters (the log names the first
 * differing line), they are prepared and the file is (re)written atomically
 * (fem::write_blob_file: a hashed HDF5 file of named blobs). The pool is prepared on
 * `threads` threads (results do not depend on it). One line per outcome goes to `log`.
 * Throws std::runtime_error when a preparation fails or the file cannot be written.
 */
RveTemplates load_or_prepare_templates(const RvePreparationParameters &p,
                                       const std::string              &cache,
                                       unsigned int                    threads,
                                       std::ostream                   &log);

/// The point sampler of SeedPolicy::template_pool over templates prepared beforehand: the
/// point with key k owns a copy of templates[pool_index(k, templates.size())] (as
/// point_sampler(p) would prepare it).
DemRveMaterial::PointSampler pool_sampler(std::vector<dem::PreparedSample> templates);
} // namespace coupling
