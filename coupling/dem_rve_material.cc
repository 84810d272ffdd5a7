#include "dem_rve_material.h"

#include "dem/homogenization.h"
#include "dem/rve_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace coupling
{
namespace
{
fem::Voigt voigt_stress(const dem::Mat2 &sigma)
{
  fem::Voigt s;
  s[0] = sigma(0, 0);
  s[1] = sigma(1, 1);
  s[2] = 0.5 * (sigma(0, 1) + sigma(1, 0));
  return s;
}

/// Cell strain component c (tensor shear) of a Voigt strain.
double cell_component(const fem::Voigt &strain, int c)
{
  return c == 2 ? 0.5 * strain[2] : strain[c];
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
  const double inf = std::numeric_limits<double>::infinity();
  dem::check_range("strain_rate", strain_rate, 0, inf, true, true);
  dem::check_range("minimum_ramp_time", minimum_ramp_time, 0, inf, false, true);
  relaxation.validate();
  dem::check_range("probe_size", probe_size, 0, 1e-2, true, false);
  dem::check_range("initial_stress_tolerance", initial_stress_tolerance, 0, inf, false, true);
}

DemRveMaterial::DemRveMaterial(const dem::PreparedSample &sample,
                               const DemRveParameters    &parameters)
    : parameters_(parameters), committed_{
                                   sample.assembly, sample.control, fem::Voigt(), fem::Voigt()}
{
  parameters_.validate();
  committed_.control.reset_reference(committed_.assembly);
  for (int c = 0; c < 3; ++c)
    committed_.control.set_strain_target(static_cast<dem::CellComponent>(c), 0.0, 0.0);
  committed_.stress = voigt_stress(dem::cell_stress(committed_.assembly));
}

std::unique_ptr<fem::Material> DemRveMaterial::clone() const
{
  return std::make_unique<DemRveMaterial>(*this);
}

void DemRveMaterial::set_initial_stress(const fem::Voigt &stress, double)
{
  double mismatch = 0;
  for (unsigned int i = 0; i < 3; ++i)
    mismatch = std::max(mismatch, std::abs(stress[i] - committed_.stress[i]));
  const double allowed = parameters_.initial_stress_tolerance * std::abs(pressure());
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

double DemRveMaterial::ramp_time(const fem::Voigt &increment) const
{
  double largest = 0;
  for (int c = 0; c < 3; ++c)
    largest = std::max(largest, std::abs(cell_component(increment, c)));
  return std::max(parameters_.minimum_ramp_time, largest / parameters_.strain_rate);
}

DemRveMaterial::Relaxed
DemRveMaterial::deform(RveState &state, const fem::Voigt &target, double ramp) const
{
  for (int c = 0; c < 3; ++c)
    state.control.set_strain_target(
        static_cast<dem::CellComponent>(c), cell_component(target, c), ramp);
  const dem::RelaxationResult r = dem::relax(state.assembly, state.control, parameters_.relaxation);
  state.strain                  = target;
  state.stress                  = voigt_stress(dem::cell_stress(state.assembly));

  Relaxed out;
  out.steps    = r.steps;
  out.residual = dem::unbalanced_force_ratio(state.assembly);
  if (!r.step.ok())
    {
      out.status  = fem::MaterialStatus::failed;
      out.message = "DEM RVE: " + r.message;
    }
  else if (!r.converged)
    {
      std::ostringstream msg;
      msg << "DEM RVE " << r.message;
      if (state.control.ramping())
        msg << "; the strain ramp of " << ramp << " s ("
            << std::ceil(ramp / state.assembly.parameters().time_step)
            << " steps) did not finish within relaxation.max_steps = "
            << parameters_.relaxation.max_steps;
      msg << "; unbalanced-force ratio now " << out.residual;
      out.status  = fem::MaterialStatus::not_converged;
      out.message = msg.str();
    }
  return out;
}

DemRveMaterial::Relaxed DemRveMaterial::probe_tangent(const RveState   &base,
                                                      fem::VoigtMatrix &tangent) const
{
  const double h       = parameters_.probe_size;
  const bool   central = parameters_.probe_scheme == ProbeScheme::central;
  Relaxed      total;
  for (unsigned int j = 0; j < 3; ++j)
    {
      fem::Voigt delta;
      delta[j] = h;
      fem::Voigt stress_plus, stress_minus = base.stress;
      for (int sign = 1; sign >= (central ? -1 : 1); sign -= 2)
        {
          RveState      probe = base;
          const Relaxed r =
              deform(probe, base.strain + double(sign) * delta, parameters_.minimum_ramp_time);
          total.steps += r.steps;
          if (r.status != fem::MaterialStatus::ok)
            {
              total.status   = r.status;
              total.residual = r.residual;
              total.message =
                  "tangent probe " + std::to_string(j) + (sign > 0 ? "+" : "-") + ": " + r.message;
              return total;
            }
          (sign > 0 ? stress_plus : stress_minus) = probe.stress;
        }
      const double width = central ? 2 * h : h;
      for (unsigned int i = 0; i < 3; ++i)
        tangent[i][j] = (stress_plus[i] - stress_minus[i]) / width;
    }
  return total;
}

fem::MaterialResponse DemRveMaterial::evaluate(const fem::Voigt &strain_increment,
                                               fem::TangentKind  kind)
{
  fem::MaterialResponse response;
  trial_.emplace(committed_);
  const Relaxed r =
      deform(*trial_, committed_.strain + strain_increment, ramp_time(strain_increment));
  last_relaxation_steps_ = r.steps;
  last_total_steps_      = r.steps;
  response.stress        = trial_->stress;
  response.inelastic     = total_slip(trial_->assembly) > total_slip(committed_.assembly);
  response.residual      = r.residual;
  if (r.status != fem::MaterialStatus::ok)
    {
      response.status  = r.status;
      response.message = r.message;
      return response;
    }

  Relaxed t;
  if (kind == fem::TangentKind::elastic)
    {
      if (!elastic_tangent_)
        {
          RveState                  base = committed_;
          dem::SimulationParameters p    = base.assembly.parameters();
          p.contact.friction             = std::numeric_limits<double>::infinity();
          base.assembly.set_parameters(p);
          fem::VoigtMatrix c;
          t = probe_tangent(base, c);
          if (t.status == fem::MaterialStatus::ok)
            elastic_tangent_ = c;
        }
      if (elastic_tangent_)
        response.tangent = *elastic_tangent_;
    }
  else
    t = probe_tangent(*trial_, response.tangent);
  last_total_steps_ += t.steps;
  if (t.status != fem::MaterialStatus::ok)
    {
      response.status   = t.status;
      response.residual = t.residual;
      response.message  = t.message;
    }
  return response;
}

void DemRveMaterial::commit()
{
  if (!trial_)
    throw std::logic_error("DemRveMaterial::commit: no trial state (call evaluate() first)");
  committed_ = std::move(*trial_);
  trial_.reset();
  elastic_tangent_.reset();
}

void DemRveMaterial::rollback()
{
  trial_.reset();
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
