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
}

DemRveMaterial::DemRveMaterial(const dem::PreparedSample &sample,
                               const DemRveParameters    &parameters)
    : parameters_(parameters), committed_(dem::initial_rve_state(sample))
{
  parameters_.validate();
}

std::unique_ptr<fem::Material> DemRveMaterial::clone() const
{
  return std::make_unique<DemRveMaterial>(*this);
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
  if (r.status != dem::RveStatus::ok)
    {
      response.status  = to_fem(r.status);
      response.message = r.message;
      return response;
    }

  dem::RveUpdateResult t;
  if (kind == fem::TangentKind::elastic)
    {
      if (!elastic_tangent_)
        {
          dem::Matrix3 c;
          t = dem::elastic_rve_tangent(parameters_, committed_, c);
          if (t.status == dem::RveStatus::ok)
            elastic_tangent_ = to_fem(c);
        }
      if (elastic_tangent_)
        response.tangent = *elastic_tangent_;
    }
  else
    {
      dem::Matrix3 c;
      t                = dem::rve_tangent(parameters_, *trial_, c);
      response.tangent = to_fem(c);
    }
  last_total_steps_ += t.steps;
  if (t.status != dem::RveStatus::ok)
    {
      response.status   = to_fem(t.status);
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
