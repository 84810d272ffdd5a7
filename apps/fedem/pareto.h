#pragma once
/// `fedem pareto`: the command line of the speed–accuracy chart of studies/pareto.h.

#include <string>
#include <vector>

namespace fedem
{
/// `fedem pareto PARAMS.prm --out DIR [--quick]`; exit codes 0 ok, 1 a run failed, 2 bad
/// command line or .prm file (the message names the argument or the entry).
int pareto_command(const std::vector<std::string> &args);
} // namespace fedem
