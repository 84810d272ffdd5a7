#include "dem_rve_material.h"

#include "dem/fabric.h"
#include "dem/homogenization.h"
#include "dem/rve_analysis.h"
#include "dem/snapshot.h"
#include "dem/state_io.h"
#include "util/hash.h"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace coupling
{
namespace
{
fem::Voigt to_fem(const dem::Voigt3 &v)
{
  fem::Voigt s;
  for (unsigned int i = 0; i < 3; ++i)
    s[i] = v[i];
  return s;
}

dem::Voigt3 to_dem(const fem::Voigt &v)
{
  return dem::Voigt3(v[0], v[1], v[2]);
}

fem::VoigtMatrix to_fem(const dem::Matrix3 &m)
{
  fem::VoigtMatrix c;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      c[i][j] = m(i, j);
  return c;
}

fem::MaterialStatus to_fem(dem::RveStatus s)
{
  switch (s)
    {
    case dem::RveStatus::ok:
      return fem::MaterialStatus::ok;
    // The protocol's stress window is met (the stress is what the FE solver uses); only the
    // unbalanced-force ratio is not: accepted, with the protocol's message kept.
    case dem::RveStatus::stagnated:
      return fem::MaterialStatus::ok;
    case dem::RveStatus::not_converged:
      return fem::MaterialStatus::not_converged;
    case dem::RveStatus::failed:
      break;
    }
  return fem::MaterialStatus::failed;
}

double total_slip(const dem::Assembly &a)
{
  double s = 0;
  for (double x : a.accumulated_slip())
    s += x;
  return s;
}
} // namespace

void DemRveParameters::validate() const
{
  dem::RveUpdateParameters::validate();
  dem::check_range("initial_stress_tolerance",
                   initial_stress_tolerance,
                   0,
                   std::numeric_limits<double>::infinity(),
                   false,
                   true);
  if (noise_sample_interval < 1)
    throw dem::ParameterError("noise_sample_interval = " + std::to_string(noise_sample_interval) +
                              " is out of range: allowed at least 1");
}

DemRveMaterial::DemRveMaterial(const dem::PreparedSample &sample,
                               const DemRveParameters    &parameters)
    : parameters_(parameters), committed_(dem::initial_rve_state(sample)),
      initial_coordination_(dem::coordination_number(sample.assembly))
{
  parameters_.validate();
}

std::unique_ptr<fem::Material> DemRveMaterial::clone() const
{
  return std::make_unique<DemRveMaterial>(*this);
}

void WeakZone::validate(const double contact_friction) const
{
  dem::check_range("weak zone x0", x0, -1e10, x1, false, true);
  dem::check_range("weak zone y0", y0, -1e10, y1, false, true);
  dem::check_range("weak zone friction", friction, 0, contact_friction);
}

void DemRveMaterial::set_weak_zone(const std::optional<WeakZone> &zone)
{
  if (zone)
    zone->validate(friction());
  weak_zone_ = zone;
}

std::unique_ptr<fem::Material>
DemRveMaterial::clone_for_point(const std::uint64_t     point_key,
                                const dealii::Point<2> &position) const
{
  std::unique_ptr<DemRveMaterial> m;
  if (!point_sampler_)
    m = std::make_unique<DemRveMaterial>(*this);
  else
    {
      m                 = std::make_unique<DemRveMaterial>(point_sampler_(point_key), parameters_);
      m->point_sampler_ = point_sampler_;
      m->weak_zone_     = weak_zone_;
      m->condensed_record_ = condensed_record_;
    }
  m->point_key_ = point_key;
  if (weak_zone_ && weak_zone_->contains(position[0], position[1]))
    {
      // the same sample with a lower μ: contacts above the new cone slide in the first
      // update's steps
      dem::SimulationParameters sp = m->committed_.assembly.parameters();
      sp.contact.friction          = weak_zone_->friction;
      m->committed_.assembly.set_parameters(sp);
    }
  return m;
}

std::unique_ptr<DemRveMaterial> DemRveMaterial::with_parameters(const DemRveParameters &parameters,
                                                                const double time_step) const
{
  parameters.validate();
  auto m         = std::make_unique<DemRveMaterial>(*this);
  m->parameters_ = parameters;
  if (time_step > 0)
    {
      dem::SimulationParameters sp = m->committed_.assembly.parameters();
      sp.time_step                 = time_step;
      m->committed_.assembly.set_parameters(sp);
    }
  m->trial_.reset();
  m->elastic_tangent_.reset();
  m->consistent_tangent_.reset();
  m->trial_tangent_.reset();
  return m;
}

fem::Voigt DemRveMaterial::committed_stress() const
{
  return to_fem(committed_.stress);
}

fem::Voigt DemRveMaterial::committed_strain() const
{
  return to_fem(committed_.strain);
}

void DemRveMaterial::set_initial_stress(const fem::Voigt &stress, double)
{
  const double mismatch = (to_dem(stress) - committed_.stress).cwiseAbs().maxCoeff();
  const double allowed  = parameters_.initial_stress_tolerance * std::abs(pressure());
  if (!(mismatch <= allowed))
    {
      std::ostringstream msg;
      msg << "DemRveMaterial: prescribed initial stress (" << stress[0] << ", " << stress[1] << ", "
          << stress[2] << ") Pa differs from the RVE's prepared stress (" << committed_.stress[0]
          << ", " << committed_.stress[1] << ", " << committed_.stress[2] << ") Pa by " << mismatch
          << " Pa, more than initial_stress_tolerance * p = " << allowed << " Pa";
      throw std::invalid_argument(msg.str());
    }
  initial_stress_mismatch_ = mismatch;
}

fem::MaterialResponse DemRveMaterial::evaluate(const fem::Voigt &strain_increment,
                                               fem::TangentKind  kind)
{
  const auto            t0       = std::chrono::steady_clock::now();
  fem::MaterialResponse response = evaluate_trial(strain_increment, kind);
  const double          seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++statistics_.evaluations;
  statistics_.work_units += static_cast<unsigned long long>(last_total_steps_);
  statistics_.evaluation_time += seconds;
  statistics_.slowest_evaluation = std::max(statistics_.slowest_evaluation, seconds);
  return response;
}

bool DemRveMaterial::committed_tangent(const fem::TangentKind kind, fem::MaterialResponse &response)
{
  std::optional<fem::VoigtMatrix> &cache =
      kind == fem::TangentKind::elastic ? elastic_tangent_ : consistent_tangent_;
  if (!cache)
    {
      dem::Matrix3               c;
      const dem::RveUpdateResult t = kind == fem::TangentKind::elastic
                                         ? dem::elastic_rve_tangent(parameters_, committed_, c)
                                         : consistent_tangent(committed_, c);
      last_total_steps_ += t.steps;
      if (t.status != dem::RveStatus::ok)
        {
          response.status   = to_fem(t.status);
          response.residual = t.residual;
          response.message  = t.message;
          return false;
        }
      cache = to_fem(c);
    }
  response.tangent = *cache;
  return true;
}

bool DemRveMaterial::elastic_tangent(fem::MaterialResponse &response)
{
  const long before = last_total_steps_;
  const bool ok     = committed_tangent(fem::TangentKind::elastic, response);
  statistics_.work_units += static_cast<unsigned long long>(last_total_steps_ - before);
  last_total_steps_ = before;
  return ok;
}

fem::MaterialResponse DemRveMaterial::evaluate_committed(const fem::TangentKind kind)
{
  fem::MaterialResponse response;
  trial_.emplace(committed_);
  last_relaxation_steps_ = 0;
  last_total_steps_      = 0;
  response.stress        = to_fem(committed_.stress);
  // The noise sample: a hash of the point and of its committed state, so the same points
  // are measured for any thread count, partition or restart.
  const std::uint64_t words[2] = {point_key_,
                                  static_cast<std::uint64_t>(committed_.assembly.step_count())};
  const std::uint64_t sample =
      util::fnv1a64(util::fnv1a64_basis, reinterpret_cast<const char *>(words), sizeof words);
  if (sample % parameters_.noise_sample_interval == 0)
    {
      dem::PeriodicRveState      relaxed = committed_;
      const dem::RveUpdateResult r =
          dem::deform_rve(parameters_,
                          relaxed,
                          committed_.strain,
                          dem::rve_ramp_time(parameters_, dem::Voigt3::Zero()));
      last_total_steps_ += r.steps;
      if (r.status == dem::RveStatus::ok || r.status == dem::RveStatus::stagnated)
        statistics_.noise_level = std::max(
            statistics_.noise_level, (relaxed.stress - committed_.stress).cwiseAbs().maxCoeff());
    }
  if (kind != fem::TangentKind::none && committed_tangent(kind, response) &&
      kind == fem::TangentKind::consistent)
    trial_tangent_ = response.tangent;
  return response;
}

fem::MaterialResponse DemRveMaterial::evaluate_trial(const fem::Voigt &strain_increment,
                                                     fem::TangentKind  kind)
{
  trial_tangent_.reset();
  if (strain_increment[0] == 0. && strain_increment[1] == 0. && strain_increment[2] == 0.)
    return evaluate_committed(kind);
  fem::MaterialResponse response;
  trial_.emplace(committed_);
  const dem::Voigt3          increment = to_dem(strain_increment);
  const dem::RveUpdateResult r         = dem::deform_rve(parameters_,
                                                 *trial_,
                                                 committed_.strain + increment,
                                                 dem::rve_ramp_time(parameters_, increment));
  last_relaxation_steps_               = r.steps;
  last_total_steps_                    = r.steps;
  response.stress                      = to_fem(trial_->stress);
  response.inelastic = total_slip(trial_->assembly) > total_slip(committed_.assembly);
  response.residual  = r.residual;
  if (r.status == dem::RveStatus::stagnated)
    response.message = r.message;
  else if (r.status != dem::RveStatus::ok)
    {
      response.status  = to_fem(r.status);
      response.message = r.message;
      return response;
    }

  if (kind == fem::TangentKind::none)
    return response;
  if (kind == fem::TangentKind::elastic)
    {
      committed_tangent(kind, response);
      return response;
    }
  dem::Matrix3               c;
  const dem::RveUpdateResult t = consistent_tangent(*trial_, c);
  response.tangent             = to_fem(c);
  last_total_steps_ += t.steps;
  if (t.status != dem::RveStatus::ok)
    {
      response.status   = to_fem(t.status);
      response.residual = t.residual;
      response.message  = t.message;
    }
  else
    trial_tangent_ = response.tangent;
  return response;
}

dem::RveUpdateResult DemRveMaterial::consistent_tangent(const dem::PeriodicRveState &state,
                                                        dem::Matrix3                &tangent) const
{
  if (parameters_.tangent_method != dem::TangentMethod::condensed)
    return dem::rve_tangent(parameters_, state, tangent);
  // the condensation's counts and, when it fell back to the probe tangent, its reason kept
  dem::CondensedTangentResult c;
  const dem::RveUpdateResult  r = dem::condensed_rve_tangent(parameters_, state, tangent, &c);
  condensed_record_->record(commits_ + 1, c);
  return r;
}

void DemRveMaterial::commit()
{
  if (!trial_)
    throw std::logic_error("DemRveMaterial::commit: no trial state (call evaluate() first)");
  condensed_record_->note_commit(++commits_);
  const bool unchanged = committed_.assembly.step_count() == trial_->assembly.step_count();
  committed_           = std::move(*trial_);
  trial_.reset();
  if (!unchanged)
    {
      elastic_tangent_.reset();
      consistent_tangent_ = trial_tangent_;
    }
  trial_tangent_.reset();
}

void DemRveMaterial::rollback()
{
  trial_.reset();
  trial_tangent_.reset();
}

// choice: the assembly is stored as the bytes of a dem state file (dem::save_state_bytes:
// one format, its hash and its system check).
void DemRveMaterial::save_committed_state(std::string &out) const
{
  const std::string bytes = dem::save_state_bytes(committed_.assembly);
  out += "dem_rve2";
  for (unsigned int i = 0; i < 3; ++i)
    fem::append_bytes(out, committed_.strain[i]);
  for (unsigned int i = 0; i < 3; ++i)
    fem::append_bytes(out, committed_.stress[i]);
  fem::append_bytes(out, static_cast<std::uint64_t>(bytes.size()));
  out += bytes;
  committed_.control.save_state(out);
}

namespace
{
/// The state in the bytes of save_committed_state(); with `expected`, dem::load_state_bytes
/// checks that the stored assembly is that system.
dem::PeriodicRveState parse_committed_state(const std::string &in, const dem::Assembly *expected)
{
  if (in.compare(0, 8, "dem_rve2") != 0)
    throw std::runtime_error("DemRveMaterial: the stored state is not a DEM RVE state");
  std::size_t k = 8;
  dem::Voigt3 strain, stress;
  for (unsigned int i = 0; i < 3; ++i)
    fem::read_bytes(in, k, strain[i]);
  for (unsigned int i = 0; i < 3; ++i)
    fem::read_bytes(in, k, stress[i]);
  std::uint64_t n = 0;
  fem::read_bytes(in, k, n);
  if (n > in.size() - k)
    throw std::runtime_error("DemRveMaterial: stored state too short");
  const std::string   bytes = in.substr(k, n);
  const dem::Assembly assembly =
      expected ? dem::load_state_bytes(bytes, *expected) : dem::load_state_bytes(bytes);
  k += n;
  dem::PeriodicRveState state{assembly, dem::PeriodicCellControl(assembly), strain, stress};
  state.control.load_state(in, k);
  if (k != in.size())
    throw std::runtime_error("DemRveMaterial: stored state of unexpected length");
  return state;
}
} // namespace

dem::PeriodicRveState DemRveMaterial::read_committed_state(const std::string &bytes)
{
  return parse_committed_state(bytes, nullptr);
}

DemRveMaterial::DemRveMaterial(const dem::PeriodicRveState &state,
                               const DemRveParameters      &parameters)
    : parameters_(parameters), committed_(state),
      initial_coordination_(dem::coordination_number(state.assembly))
{
  parameters_.validate();
}

void DemRveMaterial::load_committed_state(const std::string &in)
{
  committed_ = parse_committed_state(in, &committed_.assembly);
  trial_.reset();
  elastic_tangent_.reset();
  consistent_tangent_.reset();
  trial_tangent_.reset();
}

std::vector<std::string> DemRveMaterial::output_names() const
{
  return {"sigma_xx",
          "sigma_yy",
          "sigma_xy",
          "p",
          "q",
          "void_ratio",
          "coordination",
          "sliding_fraction",
          "fabric_a0",
          "fabric_a1",
          "fabric_a2",
          "shear_strain"};
}

std::vector<double> DemRveMaterial::output_values() const
{
  const dem::Fabric f = dem::fabric(committed_.assembly, initial_coordination_);
  return {committed_.stress[0],
          committed_.stress[1],
          committed_.stress[2],
          pressure(),
          deviator(),
          void_ratio(),
          coordination(),
          sliding_fraction(),
          f.a0,
          f.a1,
          f.a2,
          // the deviatoric invariant of the committed total strain: the engineering shear
          // strain of the in-plane Mohr circle, sqrt((e_xx - e_yy)^2 + gamma_xy^2)
          std::hypot(committed_.strain[0] - committed_.strain[1], committed_.strain[2])};
}

std::vector<std::string> DemRveMaterial::write_snapshot(const std::string &prefix) const
{
  dem::SvgOptions o;
  o.field = dem::SnapshotField::slip;
  std::ostringstream title;
  title << "RVE: p = " << pressure() << " Pa, q = " << deviator() << " Pa, e = " << void_ratio();
  o.title = title.str();
  dem::write_snapshot_svg(committed_.assembly, prefix + ".svg", o);
  const dem::SnapshotFiles csv = dem::write_snapshot_csv(committed_.assembly, prefix);
  return {prefix + ".svg", csv.grains, csv.contacts};
}

fem::MaterialStatistics DemRveMaterial::statistics() const
{
  return statistics_;
}

void DemRveMaterial::set_seed(const std::uint64_t seed, const std::string &policy)
{
  seed_        = seed;
  seed_policy_ = policy;
}

void DemRveMaterial::set_size_choice(const std::string &text,
                                     const double       target,
                                     const double       scatter)
{
  size_choice_    = text;
  target_scatter_ = target;
  size_scatter_   = scatter;
}

namespace
{
/// Counts summed field by field over the ranks of `comm`, element by element (collective;
/// the ranks' vectors may differ in length: the shorter ones count as zeros).
std::vector<CondensedTangentRecord::Counts>
sum_over_ranks(const std::vector<CondensedTangentRecord::Counts> &mine, const MPI_Comm comm)
{
  constexpr std::size_t           width = 3 + n_fallback_reasons;
  const std::size_t               n     = dealii::Utilities::MPI::max(mine.size(), comm);
  std::vector<unsigned long long> flat(n * width, 0);
  for (std::size_t k = 0; k < mine.size(); ++k)
    {
      unsigned long long *x = &flat[k * width];
      x[0]                  = mine[k].condensations;
      x[1]                  = mine[k].contacts;
      x[2]                  = mine[k].sliding;
      for (unsigned int r = 0; r < n_fallback_reasons; ++r)
        x[3 + r] = mine[k].fallbacks[r];
    }
  std::vector<unsigned long long> sum(flat.size(), 0);
  if (!flat.empty())
    MPI_Allreduce(flat.data(),
                  sum.data(),
                  static_cast<int>(flat.size()),
                  MPI_UNSIGNED_LONG_LONG,
                  MPI_SUM,
                  comm);
  std::vector<CondensedTangentRecord::Counts> out(n);
  for (std::size_t k = 0; k < n; ++k)
    {
      const unsigned long long *x = &sum[k * width];
      out[k].condensations        = x[0];
      out[k].contacts             = x[1];
      out[k].sliding              = x[2];
      for (unsigned int r = 0; r < n_fallback_reasons; ++r)
        out[k].fallbacks[r] = x[3 + r];
    }
  return out;
}
} // namespace

fem::SummaryEntries DemRveMaterial::summary_entries(const fem::MaterialRunTotals &t) const
{
  fem::SummaryEntries e;
  e.texts.emplace_back("tangent_method", dem::to_string(parameters_.tangent_method));
  if (seed_)
    e.texts.emplace_back("rve_seed_policy", seed_policy_);
  if (weak_zone_)
    {
      std::ostringstream z;
      z << "x " << weak_zone_->x0 << " to " << weak_zone_->x1 << " m, y " << weak_zone_->y0
        << " to " << weak_zone_->y1 << " m, friction " << weak_zone_->friction;
      e.texts.emplace_back("rve_weak_zone", z.str());
    }
  const double per_s = t.time > 0. ? static_cast<double>(t.evaluations) / t.time : 0.;
  e.numbers          = {{"n_rves", t.n_points},
                        {"grains_per_rve", committed_.assembly.n_grains()},
                        {"rve_updates", static_cast<double>(t.evaluations)},
                        {"rve_updates_per_s", per_s},
                        {"rve_dem_steps", static_cast<double>(t.statistics.work_units)},
                        {"rve_noise_Pa", t.statistics.noise_level},
                        {"slowest_rve_update_s", t.statistics.slowest_evaluation},
                        {"rve_void_ratio", void_ratio()},
                        {"rve_coordination", coordination()},
                        {"rve_initial_stress_xx_Pa", committed_.stress[0]},
                        {"rve_initial_stress_yy_Pa", committed_.stress[1]},
                        {"rve_initial_stress_xy_Pa", committed_.stress[2]},
                        {"rve_relaxation_stress_scale_Pa", parameters_.relaxation.stress_scale}};
  std::vector<double> steps(t.step_work_units.begin(), t.step_work_units.end());
  e.lists.emplace_back("rve_dem_steps_per_step", std::move(steps));
  if (parameters_.tangent_method == dem::TangentMethod::condensed)
    {
      // the counts of this process's points, summed over the ranks of the run
      const CondensedTangentRecord::Counts total =
          sum_over_ranks({condensed_record_->total()}, t.communicator).front();
      const std::vector<CondensedTangentRecord::Counts> per =
          sum_over_ranks(condensed_record_->steps(), t.communicator);
      e.numbers.emplace_back("condensed_tangents", static_cast<double>(total.condensations));
      e.numbers.emplace_back("condensed_fallbacks", static_cast<double>(total.total_fallbacks()));
      for (unsigned int k = 0; k < n_fallback_reasons; ++k)
        e.numbers.emplace_back(std::string("condensed_fallbacks_") +
                                   to_string(static_cast<FallbackReason>(k)),
                               static_cast<double>(total.fallbacks[k]));
      e.numbers.emplace_back("condensed_sliding_fraction", total.sliding_fraction());
      // one value per accepted step (the attempts of a step that was not accepted are in
      // the totals only); the steps before a restart were not counted by this process: NaN
      const std::size_t n    = t.step_work_units.size();
      const std::size_t mine = dealii::Utilities::MPI::max(
          static_cast<unsigned long long>(condensed_record_->committed_steps()), t.communicator);
      const std::size_t   first = n > mine ? n - mine : 0;
      const double        nan   = std::numeric_limits<double>::quiet_NaN();
      std::vector<double> tangents(first, nan), fallbacks(first, nan), sliding(first, nan);
      for (std::size_t k = 0; k + first < n; ++k)
        {
          const CondensedTangentRecord::Counts c =
              k < per.size() ? per[k] : CondensedTangentRecord::Counts();
          tangents.push_back(static_cast<double>(c.condensations));
          fallbacks.push_back(static_cast<double>(c.total_fallbacks()));
          sliding.push_back(c.sliding_fraction());
        }
      e.lists.emplace_back("condensed_tangents_per_step", std::move(tangents));
      e.lists.emplace_back("condensed_fallbacks_per_step", std::move(fallbacks));
      e.lists.emplace_back("condensed_sliding_fraction_per_step", std::move(sliding));
      // each reason's first message on the lowest rank that has one
      const auto                     mine_messages = condensed_record_->first_messages();
      const std::vector<std::string> local(mine_messages.begin(), mine_messages.end());
      const std::vector<std::vector<std::string>> all =
          dealii::Utilities::MPI::all_gather(t.communicator, local);
      for (unsigned int k = 0; k < n_fallback_reasons; ++k)
        for (const std::vector<std::string> &rank : all)
          if (!rank[k].empty())
            {
              e.texts.emplace_back(std::string("condensed_fallback_") +
                                       to_string(static_cast<FallbackReason>(k)),
                                   rank[k]);
              break;
            }
    }
  if (!size_choice_.empty())
    {
      e.texts.emplace_back("rve_size_choice", size_choice_);
      e.numbers.emplace_back("rve_target_scatter", target_scatter_);
      e.numbers.emplace_back("rve_size_scatter", size_scatter_);
    }
  if (seed_)
    e.seeds.emplace_back("rve_tessellation_seed", *seed_);
  return e;
}

double DemRveMaterial::void_ratio() const
{
  return dem::cell_void_ratio(committed_.assembly).void_ratio;
}

double DemRveMaterial::coordination() const
{
  return dem::coordination_number(committed_.assembly);
}

double DemRveMaterial::sliding_fraction() const
{
  return dem::sliding_fraction(committed_.assembly);
}

double DemRveMaterial::pressure() const
{
  return -0.5 * (committed_.stress[0] + committed_.stress[1]);
}

double DemRveMaterial::deviator() const
{
  return -0.5 * (committed_.stress[1] - committed_.stress[0]);
}
} // namespace coupling
