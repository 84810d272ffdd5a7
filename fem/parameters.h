#pragma once

#include "elastoplastic.h"
#include "load_programme.h"
#include "material.h"
#include "solver.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace dealii
{
class ParameterHandler;
}

namespace fem
{
struct RunParameters;

/// Makes the material prototype of a run (called once, after parsing).
using MaterialFactory = std::function<std::shared_ptr<const Material>()>;

/**
 * A material type defined outside fem (e.g. the DEM RVE of the coupling library), selectable
 * as `Material/Type`: it declares and reads its own subsection and returns the factory of its
 * prototype. fem itself knows only the name and the hook.
 */
class MaterialPlugin
{
public:
  virtual ~MaterialPlugin() = default;
  /// Value of `Material/Type` that selects this material (no '|').
  virtual std::string type() const = 0;
  /// Declares the plugin's entries (its own subsection) with ranges and help strings.
  virtual void declare(dealii::ParameterHandler &prm) const = 0;
  /// Reads and checks the plugin's entries for the problem of `run` (all fem entries already
  /// read); throws std::runtime_error naming the entry, the value and the allowed range.
  virtual MaterialFactory parse(dealii::ParameterHandler &prm, const RunParameters &run) const = 0;
};

using MaterialPlugins = std::vector<std::shared_ptr<const MaterialPlugin>>;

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
  MaterialFactory       material_factory; ///< set when Material/Type is a plugin's type

  /// Declares all entries with defaults, validated ranges and help strings; the plugins'
  /// types join the selection of Material/Type and declare their own entries.
  static void declare(dealii::ParameterHandler &prm, const MaterialPlugins &plugins = {});

  /// Reads the declared entries; relative paths are resolved against base_directory. The
  /// plugin selected by Material/Type reads its entries and sets material_factory.
  void parse(dealii::ParameterHandler &prm,
             const std::string        &base_directory,
             const MaterialPlugins    &plugins = {});

  /// Section "Checkpoint and output" (SolverSettings checkpoint, restart, point output).
  static void declare_checkpoint_and_output(dealii::ParameterHandler &prm);
  void        parse_checkpoint_and_output(dealii::ParameterHandler &prm);
};

/// Reads and validates a .prm file. Throws std::runtime_error whose message
/// names the file, the entry, the value and the allowed range.
RunParameters read_parameters(const std::string &filename, const MaterialPlugins &plugins = {});

/// Same for parameter text (tests); relative paths are resolved against base_directory.
RunParameters read_parameters_from_string(const std::string     &text,
                                          const std::string     &base_directory,
                                          const MaterialPlugins &plugins = {});

/// The text of a .prm file with each `include FILE` line replaced by FILE's text (itself
/// expanded; FILE relative to the working directory, as deal.II's ParameterHandler opens it),
/// between comment lines naming it: the full parameter set of a run for its provenance.
/// Throws std::runtime_error naming a file that cannot be read, or an include nested more
/// than 16 deep (a cycle).
std::string parameter_file_text(const std::string &filename);

/// The documented default parameter file (with the plugins' entries).
std::string default_parameters(const MaterialPlugins &plugins = {});

/// The material prototype the parameters describe (reads the response table, or calls the
/// plugin's factory).
std::shared_ptr<const Material> make_material(const RunParameters &parameters);

/// The boundary-value problem the parameters describe.
LoadProgramme make_programme(const RunParameters &parameters);
} // namespace fem
