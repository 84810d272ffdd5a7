#pragma once
/// `fedem through-peak`: the command line of the tangent-method study of
/// studies/through_peak.h.

#include <string>
#include <vector>

namespace fedem
{
/// `fedem through-peak PARAMS.prm --out DIR [--quick]`; exit codes 0 every method ran to the
/// end, 1 a method's run failed (the table is written all the same), 2 bad command line or
/// .prm file (the message names the argument or the entry).
int through_peak_command(const std::vector<std::string> &args);
} // namespace fedem
