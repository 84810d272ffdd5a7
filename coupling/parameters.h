#pragma once
/// deal.II ParameterHandler adapter of the DEM RVE material (MODEL.md §5, §9): subsection
/// "DEM RVE" of a `fedem run` .prm file, the preparation of the RVE template and the
/// fem::MaterialPlugin that makes `Material/Type = dem rve` available to fem.

#include "adaptive_rve_material.h"
#include "dem_rve_material.h"

#include "dem/sample_preparation.h"

#include "fem/load_programme.h"
#include "fem/parameters.h"
#include <optional>

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>

namespace coupling
{
/// How the quadrature points get their RVEs.
enum class SeedPolicy
{
  shared_template, ///< one sample prepared once, every quadrature point owns an exact copy
  per_point,       ///< each point prepares its own sample, seed point_seed(seed, point key)
  /// template_pool_size samples, template k of seed point_seed(seed, k), each prepared once
  /// (on first use); a point takes template pool_index(point key, size)
  template_pool
};

/// The entry text of a seed policy ("shared template", "per point", "template pool").
const char *to_string(SeedPolicy policy);

/// Preparation of the RVE template by the periodic route of MODEL.md §5 (plain struct).
struct RvePreparationParameters
{
  int           cells       = 5;    ///< grains along each side of the square RVE
  double        grain_size  = 0.01; ///< Voronoi lattice spacing ℓ [m]
  std::uint64_t seed        = 1;    ///< seed of the Voronoi tessellation
  SeedPolicy    seed_policy = SeedPolicy::shared_template;
  double        pressure = 160e3; ///< preparation pressure p0 [Pa] (the problem's initial stress)
  int           template_pool_size = 16; ///< templates of SeedPolicy::template_pool
  /// interparticle friction μ of the RVE's contacts (MODEL.md §2; Table 3.1: 0.25)
  double friction = 0.25;
  /// μ_prep of the compression (MODEL.md §5), in [0, μ]: lower gives a denser sample
  double preparation_friction = 0.25;
  /// DEM steps of each relaxation stage of the preparation before it fails; 0: the default
  /// of dem::PeriodicPreparationParameters (prepare_pool_template() sets
  /// pool_preparation_max_steps)
  long preparation_max_steps = 0;

