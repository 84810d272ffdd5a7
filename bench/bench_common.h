#pragma once
// Timing and machine-description helpers shared by the benchmark programs (PERFORMANCE.md:
// report the machine, the date, the build and medians of repetitions).

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

namespace bench
{
using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

inline double median(std::vector<double> x)
{
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

inline std::string cpu_model()
{
  std::ifstream f("/proc/cpuinfo");
  std::string   line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0)
      {
        const auto c = line.find(':');
        return c == std::string::npos ? line : line.substr(c + 2);
      }
  return "unknown";
}

inline std::string load_average()
{
  std::ifstream f("/proc/loadavg");
  std::string   a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

inline std::string utc_now()
{
  const std::time_t t = std::time(nullptr);
  char              buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

inline const char *build_type()
{
#if defined(__OPTIMIZE__) && defined(NDEBUG)
  return "Release";
#elif defined(__OPTIMIZE__)
  return "optimized, asserts on";
#else
  return "Debug";
#endif
}
} // namespace bench
