#include "size_scatter.h"

#include "template_cache.h"

#include "dem/relaxation.h"
#include "util/atomic_file.h"
#include "util/json_writer.h"
#include "util/parallel_for.h"
#include "util/resources.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace coupling
{
namespace
{
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// q/p with the axial direction y: p = −(σxx + σyy)/2, q = −(σyy − σxx)/2 (MODEL.md §0).
double q_over_p(const dem::Voigt3 &s)
{
  const double p = -(s[0] + s[1]) / 2.;
  return p > 0 ? -(s[1] - s[0]) / 2. / p : nan;
}

/// x with `digits` significant digits ("" when not finite); 17 reads back bit for bit.
std::string csv(const double x, const int digits = 10)
{
  if (!std::isfinite(x))
    return "";
  std::ostringstream s;
  s << std::setprecision(digits) << x;
  return s.str();
}

void number(util::JsonWriter &j, const char *key, const double x)
{
  j.key(key);
  std::isfinite(x) ? j.value(x) : j.null();
}

double json_number(const nlohmann::json &v)
{
  return v.is_number() ? v.get<double>() : nan;
}

/// DEM steps of all samples of a size.
long dem_steps(const SizeScatterRow &r)
{
  long n = 0;
  for (const SizeScatterSample &s : r.samples)
    n += s.dem_steps;
  return n;
}

/// Updates run at a size (the failed one of a sample included).
long updates(const SizeScatterRow &r)
{
  long n = 0;
  for (const SizeScatterSample &s : r.samples)
    n += static_cast<long>(s.stress.size()) - 1 + (s.failure.empty() ? 0 : 1);
  return n;
}
} // namespace

void SizeScatterSettings::validate() const
{
  if (cells.empty())
    throw dem::ParameterError("size scatter: cells is empty; allowed: a list of sizes 3...100");
  for (const int c : cells)
    dem::check_range("size scatter: cells", c, 3, 100);
  dem::check_range("size scatter: samples", samples, 2, 4096);
  dem::check_range("size scatter: levels", levels, 1, 10000);
  if (!(dem::voigt_stress_norm(increment) > 0))
    throw dem::ParameterError("size scatter: increment is zero; allowed: a nonzero strain");
}

namespace
{
/// Of the increments Δσ_s of one level: Σ_s |Δσ_s − Δσ̄|² / (n − 1) and |Δσ̄| (n ≥ 2).
struct LevelSums
{
  double variance = 0, mean_norm = 0;
};

LevelSums level_sums(const std::vector<dem::Voigt3> &increments)
{
  const std::size_t n    = increments.size();
  dem::Voigt3       mean = dem::Voigt3::Zero();
  for (const dem::Voigt3 &d : increments)
    mean += d;
  mean /= static_cast<double>(n);
  double sum = 0;
  for (const dem::Voigt3 &d : increments)
    {
      const double e = dem::voigt_stress_norm(d - mean);
      sum += e * e;
    }
  return {sum / static_cast<double>(n - 1), dem::voigt_stress_norm(mean)};
}

/// level_scatter() of every level and path_scatter() of `paths` (at least two, checked).
struct PathScatter
{
  double              path = nan;
  std::vector<double> levels; ///< levels 1 … L
};

PathScatter scatter_along(const std::vector<std::vector<dem::Voigt3>> &paths)
{
  const std::size_t length = paths.front().size();
  for (const std::vector<dem::Voigt3> &p : paths)
    if (p.size() != length)
      throw std::invalid_argument("path_scatter: paths of " + std::to_string(p.size()) + " and " +
                                  std::to_string(length) + " points");
  if (length < 2)
    throw std::invalid_argument("path_scatter: a path needs at least 2 points");
  PathScatter              out;
  double                   deviation = 0, response = 0;
  std::vector<dem::Voigt3> increments(paths.size());
  for (std::size_t l = 1; l < length; ++l)
    {
      for (std::size_t s = 0; s < paths.size(); ++s)
        increments[s] = paths[s][l] - paths[s][0];
      const LevelSums sums = level_sums(increments);
      out.levels.push_back(sums.mean_norm > 0 ? std::sqrt(sums.variance) / sums.mean_norm : nan);
      deviation += sums.variance;
      response += sums.mean_norm * sums.mean_norm;
    }
  out.path = response > 0 ? std::sqrt(deviation / response) : nan;
  return out;
}
} // namespace

double level_scatter(const std::vector<dem::Voigt3> &start, const std::vector<dem::Voigt3> &end)
{
  if (start.size() != end.size())
    throw std::invalid_argument("level_scatter: " + std::to_string(start.size()) +
                                " start stresses against " + std::to_string(end.size()) +
                                " end stresses");
  if (start.size() < 2)
    return nan;
  std::vector<dem::Voigt3> increments;
  for (std::size_t s = 0; s < start.size(); ++s)
    increments.push_back(end[s] - start[s]);
  const LevelSums sums = level_sums(increments);
  return sums.mean_norm > 0 ? std::sqrt(sums.variance) / sums.mean_norm : nan;
}

double path_scatter(const std::vector<std::vector<dem::Voigt3>> &paths)
{
  return paths.size() < 2 ? nan : scatter_along(paths).path;
}

std::string size_scatter_conditions(const DemRveSetup &setup)
{
  std::ostringstream c;
  c << std::setprecision(17);
  std::istringstream header(template_cache_header(setup.preparation));
  std::string        line;
  while (std::getline(header, line))
    {
      const std::string name = line.substr(0, line.find(' '));
      if (name == "cells" || name == "seed" || name == "seed_policy" || name == "pool_size" ||
          name == "kind" || name == "format")
        continue;
      c << line << '\n';
    }
  const DemRveParameters &m = setup.material;
  if (m.use_protocol)
    {
      const dem::UpdateProtocol &p = m.protocol;
      c << "update protocol " << p.integrator << ' ' << p.clip << ' ' << p.dt_fraction << ' '
        << p.inertial_number << ' ' << p.minimum_ramp_steps << ' ' << dem::to_string(p.scheme)
        << ' ' << p.local_damping << '\n'
        << "update fire " << p.fire.alpha_start << ' ' << p.fire.f_alpha << ' ' << p.fire.f_increase
        << ' ' << p.fire.f_decrease << ' ' << p.fire.n_min << ' ' << p.fire.dt_max_factor << '\n'
        << "update stop " << p.stress_tolerance << ' ' << p.stress_floor << ' ' << p.force_tolerance
        << ' ' << p.stagnation_checks << ' ' << p.check_interval << ' ' << p.max_steps << ' '
        << p.max_sub_ramps << '\n';
    }
  else
    {
      const dem::RelaxationCriteria &r = m.relaxation;
      c << "update legacy " << m.strain_rate << ' ' << m.minimum_ramp_time << '\n'
        << "update relaxation " << setup.relative_stress_scale << ' ' << r.kinetic_tolerance << ' '
        << r.unbalanced_tolerance << ' ' << r.check_interval << ' ' << r.max_steps << '\n';
    }
  return c.str();
}

SizeScatterTable measure_size_scatter(const DemRveSetup         &setup,
                                      const SizeScatterSettings &settings,
                                      const unsigned int         threads,
                                      std::ostream              &progress)
{
  settings.validate();
  const auto       t0 = std::chrono::steady_clock::now();
  SizeScatterTable table;
  table.conditions = size_scatter_conditions(setup);
  table.settings   = settings;
  for (const int cells : settings.cells)
    {
      SizeScatterRow row;
      row.cells  = cells;
      row.grains = cells * cells;
      row.samples.resize(static_cast<std::size_t>(settings.samples));
      std::vector<double>      cpu(row.samples.size(), 0.);
      std::mutex               progress_mutex;
      std::size_t              done = 0;
      RvePreparationParameters prep = setup.preparation;
      prep.cells                    = cells;
      prep.template_pool_size       = settings.samples;
      util::parallel_for(threads, row.samples.size(), [&](const std::size_t k, unsigned int) {
        const double              c0     = util::thread_cpu_seconds();
        const int                 index  = static_cast<int>(k);
        SizeScatterSample        &out    = row.samples[k];
        const dem::PreparedSample sample = prepare_pool_template(prep, index, nullptr, &out.seed);
        out.template_index               = index;
        out.void_ratio                   = sample.void_ratio;
        out.coordination                 = sample.coordination;
        dem::PeriodicRveState state      = dem::initial_rve_state(sample);
        out.stress.push_back(state.stress);
        for (int level = 1; level <= settings.levels; ++level)
          {
            const dem::Voigt3          target = settings.increment * static_cast<double>(level);
            const dem::RveUpdateResult r =
                dem::deform_rve(setup.material,
                                state,
                                target,
                                dem::rve_ramp_time(setup.material, target - state.strain));
            out.dem_steps += r.steps;
            if (r.status != dem::RveStatus::ok && r.status != dem::RveStatus::stagnated)
              {
                out.failure = "level " + std::to_string(level) + ": " + r.message;
                break;
              }
            out.stress.push_back(state.stress);
          }
        cpu[k] = util::thread_cpu_seconds() - c0;
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress << "[size scatter] " << cells << " x " << cells << ": " << ++done << " of "
                 << row.samples.size() << " samples, "
                 << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
                 << " s\n";
      });
      std::vector<std::vector<dem::Voigt3>> complete;
      std::vector<double>                   ratios;
      for (std::size_t k = 0; k < row.samples.size(); ++k)
        {
          row.cpu_s += cpu[k];
          if (!row.samples[k].failure.empty())
            {
              ++row.failed;
              continue;
            }
          complete.push_back(row.samples[k].stress);
          ratios.push_back(q_over_p(row.samples[k].stress.back()));
        }
      const PathScatter along =
          complete.size() >= 2
              ? scatter_along(complete)
              : PathScatter{nan,
                            std::vector<double>(static_cast<std::size_t>(settings.levels), nan)};
      row.scatter       = along.path;
      row.level_scatter = along.levels;
      row.scatter_standard_error =
          complete.size() >= 2 ? row.scatter / std::sqrt(2. * (complete.size() - 1.)) : nan;
      double mean = 0, square = 0;
      for (const double r : ratios)
        mean += r / static_cast<double>(ratios.size());
      for (const double r : ratios)
        square += (r - mean) * (r - mean);
      row.mean_q_over_p   = ratios.empty() ? nan : mean;
      row.q_over_p_spread = ratios.size() >= 2 ? std::sqrt(square / (ratios.size() - 1.)) : nan;
      progress << "[size scatter] " << cells << " x " << cells << " grains: " << complete.size()
               << " of " << row.samples.size() << " samples reached level " << settings.levels
               << ", scatter " << row.scatter << " +- " << row.scatter_standard_error << ", "
               << dem_steps(row) << " DEM steps, " << row.cpu_s << " CPU s\n";
      table.rows.push_back(std::move(row));
    }
  table.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return table;
}
namespace
{
/// b of scatter ≈ a grains^−b, least squares in log–log over the rows with a finite scatter
/// (NaN with fewer than two).
double scaling_exponent(const std::vector<SizeScatterRow> &rows)
{
  std::vector<double> x, y;
  for (const SizeScatterRow &r : rows)
    if (std::isfinite(r.scatter) && r.scatter > 0)
      {
        x.push_back(std::log(static_cast<double>(r.grains)));
        y.push_back(std::log(r.scatter));
      }
  if (x.size() < 2)
    return nan;
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < x.size(); ++k)
    mx += x[k] / static_cast<double>(x.size()), my += y[k] / static_cast<double>(x.size());
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < x.size(); ++k)
    sxy += (x[k] - mx) * (y[k] - my), sxx += (x[k] - mx) * (x[k] - mx);
  return sxx > 0 ? -sxy / sxx : nan;
}

} // namespace

