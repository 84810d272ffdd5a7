#include "adaptive_rve_material.h"

#include "dem/types.h"
#include "util/hash.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace coupling
{
namespace
{
/// Pressure p = −(σ_xx + σ_yy)/2 [Pa], compression positive.
double pressure_of(const fem::Voigt &s)
{
  return -0.5 * (s[0] + s[1]);
}

/// Stress ratio η = q/p with q the radius of the in-plane Mohr circle [-]; +∞ when p ≤ 0.
double stress_ratio(const fem::Voigt &s)
{
  const double p = pressure_of(s);
  if (!(p > 0))
    return std::numeric_limits<double>::infinity();
  return std::hypot(0.5 * (s[0] - s[1]), s[2]) / p;
}

/// The error measure of AdaptivityParameters::tolerance: |a − b| / max(|scale|, f p).
double relative_error(const fem::Voigt &a,
                      const fem::Voigt &b,
                      const fem::Voigt &scale,
                      const double      pressure,
                      const double      floor)
{
  return (a - b).norm() / std::max(scale.norm(), floor * std::abs(pressure));
}

bool is_zero(const fem::Voigt &v)
{
  return v[0] == 0. && v[1] == 0. && v[2] == 0.;
}

/// The rank-one (Broyden) correction of `s` after which s · de = ds.
void broyden(fem::VoigtMatrix &s, const fem::Voigt &de, const fem::Voigt &ds)
{
  const double dd = de * de;
  if (dd > 0.)
    s += outer_product(ds - s * de, de) / dd;
}
} // namespace

const char *to_string(const SurrogateKind kind)
{
  return kind == SurrogateKind::elastic   ? "elastic"
         : kind == SurrogateKind::tangent ? "tangent"
                                          : "secant";
}

const char *to_string(const Correction correction)
{
  return correction == Correction::none        ? "none"
         : correction == Correction::surrogate ? "surrogate"
                                               : "dem";
}

void AdaptivityParameters::validate() const
{
  dem::check_range("Adaptivity/Tolerance", tolerance, 0, 1e3, true, true);
  dem::check_range("Adaptivity/Audit fraction", audit_fraction, 0, 1);
  dem::check_range("Adaptivity/Stress floor", stress_floor, 0, 1, true, false);
  dem::check_range("Adaptivity/Yield stress ratio", yield_stress_ratio, 0, 1e3);
  dem::check_range("Adaptivity/Maximum skipped strain", maximum_skipped_strain, 0, 1, true, true);
  dem::check_range("Adaptivity/Minimum direction cosine", minimum_direction_cosine, -1, 1);
  dem::check_range("Adaptivity/Correction threshold", correction_threshold, 0, 1e3);
  if (maximum_corrections < 1)
    throw dem::ParameterError(
        "Adaptivity/Maximum corrections = " + std::to_string(maximum_corrections) +
        " is out of range: allowed at least 1");
  if (entry_steps < 1)
    throw dem::ParameterError("Adaptivity/Entry steps = " + std::to_string(entry_steps) +
                              " is out of range: allowed at least 1");
}

AdaptiveRveMaterial::AdaptiveRveMaterial(std::unique_ptr<DemRveMaterial> rve,
                                         const AdaptivityParameters     &p)
    : parameters_(p), rve_(std::move(rve))
{
  if (!rve_)
    throw std::invalid_argument("AdaptiveRveMaterial: no RVE");
  parameters_.validate();
  stress_      = rve_->committed_stress();
  yield_ratio_ = parameters_.yield_stress_ratio;
}

std::unique_ptr<fem::Material> AdaptiveRveMaterial::clone() const
{
  auto m = std::make_unique<AdaptiveRveMaterial>(
      std::unique_ptr<DemRveMaterial>(static_cast<DemRveMaterial *>(rve_->clone().release())),
      parameters_);
  m->model_              = model_;
  m->stress_             = stress_;
  m->skipped_            = skipped_;
  m->yield_ratio_        = yield_ratio_;
  m->entry_factor_       = entry_factor_;
  m->elastic_steps_      = elastic_steps_;
  m->predictor_error_    = predictor_error_;
  m->secant_             = secant_;
  m->last_dem_increment_ = last_dem_increment_;
  m->steps_              = steps_;
  m->point_key_          = point_key_;
  m->retry_in_dem_       = retry_in_dem_;
  return m;
}

std::unique_ptr<fem::Material>
AdaptiveRveMaterial::clone_for_point(const std::uint64_t     point_key,
                                     const dealii::Point<2> &position) const
{
  std::unique_ptr<fem::Material> base = rve_->clone_for_point(point_key, position);
  auto                          *dem  = dynamic_cast<DemRveMaterial *>(base.get());
  if (!dem)
    throw std::logic_error("AdaptiveRveMaterial: the RVE's clone_for_point is not a DEM RVE");
  base.release();
  auto m = std::make_unique<AdaptiveRveMaterial>(std::unique_ptr<DemRveMaterial>(dem), parameters_);
  m->point_key_ = point_key;
  return m;
}

void AdaptiveRveMaterial::set_initial_stress(const fem::Voigt &stress, const double stress_zz)
{
  rve_->set_initial_stress(stress, stress_zz);
  stress_ = rve_->committed_stress();
}

DemRveMaterial *AdaptiveRveMaterial::synced(fem::MaterialResponse &failure)
{
  if (is_zero(skipped_))
    return rve_.get();
  if (!base_)
    {
      // once per step: a copy of the RVE ramped over the skipped strain in one update and
      // committed (on the copy), so that every evaluation of the step ramps only its Δε
      base_.reset(static_cast<DemRveMaterial *>(rve_->clone().release()));
      base_response_ = base_->evaluate(skipped_, fem::TangentKind::none);
      if (base_response_.status == fem::MaterialStatus::ok)
        base_->commit();
    }
  if (base_response_.status != fem::MaterialStatus::ok)
    {
      failure = base_response_;
      return nullptr;
    }
  return base_.get();
}

void AdaptiveRveMaterial::open_step()
{
  step_open_          = true;
  correction_pending_ = corrected_ = false;
  corrections_                     = 0;
  audit_passed_ = audit_failed_ = false;
  audit_error_                  = 0;
  step_stress_                  = stress_;
  if (retry_in_dem_)
    {
      // the retry of a rejected attempt: the plain coupling's step
      step_model_ = PointModel::dem;
      return;
    }
  if (model_ == PointModel::dem)
    {
      step_model_ =
          elastic_steps_ >= parameters_.entry_steps ? PointModel::surrogate : PointModel::dem;
      return;
    }
  step_model_ = PointModel::surrogate;
  if (is_zero(skipped_) || parameters_.audit_fraction <= 0.)
    return;
  // the audit sample: a hash of the point and its committed step count, uniform in [0, 1)
  const std::uint64_t words[2] = {point_key_, steps_};
  const std::uint64_t h =
      util::fnv1a64(util::fnv1a64_basis, reinterpret_cast<const char *>(words), sizeof words);
  if (static_cast<double>(h >> 11) * 0x1.0p-53 >= parameters_.audit_fraction)
    return;
  fem::MaterialResponse failure;
  const DemRveMaterial *b = synced(failure);
  if (b)
    record_audit(b->committed_stress(), stress_);
  else
    {
      audit_error_  = std::numeric_limits<double>::infinity();
      audit_failed_ = true;
    }
  if (audit_failed_)
    step_model_ = PointModel::dem;
  else
    step_stress_ = b->committed_stress(); // the FE re-equilibrates the surrogate's error
}

bool AdaptiveRveMaterial::surrogate_holds(const fem::Voigt &strain_increment,
                                          const fem::Voigt &stress) const
{
  if ((skipped_ + strain_increment).norm() > parameters_.maximum_skipped_strain)
    return false;
  if (!(pressure_of(stress) > 0))
    return false;
  if (parameters_.surrogate == SurrogateKind::secant)
    {
      // the secant is measured along the last DEM increment: it holds for increments that
      // keep its direction (Δε = 0 gives σ_c)
      const double n = strain_increment.norm() * last_dem_increment_.norm();
      return n == 0. ? is_zero(strain_increment)
                     : strain_increment * last_dem_increment_ >=
                           parameters_.minimum_direction_cosine * n;
    }
  if (parameters_.surrogate == SurrogateKind::tangent)
    return true; // the tangent holds in every direction, to first order
  const double eta = stress_ratio(stress);
  // unloading (the ratio does not rise) stays inside the loading surface
  return eta <= stress_ratio(step_stress_) || eta <= yield_ratio_;
}

bool AdaptiveRveMaterial::surrogate_stiffness(DemRveMaterial &at, fem::VoigtMatrix &c) const
{
  if (parameters_.surrogate != SurrogateKind::elastic)
    {
      if (!secant_)
        return false;
      c = *secant_;
      return true;
    }
  fem::MaterialResponse r;
  if (!at.elastic_tangent(r))
    return false;
  c = r.tangent;
  return true;
}

fem::MaterialResponse AdaptiveRveMaterial::evaluate_dem(const fem::Voigt      &strain_increment,
                                                        const fem::TangentKind kind)
{
  fem::MaterialResponse failure;
  DemRveMaterial       *b = synced(failure);
  if (!b)
    return failure;
  // C_e of the step's DEM state for the predictor error at commit (cached by the RVE; no
  // DEM step with the condensed tangent method), computed here on the material threads
  fem::VoigtMatrix c;
  surrogate_stiffness(*b, c);
  fem::MaterialResponse r = b->evaluate(strain_increment, kind);
  trial_stress_           = r.stress;
  if (r.status == fem::MaterialStatus::ok && kind == fem::TangentKind::consistent)
    trial_tangent_ = r.tangent;
  return r;
}

fem::MaterialResponse AdaptiveRveMaterial::evaluate(const fem::Voigt      &strain_increment,
                                                    const fem::TangentKind kind)
{
  if (!step_open_)
    open_step();
  trial_increment_ = strain_increment;
  if (correction_pending_ && parameters_.correction == Correction::dem)
    {
      // the DEM for the rest of the step, each evaluation one ramp from the DEM state (as a
      // DEM point's): its first, at the converged Δε*, audits the surrogate
      correction_pending_ = false;
      fem::VoigtMatrix c;
      const bool       have      = surrogate_stiffness(*rve_, c);
      const fem::Voigt predicted = have ? step_stress_ + c * strain_increment : trial_stress_;
      step_model_                = PointModel::dem;
      fem::MaterialResponse r    = evaluate_dem(strain_increment, kind);
      if (r.status == fem::MaterialStatus::ok)
        record_audit(r.stress, predicted);
      return r;
    }
  if (correction_pending_)
    {
      correction_pending_           = false;
      const fem::MaterialResponse r = correct(strain_increment);
      if (r.status != fem::MaterialStatus::ok)
        return r;
    }
  if (corrected_)
    {
      // the DEM ran at Δε*: the surrogate covers the correction only (held whatever the
      // indicator says: the correction of a converged step is small)
      fem::MaterialResponse r;
      r.stress  = step_stress_ + corrected_stiffness_ * (strain_increment - corrected_increment_);
      r.tangent = corrected_stiffness_;
      trial_stress_ = r.stress;
      return r;
    }
  if (step_model_ == PointModel::surrogate)
    {
      fem::VoigtMatrix c;
      if (surrogate_stiffness(*rve_, c))
        {
          const fem::Voigt sigma = step_stress_ + c * strain_increment;
          if (surrogate_holds(strain_increment, sigma))
            {
              fem::MaterialResponse r;
              r.stress      = sigma;
              r.tangent     = c;
              trial_stress_ = sigma;
              return r;
            }
        }
      // the indicator failed (or C_e could not be computed): the DEM for the rest of the
      // step, from the RVE ramped over the skipped strain (lazy resynchronisation)
      step_model_ = PointModel::dem;
    }
  return evaluate_dem(strain_increment, kind);
}

bool AdaptiveRveMaterial::correct_converged_trial()
{
  if (parameters_.correction == Correction::none || !step_open_ ||
      step_model_ != PointModel::surrogate || correction_pending_)
    return false;
  if (corrected_)
    {
      // a further DEM run only while Newton moved the point since the last one by more than
      // the threshold (the step's residual is otherwise that of the DEM stresses)
      const fem::Voigt move = trial_increment_ - corrected_increment_;
      if (parameters_.correction != Correction::surrogate ||
          corrections_ >= parameters_.maximum_corrections || is_zero(move) ||
          move.norm() <=
              parameters_.correction_threshold * (skipped_ + corrected_increment_).norm())
        return false;
    }
  correction_pending_ = true;
  return true;
}

fem::MaterialResponse AdaptiveRveMaterial::correct(const fem::Voigt &strain_increment)
{
  fem::VoigtMatrix c;
  const bool       have = surrogate_stiffness(*rve_, c);
  // the surrogate's stress at Δε* (after a first run: the corrected surrogate's, the trial)
  const fem::Voigt predicted =
      have && !corrected_ ? step_stress_ + c * strain_increment : trial_stress_;
  // one ramp from the DEM state over the skipped strain and Δε* (or, after an audit this
  // step, from its synced copy over Δε*)
  fem::MaterialResponse r;
  if (corrected_)
    {
      // a further run: one ramp from the DEM state to the new Δε (the copy of the last run,
      // committed at Δε*, is dropped; its DEM work still counts)
      discarded_work_ += base_->statistics().work_units - rve_->statistics().work_units;
      base_.reset();
    }
  const bool tangent =
      parameters_.correction_tangent || parameters_.surrogate == SurrogateKind::tangent;
  const fem::TangentKind kind = tangent ? fem::TangentKind::consistent : fem::TangentKind::none;
  if (base_)
    r = base_->evaluate(strain_increment, kind);
  else
    {
      base_.reset(static_cast<DemRveMaterial *>(rve_->clone().release()));
      r = base_->evaluate(skipped_ + strain_increment, kind);
    }
  if (r.status != fem::MaterialStatus::ok)
    return r;
  base_->commit();
  record_audit(r.stress, predicted);
  const fem::Voigt s0   = rve_->committed_stress();
  const fem::Voigt ramp = skipped_ + strain_increment;
  if (parameters_.surrogate == SurrogateKind::secant)
    {
      // the secant corrected by each run (the next step's surrogate; a further run corrects
      // that of the last: S' ΔE* = Δσ_DEM)
      if (!corrected_)
        corrected_secant_ = secant_ ? *secant_ : c;
      broyden(corrected_secant_, ramp, r.stress - s0);
    }
  if (tangent)
    corrected_stiffness_ = r.tangent;
  else if (parameters_.surrogate == SurrogateKind::secant)
    corrected_stiffness_ = corrected_secant_;
  else if (!surrogate_stiffness(*base_, corrected_stiffness_))
    corrected_stiffness_ = c;
  ++corrections_;
  step_stress_         = r.stress;
  corrected_increment_ = strain_increment;
  corrected_           = true;
  return r;
}

void AdaptiveRveMaterial::record_audit(const fem::Voigt &dem_stress, const fem::Voigt &predicted)
{
  const fem::Voigt s0    = rve_->committed_stress();
  const double     error = relative_error(
      dem_stress, predicted, dem_stress - s0, pressure_of(s0), parameters_.stress_floor);
  audit_error_ = std::max(audit_error_, error);
  if (error > parameters_.tolerance)
    audit_failed_ = true;
  else
    audit_passed_ = true;
}

void AdaptiveRveMaterial::adopt_synced()
{
  if (!base_)
    return;
  const fem::Voigt s_dem = rve_->committed_stress();
  rve_                   = std::move(base_);
  // the secant learns from the resynchronising ramp too
  if (secant_)
    broyden(*secant_, skipped_, rve_->committed_stress() - s_dem);
  last_dem_increment_ = skipped_;
  skipped_            = fem::Voigt();
}

void AdaptiveRveMaterial::commit()
{
  if (!step_open_)
    throw std::logic_error("AdaptiveRveMaterial::commit: no trial state (call evaluate() first)");
  retry_in_dem_ = false;
  if (audit_passed_ || audit_failed_)
    {
      ++audits_;
      audit_max_error_ = std::max(audit_max_error_, audit_error_);
      if (audit_failed_)
        ++audit_failures_;
    }
  if (corrected_)
    {
      // the DEM state at E_c + Δε* becomes the point's DEM state; what the correction added
      // after it is skipped
      const fem::Voigt s_dem = rve_->committed_stress();
      rve_                   = std::move(base_);
      if (parameters_.surrogate == SurrogateKind::secant)
        secant_ = corrected_secant_;
      else if (parameters_.surrogate == SurrogateKind::tangent)
        secant_ = corrected_stiffness_; // the tangent of the last run
      last_dem_increment_ = skipped_ + corrected_increment_;
      skipped_            = trial_increment_ - corrected_increment_;
      predictor_error_    = audit_error_;
      if (audit_failed_)
        {
          model_         = PointModel::dem;
          yield_ratio_   = std::min(yield_ratio_, stress_ratio(s_dem));
          entry_factor_  = 0.5 * entry_factor_;
          elastic_steps_ = 0;
        }
      else
        model_ = PointModel::surrogate;
      stress_    = trial_stress_;
      step_open_ = corrected_ = false;
      trial_tangent_.reset();
      ++steps_;
      return;
    }
  if (step_model_ == PointModel::surrogate)
    {
      // an audited point: its RVE ramped over the strain skipped before this step is its new
      // DEM state, and the step started from its stress
      if (audit_passed_)
        adopt_synced();
      base_.reset();
      rve_->rollback();
      skipped_ += trial_increment_;
      model_ = PointModel::surrogate;
    }
  else
    {
      const double eta0 = stress_ratio(rve_->committed_stress());
      adopt_synced();
      const fem::Voigt s0 = rve_->committed_stress();
      fem::VoigtMatrix c;
      const bool       have = surrogate_stiffness(*rve_, c);
      rve_->commit();
      const fem::Voigt &de = trial_increment_;
      const fem::Voigt  ds = trial_stress_ - s0;
      const double      error =
          have ? relative_error(ds, c * de, ds, pressure_of(s0), parameters_.stress_floor)
                    : std::numeric_limits<double>::infinity();
      if (parameters_.surrogate == SurrogateKind::secant && !is_zero(de))
        {
          // S from the previous secant, else the consistent tangent of this step, else C_e
          fem::VoigtMatrix s = c;
          if (!have)
            {
              fem::MaterialResponse e;
              if (trial_tangent_)
                s = *trial_tangent_;
              else if (rve_->elastic_tangent(e))
                s = e.tangent;
            }
          broyden(s, de, ds);
          secant_ = s;
        }
      if (parameters_.surrogate == SurrogateKind::tangent)
        {
          // the consistent tangent of this step's last DEM evaluation, else C_e
          fem::MaterialResponse e;
          if (trial_tangent_)
            secant_ = *trial_tangent_;
          else if (rve_->elastic_tangent(e))
            secant_ = e.tangent;
        }
      if (!is_zero(de))
        last_dem_increment_ = de;
      const double eta = stress_ratio(trial_stress_);
      predictor_error_ = error;
      if (error <= 0.5 * parameters_.tolerance * entry_factor_)
        {
          ++elastic_steps_;
          yield_ratio_ = std::max(yield_ratio_, eta);
        }
      else
        {
          elastic_steps_ = 0;
          yield_ratio_   = eta;
        }
      if (audit_failed_)
        {
          yield_ratio_   = std::min(yield_ratio_, eta0);
          entry_factor_  = 0.5 * entry_factor_;
          elastic_steps_ = 0;
        }
      model_ = PointModel::dem;
    }
  stress_    = trial_stress_;
  step_open_ = false;
  trial_tangent_.reset();
  ++steps_;
}

void AdaptiveRveMaterial::rollback()
{
  // the DEM work of the dropped resynchronisation still counts
  if (base_)
    discarded_work_ += base_->statistics().work_units - rve_->statistics().work_units;
  base_.reset();
  rve_->rollback();
  step_open_          = false;
  correction_pending_ = corrected_ = false;
  retry_in_dem_                    = parameters_.retry_in_dem;
  trial_tangent_.reset();
}

void AdaptiveRveMaterial::save_committed_state(std::string &out) const
{
  std::string rve;
  rve_->save_committed_state(rve);
  out += "adaptive2";
  fem::append_bytes(out, static_cast<std::uint64_t>(rve.size()));
  out += rve;
  fem::append_bytes(out, static_cast<std::uint8_t>(model_));
  fem::append_voigt(out, stress_);
  fem::append_voigt(out, skipped_);
  fem::append_bytes(out, yield_ratio_);
  fem::append_bytes(out, entry_factor_);
  fem::append_bytes(out, elastic_steps_);
  fem::append_bytes(out, steps_);
  fem::append_bytes(out, predictor_error_);
  fem::append_bytes(out, static_cast<std::uint8_t>(secant_ ? 1 : 0));
  const fem::VoigtMatrix s = secant_ ? *secant_ : fem::VoigtMatrix();
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      fem::append_bytes(out, s[i][j]);
  fem::append_voigt(out, last_dem_increment_);
}

void AdaptiveRveMaterial::load_committed_state(const std::string &in)
{
  if (in.compare(0, 9, "adaptive2") != 0)
    throw std::runtime_error("AdaptiveRveMaterial: the stored state is not an adaptive DEM RVE "
                             "state (a checkpoint of a run without adaptivity?)");
  std::size_t   k = 9;
  std::uint64_t n = 0;
  fem::read_bytes(in, k, n);
  if (n > in.size() - k)
    throw std::runtime_error("AdaptiveRveMaterial: stored state too short");
  rve_->load_committed_state(in.substr(k, n));
  k += n;
  std::uint8_t model = 0;
  fem::read_bytes(in, k, model);
  if (model > 1)
    throw std::runtime_error("AdaptiveRveMaterial: stored model " + std::to_string(model) +
                             " is neither 0 (DEM) nor 1 (surrogate)");
  model_ = static_cast<PointModel>(model);
  fem::read_voigt(in, k, stress_);
  fem::read_voigt(in, k, skipped_);
  fem::read_bytes(in, k, yield_ratio_);
  fem::read_bytes(in, k, entry_factor_);
  fem::read_bytes(in, k, elastic_steps_);
  fem::read_bytes(in, k, steps_);
  fem::read_bytes(in, k, predictor_error_);
  std::uint8_t     has_secant = 0;
  fem::VoigtMatrix secant;
  fem::read_bytes(in, k, has_secant);
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      fem::read_bytes(in, k, secant[i][j]);
  secant_.reset();
  if (has_secant == 1)
    secant_ = secant;
  else if (has_secant != 0)
    throw std::runtime_error("AdaptiveRveMaterial: damaged stored state (secant flag)");
  fem::read_voigt(in, k, last_dem_increment_);
  if (k != in.size())
    throw std::runtime_error("AdaptiveRveMaterial: stored state of unexpected length");
  step_open_ = false;
  trial_tangent_.reset();
}

std::vector<std::string> AdaptiveRveMaterial::output_names() const
{
  std::vector<std::string> names = rve_->output_names();
  names.emplace_back("model");
  names.emplace_back("skipped_strain");
  return names;
}

std::vector<double> AdaptiveRveMaterial::output_values() const
{
  const std::vector<std::string> names  = rve_->output_names();
  std::vector<double>            values = rve_->output_values();
  const fem::Voigt               e      = rve_->committed_strain() + skipped_;
  for (std::size_t i = 0; i < names.size(); ++i)
    {
      if (names[i] == "sigma_xx")
        values[i] = stress_[0];
      else if (names[i] == "sigma_yy")
        values[i] = stress_[1];
      else if (names[i] == "sigma_xy")
        values[i] = stress_[2];
      else if (names[i] == "p")
        values[i] = pressure_of(stress_);
      else if (names[i] == "q")
        values[i] = -0.5 * (stress_[1] - stress_[0]); // the RVE's q: axial (y) minus lateral
      else if (names[i] == "shear_strain")
        values[i] = std::hypot(e[0] - e[1], e[2]);
    }
  values.push_back(static_cast<double>(model_));
  values.push_back(skipped_.norm());
  return values;
}

std::vector<std::string> AdaptiveRveMaterial::write_snapshot(const std::string &prefix) const
{
  return rve_->write_snapshot(prefix);
}

fem::MaterialStatistics AdaptiveRveMaterial::statistics() const
{
  fem::MaterialStatistics s = rve_->statistics();
  s.work_units += discarded_work_;
  s.reduced_points  = model_ == PointModel::surrogate ? 1 : 0;
  s.audits          = audits_;
  s.audit_failures  = audit_failures_;
  s.audit_max_error = audit_max_error_;
  return s;
}

fem::SummaryEntries AdaptiveRveMaterial::summary_entries(const fem::MaterialRunTotals &t) const
{
  fem::SummaryEntries e = rve_->summary_entries(t);
  e.texts.emplace_back("model", "adaptive");
  e.texts.emplace_back("surrogate", to_string(parameters_.surrogate));
  e.numbers.emplace_back("adaptivity_tolerance", parameters_.tolerance);
  e.numbers.emplace_back("audit_fraction", parameters_.audit_fraction);
  e.texts.emplace_back("correction", to_string(parameters_.correction));
  e.numbers.emplace_back("dem_steps", static_cast<double>(t.statistics.work_units));
  e.numbers.emplace_back("audits", static_cast<double>(t.statistics.audits));
  e.numbers.emplace_back("audit_failures", static_cast<double>(t.statistics.audit_failures));
  e.numbers.emplace_back("audit_max_error",
                         t.statistics.audits > 0 ? t.statistics.audit_max_error
                                                 : std::numeric_limits<double>::quiet_NaN());
  e.lists.emplace_back(
      "surrogate_points",
      std::vector<double>(t.step_reduced_points.begin(), t.step_reduced_points.end()));
  return e;
}
} // namespace coupling
