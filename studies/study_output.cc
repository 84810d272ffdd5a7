#include "study_output.h"

#include "bench/bench_common.h"

#include <cmath>
#include <sstream>

namespace studies
{
void write_number(util::JsonWriter &j, const char *key, const double x)
{
  j.key(key);
  std::isfinite(x) ? j.value(x) : j.null();
}

std::string csv_number(const double x)
{
  if (!std::isfinite(x))
    return "";
  std::ostringstream s;
  s.precision(10);
  s << x;
  return s.str();
}

void write_machine(util::JsonWriter &j)
{
  j.key("machine");
  j.begin_object();
  j.field("cpu", bench::cpu_model());
  j.field("load_average", bench::load_average());
  j.field("date_utc", bench::utc_now());
  j.field("build", bench::build_type());
  j.end_object();
}
} // namespace studies
