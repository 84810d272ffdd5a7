#include "types.h"

#include <cstdlib>
#include <sstream>
#include <string>

namespace dem
{
void check_range(
    const std::string &name, double value, double lo, double hi, bool lo_open, bool hi_open)
{
  const bool ok = !std::isnan(value) && (lo_open ? value > lo : value >= lo) &&
                  (hi_open ? value < hi : value <= hi);
  if (ok)
    return;
  // the shortest text that reads back as the same double (0.3, not 0.29999999999999999)
  const auto text = [](const double x) {
    for (const int digits : {15, 17})
      {
        std::ostringstream s;
        s.precision(digits);
        s << x;
        if (digits == 17 || std::strtod(s.str().c_str(), nullptr) == x)
          return s.str();
      }
    return std::string();
  };
  std::ostringstream msg;
  msg << "parameter '" << name << "' = " << text(value) << " is outside the allowed range "
      << (lo_open ? "(" : "[") << text(lo) << ", " << text(hi) << (hi_open ? ")" : "]");
  throw ParameterError(msg.str());
}
} // namespace dem
