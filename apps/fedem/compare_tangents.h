#pragma once
/// `fedem compare-tangents`: the command line of the tangent comparison of
/// studies/compare_tangents.h.

#include <string>
#include <vector>

namespace fedem
{
/// `fedem compare-tangents [options]`; exit codes 0 ok, 1 run-time failure, 2 bad command
/// line (the message names the argument).
int compare_tangents_command(const std::vector<std::string> &args);
} // namespace fedem
