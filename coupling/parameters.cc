#include "parameters.h"

#include <algorithm>
#include <mutex>
#include <optional>
#include <vector>

#include "size_scatter.h"
#include "template_cache.h"

#include "dem/voronoi_packing.h"

#include <deal.II/base/parameter_handler.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace coupling
{
using dealii::ParameterHandler;
using dealii::Patterns::Anything;
using dealii::Patterns::Bool;
using dealii::Patterns::Double;
using dealii::Patterns::Integer;
using dealii::Patterns::Selection;

const char *to_string(const SeedPolicy policy)
{
  switch (policy)
    {
    case SeedPolicy::per_point:
      return "per point";
    case SeedPolicy::template_pool:
      return "template pool";
    case SeedPolicy::shared_template:
      break;
    }
  return "shared template";
}

namespace
{
/// Reads all of `text` as one number (surrounding blanks allowed); false when it is not one.
bool parse_number(const std::string &text, double &value)
{
  std::size_t end = 0;
  try
    {
      value = std::stod(text, &end);
    }
  catch (const std::exception &)
    {
      return false;
    }
  return text.find_first_not_of(" \t", end) == std::string::npos;
}
} // namespace

void RvePreparationParameters::validate() const
{
  dem::check_range("cells", cells, 3, 100);
  dem::check_range("grain_size", grain_size, 0, 1e3, true, false);
  dem::check_range("pressure", pressure, 0, 1e10, true, false);
  dem::check_range("template_pool_size", template_pool_size, 1, 4096);
  dem::check_range("friction", friction, 0, 10, false, true);
  dem::check_range("preparation_friction", preparation_friction, 0, friction);
}

void declare_dem_rve_parameters(ParameterHandler &prm)
{
  const DemRveParameters d;
  const auto             str = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  prm.enter_subsection("DEM RVE");
  prm.declare_entry("Cells",
                    "5",
                    Integer(3, 100),
                    "Grains along each side of the square periodic RVE (Voronoi lattice cells, "
                    "MODEL.md §1); cells^2 grains per quadrature point.");
  prm.declare_entry("Target scatter",
                    "0",
                    Double(0, 1),
                    "The RVE size by statistical error: when > 0, the grains per RVE are not "
                    "'Cells' but the smallest size of 'Scatter table' whose scatter of the "
                    "stress response is at most this [-] (coupling/README.md, \"RVE size by "
                    "statistical error\"); 0: 'Cells'.");
  prm.declare_entry("Scatter table",
                    "",
                    dealii::Patterns::Anything(),
                    "summary.json of `fedem size-scatter` measured for this problem's RVE (the "
                    "same preparation and update protocol, else refused naming the first "
                    "difference), read when 'Target scatter' > 0. A relative path is relative "
                    "to the working directory.");
  prm.declare_entry(
      "Grain size", "0.01", Double(1e-9, 1e3), "Voronoi lattice spacing l [m] (MODEL.md §1).");
  prm.declare_entry("Seed",
                    "1",
                    Integer(0, 2147483647),
                    "Seed of the Voronoi tessellation (the rotations of the preparation keep their "
                    "default seed, dem/sample_preparation.h).");
  prm.declare_entry("Seed policy",
                    "shared template",
                    Selection("shared template|per point|template pool"),
                    "shared template: one sample prepared once at the problem's initial pressure "
                    "(Loading/Initial pressure), every quadrature point owns an exact copy. per "
                    "point: every quadrature point prepares its own sample the same way from "
                    "the tessellation seed point_seed(Seed, point key), the key derived from "
                    "the cell's CellId and the quadrature index (independent of ranks and "
                    "threads). template pool: 'Template pool size' samples, template k from "
                    "the seed point_seed(Seed, k), each prepared once at its first use; every "
                    "point owns a copy of the template its key selects (a mix of the key "
                    "modulo the pool size): heterogeneous samples at the cost of a few "
                    "preparations.");
  prm.declare_entry(
      "Template pool size", "16", Integer(1, 4096), "Templates of 'Seed policy' = template pool.");
  prm.declare_entry("Weak zone",
                    "",
                    dealii::Patterns::Anything(),
                    "An imperfection: 'x0, y0, x1, y1', the box [x0, x1] x [y0, y1] [m] whose "
                    "quadrature points' RVEs have the interparticle friction 'Weak zone "
                    "friction' in place of mu (the same samples otherwise): a weaker zone from "
                    "which a shear band can start. Empty: none.");
  prm.declare_entry("Weak zone friction",
                    "0.1",
                    Double(0, 10),
                    "Interparticle friction of the RVEs in 'Weak zone' [-], at most 'Friction' "
                    "mu.");
  prm.declare_entry("Friction",
                    str(RvePreparationParameters().friction),
                    Double(1e-6, 10),
                    "Interparticle friction coefficient mu of the RVEs' contacts (MODEL.md §2; "
                    "the thesis's Table 3.1: 0.25). Higher gives a stronger peak and more "
                    "softening of a dense sample.");
  prm.declare_entry("Preparation friction",
                    str(RvePreparationParameters().preparation_friction),
                    Double(0, 10),
                    "Friction coefficient mu_prep of the isotropic compression of the "
                    "preparation (MODEL.md §5), at most 'Friction' mu: lower gives a "
                    "denser sample (0: the densest this route makes, with a peak and softening "
                    "in shear; mu: the loosest).");
  prm.declare_entry("Template cache",
                    "",
                    dealii::Patterns::Anything(),
                    "HDF5 file of the prepared templates (the shared one and the pool) with the "
                    "parameters that produced them (coupling/template_cache.h): read when its "
                    "parameters equal this run's, otherwise the templates are prepared and the "
                    "file is written (a log line says which). Results do not depend on it. A "
                    "relative path is relative to the working directory; empty: no cache.");
  prm.declare_entry("Update protocol",
                    "fast",
                    Selection("legacy|fast|accurate"),
                    "Route of an RVE update to its relaxed state (dem/relaxation.h, "
                    "coupling/README.md). legacy: the ramp at 'Strain rate' with the relaxation "
                    "criteria below. fast, accurate: presets of the update protocol (velocity "
                    "Verlet at 0.8 of the critical dt, ramp at an inertial number, FIRE or "
                    "viscous relaxation, stop at a fraction of the update's own stress "
                    "increment) for the "
                    "update and the tangent probes; the entries Strain rate to Maximum steps "
                    "are then unused.");
  // overrides of the preset's knobs (dem::UpdateProtocol); empty or 'preset' keeps it
  prm.declare_entry("Protocol integrator",
                    "preset",
                    Selection("preset|verlet|gear|gear-3/20"),
                    "Update protocol (fast, accurate): the integrator of the update.");
  prm.declare_entry("Protocol clip",
                    "preset",
                    Selection("preset|walk|sutherland-hodgman"),
                    "Update protocol (fast, accurate): the overlap computation of the update "
                    "(dem/polygon_intersection.h); the presets use walk, the same overlaps as "
                    "the thesis experiments' sutherland-hodgman within 1e-12 in less time.");
  prm.declare_entry("Protocol dt fraction",
                    "",
                    Anything(),
                    "Update protocol: dt as a fraction of the sample's critical dt, in [0, 1) "
                    "(0 keeps the sample's dt); empty: the preset's.");
  prm.declare_entry("Protocol inertial number",
                    "",
                    Anything(),
                    "Update protocol: inertial number of the ramp I = rate d sqrt(rho/p), in "
                    "(0, 1]; empty: the preset's (fast 3e-4, accurate 3e-5).");
  prm.declare_entry("Protocol relaxation",
                    "preset",
                    Selection("preset|viscous|local|fire"),
                    "Update protocol: the relaxation after the ramp (dem/relaxation.h).");
  prm.declare_entry("Protocol stress tolerance",
                    "",
                    Anything(),
                    "Update protocol: stop when the stress changes by at most this fraction of "
                    "the update's |dsigma| between checks, in (0, 1); empty: the preset's.");
  prm.declare_entry("Protocol force tolerance",
                    "",
                    Anything(),
                    "Update protocol: and the unbalanced-force ratio of the non-rattlers is at "
                    "most this, in (0, 1); empty: the preset's.");
  prm.declare_entry("Protocol maximum steps",
                    "",
                    Anything(),
                    "Update protocol: DEM steps of one update (ramp and relaxation), at least "
                    "1; empty: the preset's.");
  prm.declare_entry("Protocol maximum sub-ramps",
                    "",
                    Anything(),
                    "Update protocol: a ramp that alone would take the maximum steps or more "
                    "(a large increment, e.g. an adaptive point's skipped strain, or a low "
                    "pressure) runs as equal sub-ramps of at most half of them, each relaxed, "
                    "at most this many (more: not converged at once), in [1, 1e6]; 1: none; "
                    "empty: the preset's (1).");
  prm.declare_entry("Strain rate",
                    str(d.strain_rate),
                    Double(1e-9, 1e9),
                    "Rate of the cell strain ramp of an RVE update [1/s]: a ramp lasts "
                    "max|dE|/rate (MODEL.md §9).");
  prm.declare_entry("Minimum ramp time",
                    str(d.minimum_ramp_time),
                    Double(0., 1e3),
                    "Shortest ramp of an update, also the ramp of each probe [s].");
  prm.declare_entry("Relaxation stress scale",
                    "1e-4",
                    Double(1e-12, 1.),
                    "Stress unit of the relaxation criteria as a fraction of the preparation "
                    "pressure [-] (MODEL.md §4; 1e-4 = the |dsigma| of the envelopes).");
  prm.declare_entry("Kinetic tolerance",
                    str(d.relaxation.kinetic_tolerance),
                    Double(1e-12, 1e6),
                    "Relaxed when the kinetic energy of the grains in contact is below this "
                    "times V s^2/kn, s = the stress scale [-].");
  prm.declare_entry("Unbalanced force tolerance",
                    str(d.relaxation.unbalanced_tolerance),
                    Double(1e-12, 1.),
                    "... and the unbalanced-force ratio is below this [-].");
  prm.declare_entry("Check interval",
                    std::to_string(d.relaxation.check_interval),
                    Integer(1, 1000000),
                    "DEM steps between two checks of the relaxation criteria.");
  prm.declare_entry("Maximum steps",
                    std::to_string(d.relaxation.max_steps),
                    Integer(1, 2000000000),
                    "DEM steps (ramp + relaxation) of one update or probe before it reports "
                    "not_converged and the FE step is cut.");
  prm.declare_entry("Tangent method",
                    "probe",
                    Selection("probe|condensed|elastic"),
                    "Stiffness of Material/Tangent = consistent (MODEL.md §9): probe (finite "
                    "strain probes on clones), condensed (static condensation of the contact "
                    "network), elastic (probes with friction disabled).");
  prm.declare_entry("Probe scheme",
                    "forward",
                    Selection("forward|central"),
                    "Finite differences of the probe tangent: forward (3 relaxations) or "
                    "central (6).");
  prm.declare_entry("Probe size",
                    str(d.probe_size),
                    Double(1e-12, 1e-2),
                    "Strain probe h of the tangent, Voigt components [-].");
  prm.declare_entry("Initial stress tolerance",
                    str(d.initial_stress_tolerance),
                    Double(0., 1e3),
                    "Largest |sigma_prescribed - sigma_RVE| component accepted at the start, "
                    "as a fraction of the RVE pressure [-].");
  prm.declare_entry("Noise sample interval",
                    std::to_string(d.noise_sample_interval),
                    Integer(1, 1000000),
                    "evaluate(0) at the start of a load step returns the committed response; "
                    "the relaxation noise is measured on about one point in this many per step "
                    "(1 = every point) [-].");
  prm.leave_subsection();

  const AdaptivityParameters a;
  prm.enter_subsection("Adaptivity");
  prm.declare_entry("Model",
                    "dem",
                    Selection("dem|adaptive"),
                    "dem: every quadrature point runs its DEM RVE in every evaluation. "
                    "adaptive: a point runs an elastic surrogate (its RVE's mu = infinity "
                    "tangent) inside its measured elastic domain and its DEM elsewhere, with "
                    "an audit (coupling/README.md, 'Adaptive model choice').");
  prm.declare_entry("Tolerance",
                    str(a.tolerance),
                    Double(0., 1e3),
                    "Error tolerance of the surrogate, as a fraction of the point's stress "
                    "change since its last DEM state [-]: the audit's limit; half of it is "
                    "the elastic-predictor error of a DEM step below which the point may "
                    "leave the DEM. Must be > 0.");
  prm.declare_entry("Stress floor",
                    str(a.stress_floor),
                    Double(0., 1.),
                    "The floor of the error's scale |dsigma|, as a fraction of the point's "
                    "pressure [-]: a point whose stress hardly changes is measured against "
                    "this (the RVE's stress scatter). Must be > 0.");
  prm.declare_entry("Audit fraction",
                    str(a.audit_fraction),
                    Double(0., 1.),
                    "Fraction of the surrogate points also run through the DEM at the start "
                    "of each load step [-].");
  prm.declare_entry("Yield stress ratio",
                    str(a.yield_stress_ratio),
                    Double(0., 1e3),
                    "q/p up to which a point whose DEM has not shown its yield is trusted to "
                    "be elastic [-]; the point's DEM steps then set its own estimate.");
  prm.declare_entry("Maximum skipped strain",
                    str(a.maximum_skipped_strain),
                    Double(0., 1.),
                    "Largest strain (Voigt norm) a surrogate point may skip before it runs "
                    "its DEM again [-]. Must be > 0.");
  prm.declare_entry("Surrogate",
                    to_string(a.surrogate),
                    Selection("secant|elastic|tangent"),
                    "The reduced model of a surrogate point. secant: its measured secant "
                    "stiffness (the consistent tangent corrected by each DEM increment), held "
                    "while the increment keeps the direction of its last DEM increment. "
                    "elastic: its RVE's mu = infinity tangent, held while the stress ratio "
                    "stays inside the point's yield estimate or falls. tangent: the consistent "
                    "tangent of its last DEM run (tangent reuse), with Correction = surrogate "
                    "also the stiffness of the correction after each DEM run.");
  prm.declare_entry("Minimum direction cosine",
                    str(a.minimum_direction_cosine),
                    Double(-1., 1.),
                    "Secant surrogate: the smallest cosine between a point's strain increment "
                    "and its last DEM increment for which the surrogate holds [-].");
  prm.declare_entry("Entry steps",
                    std::to_string(a.entry_steps),
                    Integer(1, 1000000),
                    "Consecutive elastic DEM steps before a point may leave the DEM [-].");
  prm.declare_entry("Correction",
                    to_string(a.correction),
                    Selection("none|surrogate|dem"),
                    "What a surrogate point does once Newton has converged on it. none: the "
                    "step commits the surrogate. surrogate: its DEM runs once at the converged "
                    "strain and Newton iterates on with the surrogate for the correction only. "
                    "dem: the point runs its DEM for the rest of the step (each evaluation one "
                    "ramp from its DEM state). The first DEM run "
                    "audits the surrogate (an error above the tolerance sends the point to the "
                    "DEM for the next step).");
  prm.declare_entry("Maximum corrections",
                    std::to_string(a.maximum_corrections),
                    Integer(1, 1000),
                    "Correction = surrogate: the most DEM runs of a surrogate point per load "
                    "step [-]. After each, Newton converges on the DEM stress plus the "
                    "point's Correction stiffness times the strain since the run, and the "
                    "point runs its DEM again, from its DEM state to the new strain, while "
                    "Newton moved it by more than the correction threshold.");
  prm.declare_entry("Correction threshold",
                    str(a.correction_threshold),
                    Double(0., 1e3),
                    "Correction = surrogate: the move of a corrected point's strain "
                    "increment since its last DEM run, as a fraction of that run's strain, "
                    "above which it runs its DEM again [-]; 0: any move.");
  prm.declare_entry("Correction stiffness",
                    a.correction_tangent ? "tangent" : "secant",
                    Selection("secant|tangent"),
                    "Correction = surrogate: the stiffness of a point's surrogate after each "
                    "DEM run. secant: its secant corrected by the run (Broyden). tangent: the "
                    "run's consistent tangent (the plain coupling's Newton tangent); always "
                    "with Surrogate = tangent.");
  prm.declare_entry("Retry in DEM",
                    a.retry_in_dem ? "true" : "false",
                    Bool(),
                    "Whether a rejected attempt of a load step (a step cut) is retried with "
                    "every point in the DEM (the plain coupling for that step).");
  prm.leave_subsection();
}

DemRveSetup parse_dem_rve_parameters(ParameterHandler &prm,
                                     const double      preparation_pressure,
                                     const bool        choose_size)
{
  DemRveSetup s;
  prm.enter_subsection("DEM RVE");
  s.preparation.cells                = prm.get_integer("Cells");
  s.preparation.grain_size           = prm.get_double("Grain size");
  s.preparation.seed                 = static_cast<std::uint64_t>(prm.get_integer("Seed"));
  const std::string policy           = prm.get("Seed policy");
  s.preparation.template_pool_size   = static_cast<int>(prm.get_integer("Template pool size"));
  s.preparation.friction             = prm.get_double("Friction");
  s.preparation.preparation_friction = prm.get_double("Preparation friction");
  if (s.preparation.preparation_friction > s.preparation.friction)
    {
      std::ostringstream m;
      m << "subsection 'DEM RVE': entry 'Preparation friction' = "
        << s.preparation.preparation_friction << " is outside 0..." << s.preparation.friction
        << " (at most entry 'Friction')";
      throw std::runtime_error(m.str());
    }
  s.template_cache       = prm.get("Template cache");
  s.target_scatter       = prm.get_double("Target scatter");
  s.scatter_table        = prm.get("Scatter table");
  const std::string zone = prm.get("Weak zone");
  if (zone.find_first_not_of(" \t") != std::string::npos)
    {
      std::vector<double> v;
      std::istringstream  in(zone);
      std::string         item;
      while (std::getline(in, item, ','))
        {
          double x = 0;
          if (!parse_number(item, x))
            {
              v.clear();
              break;
            }
          v.push_back(x);
        }
      if (v.size() != 4)
        throw std::runtime_error("subsection 'DEM RVE': entry 'Weak zone' = '" + zone +
                                 "' is not 'x0, y0, x1, y1' (four numbers in m, x0 < x1, "
                                 "y0 < y1)");
      WeakZone w;
      w.x0 = v[0], w.y0 = v[1], w.x1 = v[2], w.y1 = v[3];
      w.friction = prm.get_double("Weak zone friction");
      try
        {
          w.validate(s.preparation.friction);
        }
      catch (const dem::ParameterError &e)
        {
          throw std::runtime_error("subsection 'DEM RVE': entry 'Weak zone' = '" + zone +
                                   "': " + e.what());
        }
      s.weak_zone = w;
    }
  const std::string protocol = prm.get("Update protocol");
  s.material.use_protocol    = protocol != "legacy";
  if (s.material.use_protocol)
    s.material.protocol = dem::protocol_preset(protocol);
  try
    {
      dem::UpdateProtocol &pr       = s.material.protocol;
      bool                 override = false;
      const auto           number   = [&](const char *entry, double &value) {
        const std::string text = prm.get(entry);
        if (text.find_first_not_of(" \t") == std::string::npos)
          return;
        if (!parse_number(text, value))
          throw dem::ParameterError(std::string("DEM RVE/") + entry + " = '" + text +
                                    "' is not a number");
        override = true;
      };
      number("Protocol dt fraction", pr.dt_fraction);
      number("Protocol inertial number", pr.inertial_number);
      number("Protocol stress tolerance", pr.stress_tolerance);
      number("Protocol force tolerance", pr.force_tolerance);
      double max_steps = static_cast<double>(pr.max_steps);
      number("Protocol maximum steps", max_steps);
      pr.max_steps     = static_cast<long>(max_steps);
      double sub_ramps = static_cast<double>(pr.max_sub_ramps);
      number("Protocol maximum sub-ramps", sub_ramps);
      if (sub_ramps != std::floor(sub_ramps))
        throw dem::ParameterError(
            "DEM RVE/Protocol maximum sub-ramps = " + prm.get("Protocol maximum sub-ramps") +
            " is not a whole number, allowed [1, 1e6]");
      pr.max_sub_ramps = static_cast<long>(sub_ramps);
      if (prm.get("Protocol integrator") != "preset")
        {
          pr.integrator = prm.get("Protocol integrator");
          override      = true;
        }
      if (prm.get("Protocol clip") != "preset")
        {
          pr.clip  = prm.get("Protocol clip");
          override = true;
        }
      if (prm.get("Protocol relaxation") != "preset")
        {
          pr.scheme = dem::parse_relaxation_scheme("DEM RVE/Protocol relaxation",
                                                   prm.get("Protocol relaxation"));
          override  = true;
        }
      if (override && !s.material.use_protocol)
        throw dem::ParameterError("DEM RVE/Protocol ... entries apply to Update protocol = fast "
                                  "or accurate, not to legacy");
      pr.validate();
    }
  catch (const dem::ParameterError &e)
    {
      throw std::runtime_error(std::string("subsection 'DEM RVE': ") + e.what());
    }
  s.material.strain_rate                     = prm.get_double("Strain rate");
  s.material.minimum_ramp_time               = prm.get_double("Minimum ramp time");
  s.relative_stress_scale                    = prm.get_double("Relaxation stress scale");
  s.material.relaxation.kinetic_tolerance    = prm.get_double("Kinetic tolerance");
  s.material.relaxation.unbalanced_tolerance = prm.get_double("Unbalanced force tolerance");
  s.material.relaxation.check_interval       = prm.get_integer("Check interval");
  s.material.relaxation.max_steps            = prm.get_integer("Maximum steps");
  s.material.tangent_method =
      dem::parse_tangent_method("DEM RVE/Tangent method", prm.get("Tangent method"));
  s.material.probe_scheme =
      prm.get("Probe scheme") == "central" ? ProbeScheme::central : ProbeScheme::forward;
  s.material.probe_size = prm.get_double("Probe size");
  s.material.noise_sample_interval =
      static_cast<unsigned int>(prm.get_integer("Noise sample interval"));
  s.material.initial_stress_tolerance = prm.get_double("Initial stress tolerance");
  prm.leave_subsection();

  prm.enter_subsection("Adaptivity");
  if (prm.get("Model") == "adaptive")
    {
      AdaptivityParameters a;
      a.tolerance                  = prm.get_double("Tolerance");
      a.audit_fraction             = prm.get_double("Audit fraction");
      a.stress_floor               = prm.get_double("Stress floor");
      a.yield_stress_ratio         = prm.get_double("Yield stress ratio");
      a.maximum_skipped_strain     = prm.get_double("Maximum skipped strain");
      a.entry_steps                = static_cast<unsigned int>(prm.get_integer("Entry steps"));
      const std::string surrogate  = prm.get("Surrogate");
      a.surrogate                  = surrogate == "elastic"   ? SurrogateKind::elastic
                                     : surrogate == "tangent" ? SurrogateKind::tangent
                                                              : SurrogateKind::secant;
      a.minimum_direction_cosine   = prm.get_double("Minimum direction cosine");
      const std::string correction = prm.get("Correction");
      a.correction                 = correction == "surrogate" ? Correction::surrogate
                                     : correction == "dem"     ? Correction::dem
                                                               : Correction::none;
      a.maximum_corrections  = static_cast<unsigned int>(prm.get_integer("Maximum corrections"));
      a.correction_threshold = prm.get_double("Correction threshold");
      a.retry_in_dem         = prm.get_bool("Retry in DEM");
      a.correction_tangent   = prm.get("Correction stiffness") == "tangent";
      try
        {
          a.validate();
        }
      catch (const dem::ParameterError &e)
        {
          prm.leave_subsection();
          throw std::runtime_error(std::string("subsection 'Adaptivity': ") + e.what());
        }
      s.adaptivity = a;
    }
  prm.leave_subsection();

  s.preparation.seed_policy = policy == "per point"       ? SeedPolicy::per_point
                              : policy == "template pool" ? SeedPolicy::template_pool
                                                          : SeedPolicy::shared_template;

  if (!(preparation_pressure > 0))
    throw std::runtime_error("the DEM RVE is prepared at the problem's initial pressure: entry "
                             "'Loading/Initial pressure' = " +
                             std::to_string(preparation_pressure) + " must be > 0");
  s.preparation.pressure             = preparation_pressure;
  s.material.relaxation.stress_scale = s.relative_stress_scale * preparation_pressure;
  try
    {
      s.preparation.validate();
      s.material.validate();
    }
  catch (const dem::ParameterError &e)
    {
      throw std::runtime_error(std::string("subsection 'DEM RVE': ") + e.what());
    }
  const bool no_table = s.scatter_table.find_first_not_of(" \t") == std::string::npos;
  if (s.target_scatter > 0 && choose_size)
    {
      if (no_table)
        throw std::runtime_error(
            "subsection 'DEM RVE': entry 'Target scatter' = " + std::to_string(s.target_scatter) +
            " needs entry 'Scatter table' (the summary.json of fedem "
            "size-scatter), which is empty");
      const SizeChoice c  = choose_rve_size(read_size_scatter(s.scatter_table),
                                           s.target_scatter,
                                           size_scatter_conditions(s),
                                           s.scatter_table);
      s.preparation.cells = c.cells;
      s.size_choice       = c.text;
      s.size_scatter      = c.scatter;
    }
  else if (s.target_scatter == 0 && !no_table)
    throw std::runtime_error("subsection 'DEM RVE': entry 'Scatter table' = '" + s.scatter_table +
                             "' is read only with 'Target scatter' > 0, which is 0 (allowed: "
                             "an empty table, or a target in (0, 1])");
  return s;
}

std::uint64_t point_seed(const std::uint64_t base_seed, const std::uint64_t point_key)
{
  // splitmix64 finaliser of base + (key + 1) golden-ratio increments (odd: one-to-one in key)
  std::uint64_t z = base_seed + 0x9e3779b97f4a7c15ull * (point_key + 1);
  z               = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z               = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

int pool_index(const std::uint64_t point_key, const int pool_size)
{
  if (pool_size < 1)
    throw std::invalid_argument("pool_index: pool size " + std::to_string(pool_size) +
                                " is out of range: allowed at least 1");
  return static_cast<int>(point_seed(0, point_key) % static_cast<std::uint64_t>(pool_size));
}

namespace
{
/// Templates of a pool, each prepared by the first thread that needs it.
struct TemplatePool
{
  explicit TemplatePool(const RvePreparationParameters &p)
      : parameters(p), prepared(new std::once_flag[p.template_pool_size]),
        samples(p.template_pool_size)
  {
  }
  RvePreparationParameters                        parameters;
  std::unique_ptr<std::once_flag[]>               prepared;
  std::vector<std::optional<dem::PreparedSample>> samples;
};
} // namespace

dem::PreparedSample prepare_pool_template(const RvePreparationParameters &p,
                                          const int                       k,
                                          std::string                    *note,
                                          std::uint64_t                  *seed)
{
  std::string failures;
  for (int j = 0; j < pool_template_attempts; ++j)
    {
      RvePreparationParameters q = p;
      q.seed = point_seed(p.seed, static_cast<std::uint64_t>(k + j * p.template_pool_size));
      q.preparation_max_steps = pool_preparation_max_steps;
      try
        {
          dem::PreparedSample s = prepare_rve_template(q);
          if (note)
            *note += failures;
          if (seed)
            *seed = q.seed;
          return s;
        }
      catch (const std::runtime_error &e)
        {
          failures += "template " + std::to_string(k) + ": seed " + std::to_string(q.seed) +
                      " not prepared (" + e.what() + ")\n";
        }
    }
  throw std::runtime_error("DEM RVE template pool: template " + std::to_string(k) + " of " +
                           std::to_string(p.template_pool_size) + " could not be prepared in " +
                           std::to_string(pool_template_attempts) + " attempts:\n" + failures);
}

DemRveMaterial::PointSampler point_sampler(const RvePreparationParameters &p)
{
  p.validate();
  switch (p.seed_policy)
    {
    case SeedPolicy::per_point:
      return [p](const std::uint64_t key) {
        RvePreparationParameters q = p;
        q.seed                     = point_seed(p.seed, key);
        return prepare_rve_template(q);
      };
    case SeedPolicy::template_pool:
      {
        auto pool = std::make_shared<TemplatePool>(p);
        return [pool](const std::uint64_t key) {
          const int k = pool_index(key, pool->parameters.template_pool_size);
          std::call_once(pool->prepared[k], [&pool, k] {
            pool->samples[k] = prepare_pool_template(pool->parameters, k);
          });
          return *pool->samples[k];
        };
      }
    case SeedPolicy::shared_template:
      break;
    }
  throw std::invalid_argument("point_sampler: the shared template has no point sampler");
}

dem::PeriodicPreparationParameters rve_preparation_parameters(const RvePreparationParameters &p)
{
  dem::PeriodicPreparationParameters prep;
  prep.pressure                = p.pressure;
  prep.preparation_friction    = p.preparation_friction;
  prep.relaxation.stress_scale = 1e-2 * p.pressure;
  if (p.preparation_max_steps > 0)
    prep.relaxation.max_steps = p.preparation_max_steps;
  return prep;
}

dem::SimulationParameters rve_simulation_parameters(const RvePreparationParameters &p)
{
  dem::SimulationParameters sim;
  sim.contact.friction = p.friction;
  return sim;
}

dem::PreparedSample prepare_rve_template(const RvePreparationParameters &p)
{
  p.validate();
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = p.cells;
  vp.cell_size            = p.grain_size;
  vp.seed                 = p.seed;
  return dem::prepare_periodic_sample(dem::generate_voronoi_tessellation(vp),
                                      rve_simulation_parameters(p),
                                      rve_preparation_parameters(p));
}

namespace
{
/// Subsections "DEM RVE" and "Adaptivity" for the problem of `run`: the problems the DEM RVE
/// can start (a biaxial test, a weightless footing) and the preparation pressure of each.
DemRveSetup
parse_dem_rve_for_run(ParameterHandler &prm, const fem::RunParameters &run, const bool choose_size)
{
  if (run.problem != "biaxial" && run.problem != "footing")
    throw std::runtime_error("entry 'Problem/Type' = '" + run.problem +
                             "' cannot use 'Material/Type' = 'dem rve'; allowed: biaxial, "
                             "footing");
  // The RVE templates are prepared at one pressure, so every point must start at it: a
  // footing's layer is weightless, its geostatic stress the surcharge (MODEL.md §9).
  if (run.problem == "footing" && run.footing.unit_weight != 0)
    throw std::runtime_error(
        "entry 'Loading/Unit weight' = " + std::to_string(run.footing.unit_weight) +
        " cannot be used with 'Material/Type' = 'dem rve' on a footing: the RVE templates "
        "have one initial stress, so the layer must be weightless (allowed: 0; the "
        "surcharge sets the initial pressure)");
  return parse_dem_rve_parameters(prm,
                                  run.problem == "footing" ? run.footing.surcharge
                                                           : run.biaxial.initial_pressure,
                                  choose_size);
}

class DemRvePlugin final : public fem::MaterialPlugin
{
public:
  explicit DemRvePlugin(std::ostream &log) : log_(log) {}

  std::string type() const override { return "dem rve"; }

  void declare(ParameterHandler &prm) const override { declare_dem_rve_parameters(prm); }

  fem::MaterialFactory parse(ParameterHandler &prm, const fem::RunParameters &run) const override
  {
    const DemRveSetup  s       = parse_dem_rve_for_run(prm, run, true);
    std::ostream      *log     = &log_;
    const unsigned int threads = run.settings.threads > 0
                                     ? run.settings.threads
                                     : std::max(1u, std::thread::hardware_concurrency());
    return [s, log, threads]() -> std::shared_ptr<const fem::Material> {
      const auto t0 = std::chrono::steady_clock::now();
      // with a cache every template is prepared (or read) here; without one the pool's
      // templates are prepared on first use by the material threads (same samples)
      std::optional<RveTemplates> templates;
      if (!s.template_cache.empty())
        templates = load_or_prepare_templates(s.preparation, s.template_cache, threads, *log);
      const dem::PreparedSample sample =
          templates ? templates->prototype : prepare_rve_template(s.preparation);
      auto material = std::make_shared<DemRveMaterial>(sample, s.material);
      material->set_seed(s.preparation.seed,
                         std::string(to_string(s.preparation.seed_policy)) +
                             (s.preparation.seed_policy == SeedPolicy::template_pool
                                  ? " of " + std::to_string(s.preparation.template_pool_size)
                                  : ""));
      if (templates && s.preparation.seed_policy == SeedPolicy::template_pool)
        material->set_point_sampler(pool_sampler(std::move(templates->pool)));
      else if (s.preparation.seed_policy != SeedPolicy::shared_template)
        material->set_point_sampler(point_sampler(s.preparation));
      material->set_weak_zone(s.weak_zone);
      if (!s.size_choice.empty())
        {
          material->set_size_choice(s.size_choice, s.target_scatter, s.size_scatter);
          *log << "DEM RVE size: " << s.size_choice << '\n';
        }
      material->set_fallback_log(log);
      std::shared_ptr<const fem::Material> prototype = material;
      if (s.adaptivity)
        prototype = std::make_shared<AdaptiveRveMaterial>(
            std::make_unique<DemRveMaterial>(*material), *s.adaptivity);
      const fem::Voigt sigma = material->committed_stress();
      *log << "DEM RVE template: " << sample.assembly.n_grains()
           << " grains, e = " << sample.void_ratio << ", coordination " << sample.coordination
           << ", " << sample.steps << " preparation steps, "
           << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
           << " s; stress (" << sigma[0] << ", " << sigma[1] << ", " << sigma[2] << ") Pa; tangent "
           << dem::to_string(s.material.tangent_method)
           << (s.adaptivity ? "; adaptive model choice" : "") << '\n';
      return prototype;
    };
  }

private:
  std::ostream &log_;
};
} // namespace

std::shared_ptr<const fem::MaterialPlugin> dem_rve_material_plugin(std::ostream &log)
{
  return std::make_shared<DemRvePlugin>(log);
}

namespace
{
/// The plugin of read_dem_rve_problem(): reads the DEM RVE's subsections as DemRvePlugin does
/// and keeps the setup; its factory makes no material.
class SetupReader final : public fem::MaterialPlugin
{
public:
  explicit SetupReader(DemRveSetup &setup) : setup_(setup) {}
  std::string type() const override { return "dem rve"; }
  void        declare(ParameterHandler &prm) const override { declare_dem_rve_parameters(prm); }
  fem::MaterialFactory parse(ParameterHandler &prm, const fem::RunParameters &run) const override
  {
    setup_ = parse_dem_rve_for_run(prm, run, false);
    return []() -> std::shared_ptr<const fem::Material> {
      throw std::logic_error("read_dem_rve_problem: its factory makes no material");
    };
  }

private:
  DemRveSetup &setup_;
};
} // namespace

DemRveProblem read_dem_rve_problem(const std::string &prm_file)
{
  DemRveProblem p;
  p.run = fem::read_parameters(prm_file, {std::make_shared<SetupReader>(p.setup)});
  if (p.run.material != "dem rve")
    throw std::runtime_error("'" + prm_file + "': entry 'Material/Type' = '" + p.run.material +
                             "' is not 'dem rve' (the DEM RVE is what is measured)");
  return p;
}

fem::LoadProgramme make_programme_at_material_stress(fem::RunParameters   run,
                                                     const fem::Material &prototype)
{
  if (run.problem != "biaxial" && run.problem != "footing")
    throw std::runtime_error("make_programme_at_material_stress: problem '" + run.problem +
                             "' is neither biaxial nor footing");
  const fem::Voigt sigma0 = prototype.committed_stress();
  if (!(sigma0[0] < 0 && sigma0[1] < 0))
    throw std::runtime_error("make_programme_at_material_stress: the material's initial "
                             "stress is not compressive");
  if (run.problem == "footing")
    {
      if (run.footing.unit_weight != 0)
        throw std::runtime_error("make_programme_at_material_stress: a footing on RVEs of one "
                                 "initial stress needs a weightless layer (unit weight 0)");
      // Surcharge −σ0_yy on the surface and on the footing, K0 = σ0_xx / σ0_yy: the
      // geostatic state of make_footing is σ0 but for its shear.
      run.footing.surcharge                  = -sigma0[1];
      run.footing.earth_pressure_coefficient = sigma0[0] / sigma0[1];
      fem::LoadProgramme programme           = fem::make_footing(run.footing);
      programme.initial_stress = [sigma0](const dealii::Point<2> &) { return sigma0; };
      return programme;
    }
  const bool confinement       = run.biaxial.confinement_steps > 0;
  run.biaxial.initial_pressure = -sigma0[0];
  if (!confinement)
    run.biaxial.confining_pressure = -sigma0[0];
  fem::LoadProgramme programme = fem::make_biaxial(run.biaxial);
  programme.initial_stress     = [sigma0](const dealii::Point<2> &) { return sigma0; };
  return programme;
}
} // namespace coupling
