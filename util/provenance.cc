#include "provenance.h"

#include "json_writer.h"
#include "util/build_info.h"

namespace util
{
const BuildInfo &build_info()
{
  static const BuildInfo info{FEDEM_BUILD_COMMIT, FEDEM_BUILD_TYPE, FEDEM_BUILD_COMPILER};
  return info;
}

void write_provenance(JsonWriter &j, const Provenance &provenance)
{
  const BuildInfo &b = build_info();
  j.key("provenance");
  j.begin_object();
  j.field("commit", b.commit);
  j.field("build_type", b.build_type);
  j.field("compiler", b.compiler);
  j.field("parameters", provenance.parameters);
  j.key("seeds");
  j.begin_object();
  for (const auto &[name, value] : provenance.seeds)
    j.field(name, value);
  j.end_object();
  j.end_object();
}
} // namespace util
