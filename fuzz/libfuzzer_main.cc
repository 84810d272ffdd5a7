// libFuzzer entry point of one target of targets.h (FEDEM_FUZZ_TARGET names it).
#include "targets.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  static const fuzz::Target *target = fuzz::find_target(FEDEM_FUZZ_TARGET);
  if (!target)
    std::abort();
  target->run(std::string(reinterpret_cast<const char *>(data), size));
  return 0;
}
