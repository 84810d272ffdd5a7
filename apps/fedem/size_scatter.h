#pragma once
/// `fedem size-scatter`: the command line of the RVE size table of studies/size_scatter.h.

#include <string>
#include <vector>

namespace fedem
{
/// `fedem size-scatter PARAMS.prm --out DIR [--quick]`; exit codes 0 ok, 1 a size whose
/// samples did not all finish, 2 bad command line or .prm file (the message names the
/// argument or the entry).
int size_scatter_command(const std::vector<std::string> &args);
} // namespace fedem
