#include "targets.h"

#include "dem/state_io.h"
#include "util/user_block.h"

#ifdef FEDEM_FUZZ_WITH_FEM
#include "coupling/parameters.h"
#include "fem/parameters.h"
#include "fem/solver.h"
#endif

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fuzz
{
namespace
{
template <typename F> Outcome guarded(F &&f)
{
  try
    {
      f();
      return {true, {}};
    }
  catch (const std::exception &e)
    {
      return {false, e.what()};
    }
}

Outcome state(const std::string &bytes)
{
  return guarded([&] { dem::load_state_bytes(bytes); });
}

/// The user block of dem/state_io.h restamped (magic line, version, the input's size and
/// hash): the input then passes the header check and reaches HDF5 and the loader.
Outcome state_rehashed(const std::string &input)
{
  std::string bytes = input;
  if (bytes.size() > util::user_block::size)
    util::user_block::stamp(dem::state_file_format, bytes);
  return state(bytes);
}

#ifdef FEDEM_FUZZ_WITH_FEM
/// A scratch file of this process holding `bytes` (the checkpoint reader takes a path).
std::string scratch_file(const std::string &bytes)
{
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("fedem-fuzz-" + std::to_string(::getpid()) + ".h5"))
                               .string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

Outcome checkpoint(const std::string &bytes)
{
  const std::string path = scratch_file(bytes);
  const Outcome     o    = guarded([&] { fem::read_checkpoint(path); });
  std::remove(path.c_str());
  return o;
}

Outcome prm(const std::string &text)
{
  static std::ostringstream         log;
  static const fem::MaterialPlugins plugins = {coupling::dem_rve_material_plugin(log)};
  return guarded([&] {
    fem::read_parameters_from_string(
        text, std::filesystem::temp_directory_path().string(), plugins);
  });
}
#endif
} // namespace

const std::vector<Target> &targets()
{
  static const std::vector<Target> t = {
      {"state", "dem::load_state_bytes of the input", state},
      {"state_rehashed", "dem::load_state_bytes after restamping size and hash", state_rehashed},
#ifdef FEDEM_FUZZ_WITH_FEM
      {"checkpoint", "fem::read_checkpoint of the input written to a file", checkpoint},
      {"prm", "fem::read_parameters_from_string with the DEM RVE plugin", prm},
#endif
  };
  return t;
}

const Target *find_target(const std::string &name)
{
  for (const Target &t : targets())
    if (t.name == name)
      return &t;
  return nullptr;
}
} // namespace fuzz
