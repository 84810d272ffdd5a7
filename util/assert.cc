#include "assert.h"

#include <cstdio>
#include <cstdlib>

namespace util
{
void assertion_failed(const char *condition, const char *message, const char *file, const int line)
{
  std::fprintf(stderr, "%s:%d: assertion '%s' failed: %s\n", file, line, condition, message);
  std::fflush(stderr);
  std::abort();
}
} // namespace util
