#pragma once
/// util::JsonWriter under its former name dem::JsonWriter, for the RVE laboratory's
/// programs (a class, so that their forward declarations still match).

#include "util/json_writer.h"

namespace dem
{
class JsonWriter : public util::JsonWriter
{
public:
  using util::JsonWriter::JsonWriter;
};
} // namespace dem
