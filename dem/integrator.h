#pragma once
/// Time integrators behind one interface (MODEL.md §4). A step is
/// predict → forces at the predicted state → correct; forces are evaluated once per step.

#include "motion_state.h"

#include <memory>
#include <string>

namespace dem
{
class Integrator
{
public:
  virtual ~Integrator() = default;
  /// Name used in files and on the command line ("gear", "verlet").
  virtual std::string name() const = 0;
  /// Advances positions and velocities to their predicted values at t + dt.
  virtual void predict(MotionState &s, double dt) const = 0;
  /// Corrects the predicted state with the generalised forces evaluated at it;
  /// force[i] × inv_mass[i] is the acceleration of DOF i.
  virtual void correct(MotionState &s, const std::vector<double> &force, double dt) const = 0;
};

/// Gear's six-value (fifth-order) predictor–corrector for second-order equations
/// (Allen & Tildesley, App. E; thesis §3.5). Corrector coefficients
/// (c0, 251/360, 1, 11/18, 1/6, 1/60), c0 = 3/16 for velocity-dependent forces (default)
/// or 3/20 for position-only forces.
class GearIntegrator final : public Integrator
{
public:
  explicit GearIntegrator(double c0 = 3.0 / 16.0);
  std::string name() const override { return "gear"; }
  void        predict(MotionState &s, double dt) const override;
  void        correct(MotionState &s, const std::vector<double> &force, double dt) const override;
  double      c0() const { return coeff_[0]; }

private:
  double coeff_[max_derivatives];
};

/// Velocity Verlet with an explicit velocity predictor v + a dt for the velocity-dependent
/// forces; the corrector sets v = v_old + (a_old + a_new) dt/2. Second order, cheaper.
class VerletIntegrator final : public Integrator
{
public:
  std::string name() const override { return "verlet"; }
  void        predict(MotionState &s, double dt) const override;
  void        correct(MotionState &s, const std::vector<double> &force, double dt) const override;
};

/// "gear" (c0 = 3/16), "gear-3/20" or "verlet"; throws ParameterError otherwise.
std::unique_ptr<Integrator> make_integrator(const std::string &name);
} // namespace dem
