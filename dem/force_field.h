#pragma once
/// Extra forces on the grains evaluated every step at the predicted state (membrane,
/// body forces …), composed into an Assembly.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace dem
{
class Assembly;

/// Complete state of a force field as named arrays, for state files (state_io.h): a
/// field restored from it continues bit-identically.
struct ForceFieldState
{
  std::string                                      type; ///< name() of the field
  std::map<std::string, std::vector<double>>       reals;
  std::map<std::string, std::vector<std::int64_t>> integers;
  std::map<std::string, std::string>               texts;
};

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
  /// Everything needed to continue bit-identically.
  virtual ForceFieldState state() const = 0;
  /// Restores a state written by state() of a field of the same type; throws
  /// std::runtime_error naming the missing or malformed entry.
  virtual void restore(const ForceFieldState &state) = 0;
};

/// Entry `name` of a state, or std::runtime_error naming the field type and the entry.
const std::vector<double>       &state_reals(const ForceFieldState &s, const std::string &name);
const std::vector<std::int64_t> &state_integers(const ForceFieldState &s, const std::string &name);
const std::string               &state_text(const ForceFieldState &s, const std::string &name);
} // namespace dem
