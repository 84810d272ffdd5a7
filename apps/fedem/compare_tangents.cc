#include "compare_tangents.h"

#include "apps/cli/cli.h"
#include "coupling/dem_rve_material.h"
#include "dem/condensed_tangent.h"
#include "dem/homogenization.h"
#include "dem/rve_analysis.h"
#include "dem/sample_preparation.h"
#include "fem/elastoplastic.h"
#include "fem/fitted_envelope_law.h"
#include "fem/load_programme.h"
#include "fem/response_table.h"
#include "fem/solver.h"
#include "lab/envelope_analysis.h"
#include "util/json_writer.h"

#include <Eigen/LU>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

namespace fedem
{
namespace
{
using rve::UsageError;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split(const std::string &text, char separator)
{
  std::vector<std::string> out;
  std::string              item;
  std::istringstream       in(text);
  while (std::getline(in, item, separator))
    out.push_back(item);
  if (!text.empty() && text.back() == separator)
    out.emplace_back();
  return out;
}

std::string trim(const std::string &s)
{
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void write_vector(util::JsonWriter &j, const Eigen::VectorXd &v)
{
  j.begin_array();
  for (Eigen::Index k = 0; k < v.size(); ++k)
    j.value(v[k]);
  j.end_array();
}

/// Newton iterations of one FE problem.
struct NewtonRecord
{
  bool                      ok = false;
  std::string               status;
  std::vector<unsigned int> iterations; ///< per accepted step
  unsigned int              cuts    = 0;
  double                    seconds = 0;
  unsigned int              total() const
  {
    unsigned int n = 0;
    for (unsigned int k : iterations)
      n += k;
    return n;
  }
};

/// The small FE problem of the comparison: one Q1 element (four quadrature points) of a
/// smooth-platen biaxial test, 5 cm × 5 cm, uniform initial stress σ0 (Voigt, Pa) held on the
/// four sides as the tractions σ0·n (for σ0 = −p0 I the lateral pressure p0), the top
/// shortened by `axial_strain` in `steps` steps; direct solver, Newton tolerance 1e-4 of
/// |f_int| (above the RVE noise, as in the coupling tests).
NewtonRecord run_fe_problem(std::shared_ptr<const fem::Material> material,
                            const dem::Voigt3                   &initial_stress,
                            double                               axial_strain,
                            unsigned int                         steps)
{
  fem::BiaxialSetup b;
  b.width = b.height = 0.05;
  b.cells_x = b.cells_y = 1;
  b.rough_platens       = false;
  b.axial_strain        = axial_strain;
  b.axial_steps         = steps;
  fem::LoadProgramme lp = fem::make_biaxial(b);
  const fem::Voigt   s0({initial_stress[0], initial_stress[1], initial_stress[2]});
  lp.initial_stress    = [s0](const dealii::Point<2> &) { return s0; };
  lp.initial_stress_zz = [s0](const dealii::Point<2> &) { return (s0[0] + s0[1]) / 2; };
  // σ0·n on the sides (boundary ids of make_biaxial: 0 left, 1 right) and its x part on the
  // platens (2 bottom, 3 top), whose y displacement is prescribed; for σ0 = −p0 I this is
  // make_biaxial's lateral pressure
  std::vector<fem::TractionCondition> &tractions = lp.stages.back().tractions;
  tractions.clear();
  auto add = [&tractions](unsigned int id, double tx, double ty) {
    const dealii::Tensor<1, 2> t({tx, ty});
    tractions.push_back({static_cast<dealii::types::boundary_id>(id),
                         [t](const dealii::Point<2> &, double) { return t; }});
  };
  add(0, -s0[0], -s0[2]);
  add(1, s0[0], s0[2]);
  if (s0[2] != 0)
    {
      add(2, -s0[2], 0);
      add(3, s0[2], 0);
    }
  fem::SolverSettings s;
  s.degree                    = 1;
  s.linear_solver             = fem::LinearSolverType::direct;
  s.newton_tolerance          = 1e-4;
  s.newton_absolute_tolerance = 1e-6;
  s.threads                   = 1;
  s.verbose                   = false;
  std::ostringstream     log;
  const auto             t0 = std::chrono::steady_clock::now();
  fem::QuasiStaticSolver solver(MPI_COMM_WORLD, s, lp, material, log);
  const fem::RunSummary  r = solver.run();
  NewtonRecord           out;
  out.seconds = seconds_since(t0);
  out.ok      = r.ok;
  out.status  = r.status;
  for (const fem::StepRecord &step : r.steps)
    {
      out.iterations.push_back(step.newton_iterations);
      out.cuts += step.cuts;
    }
  return out;
}

/// Thesis-style stress of a Voigt stress: (p, q), compression positive, 1 = y.
Eigen::Vector2d thesis_stress(const dem::Voigt3 &s)
{
  return Eigen::Vector2d(-(s[1] + s[0]) / 2, -(s[1] - s[0]) / 2);
}

/// Whether option --`name` appears on the command line (as "--name" or "--name=value").
bool given(const std::vector<std::string> &args, const std::string &name)
{
  for (const std::string &a : args)
    if (a == "--" + name || a.rfind("--" + name + "=", 0) == 0)
      return true;
  return false;
}

/// The committed RVE state of one point of a `fedem run` checkpoint.
struct CheckpointPointInfo
{
  dem::PeriodicRveState state;
  long long             point    = 0; ///< K, global numbering
  unsigned int          n_points = 0; ///< quadrature points of the checkpoint
  unsigned int          step     = 0; ///< accepted steps before the checkpoint
  fem::Voigt            strain;       ///< the point's committed FE strain [-]
};

/// Reads point K of checkpoint `path` through fem::read_checkpoint and
/// coupling::DemRveMaterial::read_committed_state; throws UsageError naming --checkpoint
/// (missing, damaged, no DEM RVE states) or --point (out of range).
CheckpointPointInfo read_checkpoint_point(const std::string &path, long long point)
{
  if (!std::filesystem::exists(path))
    throw UsageError("argument --checkpoint: " + path + " does not exist");
  fem::CheckpointContents c;
  try
    {
      c = fem::read_checkpoint(path);
    }
  catch (const std::runtime_error &e)
    {
      throw UsageError(std::string("argument --checkpoint: ") + e.what());
    }
  if (c.material != "dem_rve")
    throw UsageError("argument --checkpoint: " + path + " holds states of material '" + c.material +
                     "', not DEM RVE states (material dem_rve)");
  if (point < 0 || point >= static_cast<long long>(c.points.size()))
    throw UsageError("argument --point = " + std::to_string(point) + ": allowed 0 to " +
                     std::to_string(static_cast<long long>(c.points.size()) - 1) + " (" + path +
                     " holds " + std::to_string(c.points.size()) + " quadrature points)");
  const fem::CheckpointPoint &q = c.points[static_cast<std::size_t>(point)];
  try
    {
      return {coupling::DemRveMaterial::read_committed_state(q.material_state),
              point,
              static_cast<unsigned int>(c.points.size()),
              c.step,
              q.strain};
    }
  catch (const std::runtime_error &e)
    {
      throw UsageError("argument --checkpoint: point " + std::to_string(point) + ": " + e.what());
    }
}
} // namespace

Eigen::Vector2d voigt_strain_response(const dem::Matrix3 &tangent, const Eigen::Vector2d &dsigma)
{
  const double                      dp = dsigma[0], dq = dsigma[1];
  const Eigen::Vector2d             ds(-(dp - dq), -(dp + dq)); // (dσ_xx, dσ_yy)
  const Eigen::Matrix2d             block = tangent.topLeftCorner<2, 2>();
  Eigen::FullPivLU<Eigen::Matrix2d> lu(block);
  if (!lu.isInvertible())
    return Eigen::Vector2d(nan, nan);
  const Eigen::Vector2d de = lu.solve(ds); // (dε_xx, dε_yy)
  return Eigen::Vector2d(-(de[0] + de[1]), -(de[1] - de[0]));
}

EnvelopeFits read_envelope_fits(const std::string &filename)
{
  std::ifstream in(filename);
  if (!in)
    throw std::runtime_error(filename + ": cannot be read");
  std::string                line;
  std::map<std::string, int> column;
  int                        line_number = 0;
  EnvelopeFits               fits;
  while (std::getline(in, line))
    {
      ++line_number;
      const std::string t = trim(line);
      if (t.empty() || t[0] == '#')
        continue;
      const std::vector<std::string> fields = split(t, ',');
      if (column.empty())
        {
          for (std::size_t k = 0; k < fields.size(); ++k)
            column[trim(fields[k])] = static_cast<int>(k);
          for (const char *name : {"law",
                                   "E_Pa",
                                   "nu",
                                   "alpha",
                                   "phi_deg",
                                   "psi_deg",
                                   "h_Pa",
                                   "M11",
                                   "M12",
                                   "M21",
                                   "M22",
                                   "m1",
                                   "m2",
                                   "residual"})
            if (!column.count(name))
              throw std::runtime_error(filename + ":" + std::to_string(line_number) +
                                       ": header has no column '" + name + "'");
          continue;
        }
      auto number = [&](const char *name) {
        const std::size_t k = static_cast<std::size_t>(column.at(name));
        const std::string f = k < fields.size() ? trim(fields[k]) : std::string();
        if (f.empty() || f == "nan" || f == "NaN")
          return nan;
        char        *end = nullptr;
        const double v   = std::strtod(f.c_str(), &end);
        if (end != f.c_str() + f.size())
          throw std::runtime_error(filename + ":" + std::to_string(line_number) + ": column " +
                                   name + " = '" + f + "' is not a number");
        return v;
      };
      EnvelopeFit fit;
      fit.youngs_modulus      = number("E_Pa");
      fit.poisson_ratio       = number("nu");
      fit.coupling            = number("alpha");
      fit.yield_direction_deg = number("phi_deg");
      fit.flow_direction_deg  = number("psi_deg");
      fit.plastic_modulus     = number("h_Pa");
      fit.linear << number("M11"), number("M12"), number("M21"), number("M22");
      fit.shift << number("m1"), number("m2");
      fit.residual          = number("residual");
      const std::string law = trim(fields.at(static_cast<std::size_t>(column.at("law"))));
      if (law == "elastoplastic")
        fits.elastoplastic = fit;
      else if (law == "hypoplastic")
        fits.hypoplastic = fit;
    }
  if (column.empty())
    throw std::runtime_error(filename + ": no header line");
  return fits;
}

int compare_tangents_command(const std::vector<std::string> &args)
{
  try
    {
      rve::ArgumentParser p(
          "fedem compare-tangents",
          "At one periodic RVE state (a sample prepared by the periodic route of MODEL.md §5,\n"
          "optionally strained first, or with --checkpoint FILE --point K the committed RVE of\n"
          "quadrature point K of a `fedem run` checkpoint), computes the probe, condensed and "
          "elastic (mu = inf)\n"
          "tangents of MODEL.md §9, compares them with each other and, with --envelope, with\n"
          "the fitted elasto-plastic and hypoplastic laws of `rve envelope` (DIR/fits.csv),\n"
          "per loading direction in the (dp, dq) plane; and counts the Newton iterations each\n"
          "tangent needs in one Q1 element of a biaxial test. Writes OUT/summary.json,\n"
          "OUT/direction_response.csv and, with matplotlib, OUT/tangents.png. Voigt order\n"
          "(xx, yy, xy), tension positive; thesis quantities compression positive, 1 = y.\n"
          "Points K are numbered as in the run's per-point output (points_*.vtu, points.h5):\n"
          "rank-major, cell order within a rank, quadrature order within a cell.");
      p.add_int("cells", "grains along each side of the RVE", 5);
      p.add_uint64("seed", "seed of the Voronoi tessellation", 1);
      p.add_double("shrink",
                   "grain shrink factor of the preparation (0.6: the coupling's "
                   "periodic route; 1: the perfect packing of `rve envelope`, so that "
                   "its fits belong to the same sample)",
                   0.6);
      p.add_double("p0", "confining pressure of the preparation [Pa]", 160e3);
      p.add_string(
          "strain", "total strain 'exx,eyy,gxy' applied before the comparison", std::string());
      p.add_string("checkpoint",
                   "HDF5 checkpoint of `fedem run` with DEM RVE states (excludes --cells, "
                   "--seed, --p0, --strain)",
                   std::string());
      p.add_optional_int("point", "quadrature point K of --checkpoint (global numbering)");
      p.add_string(
          "envelope", "directory of `rve envelope` on the same sample (fits.csv)", std::string());
      p.add_int("directions", "loading directions in the (dp, dq) plane", 36);
      p.add_double("probe-size", "probe size h of the probe tangents [-]", 1e-5);
      p.add_double("fe-strain", "axial strain of the FE problem [-]", 2.5e-4);
      p.add_int("fe-steps", "load steps of the FE problem", 1);
      p.add_flag("no-fe", "skip the FE problem (no Newton iterations)");
      p.add_flag("no-plot", "do not call scripts/plot_tangents.py");
      p.add_string("out", "output directory (created if missing)", std::string("compare_tangents"));
      if (!p.parse(args))
        return 0;

      const std::string checkpoint      = p.get_string("checkpoint");
      const bool        from_checkpoint = !checkpoint.empty();
      if (from_checkpoint)
        {
          for (const char *excluded : {"cells", "seed", "p0", "strain", "shrink"})
            if (given(args, excluded))
              throw UsageError(std::string("argument --") + excluded +
                               ": not allowed with --checkpoint (the state comes from the "
                               "checkpoint)");
          if (!p.has("point"))
            throw UsageError("argument --point: required with --checkpoint");
        }
      else if (p.has("point"))
        throw UsageError("argument --point: only with --checkpoint");
      const long long cells = p.get_int("cells");
      if (cells < 3 || cells > 100)
        throw UsageError("argument --cells = " + std::to_string(cells) + ": allowed 3 to 100");
      double p0 = p.get_double("p0");
      if (!(p0 > 0 && p0 <= 1e9))
        throw UsageError("argument --p0 = " + std::to_string(p0) + ": allowed (0, 1e9] Pa");
      const long long n_directions = p.get_int("directions");
      if (n_directions < 4 || n_directions > 3600)
        throw UsageError("argument --directions = " + std::to_string(n_directions) +
                         ": allowed 4 to 3600");
      const double fe_strain = p.get_double("fe-strain");
      if (!(fe_strain > 0 && fe_strain <= 0.05))
        throw UsageError("argument --fe-strain = " + std::to_string(fe_strain) +
                         ": allowed (0, 0.05]");
      const long long fe_steps = p.get_int("fe-steps");
      if (fe_steps < 1 || fe_steps > 100)
        throw UsageError("argument --fe-steps = " + std::to_string(fe_steps) +
                         ": allowed 1 to 100");
      dem::RveUpdateParameters up;
      up.probe_size = p.get_double("probe-size");
      try
        {
          up.validate();
        }
      catch (const dem::ParameterError &e)
        {
          throw UsageError(std::string("argument --probe-size: ") + e.what());
        }
      dem::Voigt3 strain   = dem::Voigt3::Zero();
      const bool  strained = !p.get_string("strain").empty();
      if (strained)
        {
          const std::vector<std::string> parts = split(p.get_string("strain"), ',');
          if (parts.size() != 3)
            throw UsageError("argument --strain = '" + p.get_string("strain") +
                             "': expected three numbers exx,eyy,gxy");
          for (int c = 0; c < 3; ++c)
            strain[c] = rve::parse_double("--strain", trim(parts[c]));
          if (strain.cwiseAbs().maxCoeff() > 0.05)
            throw UsageError("argument --strain: components beyond 0.05 are not small strains");
        }
      EnvelopeFits fits;
      const bool   with_envelope = !p.get_string("envelope").empty();
      if (with_envelope)
        {
          const std::filesystem::path f =
              std::filesystem::path(p.get_string("envelope")) / "fits.csv";
          if (!std::filesystem::exists(f))
            throw UsageError("argument --envelope: " + f.string() + " does not exist");
          try
            {
              fits = read_envelope_fits(f.string());
            }
          catch (const std::runtime_error &e)
            {
              throw UsageError(std::string("argument --envelope: ") + e.what());
            }
        }
      const std::filesystem::path dir = p.get_string("out");
      std::filesystem::create_directories(dir);

      // --- the RVE state ------------------------------------------------------------
      dem::VoronoiParameters vp;
      vp.cells_x = vp.cells_y = static_cast<int>(cells);
      vp.seed                 = p.get_uint64("seed");
      std::optional<dem::PreparedSample> sample;
      std::optional<CheckpointPointInfo> point_info;
      if (from_checkpoint)
        {
          point_info.emplace(read_checkpoint_point(checkpoint, p.get_int("point")));
          p0 = thesis_stress(point_info->state.stress)[0];
          if (!(p0 > 0))
            {
              std::cerr << "fedem compare-tangents: point " << point_info->point
                        << " of the checkpoint has p = " << p0 << " Pa, not compressive\n";
              return 1;
            }
          std::cerr << "fedem compare-tangents: point " << point_info->point << " of " << checkpoint
                    << " (step " << point_info->step << ", p = " << p0 << " Pa)\n";
        }
      else
        {
          dem::PeriodicPreparationParameters prep;
          prep.pressure      = p0;
          prep.shrink_factor = p.get_double("shrink");
          if (!(prep.shrink_factor > 0 && prep.shrink_factor <= 1))
            throw rve::UsageError("argument --shrink: " + std::to_string(prep.shrink_factor) +
                                  " is outside the allowed range (0, 1]");
          if (prep.shrink_factor >= 1.0)
            {
              // The perfect packing exactly as `rve envelope` prepares it (envelope_experiment.cc).
              prep.rotation_disorder = 0.0;
              prep.seed              = vp.seed;
            }
          std::cerr << "fedem compare-tangents: preparing " << cells << "x" << cells << " RVE at "
                    << p0 << " Pa\n";
          sample = dem::prepare_periodic_sample(
              dem::generate_voronoi_tessellation(vp), dem::SimulationParameters(), prep);
        }
      up.relaxation.stress_scale = 1e-4 * p0;
      dem::PeriodicRveState state =
          point_info ? point_info->state : dem::initial_rve_state(*sample);
      if (strained)
        {
          const dem::RveUpdateResult r =
              dem::deform_rve(up, state, strain, dem::rve_ramp_time(up, strain));
          if (r.status != dem::RveStatus::ok)
            {
              std::cerr << "fedem compare-tangents: --strain: " << r.message << '\n';
              return 1;
            }
        }

      // --- the DEM tangents ---------------------------------------------------------
      std::cerr << "fedem compare-tangents: tangents\n";
      dem::Matrix3               probe, condensed, elastic, condensed_elastic;
      auto                       t0                  = std::chrono::steady_clock::now();
      const dem::RveUpdateResult rp                  = dem::probe_rve_tangent(up, state, probe);
      const double               t_probe             = seconds_since(t0);
      t0                                             = std::chrono::steady_clock::now();
      const dem::RveUpdateResult re                  = dem::elastic_rve_tangent(up, state, elastic);
      const double               t_elastic           = seconds_since(t0);
      t0                                             = std::chrono::steady_clock::now();
      const dem::CondensedTangentResult cc           = dem::condensed_tangent(state);
      const double                      t_condensed  = seconds_since(t0);
      dem::PeriodicRveState             frictionless = state;
      {
        dem::SimulationParameters sp = frictionless.assembly.parameters();
        sp.contact.friction          = std::numeric_limits<double>::infinity();
        frictionless.assembly.set_parameters(sp);
      }
      t0                                                    = std::chrono::steady_clock::now();
      const dem::CondensedTangentResult ce                  = dem::condensed_tangent(frictionless);
      const double                      t_condensed_elastic = seconds_since(t0);
      for (const dem::RveUpdateResult *r : {&rp, &re})
        if (r->status != dem::RveStatus::ok)
          {
            std::cerr << "fedem compare-tangents: probe tangent: " << r->message << '\n';
            return 1;
          }
      // The condensed tangent as the FE coupling uses it: the probe tangent when singular.
      condensed         = cc.ok ? cc.tangent : probe;
      condensed_elastic = ce.ok ? ce.tangent : elastic;

      // --- per loading direction ----------------------------------------------------
      const double dsigma = 1e-4 * p0;
      std::vector<std::pair<std::string, std::function<Eigen::Vector2d(const Eigen::Vector2d &)>>>
          operators = {
              {"probe", [&](const Eigen::Vector2d &d) { return voigt_strain_response(probe, d); }},
              {"condensed",
               [&](const Eigen::Vector2d &d) { return voigt_strain_response(condensed, d); }},
              {"elastic",
               [&](const Eigen::Vector2d &d) { return voigt_strain_response(elastic, d); }},
              {"condensed_elastic", [&](const Eigen::Vector2d &d) {
                 return voigt_strain_response(condensed_elastic, d);
               }}};
      rve::ElastoPlasticLaw ep;
      rve::HypoplasticLaw   hp;
      if (fits.elastoplastic)
        {
          const EnvelopeFit &f      = *fits.elastoplastic;
          ep.elastic.youngs_modulus = f.youngs_modulus;
          ep.elastic.poisson_ratio  = f.poisson_ratio;
          ep.elastic.coupling       = f.coupling;
          ep.flow.yield_direction   = f.yield_direction_deg * M_PI / 180;
          ep.flow.flow_direction    = f.flow_direction_deg * M_PI / 180;
          ep.flow.plastic_modulus   = f.plastic_modulus;
          operators.emplace_back("elastoplastic",
                                 [&](const Eigen::Vector2d &d) { return ep.strain(d); });
        }
      if (fits.hypoplastic)
        {
          hp.linear = fits.hypoplastic->linear;
          hp.shift  = fits.hypoplastic->shift;
          operators.emplace_back("hypoplastic",
                                 [&](const Eigen::Vector2d &d) { return hp.strain(d); });
        }
      const std::vector<double> theta = rve::uniform_directions(static_cast<int>(n_directions));
      std::vector<std::vector<Eigen::Vector2d>> response(operators.size());
      for (std::size_t o = 0; o < operators.size(); ++o)
        for (double t : theta)
          response[o].push_back(
              operators[o].second(dsigma * Eigen::Vector2d(std::cos(t), std::sin(t))));
      // sqrt(Σ_θ |dε_a − dε_b|² / Σ_θ |dε_b|²), the normalised residual of the envelope fits.
      auto direction_difference = [&](std::size_t a, std::size_t b) {
        double num = 0, den = 0;
        for (std::size_t k = 0; k < theta.size(); ++k)
          {
            num += (response[a][k] - response[b][k]).squaredNorm();
            den += response[b][k].squaredNorm();
          }
        return den > 0 ? std::sqrt(num / den) : nan;
      };

      // --- Newton iterations in the same FE problem -----------------------------------
      std::vector<std::pair<std::string, NewtonRecord>> newton;
      std::string hypoplastic_not_run; ///< why the fitted hypoplastic law was not run
      // the FE problem starts from the prepared sample (isotropic) or the checkpoint's state
      const dem::Voigt3 fe_initial_stress =
          point_info ? point_info->state.stress : dem::Voigt3(-p0, -p0, 0);
      if (!p.get_flag("no-fe"))
        {
          for (dem::TangentMethod m : {dem::TangentMethod::probe,
                                       dem::TangentMethod::condensed,
                                       dem::TangentMethod::elastic})
            {
              std::cerr << "fedem compare-tangents: FE problem with the " << dem::to_string(m)
                        << " tangent\n";
              coupling::DemRveParameters cp;
              static_cast<dem::RveUpdateParameters &>(cp) = up;
              cp.tangent_method                           = m;
              newton.emplace_back(
                  dem::to_string(m),
                  run_fe_problem(
                      point_info ? std::make_shared<coupling::DemRveMaterial>(point_info->state, cp)
                                 : std::make_shared<coupling::DemRveMaterial>(*sample, cp),
                      fe_initial_stress,
                      fe_strain,
                      static_cast<unsigned>(fe_steps)));
            }
          if (fits.elastoplastic)
            {
              const EnvelopeFit            &f  = *fits.elastoplastic;
              const Eigen::Vector2d         pq = thesis_stress(state.stress);
              const fem::ResponseTable::Row row{pq[0],
                                                pq[1] / pq[0],
                                                f.youngs_modulus,
                                                f.poisson_ratio,
                                                f.coupling,
                                                f.yield_direction_deg,
                                                f.flow_direction_deg,
                                                f.plastic_modulus};
              std::cerr
                  << "fedem compare-tangents: FE problem with the fitted elasto-plastic law\n";
              auto table = std::make_shared<const fem::ResponseTable>(
                  std::vector<fem::ResponseTable::Row>{row});
              newton.emplace_back("elastoplastic",
                                  run_fe_problem(std::make_shared<fem::Elastoplastic>(table),
                                                 fe_initial_stress,
                                                 fe_strain,
                                                 static_cast<unsigned>(fe_steps)));
            }
          if (fits.hypoplastic)
            {
              fem::FittedEnvelopeParameters fp;
              for (unsigned int r = 0; r < 2; ++r)
                {
                  fp.shift[r] = fits.hypoplastic->shift[r];
                  for (unsigned int c = 0; c < 2; ++c)
                    fp.linear[r][c] = fits.hypoplastic->linear(r, c);
                }
              try
                {
                  auto law = std::make_shared<fem::FittedEnvelopeLaw>(fp);
                  std::cerr
                      << "fedem compare-tangents: FE problem with the fitted hypoplastic law\n";
                  newton.emplace_back(
                      "hypoplastic",
                      run_fe_problem(
                          law, fe_initial_stress, fe_strain, static_cast<unsigned>(fe_steps)));
                }
              catch (const std::invalid_argument &e)
                {
                  hypoplastic_not_run = std::string("not run: ") + e.what();
                  std::cerr << "fedem compare-tangents: fitted hypoplastic law "
                            << hypoplastic_not_run << '\n';
                }
            }
        }

      // --- outputs --------------------------------------------------------------------
      {
        std::ofstream csv(dir / "direction_response.csv");
        csv << "# strain response (de, dgamma) to (dp, dq) = |dsigma| (cos theta, sin theta); "
               "compression positive, 1 = axial = y\n"
            << "theta_deg,dp_Pa,dq_Pa";
        for (const auto &o : operators)
          csv << ',' << o.first << "_de," << o.first << "_dgamma";
        csv << '\n';
        csv.precision(10);
        for (std::size_t k = 0; k < theta.size(); ++k)
          {
            csv << theta[k] * 180 / M_PI << ',' << dsigma * std::cos(theta[k]) << ','
                << dsigma * std::sin(theta[k]);
            for (std::size_t o = 0; o < operators.size(); ++o)
              csv << ',' << response[o][k][0] << ',' << response[o][k][1];
            csv << '\n';
          }
      }
      std::ostringstream json;
      util::JsonWriter   j(json);
      j.begin_object();
      j.field("program", "fedem compare-tangents");
      j.field("sign_convention",
              "tangents: Voigt (exx, eyy, gxy = 2 exy) -> (sxx, syy, sxy), tension positive, Pa; "
              "directions: (dp, dq) and (de, dgamma) compression positive, 1 = axial = y");
      j.key("state");
      j.begin_object();
      if (point_info)
        {
          j.field("checkpoint", checkpoint);
          j.field("point", point_info->point);
          j.field("checkpoint_points", point_info->n_points);
          j.field("checkpoint_step", point_info->step);
          j.key("fe_strain");
          write_vector(
              j,
              Eigen::Vector3d(point_info->strain[0], point_info->strain[1], point_info->strain[2]));
        }
      else
        {
          j.field("cells", static_cast<long long>(cells));
          j.field("seed", static_cast<unsigned long long>(vp.seed));
          j.field("shrink_factor",
                  point_info ? std::numeric_limits<double>::quiet_NaN() : p.get_double("shrink"));
        }
      j.field("p0_Pa", p0);
      j.field("grains", state.assembly.n_grains());
      j.field("contacts", static_cast<long>(state.assembly.contacts().size()));
      j.field("sliding_fraction", dem::sliding_fraction(state.assembly));
      j.field("void_ratio", dem::cell_void_ratio(state.assembly).void_ratio);
      j.key("strain");
      write_vector(j, state.strain);
      j.key("stress_Pa");
      write_vector(j, state.stress);
      const Eigen::Vector2d pq = thesis_stress(state.stress);
      j.field("p_Pa", pq[0]);
      j.field("q_Pa", pq[1]);
      j.end_object();

      j.key("tangents");
      j.begin_object();
      j.key("probe");
      j.matrix(probe);
      j.key("condensed");
      j.matrix(condensed);
      j.key("elastic");
      j.matrix(elastic);
      j.key("condensed_elastic");
      j.matrix(condensed_elastic);
      j.key("affine");
      j.matrix(cc.affine);
      j.end_object();
      j.key("condensed");
      j.begin_object();
      j.field("ok", cc.ok);
      j.field("message", cc.ok ? std::string() : cc.message + "; probe tangent used");
      j.field("grains", cc.n_grains);
      j.field("rattlers", cc.n_rattlers);
      j.field("contacts", cc.n_contacts);
      j.field("sliding_contacts", cc.n_sliding);
      j.field("reciprocal_condition", cc.reciprocal_condition);
      j.field("elastic_ok", ce.ok);
      j.field("elastic_message",
              ce.ok ? std::string() : ce.message + "; elastic probe tangent used");
      j.end_object();
      j.key("tangent_times_us");
      j.begin_object();
      j.field("probe", 1e6 * t_probe);
      j.field("condensed", 1e6 * t_condensed);
      j.field("elastic", 1e6 * t_elastic);
      j.field("condensed_elastic", 1e6 * t_condensed_elastic);
      j.end_object();
      j.key("probe_steps");
      j.begin_object();
      j.field("probe", rp.steps);
      j.field("elastic", re.steps);
      j.end_object();
      j.key("frobenius_differences");
      j.begin_object();
      j.field("condensed_vs_probe", dem::relative_frobenius_difference(condensed, probe));
      j.field("elastic_vs_probe", dem::relative_frobenius_difference(elastic, probe));
      j.field("condensed_vs_elastic", dem::relative_frobenius_difference(condensed, elastic));
      j.field("condensed_elastic_vs_elastic",
              dem::relative_frobenius_difference(condensed_elastic, elastic));
      j.field("affine_vs_elastic", dem::relative_frobenius_difference(cc.affine, elastic));
      j.end_object();

      j.key("fits");
      j.begin_object();
      for (const auto &[name, fit] : {std::make_pair("elastoplastic", fits.elastoplastic),
                                      std::make_pair("hypoplastic", fits.hypoplastic)})
        {
          j.key(name);
          if (!fit)
            {
              j.null();
              continue;
            }
          j.begin_object();
          j.field("E_Pa", fit->youngs_modulus);
          j.field("nu", fit->poisson_ratio);
          j.field("alpha", fit->coupling);
          j.field("phi_deg", fit->yield_direction_deg);
          j.field("psi_deg", fit->flow_direction_deg);
          j.field("h_Pa", fit->plastic_modulus);
          j.key("M_per_Pa");
          j.begin_array();
          for (int r = 0; r < 2; ++r)
            write_vector(j, fit->linear.row(r).transpose());
          j.end_array();
          j.key("m_per_Pa");
          write_vector(j, fit->shift);
          j.field("residual", fit->residual);
          j.end_object();
        }
      j.end_object();

      j.field("direction_stress_increment_Pa", dsigma);
      j.key("direction_response");
      j.begin_array();
      for (std::size_t k = 0; k < theta.size(); ++k)
        {
          j.begin_object();
          j.field("theta_deg", theta[k] * 180 / M_PI);
          j.field("dp_Pa", dsigma * std::cos(theta[k]));
          j.field("dq_Pa", dsigma * std::sin(theta[k]));
          for (std::size_t o = 0; o < operators.size(); ++o)
            {
              j.key(operators[o].first);
              write_vector(j, response[o][k]);
            }
          j.end_object();
        }
      j.end_array();
      j.key("direction_differences");
      j.begin_object();
      {
        std::map<std::string, std::size_t> index;
        for (std::size_t o = 0; o < operators.size(); ++o)
          index[operators[o].first] = o;
        std::vector<std::pair<std::string, std::string>> pairs = {
            {"condensed", "probe"}, {"elastic", "probe"}, {"condensed_elastic", "elastic"}};
        for (const char *law : {"elastoplastic", "hypoplastic"})
          if (index.count(law))
            for (const char *t : {"probe", "condensed", "elastic", "condensed_elastic"})
              pairs.emplace_back(t, law);
        if (index.count("elastoplastic") && index.count("hypoplastic"))
          pairs.emplace_back("hypoplastic", "elastoplastic");
        for (const auto &[a, b] : pairs)
          j.field(a + "_vs_" + b, direction_difference(index.at(a), index.at(b)));
      }
      j.end_object();

      j.key("newton_iterations");
      j.begin_object();
      for (const auto &[name, rec] : newton)
        {
          j.key(name);
          if (rec.ok)
            j.value(rec.total());
          else
            j.null();
        }
      if (!hypoplastic_not_run.empty())
        {
          j.key("hypoplastic");
          j.null();
        }
      j.end_object();
      j.key("newton_details");
      j.begin_object();
      j.field("problem",
              std::string("one Q1 element (4 quadrature points) of a smooth-platen biaxial test, "
                          "5 x 5 cm, top shortened by fe_strain in fe_steps steps, direct solver, "
                          "Newton tolerance 1e-4 |f_int|; ") +
                  (point_info
                       ? "the 4 RVEs are clones of the checkpoint's state, the initial "
                         "stress is its stress, held on the sides as tractions sigma0.n"
                       : "initial and lateral stress -p0, the RVEs start from the prepared "
                         "sample (not the --strain state: the FE problem starts isotropic)"));
      j.key("initial_stress_Pa");
      write_vector(j, fe_initial_stress);
      j.field("fe_strain", fe_strain);
      j.field("fe_steps", static_cast<long long>(fe_steps));
      for (const auto &[name, rec] : newton)
        {
          j.key(name);
          j.begin_object();
          j.field("ok", rec.ok);
          j.field("status", rec.status);
          j.key("per_step");
          j.begin_array();
          for (unsigned int k : rec.iterations)
            j.value(k);
          j.end_array();
          j.field("cuts", rec.cuts);
          j.field("seconds", rec.seconds);
          j.end_object();
        }
      if (!hypoplastic_not_run.empty())
        j.field("hypoplastic", hypoplastic_not_run);
      j.end_object();
      j.end_object();
      std::ofstream(dir / "summary.json") << json.str() << '\n';

      std::cerr << "fedem compare-tangents: condensed vs probe "
                << dem::relative_frobenius_difference(condensed, probe)
                << ", condensed (mu = inf) vs elastic "
                << dem::relative_frobenius_difference(condensed_elastic, elastic);
      for (const auto &[name, rec] : newton)
        std::cerr << "; " << name << " " << rec.total() << " Newton iterations";
      std::cerr << "\nfedem compare-tangents: wrote " << (dir / "summary.json").string() << '\n';

      if (!p.get_flag("no-plot"))
        {
          const bool have =
              std::filesystem::exists("/usr/bin/python3") &&
              std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
          if (have)
            {
              const std::string cmd = "/usr/bin/python3 '" FEDEM_SOURCE_DIR
                                      "/scripts/plot_tangents.py' '" +
                                      dir.string() + "'";
              if (std::system(cmd.c_str()) != 0)
                std::cerr << "fedem compare-tangents: plot script failed: " << cmd << '\n';
            }
          else
            std::cerr
                << "fedem compare-tangents: /usr/bin/python3 with matplotlib not found, no PNG\n";
        }
      for (const auto &[name, rec] : newton)
        if (!rec.ok)
          {
            std::cerr << "fedem compare-tangents: FE problem with " << name << ": " << rec.status
                      << '\n';
            return 1;
          }
      return 0;
    }
  catch (const UsageError &e)
    {
      std::cerr << "fedem compare-tangents: " << e.what() << '\n';
      return rve::exit_usage;
    }
}
} // namespace fedem
