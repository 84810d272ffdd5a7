#pragma once
/// `fedem mesh-study`: the command line of the mesh-dependence study of studies/mesh_study.h.

#include <string>
#include <vector>

namespace fedem
{
/// `fedem mesh-study PARAMS.prm --out DIR [--quick]`; exit codes 0 ok, 1 a run failed, 2 bad
/// problem, rve::exit_usage bad command line.
int mesh_study_command(const std::vector<std::string> &args);
} // namespace fedem
