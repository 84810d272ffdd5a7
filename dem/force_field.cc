#include "force_field.h"

#include <stdexcept>

namespace dem
{
namespace
{
template <class Map>
const typename Map::mapped_type &
entry(const Map &m, const ForceFieldState &s, const std::string &name)
{
  const auto it = m.find(name);
  if (it == m.end())
    throw std::runtime_error("state of force field '" + s.type + "' has no entry '" + name + "'");
  return it->second;
}
} // namespace

const std::vector<double> &state_reals(const ForceFieldState &s, const std::string &name)
{
  return entry(s.reals, s, name);
}

const std::vector<std::int64_t> &state_integers(const ForceFieldState &s, const std::string &name)
{
  return entry(s.integers, s, name);
}

const std::string &state_text(const ForceFieldState &s, const std::string &name)
{
  return entry(s.texts, s, name);
}
} // namespace dem
