#include "template_cache.h"

#include "dem/state_io.h"
#include "fem/hdf5_io.h"
#include "fem/material.h"
#include "util/parallel_for.h"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace coupling
{
namespace
{
/// Version of the cache layout; a change of the bytes of a template increments it.
constexpr int cache_format = 1;

std::string pool_blob_name(const std::size_t k)
{
  return "pool_" + std::to_string(k);
}
} // namespace

std::string
first_differing_line(const std::string &mine, const std::string &theirs, const std::string &label)
{
  std::istringstream a(mine), b(theirs);
  std::string        la, lb;
  while (true)
    {
      const bool ga = static_cast<bool>(std::getline(a, la));
      const bool gb = static_cast<bool>(std::getline(b, lb));
      if (!ga && !gb)
        return "none";
      if (!ga || !gb || la != lb)
        return "'" + (ga ? la : std::string("<end>")) + "' (" + label + ": '" +
               (gb ? lb : std::string("<end>")) + "')";
    }
}

std::string prepared_sample_bytes(const dem::PreparedSample &s)
{
  const std::string state = dem::save_state_bytes(s.assembly);
  std::string       out   = "rve_template1";
  fem::append_bytes(out, static_cast<std::uint64_t>(state.size()));
  out += state;
  s.control.save_state(out);
  fem::append_bytes(out, s.void_ratio);
  fem::append_bytes(out, s.coordination);
  fem::append_bytes(out, static_cast<std::int64_t>(s.steps));
  fem::append_bytes(out, static_cast<std::uint8_t>(s.converged ? 1 : 0));
  fem::append_bytes(out, static_cast<std::uint64_t>(s.protocol.size()));
  out += s.protocol;
  return out;
}

dem::PreparedSample read_prepared_sample(const std::string &in)
{
  const std::string magic = "rve_template1";
  if (in.compare(0, magic.size(), magic) != 0)
    throw std::runtime_error("not a prepared RVE template");
  std::size_t   k = magic.size();
  std::uint64_t n = 0;
  fem::read_bytes(in, k, n);
  if (n > in.size() - k)
    throw std::runtime_error("prepared RVE template too short");
  dem::Assembly assembly = dem::load_state_bytes(in.substr(k, n));
  k += n;
  dem::PreparedSample s{assembly, dem::PeriodicCellControl(assembly), 0., 0., 0, false, {}};
  s.control.load_state(in, k);
  std::int64_t steps     = 0;
  std::uint8_t converged = 0;
  fem::read_bytes(in, k, s.void_ratio);
  fem::read_bytes(in, k, s.coordination);
  fem::read_bytes(in, k, steps);
  fem::read_bytes(in, k, converged);
  fem::read_bytes(in, k, n);
  if (n != in.size() - k)
    throw std::runtime_error("prepared RVE template of unexpected length");
  s.steps     = static_cast<long>(steps);
  s.converged = converged != 0;
  s.protocol  = in.substr(k, n);
  return s;
}

std::string template_cache_header(const RvePreparationParameters &p)
{
  const dem::PeriodicPreparationParameters prep = rve_preparation_parameters(p);
  const dem::SimulationParameters          sim  = rve_simulation_parameters(p);
  std::ostringstream                       h;
  h << std::setprecision(17);
  h << "kind dem-rve-templates\n"
    << "format " << cache_format << '\n'
    << "state_format " << dem::state_format_version << '\n'
    << "cells " << p.cells << '\n'
    << "grain_size " << p.grain_size << '\n'
    << "seed " << p.seed << '\n'
    << "seed_policy " << to_string(p.seed_policy) << '\n'
    << "pool_size " << (p.seed_policy == SeedPolicy::template_pool ? p.template_pool_size : 0)
    << '\n'
    << "pressure " << p.pressure << '\n'
    << "pool_attempts " << pool_template_attempts << ' ' << pool_preparation_max_steps << '\n'
    << "preparation periodic route\n"
    << "shrink_factor " << prep.shrink_factor << '\n'
    << "rotation_disorder " << prep.rotation_disorder << '\n'
    << "rotation_seed " << prep.seed << '\n'
    << "preparation_friction " << prep.preparation_friction << '\n'
    << "relaxation " << prep.relaxation.stress_scale << ' ' << prep.relaxation.stress_tolerance
    << ' ' << prep.relaxation.kinetic_tolerance << ' ' << prep.relaxation.unbalanced_tolerance
    << ' ' << prep.relaxation.check_interval << ' ' << prep.relaxation.max_steps << '\n'
    << "servo " << prep.servo.stiffness << ' ' << prep.servo.time_constant << ' '
    << prep.servo.max_strain_rate << ' ' << prep.servo.adaptation_ratio << '\n'
    << "contact " << sim.contact.normal_stiffness << ' ' << sim.contact.tangential_stiffness << ' '
    << sim.contact.friction << ' ' << sim.contact.normal_damping << ' '
    << sim.contact.tangential_damping
    << (sim.contact.contact_length == dem::ContactLength::harmonic_radius
            ? std::string()
            : std::string(" ") + dem::contact_length_name(sim.contact.contact_length))
    << '\n'
    << "simulation " << sim.wall_stiffness << ' ' << sim.wall_damping << ' ' << sim.density << ' '
    << sim.time_step << ' ' << sim.integrator << ' ' << sim.clip << ' ' << sim.skin_fraction << ' '
    << sim.max_overlap_fraction << '\n';
  return h.str();
}

RveTemplates load_or_prepare_templates(const RvePreparationParameters &p,
                                       const std::string              &cache,
                                       const unsigned int              threads,
                                       std::ostream                   &log)
{
  p.validate();
  const bool        pool   = p.seed_policy == SeedPolicy::template_pool;
  const std::size_t n_pool = pool ? static_cast<std::size_t>(p.template_pool_size) : 0;
  const std::string header = template_cache_header(p);
  if (!cache.empty() && std::filesystem::exists(cache))
    {
      std::string why;
      try
        {
          const fem::BlobFile f = fem::read_blob_file(cache);
          if (f.header != header)
            why = "it was written for other parameters, first difference " +
                  first_differing_line(header, f.header, "file");
          else
            {
              RveTemplates t{read_prepared_sample(f.blob("prototype")), {}, true};
              for (std::size_t k = 0; k < n_pool; ++k)
                t.pool.push_back(read_prepared_sample(f.blob(pool_blob_name(k))));
              log << "DEM RVE template cache: read " << 1 + n_pool << " templates from '" << cache
                  << "'\n";
              return t;
            }
        }
      catch (const std::exception &e)
        {
          why = e.what();
        }
      log << "DEM RVE template cache: '" << cache << "' not used (" << why
          << "); preparing the templates again\n";
    }
  const auto                                      t0 = std::chrono::steady_clock::now();
  std::vector<std::optional<dem::PreparedSample>> samples(1 + n_pool);
  std::vector<std::string>                        notes(samples.size());
  util::parallel_for(threads, samples.size(), [&](const std::size_t i, unsigned int) {
    samples[i] = i == 0 ? prepare_rve_template(p)
                        : prepare_pool_template(p, static_cast<int>(i - 1), &notes[i]);
  });
  for (const std::string &n : notes)
    if (!n.empty())
      log << "DEM RVE template pool: " << n;
  RveTemplates t{std::move(*samples[0]), {}, false};
  for (std::size_t k = 0; k < n_pool; ++k)
    t.pool.push_back(std::move(*samples[1 + k]));
  if (!cache.empty())
    {
      fem::BlobFile f;
      f.header = header;
      f.blobs.emplace_back("prototype", prepared_sample_bytes(t.prototype));
      for (std::size_t k = 0; k < n_pool; ++k)
        f.blobs.emplace_back(pool_blob_name(k), prepared_sample_bytes(t.pool[k]));
      const std::filesystem::path dir = std::filesystem::path(cache).parent_path();
      if (!dir.empty())
        std::filesystem::create_directories(dir);
      fem::write_blob_file(cache, f);
      log << "DEM RVE template cache: prepared " << 1 + n_pool << " templates in "
          << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
          << " s, wrote '" << cache << "'\n";
    }
  return t;
}

DemRveMaterial::PointSampler pool_sampler(std::vector<dem::PreparedSample> templates)
{
  if (templates.empty())
    throw std::invalid_argument("pool_sampler: no templates");
  auto shared = std::make_shared<const std::vector<dem::PreparedSample>>(std::move(templates));
  return [shared](const std::uint64_t key) {
    return (*shared)[pool_index(key, static_cast<int>(shared->size()))];
  };
}
} // namespace coupling
