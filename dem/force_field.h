#pragma once
/// Extra forces on the grains evaluated every step at the predicted state (membrane,
/// body forces …), composed into an Assembly.

#include <memory>
#include <string>
#include <vector>

namespace dem
{
class Assembly;

class ForceField
{
public:
  virtual ~ForceField() = default;
  /// Deep copy, so that cloned assemblies evolve independently.
  virtual std::unique_ptr<ForceField> clone() const = 0;
  virtual std::string                 name() const  = 0;
  /// Adds generalised forces to `force` (x, y, torque of grain i at 3i, 3i+1, 3i+2) [N/m, N]
  /// for the assembly's current (predicted) state. Called once per step after the contact
  /// and wall forces, so the assembly's contacts and wall contacts are up to date.
  virtual void add_forces(const Assembly &assembly, std::vector<double> &force) = 0;
};
} // namespace dem
