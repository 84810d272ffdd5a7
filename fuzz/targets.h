#pragma once
/// Entry points of the fuzz targets and of their corpus replay: one input (the bytes of a
/// file) through the project's own reader, with every exception caught. A crash, a hang or a
/// sanitizer report is a bug; an exception is the reader refusing the input.

#include <string>
#include <vector>

namespace fuzz
{
/// How one input ended.
struct Outcome
{
  bool        accepted = false; ///< read without an exception
  std::string message;          ///< the exception's text when refused
};

/// A named entry point.
struct Target
{
  std::string name;
  std::string help;
  Outcome (*run)(const std::string &bytes);
};

/// The targets of this build: `state` (dem::load_state_bytes), `state_rehashed` (the same
/// with the size and hash of the user block recomputed, so that inputs reach HDF5 and the
/// validation), and with deal.II `checkpoint` (fem::read_checkpoint of the bytes as a file)
/// and `prm` (fem::read_parameters_from_string with the DEM RVE plugin: deal.II's
/// ParameterHandler and our validation).
const std::vector<Target> &targets();

/// The target called `name`, or nullptr.
const Target *find_target(const std::string &name);
} // namespace fuzz
