#include "resources.h"

#include <sys/resource.h>

namespace util
{
double peak_rss_mib()
{
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0)
    return 0.;
  return static_cast<double>(usage.ru_maxrss) / 1024.; // Linux: ru_maxrss in KiB
}
} // namespace util