void write_size_scatter(const SizeScatterTable                        &table,
                        const std::filesystem::path                   &dir,
                        const std::function<void(util::JsonWriter &)> &more)
{
  std::filesystem::create_directories(dir);
  {
    std::ostringstream out;
    out << "cells,grains,samples,failed,scatter,scatter_standard_error,mean_q_over_p,"
           "q_over_p_spread,dem_steps_per_update,cpu_s\n";
    for (const SizeScatterRow &r : table.rows)
      {
        const long n = updates(r);
        out << r.cells << ',' << r.grains << ',' << r.samples.size() << ',' << r.failed << ','
            << csv(r.scatter) << ',' << csv(r.scatter_standard_error) << ',' << csv(r.mean_q_over_p)
            << ',' << csv(r.q_over_p_spread) << ','
            << csv(n > 0 ? static_cast<double>(dem_steps(r)) / static_cast<double>(n) : nan) << ','
            << csv(r.cpu_s) << '\n';
      }
    util::write_file_atomically((dir / "size_scatter.csv").string(), out.str());
  }
  {
    std::ostringstream out;
    out << "cells,template,seed,level,strain_xx,strain_yy,strain_xy,stress_xx_Pa,stress_yy_Pa,"
           "stress_xy_Pa,q_over_p\n";
    for (const SizeScatterRow &r : table.rows)
      for (const SizeScatterSample &s : r.samples)
        for (std::size_t l = 0; l < s.stress.size(); ++l)
          {
            const dem::Voigt3 e = table.settings.increment * static_cast<double>(l);
            out << r.cells << ',' << s.template_index << ',' << s.seed << ',' << l << ','
                << csv(e[0]) << ',' << csv(e[1]) << ',' << csv(e[2]) << ','
                << csv(s.stress[l][0], 17) << ',' << csv(s.stress[l][1], 17) << ','
                << csv(s.stress[l][2], 17) << ',' << csv(q_over_p(s.stress[l])) << '\n';
          }
    util::write_file_atomically((dir / "size_scatter_samples.csv").string(), out.str());
  }
  std::ostringstream text;
  {
    util::JsonWriter j(text);
    j.begin_object();
    j.field("kind", "size_scatter");
    j.field("conditions", table.conditions);
    j.key("settings");
    j.begin_object();
    j.key("cells");
    j.begin_array();
    for (const int c : table.settings.cells)
      j.value(c);
    j.end_array();
    j.field("samples", table.settings.samples);
    j.key("increment");
    j.vector(table.settings.increment);
    j.field("levels", table.settings.levels);
    j.end_object();
    j.key("rows");
    j.begin_array();
    for (const SizeScatterRow &r : table.rows)
      {
        j.begin_object();
        j.field("cells", r.cells);
        j.field("grains", r.grains);
        j.field("samples", static_cast<int>(r.samples.size()));
        j.field("failed", r.failed);
        number(j, "scatter", r.scatter);
        number(j, "scatter_standard_error", r.scatter_standard_error);
        j.key("level_scatter");
        j.begin_array();
        for (const double x : r.level_scatter)
          std::isfinite(x) ? j.value(x) : j.null();
        j.end_array();
        number(j, "mean_q_over_p", r.mean_q_over_p);
        number(j, "q_over_p_spread", r.q_over_p_spread);
        const long n = updates(r);
        number(j,
               "dem_steps_per_update",
               n > 0 ? static_cast<double>(dem_steps(r)) / static_cast<double>(n) : nan);
        j.field("cpu_s", r.cpu_s);
        j.key("failures");
        j.begin_array();
        for (const SizeScatterSample &s : r.samples)
          if (!s.failure.empty())
            j.value("template " + std::to_string(s.template_index) + " (seed " +
                    std::to_string(s.seed) + "): " + s.failure);
        j.end_array();
        j.end_object();
      }
    j.end_array();
    number(j, "scaling_exponent", scaling_exponent(table.rows));
    j.field("wall_time_s", table.wall_time_s);
    if (more)
      more(j);
    j.end_object();
  }
  text << '\n';
  util::write_file_atomically((dir / "summary.json").string(), text.str());
}

