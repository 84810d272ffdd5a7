#pragma once
/// The error of a refused `Restart file` (missing, not a checkpoint, damaged, of another
/// format version or of another problem): bad input, which `fedem run` reports with exit
/// code 2 like a bad parameter file, not a failure of the run.

#include <stdexcept>

namespace fem
{
/// Thrown by QuasiStaticSolver::run() on every rank; the message is
/// "checkpoint '<file>' refused: <why>".
class RestartRefused : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};
} // namespace fem
