#pragma once

#include "elastoplastic.h"
#include "load_programme.h"
#include "material.h"
#include "solver.h"

#include <memory>
#include <string>

namespace dealii
{
class ParameterHandler;
}

namespace fem
{
/// Everything `fedem run` reads from a .prm file (step-44 style AllParameters).
struct RunParameters
{
  std::string    problem = "biaxial"; ///< biaxial | footing
  BiaxialSetup   biaxial;
  FootingSetup   footing;
  SolverSettings settings;

  std::string material       = "linear elastic"; ///< linear elastic | elastoplastic | hypoplastic
  double      youngs_modulus = 100e6;            ///< E [Pa]
  double      poisson_ratio  = 0.2;              ///< ν [-]
  double      hypoplastic_nonlinearity = 0.5;    ///< c_N [-]
  std::string response_table;                    ///< path of the elasto-plastic table (resolved)
  ElastoplasticSettings elastoplastic;

  /// Declares all entries with defaults, validated ranges and help strings.
  static void declare(dealii::ParameterHandler &prm);

  /// Reads the declared entries; relative paths are resolved against base_directory.
  void parse(dealii::ParameterHandler &prm, const std::string &base_directory);

  /// Section "Checkpoint and output" (SolverSettings checkpoint, restart, point output).
  static void declare_checkpoint_and_output(dealii::ParameterHandler &prm);
  void        parse_checkpoint_and_output(dealii::ParameterHandler &prm);
};

/// Reads and validates a .prm file. Throws std::runtime_error whose message
/// names the file, the entry, the value and the allowed range.
RunParameters read_parameters(const std::string &filename);

/// Same for parameter text (tests); relative paths are resolved against base_directory.
RunParameters read_parameters_from_string(const std::string &text,
                                          const std::string &base_directory);

/// The documented default parameter file.
std::string default_parameters();

/// The material prototype the parameters describe (reads the response table).
std::shared_ptr<const Material> make_material(const RunParameters &parameters);

/// The boundary-value problem the parameters describe.
LoadProgramme make_programme(const RunParameters &parameters);
} // namespace fem
