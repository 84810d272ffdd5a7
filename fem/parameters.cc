#include "parameters.h"

#include "hypoplastic.h"
#include "linear_elastic.h"
#include "response_table.h"

#include <deal.II/base/exceptions.h>
#include <deal.II/base/parameter_handler.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace fem
{
using dealii::ParameterHandler;
using dealii::Patterns::Anything;
using dealii::Patterns::Bool;
using dealii::Patterns::Double;
using dealii::Patterns::Integer;
using dealii::Patterns::Selection;

namespace
{
std::string material_types(const MaterialPlugins &plugins)
{
  std::string types = "linear elastic|elastoplastic|hypoplastic";
  for (const auto &p : plugins)
    types += "|" + p->type();
  return types;
}
} // namespace

void RunParameters::declare(ParameterHandler &prm, const MaterialPlugins &plugins)
{
  prm.enter_subsection("Problem");
  prm.declare_entry("Type",
                    "biaxial",
                    Selection("biaxial|footing"),
                    "Boundary-value problem: biaxial (W x H specimen between platens) or "
                    "footing (rigid strip footing on a layer).");
  prm.declare_entry("Output directory",
                    "fedem-output",
                    Anything(),
                    "Directory for VTU/PVD, load_displacement.csv and summary.json; relative to "
                    "the working directory.");
  prm.declare_entry("Output interval",
                    "1",
                    Integer(1, 1000000),
                    "Write VTU every n accepted load steps (the last step is always written).");
  prm.declare_entry(
      "Threads",
      "0",
      Integer(0, 1024),
      "Threads for the material evaluation pass; 0 = DEAL_II_NUM_THREADS or all cores.");
  prm.declare_entry("Verbose", "true", Bool(), "Log every Newton iteration on rank 0.");
  prm.leave_subsection();

  prm.enter_subsection("Geometry");
  prm.declare_entry("Width", "0.05", Double(1e-6, 1e6), "Specimen or layer width W [m].");
  prm.declare_entry("Height", "0.1", Double(1e-6, 1e6), "Specimen or layer height H [m].");
  prm.declare_entry("Cells x", "4", Integer(1, 4096), "Coarse cells across the width.");
  prm.declare_entry("Cells y", "8", Integer(1, 4096), "Coarse cells across the height.");
  prm.declare_entry(
      "Global refinements", "0", Integer(0, 8), "Uniform refinements of the coarse mesh.");
  prm.declare_entry("Footing width",
                    "1",
                    Double(1e-6, 1e6),
                    "Width B of the strip footing, centred on the top surface [m] (footing only).");
  prm.leave_subsection();

  prm.enter_subsection("Finite element");
  prm.declare_entry("Degree", "2", Integer(1, 2), "Polynomial degree of FE_Q (1 or 2).");
  prm.declare_entry("Volumetric strain",
                    "full",
                    Selection("full|mean dilatation"),
                    "full: each quadrature point's strain is the displacement's symmetric "
                    "gradient; mean dilatation (B-bar): the points of a cell share the cell's "
                    "mean volumetric strain, which removes the volumetric locking and the "
                    "pressure mode of Q1 under incompressible or dilatant flow "
                    "(fem/README.md, \"Volumetric strain\").");
  prm.declare_entry("Material points",
                    "gauss",
                    Selection("gauss|one per cell"),
                    "gauss: the law is evaluated at the (degree + 1)^2 Gauss points of a cell; "
                    "one per cell (Q1 only): once per cell, at the cell's mean strain, with an "
                    "elastic hourglass stabilisation of shear modulus 'Hourglass shear "
                    "modulus' (fem/README.md, \"One material point per cell\"): a quarter of "
                    "the material points of the same mesh.");
  prm.declare_entry("Hourglass shear modulus",
                    "0",
                    Double(0, 1e13),
                    "G_hg [Pa] of the deviatoric stabilisation of 'Material points' = one per "
                    "cell; > 0 there (a few per cent of the material's shear modulus).");
  prm.leave_subsection();

  prm.enter_subsection("Material");
  prm.declare_entry("Type",
                    "linear elastic",
                    Selection(material_types(plugins)),
                    "Constitutive law (fem/README.md; further types from linked libraries, "
                    "e.g. dem rve of coupling/README.md).");
  prm.declare_entry("Young's modulus",
                    "100e6",
                    Double(1., 1e13),
                    "E [Pa]: 3D constant for linear elastic and hypoplastic (plane strain).");
  prm.declare_entry("Poisson's ratio",
                    "0.2",
                    Double(-0.99, 0.49),
                    "nu [-]: 3D constant for linear elastic and hypoplastic.");
  prm.declare_entry("Response table",
                    "",
                    Anything(),
                    "Elasto-plastic parameter table (CSV, format in fem/response_table.h); "
                    "relative to the directory of the .prm file.");
  prm.declare_entry("Substep tolerance",
                    "1e-6",
                    Double(1e-12, 0.1),
                    "Elasto-plastic substepping: local error relative to |sigma| [-].");
  prm.declare_entry("Minimum pressure",
                    "1",
                    Double(0., 1e9),
                    "Elasto-plastic: p at or below which the law fails (tension) [Pa].");
  prm.declare_entry("Hypoplastic nonlinearity",
                    "0.5",
                    Double(0., 0.99),
                    "c_N of dsigma = L deps - c_N E sigma/|sigma| |deps| [-].");
  prm.declare_entry("Tangent",
                    "consistent",
                    Selection("consistent|elastic|secant"),
                    "Stiffness used by Newton: consistent (quadratic convergence), elastic (at "
                    "the committed state), or secant: the elastic one at each point's first "
                    "evaluation, then updated after every evaluation by Broyden's secant "
                    "condition on the point's last two evaluations and carried from step to step "
                    "(the law computes the stress only; fem/README.md, \"Secant tangent\").");
  prm.declare_entry("Secant minimum change",
                    "0",
                    Double(0., 1.),
                    "Tangent = secant: a point's stiffness is updated only when its strain "
                    "increment differs from its last evaluation's by at least this fraction of "
                    "its norm; above 0 for a law whose stress has noise (e.g. an iterative "
                    "relaxation), 0 for an exact law [-].");
  prm.leave_subsection();

  prm.enter_subsection("Loading");
  prm.declare_entry("Platens",
                    "rough",
                    Selection("rough|smooth|sledge"),
                    "Biaxial platens: rough (u_x = 0), smooth (one corner fixed in x), or "
                    "sledge: both rough, the top one on a sledge (its u_x equal over the "
                    "platen and free: it translates sideways as a rigid body, with no "
                    "horizontal force), so that a single shear band can cross the specimen "
                    "(the apparatus of Vardoulakis, Goldscheider & Gudehus 1978).");
  prm.declare_entry("Initial pressure",
                    "160e3",
                    Double(0., 1e10),
                    "Biaxial: isotropic initial stress -p0 I, in equilibrium with the initial "
                    "boundary pressure [Pa].");
  prm.declare_entry("Confining pressure",
                    "160e3",
                    Double(0., 1e10),
                    "Biaxial: lateral pressure of the axial stage; the confinement stage ramps the "
                    "pressure on all sides from the initial value to this one [Pa].");
  prm.declare_entry("Confinement steps",
                    "0",
                    Integer(0, 100000),
                    "Biaxial: load steps of the confinement stage; 0 = no confinement stage.");
  prm.declare_entry("Axial strain",
                    "0.01",
                    Double(-0.5, 0.5),
                    "Biaxial: platen shortening / H of the axial stage, compression positive [-].");
  prm.declare_entry(
      "Axial steps", "10", Integer(1, 100000), "Biaxial: load steps of the axial stage.");
  prm.declare_entry("Unit weight",
                    "0",
                    Double(0., 1e6),
                    "Body force -gamma e_y [N/m^3]. Biaxial: ramped in the first stage. Footing: "
                    "balanced by the geostatic initial stress.");
  prm.declare_entry("Surcharge",
                    "10e3",
                    Double(0., 1e10),
                    "Footing: pressure on the surface, also in the initial stress [Pa].");
  prm.declare_entry("Earth pressure coefficient",
                    "1",
                    Double(0., 10.),
                    "Footing: K0 = sigma_xx / sigma_yy of the geostatic initial stress [-].");
  prm.declare_entry(
      "Footing", "rough", Selection("rough|smooth"), "Footing base: rough (u_x = 0) or smooth.");
  prm.declare_entry("Footing displacement",
                    "0.01",
                    Double(-10., 10.),
                    "Footing settlement, downward positive [m].");
  prm.declare_entry("Footing steps", "10", Integer(1, 100000), "Footing: load steps.");
  prm.leave_subsection();

  prm.enter_subsection("Newton");
  prm.declare_entry("Relative tolerance",
                    "1e-10",
                    Double(1e-15, 1e-2),
                    "Converged when |R_free| <= tol |f_int| [-].");
  prm.declare_entry(
      "Absolute tolerance", "1e-9", Double(0., 1e9), "... or when |R_free| <= this value [N/m].");
  prm.declare_entry("Maximum iterations", "25", Integer(1, 1000), "Newton iterations per attempt.");
  prm.declare_entry("Line search", "true", Bool(), "Backtracking line search on |R|.");
  prm.declare_entry("Line search steps", "5", Integer(0, 30), "Maximum halvings of a Newton step.");
  prm.declare_entry("Minimum step fraction",
                    "1e-3",
                    Double(1e-12, 1.),
                    "Stop when a cut load step falls below this fraction of the nominal step.");
  prm.declare_entry("Continuation",
                    "none",
                    Selection("none|arc length|after peak"),
                    "Past a peak (fem/README.md, \"Continuation past the peak\"): none = every "
                    "step prescribes its load factor; arc length = arc-length steps after the "
                    "first step of each stage (the load factor an unknown, the step's RMS strain "
                    "increment fixed); after peak = prescribed steps with cuts until the load "
                    "falls or a step cannot be cut further, then arc-length steps.");
  prm.declare_entry("Continuation steps factor",
                    "20",
                    Integer(1, 100000),
                    "A stage in continuation fails after this many times its nominal steps.");
  prm.declare_entry(
      "Noise floor tolerance",
      "0",
      Double(0., 0.1),
      "Accept an iterate with |R_free| <= this fraction of |f_int| once Newton "
      "makes no progress (the smallest |R| of the last 'Stagnation iterations' "
      "iterations at least 0.9 times the smallest before them, or their mean at least 0.9 "
      "times the mean of the window before): the floor that "
      "a law with a non-smooth response (e.g. a discrete-element RVE) puts under |R|. Such steps "
      "are listed in summary.json (noise_floor_steps). 0: off.");
  prm.declare_entry("Stagnation iterations",
                    "5",
                    Integer(2, 1000),
                    "Window of the no-progress test of 'Noise floor tolerance'.");
  prm.declare_entry(
      "Divergence factor",
      "1e6",
      Double(1., 1e20),
      "Divergence when |R| exceeds this factor times |R| after the first correction.");
  prm.leave_subsection();

  prm.enter_subsection("Linear solver");
  prm.declare_entry(
      "Type",
      "auto",
      Selection("auto|cg|gmres|direct"),
      "auto: CG + AMG for symmetric tangents, GMRES + AMG otherwise; direct: Amesos KLU.");
  prm.declare_entry("Relative tolerance",
                    "1e-12",
                    Double(1e-16, 1e-2),
                    "Krylov tolerance relative to |rhs| [-].");
  prm.declare_entry("Maximum iterations", "5000", Integer(1, 1000000), "Krylov iterations.");
  prm.leave_subsection();
  declare_checkpoint_and_output(prm);
  for (const auto &p : plugins)
    p->declare(prm);
}

// Checkpoints, restart, per-point output and progress (SolverSettings, fem/README.md).
void RunParameters::declare_checkpoint_and_output(ParameterHandler &prm)
{
  prm.enter_subsection("Checkpoint and output");
  prm.declare_entry("Checkpoint interval",
                    "0",
                    Integer(0, 1000000),
                    "Write an HDF5 checkpoint every n accepted load steps (0: never).");
  prm.declare_entry("Checkpoint file",
                    "",
                    Anything(),
                    "Checkpoint path; empty: <Output directory>/checkpoint.h5. Written to a "
                    "temporary name, then renamed.");
  prm.declare_entry("Restart file",
                    "",
                    Anything(),
                    "Continue from this checkpoint (same mesh, material, load programme and "
                    "rank count); empty: start afresh.");
  prm.declare_entry("Stop after steps",
                    "0",
                    Integer(0, 1000000),
                    "Stop after this many accepted steps in total, writing a checkpoint if "
                    "checkpoints are on (0: run to the end).");
  prm.declare_entry("Point output",
                    "true",
                    Bool(),
                    "Per-quadrature-point material output (points_NNNN.vtu, points.pvd, "
                    "points.h5) at every output step, if the material has output values.");
  prm.declare_entry("Snapshot points",
                    "",
                    Anything(),
                    "Quadrature points whose material snapshot (RVE picture) is written at "
                    "every output step: comma-separated global indices and/or 'corners'.");
  prm.declare_entry("Progress", "true", Bool(), "Progress line per load step on rank 0.");
  prm.leave_subsection();
}

void RunParameters::parse_checkpoint_and_output(ParameterHandler &prm)
{
  prm.enter_subsection("Checkpoint and output");
  settings.checkpoint_interval = prm.get_integer("Checkpoint interval");
  settings.checkpoint_file     = prm.get("Checkpoint file");
  settings.restart_file        = prm.get("Restart file");
  settings.stop_after_steps    = prm.get_integer("Stop after steps");
  settings.point_output        = prm.get_bool("Point output");
  settings.progress            = prm.get_bool("Progress");
  settings.snapshot_points.clear();
  settings.snapshot_corners = false;
  std::stringstream list(prm.get("Snapshot points"));
  for (std::string item; std::getline(list, item, ',');)
    {
      const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
      if (b == std::string::npos)
        continue;
      item = item.substr(b, e - b + 1);
      if (item == "corners")
        {
          settings.snapshot_corners = true;
          continue;
        }
      std::size_t used = 0;
      long        k    = -1;
      try
        {
          k = std::stol(item, &used);
        }
      catch (const std::exception &)
        {
        }
      if (used != item.size() || k < 0)
        throw std::runtime_error("entry 'Checkpoint and output/Snapshot points' has '" + item +
                                 "': expected non-negative point indices or 'corners'");
      settings.snapshot_points.push_back(static_cast<unsigned int>(k));
    }
  prm.leave_subsection();
}

void RunParameters::parse(ParameterHandler      &prm,
                          const std::string     &base_directory,
                          const MaterialPlugins &plugins)
{
  parse_checkpoint_and_output(prm);
  prm.enter_subsection("Problem");
  problem                   = prm.get("Type");
  settings.output_directory = prm.get("Output directory");
  settings.output_interval  = prm.get_integer("Output interval");
  settings.threads          = prm.get_integer("Threads");
  settings.verbose          = prm.get_bool("Verbose");
  prm.leave_subsection();

  prm.enter_subsection("Geometry");
  biaxial.width = footing.width = prm.get_double("Width");
  biaxial.height = footing.height = prm.get_double("Height");
  biaxial.cells_x = footing.cells_x = prm.get_integer("Cells x");
  biaxial.cells_y = footing.cells_y = prm.get_integer("Cells y");
  biaxial.global_refinements = footing.global_refinements = prm.get_integer("Global refinements");
  footing.footing_width                                   = prm.get_double("Footing width");
  prm.leave_subsection();

  prm.enter_subsection("Finite element");
  settings.degree                  = prm.get_integer("Degree");
  settings.mean_dilatation         = prm.get("Volumetric strain") == "mean dilatation";
  settings.one_point_per_cell      = prm.get("Material points") == "one per cell";
  settings.hourglass_shear_modulus = prm.get_double("Hourglass shear modulus");
  if (settings.one_point_per_cell && settings.degree != 1)
    throw std::runtime_error("subsection 'Finite element': entry 'Material points' = one per "
                             "cell needs entry 'Degree' = 1, not " +
                             std::to_string(settings.degree));
  if (settings.one_point_per_cell && !(settings.hourglass_shear_modulus > 0.))
    {
      std::ostringstream m;
      m << "subsection 'Finite element': entry 'Hourglass shear modulus' = "
        << settings.hourglass_shear_modulus
        << " is outside (0, 1e13] Pa, which 'Material points' = one per cell needs";
      throw std::runtime_error(m.str());
    }
  prm.leave_subsection();

  prm.enter_subsection("Material");
  material                        = prm.get("Type");
  youngs_modulus                  = prm.get_double("Young's modulus");
  poisson_ratio                   = prm.get_double("Poisson's ratio");
  response_table                  = prm.get("Response table");
  elastoplastic.substep_tolerance = prm.get_double("Substep tolerance");
  elastoplastic.minimum_pressure  = prm.get_double("Minimum pressure");
  hypoplastic_nonlinearity        = prm.get_double("Hypoplastic nonlinearity");
  const std::string tangent       = prm.get("Tangent");
  settings.tangent = tangent == "consistent" ? TangentKind::consistent : TangentKind::elastic;
  settings.secant_tangent        = tangent == "secant";
  settings.secant_minimum_change = prm.get_double("Secant minimum change");
  prm.leave_subsection();

  prm.enter_subsection("Loading");
  biaxial.rough_platens      = prm.get("Platens") != "smooth";
  biaxial.sledge             = prm.get("Platens") == "sledge";
  biaxial.initial_pressure   = prm.get_double("Initial pressure");
  biaxial.confining_pressure = prm.get_double("Confining pressure");
  biaxial.confinement_steps  = prm.get_integer("Confinement steps");
  biaxial.axial_strain       = prm.get_double("Axial strain");
  biaxial.axial_steps        = prm.get_integer("Axial steps");
  biaxial.unit_weight = footing.unit_weight = prm.get_double("Unit weight");
  footing.surcharge                         = prm.get_double("Surcharge");
  footing.earth_pressure_coefficient        = prm.get_double("Earth pressure coefficient");
  footing.rough_footing                     = prm.get("Footing") == "rough";
  footing.footing_displacement              = prm.get_double("Footing displacement");
  footing.steps                             = prm.get_integer("Footing steps");
  prm.leave_subsection();

  prm.enter_subsection("Newton");
  settings.newton_tolerance          = prm.get_double("Relative tolerance");
  settings.newton_absolute_tolerance = prm.get_double("Absolute tolerance");
  settings.newton_max_iterations     = prm.get_integer("Maximum iterations");
  settings.line_search               = prm.get_bool("Line search");
  settings.line_search_max_steps     = prm.get_integer("Line search steps");
  settings.minimum_step_fraction     = prm.get_double("Minimum step fraction");
  {
    const std::string c   = prm.get("Continuation");
    settings.continuation = c == "arc length"   ? Continuation::arc_length
                            : c == "after peak" ? Continuation::after_peak
                                                : Continuation::none;
  }
  settings.continuation_steps_factor = prm.get_integer("Continuation steps factor");
  settings.divergence_factor         = prm.get_double("Divergence factor");
  settings.noise_floor_tolerance     = prm.get_double("Noise floor tolerance");
  settings.stagnation_iterations     = prm.get_integer("Stagnation iterations");
  if (settings.noise_floor_tolerance > 0. &&
      settings.noise_floor_tolerance < settings.newton_tolerance)
    {
      std::ostringstream m;
      m << "subsection 'Newton': entry 'Noise floor tolerance' = " << settings.noise_floor_tolerance
        << " is outside " << settings.newton_tolerance
        << "...0.1 (0 or at least entry 'Relative tolerance')";
      throw std::runtime_error(m.str());
    }
  prm.leave_subsection();

  prm.enter_subsection("Linear solver");
  const std::string type         = prm.get("Type");
  settings.linear_solver         = type == "cg"       ? LinearSolverType::cg
                                   : type == "gmres"  ? LinearSolverType::gmres
                                   : type == "direct" ? LinearSolverType::direct
                                                      : LinearSolverType::automatic;
  settings.linear_tolerance      = prm.get_double("Relative tolerance");
  settings.linear_max_iterations = prm.get_integer("Maximum iterations");
  prm.leave_subsection();

  if (problem == "footing" && !(footing.footing_width < footing.width))
    throw std::runtime_error(
        "entry 'Geometry/Footing width' = " + std::to_string(footing.footing_width) +
        " must be smaller than 'Geometry/Width' = " + std::to_string(footing.width));
  if (material == "elastoplastic")
    {
      if (response_table.empty())
        throw std::runtime_error(
            "entry 'Material/Response table' is empty; the elastoplastic material needs a table");
      const std::filesystem::path path(response_table);
      if (path.is_relative())
        response_table = (std::filesystem::path(base_directory) / path).string();
      const double p_start = problem == "biaxial" ? biaxial.initial_pressure : footing.surcharge;
      if (!(p_start > elastoplastic.minimum_pressure))
        throw std::runtime_error(
            std::string("the elastoplastic law needs a compressive initial state: entry '") +
            (problem == "biaxial" ? "Loading/Initial pressure" : "Loading/Surcharge") +
            "' = " + std::to_string(p_start) + " must exceed 'Material/Minimum pressure' = " +
            std::to_string(elastoplastic.minimum_pressure));
    }
  material_factory = nullptr;
  for (const auto &p : plugins)
    if (material == p->type())
      material_factory = p->parse(prm, *this);
}

namespace
{
RunParameters parse_with(const std::function<void(ParameterHandler &)> &read,
                         const std::string                             &source,
                         const std::string                             &base_directory,
                         const MaterialPlugins                         &plugins)
{
  ParameterHandler prm;
  RunParameters::declare(prm, plugins);
  try
    {
      read(prm);
    }
  catch (const dealii::ExceptionBase &e)
    {
      std::ostringstream info;
      e.print_info(info);
      throw std::runtime_error("invalid parameter file " + source + ":\n" + info.str());
    }
  RunParameters p;
  try
    {
      p.parse(prm, base_directory, plugins);
    }
  catch (const std::exception &e)
    {
      throw std::runtime_error("invalid parameter file " + source + ": " + e.what());
    }
  return p;
}
} // namespace

RunParameters read_parameters(const std::string &filename, const MaterialPlugins &plugins)
{
  if (!std::filesystem::exists(filename))
    throw std::runtime_error("parameter file '" + filename + "' does not exist");
  // a directory opens as an empty stream: the run would go on with the defaults
  if (!std::filesystem::is_regular_file(filename))
    throw std::runtime_error("parameter file '" + filename + "' is not a regular file");
  const std::string base = std::filesystem::absolute(filename).parent_path().string();
  return parse_with([&filename](ParameterHandler &prm) { prm.parse_input(filename, "", false); },
                    "'" + filename + "'",
                    base,
                    plugins);
}

RunParameters read_parameters_from_string(const std::string     &text,
                                          const std::string     &base_directory,
                                          const MaterialPlugins &plugins)
{
  return parse_with(
      [&text](ParameterHandler &prm) { prm.parse_input_from_string(text, "", false); },
      "(string)",
      base_directory,
      plugins);
}

namespace
{
std::string expanded_text(const std::string &filename, const int depth)
{
  if (depth > 16)
    throw std::runtime_error("parameter file '" + filename +
                             "': includes nested more than 16 deep (a cycle?)");
  std::ifstream in(filename);
  if (!in)
    throw std::runtime_error("parameter file '" + filename + "' cannot be read");
  std::ostringstream out;
  std::string        line;
  while (std::getline(in, line))
    {
      // as ParameterHandler::scan_line: the comment cut, the line trimmed, then `include`
      std::string code = line.substr(0, line.find('#'));
      code.erase(0, code.find_first_not_of(" \t"));
      code.erase(code.find_last_not_of(" \t\r") + 1);
      if (code.rfind("include", 0) == 0 || code.rfind("INCLUDE", 0) == 0)
        {
          std::string file = code.substr(7);
          file.erase(0, file.find_first_not_of(" \t"));
          out << "# " << line << " (expanded)\n"
              << expanded_text(file, depth + 1) << "# end of " << file << '\n';
        }
      else
        out << line << '\n';
    }
  return out.str();
}
} // namespace

std::string parameter_file_text(const std::string &filename)
{
  return expanded_text(filename, 0);
}

std::string default_parameters(const MaterialPlugins &plugins)
{
  ParameterHandler prm;
  RunParameters::declare(prm, plugins);
  std::ostringstream out;
  prm.print_parameters(out, ParameterHandler::Text);
  return out.str();
}

std::shared_ptr<const Material> make_material(const RunParameters &p)
{
  if (p.material_factory)
    return p.material_factory();
  if (p.material == "elastoplastic")
    {
      auto table = std::make_shared<const ResponseTable>(ResponseTable::read(p.response_table));
      return std::make_shared<Elastoplastic>(table, p.elastoplastic);
    }
  if (p.material == "hypoplastic")
    return std::make_shared<Hypoplastic>(
        p.youngs_modulus, p.poisson_ratio, p.hypoplastic_nonlinearity);
  return std::make_shared<LinearElastic>(p.youngs_modulus, p.poisson_ratio);
}

LoadProgramme make_programme(const RunParameters &p)
{
  return p.problem == "footing" ? make_footing(p.footing) : make_biaxial(p.biaxial);
}
} // namespace fem
