#pragma once
/// The writers the studies share: numbers in summary.json and in CSV files (NaN as null or
/// an empty field) and the machine of a run.

#include "util/json_writer.h"

#include <string>

namespace studies
{
/// `key`: x, or null when x is not finite.
void write_number(util::JsonWriter &j, const char *key, double x);

/// x with 10 significant digits, "" when it is not finite.
std::string csv_number(double x);

/// The key "machine": cpu, load_average, date_utc and build of this run.
void write_machine(util::JsonWriter &j);
} // namespace studies