SizeScatterTable read_size_scatter(const std::filesystem::path &summary)
{
  const std::string name = summary.string();
  std::ifstream     in(summary);
  if (!in)
    throw std::runtime_error("size scatter table '" + name + "' cannot be read");
  nlohmann::json j;
  try
    {
      in >> j;
    }
  catch (const std::exception &e)
    {
      throw std::runtime_error("size scatter table '" + name + "' is not JSON: " + e.what());
    }
  if (!j.is_object() || j.value("kind", std::string()) != "size_scatter")
    throw std::runtime_error("size scatter table '" + name +
                             "' is not a summary.json of fedem size-scatter (kind is not "
                             "'size_scatter')");
  SizeScatterTable t;
  try
    {
      t.conditions       = j.at("conditions").get<std::string>();
      t.settings.cells   = j.at("settings").at("cells").get<std::vector<int>>();
      t.settings.samples = j.at("settings").at("samples").get<int>();
      t.settings.levels  = j.at("settings").at("levels").get<int>();
      for (const nlohmann::json &r : j.at("rows"))
        {
          SizeScatterRow row;
          row.cells                  = r.at("cells").get<int>();
          row.grains                 = r.at("grains").get<int>();
          row.failed                 = r.at("failed").get<int>();
          row.scatter                = json_number(r.at("scatter"));
          row.scatter_standard_error = json_number(r.at("scatter_standard_error"));
          row.samples.resize(r.at("samples").get<std::size_t>());
          t.rows.push_back(std::move(row));
        }
    }
  catch (const nlohmann::json::exception &e)
    {
      throw std::runtime_error("size scatter table '" + name + "' lacks an entry: " + e.what());
    }
  return t;
}

