#pragma once
/// Provenance of a run for its summary.json: the build (commit, build type, compiler) and
/// the inputs (the full parameter set and the seeds), enough to repeat the run.

#include <string>
#include <utility>
#include <vector>

namespace util
{
class JsonWriter;

/// The build of this program, fixed when the build tree was configured.
struct BuildInfo
{
  std::string commit;     ///< `git describe --always --dirty` of the source, "unknown" outside git
  std::string build_type; ///< CMAKE_BUILD_TYPE (Release, Debug)
  std::string compiler;   ///< compiler id and version
};

/// The build of this program.
const BuildInfo &build_info();

/// The inputs of a run.
struct Provenance
{
  std::string parameters; ///< the full parameter set, e.g. the text of the .prm file
  std::vector<std::pair<std::string, unsigned long long>> seeds; ///< (name, value)
};

/// Writes member "provenance" of the current object of `j`: commit, build_type, compiler,
/// parameters (a string) and seeds (an object of name: value).
void write_provenance(JsonWriter &j, const Provenance &provenance);
} // namespace util
