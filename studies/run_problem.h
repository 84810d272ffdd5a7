#pragma once
/// One boundary-value problem of a .prm file solved as `fedem run` solves it (the DEM RVE's
/// biaxial programme starts at the material's own stress), with its output files:
/// load_displacement.csv, VTU/PVD, pq_path.csv (biaxial) and, last, summary.json.

#include "fem/material.h"
#include "fem/parameters.h"
#include "fem/run_summary.h"
#include "fem/solver.h"

#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace studies
{
/// The material types linked from outside fem: the DEM RVE of coupling/ (logging to `log`).
fem::MaterialPlugins material_plugins(std::ostream &log);

/// The .prm file or the material it describes cannot be used (the message names the file or
/// the entry, the value and the allowed range).
class ProblemInputError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// What run_problem() returns.
struct ProblemRun
{
  fem::RunParameters                 parameters;
  fem::RunSummary                    summary;
  std::optional<fem::BiaxialSummary> biaxial;      ///< the peak and the band (biaxial problems)
  std::string                        summary_file; ///< summary.json (rank 0), empty elsewhere
  double cpu_seconds = 0.; ///< CPU time of this process during the run, all threads [s]
};

/// Reads `prm_file` (fem::read_parameters with material_plugins(log)), writes to
/// `output_directory` when not empty (else the file's own), solves the problem on
/// MPI_COMM_WORLD and writes its outputs. Throws ProblemInputError with the message of what
/// read_parameters or the material factory threw, and fem::RestartRefused.
ProblemRun
run_problem(const std::string &prm_file, const std::string &output_directory, std::ostream &log);

/// One run of a study (`fedem pareto`, `fedem through-peak`): the .prm text `base` with the
/// line `# ` + `label`, `overrides` (later entries win), the DEM RVE's `Template cache` =
/// `cache` and the output directory `directory` (emptied first; both made absolute)
/// appended, written to `directory`.prm and run by run_problem() with its log written to
/// `directory`/run.log as the run goes.
ProblemRun run_with_overrides(const std::string &base,
                              const std::string &label,
                              const std::string &overrides,
                              const std::string &directory,
                              const std::string &cache);

/// The number `key` of the material's summary entries (NaN when absent).
double material_number(const fem::RunSummary &summary, const std::string &key);

/// The list `key` of the material's summary entries (empty when absent).
std::vector<double> material_list(const fem::RunSummary &summary, const std::string &key);
} // namespace studies
