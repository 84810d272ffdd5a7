#include "types.h"

#include <sstream>

namespace dem
{
void check_range(
    const std::string &name, double value, double lo, double hi, bool lo_open, bool hi_open)
{
  const bool ok = !std::isnan(value) && (lo_open ? value > lo : value >= lo) &&
                  (hi_open ? value < hi : value <= hi);
  if (ok)
    return;
  std::ostringstream msg;
  msg.precision(17);
  msg << "parameter '" << name << "' = " << value << " is outside the allowed range "
      << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  throw ParameterError(msg.str());
}
} // namespace dem
