#include "periodic_rve.h"

#include "condensed_tangent.h"
#include "homogenization.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace dem
{
namespace
{
/// Cell strain component c (tensor shear) of a Voigt strain.
double cell_component(const Voigt3 &strain, int c)
{
  return c == 2 ? 0.5 * strain[2] : strain[c];
}
} // namespace

const char *to_string(TangentMethod method)
{
  switch (method)
    {
    case TangentMethod::probe:
      return "probe";
    case TangentMethod::condensed:
      return "condensed";
    case TangentMethod::elastic:
      return "elastic";
    }
  return "unknown";
}

TangentMethod parse_tangent_method(const std::string &entry, const std::string &text)
{
  for (TangentMethod m : {TangentMethod::probe, TangentMethod::condensed, TangentMethod::elastic})
    if (text == to_string(m))
      return m;
  throw ParameterError(entry + " = '" + text + "' is not one of probe, condensed, elastic");
}

void RveUpdateParameters::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("strain_rate", strain_rate, 0, inf, true, true);
  check_range("minimum_ramp_time", minimum_ramp_time, 0, inf, false, true);
  relaxation.validate();
  protocol.validate();
  check_range("probe_size", probe_size, 0, 1e-2, true, false);
}

Voigt3 voigt_cell_stress(const Assembly &a)
{
  const Mat2 sigma = cell_stress(a);
  return Voigt3(sigma(0, 0), sigma(1, 1), 0.5 * (sigma(0, 1) + sigma(1, 0)));
}

PeriodicRveState initial_rve_state(const PreparedSample &sample)
{
  PeriodicRveState s{sample.assembly, sample.control, Voigt3::Zero(), Voigt3::Zero()};
  s.control.reset_reference(s.assembly);
  for (int c = 0; c < 3; ++c)
    s.control.set_strain_target(static_cast<CellComponent>(c), 0.0, 0.0);
  s.stress = voigt_cell_stress(s.assembly);
  return s;
}

double rve_ramp_time(const RveUpdateParameters &p, const Voigt3 &increment)
{
  double largest = 0;
  for (int c = 0; c < 3; ++c)
    largest = std::max(largest, std::abs(cell_component(increment, c)));
  return std::max(p.minimum_ramp_time, largest / p.strain_rate);
}

RveUpdateResult
deform_rve(const RveUpdateParameters &p, PeriodicRveState &state, const Voigt3 &target, double ramp)
{
  if (p.use_protocol)
    {
      const Eigen::Vector3d cell(target[0], target[1], 0.5 * target[2]);
      const ProtocolResult  r =
          run_protocol(p.protocol, state.assembly, state.control, cell, state.stress);
      state.strain = target;
      state.stress = voigt_cell_stress(state.assembly);
      RveUpdateResult out;
      out.steps      = r.steps;
      out.ramp_steps = r.ramp_steps;
      out.residual   = r.force_ratio;
      switch (r.status)
        {
        case ProtocolStatus::converged:
          break;
        case ProtocolStatus::stagnated:
          out.status  = RveStatus::stagnated;
          out.message = "DEM RVE protocol " + r.message;
          break;
        case ProtocolStatus::not_converged:
          out.status  = RveStatus::not_converged;
          out.message = "DEM RVE protocol " + r.message;
          break;
        case ProtocolStatus::failed:
          out.status  = RveStatus::failed;
          out.message = "DEM RVE protocol: " + r.message;
          break;
        }
      return out;
    }
  for (int c = 0; c < 3; ++c)
    state.control.set_strain_target(static_cast<CellComponent>(c), cell_component(target, c), ramp);
  const RelaxationResult r = relax(state.assembly, state.control, p.relaxation);
  state.strain             = target;
  state.stress             = voigt_cell_stress(state.assembly);

  RveUpdateResult out;
  out.steps    = r.steps;
  out.residual = unbalanced_force_ratio(state.assembly);
  if (!r.step.ok())
    {
      out.status  = RveStatus::failed;
      out.message = "DEM RVE: " + r.message;
    }
  else if (!r.converged)
    {
      std::ostringstream msg;
      msg << "DEM RVE " << r.message;
      if (state.control.ramping())
        msg << "; the strain ramp of " << ramp << " s ("
            << std::ceil(ramp / state.assembly.parameters().time_step)
            << " steps) did not finish within relaxation.max_steps = " << p.relaxation.max_steps;
      msg << "; unbalanced-force ratio now " << out.residual;
      out.status  = RveStatus::not_converged;
      out.message = msg.str();
    }
  return out;
}

RveUpdateResult
probe_rve_tangent(const RveUpdateParameters &p, const PeriodicRveState &base, Matrix3 &tangent)
{
  const double    h       = p.probe_size;
  const bool      central = p.probe_scheme == ProbeScheme::central;
  RveUpdateResult total;
  for (int j = 0; j < 3; ++j)
    {
      const Voigt3 delta       = h * Voigt3::Unit(j);
      Voigt3       stress_plus = base.stress, stress_minus = base.stress;
      for (int sign = 1; sign >= (central ? -1 : 1); sign -= 2)
        {
          PeriodicRveState      probe = base;
          const RveUpdateResult r =
              deform_rve(p, probe, base.strain + double(sign) * delta, p.minimum_ramp_time);
          total.steps += r.steps;
          if (r.status != RveStatus::ok && r.status != RveStatus::stagnated)
            {
              total.status   = r.status;
              total.residual = r.residual;
              total.message =
                  "tangent probe " + std::to_string(j) + (sign > 0 ? "+" : "-") + ": " + r.message;
              return total;
            }
          (sign > 0 ? stress_plus : stress_minus) = probe.stress;
        }
      tangent.col(j) = (stress_plus - stress_minus) / (central ? 2 * h : h);
    }
  return total;
}

RveUpdateResult
elastic_rve_tangent(const RveUpdateParameters &p, const PeriodicRveState &base, Matrix3 &tangent)
{
  PeriodicRveState     frictionless = base;
  SimulationParameters sp           = frictionless.assembly.parameters();
  sp.contact.friction               = std::numeric_limits<double>::infinity();
  frictionless.assembly.set_parameters(sp);
  return p.tangent_method == TangentMethod::condensed
             ? condensed_rve_tangent(p, frictionless, tangent)
             : probe_rve_tangent(p, frictionless, tangent);
}
RveUpdateResult condensed_rve_tangent(const RveUpdateParameters &p,
                                      const PeriodicRveState    &base,
                                      Matrix3                   &tangent,
                                      CondensedTangentResult    *condensation)
{
  const CondensedTangentResult c = condensed_tangent(base);
  if (condensation)
    *condensation = c;
  if (c.ok)
    {
      tangent = c.tangent;
      RveUpdateResult r;
      r.residual = unbalanced_force_ratio(base.assembly);
      return r;
    }
  RveUpdateResult r = probe_rve_tangent(p, base, tangent);
  r.message         = "condensed tangent: " + c.message + "; probe tangent used" +
              (r.message.empty() ? "" : "; " + r.message);
  return r;
}

RveUpdateResult
rve_tangent(const RveUpdateParameters &p, const PeriodicRveState &base, Matrix3 &tangent)
{
  switch (p.tangent_method)
    {
    case TangentMethod::condensed:
      return condensed_rve_tangent(p, base, tangent);
    case TangentMethod::elastic:
      return elastic_rve_tangent(p, base, tangent);
    case TangentMethod::probe:
      break;
    }
  return probe_rve_tangent(p, base, tangent);
}
} // namespace dem