  /// Throws dem::ParameterError naming the entry, its value and the allowed range.
  void validate() const;
};

/// Everything subsection "DEM RVE" describes.
struct DemRveSetup
{
  RvePreparationParameters preparation;
  DemRveParameters         material;
  /// relaxation.stress_scale of `material` as a fraction of the preparation pressure [-].
  double relative_stress_scale = 1e-4;
  /// HDF5 file of the prepared templates (coupling/template_cache.h); empty: no cache.
  std::string template_cache;
  /// The imperfection of entries 'Weak zone' and 'Weak zone friction'; none when empty.
  std::optional<WeakZone> weak_zone;
  /// Subsection "Adaptivity" with Model = adaptive; none for Model = dem (the plain DEM RVE).
  std::optional<AdaptivityParameters> adaptivity;
  /// Entries 'Target scatter' and 'Scatter table': when the target is > 0, preparation.cells
  /// is the size chosen from the table (coupling/size_scatter.h, choose_rve_size()), and
  /// size_choice says so (empty otherwise).
  double      target_scatter = 0;
  std::string scatter_table;
  std::string size_choice;
  double      size_scatter = 0; ///< the table's scatter at the chosen size
};

/// Declares subsections "DEM RVE" and "Adaptivity" (defaults of MODEL.md and coupling/README.md,
/// Patterns ranges, help strings).
void declare_dem_rve_parameters(dealii::ParameterHandler &prm);

/// Reads subsections "DEM RVE" and "Adaptivity"; the preparation pressure is `preparation_pressure`
/// (the problem's initial pressure). With a 'Target scatter' > 0 and `choose_size`, the
/// size is chosen from the 'Scatter table' (without it, 'Cells' stays and the table is not
/// read). Throws std::runtime_error naming the entry, the value and the allowed range.
DemRveSetup parse_dem_rve_parameters(dealii::ParameterHandler &prm,
                                     double                    preparation_pressure,
                                     bool                      choose_size = true);

/// Tessellation seed of the quadrature point with key `point_key` (fem::point_key) under
/// SeedPolicy::per_point: a splitmix64 mix of the base seed and the key.
std::uint64_t point_seed(std::uint64_t base_seed, std::uint64_t point_key);

/// Template of the point with key `point_key` in a pool of `pool_size` templates
/// (SeedPolicy::template_pool): a splitmix64 mix of the key, modulo the size.
int pool_index(std::uint64_t point_key, int pool_size);

/// Attempts of prepare_pool_template() before it gives up.
constexpr int pool_template_attempts = 4;
/// DEM steps of one relaxation stage of a pool template's preparation before the attempt
/// counts as failed (the prepared 10 × 10 samples relax in ≈ 90 000 steps; the default
/// budget of 10⁶ made one failed attempt cost more than the other 16 templates together).
constexpr long pool_preparation_max_steps = 300000;

/**
 * Template k of a pool (SeedPolicy::template_pool): the sample of the first tessellation seed
 * point_seed(p.seed, k + j N), j = 0, 1, ..., pool_template_attempts − 1 (N = pool size),
 * whose preparation converges (**choice**: a 10 × 10 tessellation now and then never
 * relaxes in the preparation; its template is replaced by the next seed of its own
 * sequence rather than ending the run). `note`, if given, receives one line per failed
 * attempt (seed and reason). Throws std::runtime_error naming template k and every seed
 * tried when all attempts fail. `seed`, if given, receives the tessellation seed of the
 * template returned.
 */
dem::PreparedSample prepare_pool_template(const RvePreparationParameters &p,
                                          int                             k,
                                          std::string                    *note = nullptr,
                                          std::uint64_t                  *seed = nullptr);

/// The point sampler of a per-point or pool seed policy (DemRveMaterial::set_point_sampler):
/// per_point prepares the sample of seed point_seed(seed, key) at every call; template_pool
/// prepares template k (prepare_pool_template()) at its first use, once, and returns copies.
/// Safe to call from several threads. Throws std::invalid_argument for shared_template.
DemRveMaterial::PointSampler point_sampler(const RvePreparationParameters &p);

/// The preparation protocol of prepare_rve_template() for `p` (the periodic route at
/// p.pressure, relaxation tolerance unit 1 % of it, the other entries at their defaults).
dem::PeriodicPreparationParameters rve_preparation_parameters(const RvePreparationParameters &p);

/// The DEM parameters of the RVE (MODEL.md §2 defaults, Table 3.1) with the friction of `p`.
dem::SimulationParameters rve_simulation_parameters(const RvePreparationParameters &p);

/// The RVE template: Voronoi tessellation (cells × cells, ℓ, seed) prepared by
/// dem::prepare_periodic_sample at the preparation pressure (default rotation seed).
dem::PreparedSample prepare_rve_template(const RvePreparationParameters &p);

/// The plugin of `Material/Type = dem rve` for fem::read_parameters; its factory prepares
/// the template (a few seconds for 5 × 5 grains) and logs the sample to `log`.
std::shared_ptr<const fem::MaterialPlugin> dem_rve_material_plugin(std::ostream &log);

/// A .prm file of a problem on DEM RVEs, read as `fedem run` reads it.
struct DemRveProblem
{
  fem::RunParameters run;
  DemRveSetup        setup; ///< its subsections "DEM RVE" and "Adaptivity"
};

/// Reads `prm_file` (fem::read_parameters with the DEM RVE's entries; the size is not chosen
/// from a scatter table: setup.preparation.cells is the entry 'Cells'). Throws
/// std::runtime_error naming the entry, its value and the allowed range, also when
/// Material/Type is not 'dem rve'.
DemRveProblem read_dem_rve_problem(const std::string &prm_file);

/**
 * The programme of `run` started at the material's own initial stress σ0 (the RVE stress
 * after preparation, MODEL.md §9), so the first residual is only the RVE's shear noise.
 * Biaxial: initial stress field σ0, lateral pressure −σ0_xx (also the confining pressure
 * when there is no confinement stage). Footing: a weightless layer (unit weight 0, else
 * std::runtime_error: the templates have one stress) at σ0, surcharge −σ0_yy, K0 =
 * σ0_xx/σ0_yy. Other problems: std::runtime_error.
 */
fem::LoadProgramme make_programme_at_material_stress(fem::RunParameters   run,
                                                     const fem::Material &prototype);
} // namespace coupling