SizeChoice choose_rve_size(const SizeScatterTable &table,
                           const double            target,
                           const std::string      &conditions,
                           const std::string      &table_name)
{
  if (table.conditions != conditions)
    throw std::runtime_error(
        "entry 'DEM RVE/Scatter table' = '" + table_name +
        "' was measured for another material or update protocol, first difference " +
        first_differing_line(conditions, table.conditions, "table") +
        "; measure one for this problem with fedem size-scatter");
  const SizeScatterRow *best   = nullptr;
  double                lowest = std::numeric_limits<double>::infinity();
  for (const SizeScatterRow &r : table.rows)
    {
      if (r.failed > 0 || !std::isfinite(r.scatter))
        continue;
      lowest = std::min(lowest, r.scatter);
      if (r.scatter <= target && (!best || r.grains < best->grains))
        best = &r;
    }
  if (!best)
    {
      std::ostringstream m;
      m << "entry 'DEM RVE/Target scatter' = " << target << " is below every size of '"
        << table_name << "' whose samples all finished";
      if (std::isfinite(lowest))
        m << "; allowed: at least " << lowest << " (the smallest scatter measured)";
      else
        m << "; the table has no such size";
      throw std::runtime_error(m.str());
    }
  SizeChoice c;
  c.cells   = best->cells;
  c.scatter = best->scatter;
  std::ostringstream t;
  t << best->cells << " x " << best->cells << " grains, the smallest size of '" << table_name
    << "' with a scatter of at most " << target << " (measured " << best->scatter << " +- "
    << best->scatter_standard_error << " over " << best->samples.size() << " samples)";
  c.text = t.str();
  return c;
}
} // namespace coupling
