#include "studies/compare_tangents.h"

#include "coupling/dem_rve_material.h"
#include "dem/homogenization.h"
#include "dem/rve_analysis.h"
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
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

namespace studies
{
namespace
{
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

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

/// Thesis-style stress of a Voigt stress: (p, q), compression positive, 1 = y.
Eigen::Vector2d thesis_stress(const dem::Voigt3 &s)
{
  return Eigen::Vector2d(-(s[1] + s[0]) / 2, -(s[1] - s[0]) / 2);
}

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

/// The Newton iterations of the FE problem with each DEM tangent and each fitted law.
void run_fe_problems(const CompareTangentsSettings  &st,
                     const dem::RveUpdateParameters &up,
                     const dem::PreparedSample      *sample,
                     const dem::Voigt3              &pq_stress,
                     CompareTangentsResult          &r)
{
  const auto note = [&st](const std::string &line) {
    if (st.progress)
      st.progress(line);
  };
  for (dem::TangentMethod m :
       {dem::TangentMethod::probe, dem::TangentMethod::condensed, dem::TangentMethod::elastic})
    {
      note(std::string("FE problem with the ") + dem::to_string(m) + " tangent");
      coupling::DemRveParameters cp;
      static_cast<dem::RveUpdateParameters &>(cp) = up;
      cp.tangent_method                           = m;
      r.newton.emplace_back(
          dem::to_string(m),
          run_fe_problem(r.point ? std::make_shared<coupling::DemRveMaterial>(r.point->state, cp)
                                 : std::make_shared<coupling::DemRveMaterial>(*sample, cp),
                         r.fe_initial_stress,
                         st.fe_strain,
                         st.fe_steps));
    }
  if (st.fits.elastoplastic)
    {
      const rve::EnvelopeFit       &f  = *st.fits.elastoplastic;
      const Eigen::Vector2d         pq = thesis_stress(pq_stress);
      const fem::ResponseTable::Row row{pq[0],
                                        pq[1] / pq[0],
                                        f.youngs_modulus,
                                        f.poisson_ratio,
                                        f.coupling,
                                        f.yield_direction_deg,
                                        f.flow_direction_deg,
                                        f.plastic_modulus};
      note("FE problem with the fitted elasto-plastic law");
      auto table =
          std::make_shared<const fem::ResponseTable>(std::vector<fem::ResponseTable::Row>{row});
      r.newton.emplace_back("elastoplastic",
                            run_fe_problem(std::make_shared<fem::Elastoplastic>(table),
                                           r.fe_initial_stress,
                                           st.fe_strain,
                                           st.fe_steps));
    }
  if (st.fits.hypoplastic)
    {
      fem::FittedEnvelopeParameters fp;
      for (unsigned int i = 0; i < 2; ++i)
        {
          fp.shift[i] = st.fits.hypoplastic->shift[i];
          for (unsigned int c = 0; c < 2; ++c)
            fp.linear[i][c] = st.fits.hypoplastic->linear(i, c);
        }
      try
        {
          auto law = std::make_shared<fem::FittedEnvelopeLaw>(fp);
          note("FE problem with the fitted hypoplastic law");
          r.newton.emplace_back(
              "hypoplastic", run_fe_problem(law, r.fe_initial_stress, st.fe_strain, st.fe_steps));
        }
      catch (const std::invalid_argument &e)
        {
          r.hypoplastic_not_run = std::string("not run: ") + e.what();
          note("fitted hypoplastic law " + r.hypoplastic_not_run);
        }
    }
}
} // namespace

unsigned int NewtonRecord::total() const
{
  unsigned int n = 0;
  for (unsigned int k : iterations)
    n += k;
  return n;
}

double CompareTangentsResult::direction_difference(const std::string &a, const std::string &b) const
{
  const std::vector<Eigen::Vector2d> *ra = nullptr, *rb = nullptr;
  for (const auto &[name, response] : responses)
    {
      if (name == a)
        ra = &response;
      if (name == b)
        rb = &response;
    }
  if (!ra || !rb)
    return nan;
  double num = 0, den = 0;
  for (std::size_t k = 0; k < ra->size(); ++k)
    {
      num += ((*ra)[k] - (*rb)[k]).squaredNorm();
      den += (*rb)[k].squaredNorm();
    }
  return den > 0 ? std::sqrt(num / den) : nan;
}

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

CheckpointPoint read_checkpoint_point(const std::string &path, long long point)
{
  if (!std::filesystem::exists(path))
    throw SettingError("checkpoint", path + " does not exist");
  fem::CheckpointContents c;
  try
    {
      c = fem::read_checkpoint(path);
    }
  catch (const std::runtime_error &e)
    {
      throw SettingError("checkpoint", e.what());
    }
  if (c.material != "dem_rve")
    throw SettingError("checkpoint",
                       path + " holds states of material '" + c.material +
                           "', not DEM RVE states (material dem_rve)");
  if (point < 0 || point >= static_cast<long long>(c.points.size()))
    throw SettingError("point",
                       "= " + std::to_string(point) + ": allowed 0 to " +
                           std::to_string(static_cast<long long>(c.points.size()) - 1) + " (" +
                           path + " holds " + std::to_string(c.points.size()) +
                           " quadrature points)");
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
      throw SettingError("checkpoint", "point " + std::to_string(point) + ": " + e.what());
    }
}

CompareTangentsResult compare_tangents(const CompareTangentsSettings &st)
{
  const auto note = [&st](const std::string &line) {
    if (st.progress)
      st.progress(line);
  };
  CompareTangentsResult r;
  r.settings = st;
  r.p0       = st.p0;

  // --- the RVE state ----------------------------------------------------------------
  std::optional<dem::PreparedSample> sample;
  if (!st.checkpoint.empty())
    {
      r.point.emplace(read_checkpoint_point(st.checkpoint, st.point));
      r.p0 = thesis_stress(r.point->state.stress)[0];
      std::ostringstream m;
      if (!(r.p0 > 0))
        {
          m << "point " << r.point->point << " of the checkpoint has p = " << r.p0
            << " Pa, not compressive";
          throw StudyError(m.str());
        }
      m << "point " << r.point->point << " of " << st.checkpoint << " (step " << r.point->step
        << ", p = " << r.p0 << " Pa)";
      note(m.str());
    }
  else
    {
      dem::VoronoiParameters vp;
      vp.cells_x = vp.cells_y = st.cells;
      vp.seed                 = st.seed;
      dem::PeriodicPreparationParameters prep;
      prep.pressure      = st.p0;
      prep.shrink_factor = st.shrink;
      if (prep.shrink_factor >= 1.0)
        {
          // The perfect packing exactly as `rve envelope --boundary periodic` prepares it
          // (envelope_experiment.cc).
          prep.rotation_disorder = 0.0;
          prep.seed              = vp.seed;
        }
      std::ostringstream m;
      m << "preparing " << st.cells << "x" << st.cells << " RVE at " << st.p0 << " Pa";
      note(m.str());
      sample = dem::prepare_periodic_sample(
          dem::generate_voronoi_tessellation(vp), dem::SimulationParameters(), prep);
    }
  dem::RveUpdateParameters up = st.update;
  up.relaxation.stress_scale  = 1e-4 * r.p0;
  dem::PeriodicRveState state = r.point ? r.point->state : dem::initial_rve_state(*sample);
  if (st.strain)
    {
      const dem::RveUpdateResult u =
          dem::deform_rve(up, state, *st.strain, dem::rve_ramp_time(up, *st.strain));
      if (u.status != dem::RveStatus::ok)
        throw StudyError("--strain: " + u.message);
    }
  r.grains           = state.assembly.n_grains();
  r.contacts         = static_cast<long>(state.assembly.contacts().size());
  r.sliding_fraction = dem::sliding_fraction(state.assembly);
  r.void_ratio       = dem::cell_void_ratio(state.assembly).void_ratio;
  r.strain           = state.strain;
  r.stress           = state.stress;

  // --- the DEM tangents -------------------------------------------------------------
  note("tangents");
  auto                       t0      = std::chrono::steady_clock::now();
  const dem::RveUpdateResult rp      = dem::probe_rve_tangent(up, state, r.probe);
  r.t_probe                          = seconds_since(t0);
  t0                                 = std::chrono::steady_clock::now();
  const dem::RveUpdateResult re      = dem::elastic_rve_tangent(up, state, r.elastic);
  r.t_elastic                        = seconds_since(t0);
  t0                                 = std::chrono::steady_clock::now();
  r.condensed_result                 = dem::condensed_tangent(state);
  r.t_condensed                      = seconds_since(t0);
  dem::PeriodicRveState frictionless = state;
  {
    dem::SimulationParameters sp = frictionless.assembly.parameters();
    sp.contact.friction          = std::numeric_limits<double>::infinity();
    frictionless.assembly.set_parameters(sp);
  }
  t0                         = std::chrono::steady_clock::now();
  r.condensed_elastic_result = dem::condensed_tangent(frictionless);
  r.t_condensed_elastic      = seconds_since(t0);
  for (const dem::RveUpdateResult *u : {&rp, &re})
    if (u->status != dem::RveStatus::ok)
      throw StudyError("probe tangent: " + u->message);
  r.probe_steps   = rp.steps;
  r.elastic_steps = re.steps;
  // The condensed tangent as the FE coupling uses it: the probe tangent when singular.
  r.condensed = r.condensed_result.ok ? r.condensed_result.tangent : r.probe;
  r.condensed_elastic =
      r.condensed_elastic_result.ok ? r.condensed_elastic_result.tangent : r.elastic;

  // --- per loading direction ----------------------------------------------------------
  r.dsigma = 1e-4 * r.p0;
  std::vector<std::pair<std::string, std::function<Eigen::Vector2d(const Eigen::Vector2d &)>>>
      operators;
  for (const auto &[name, c] : {std::make_pair("probe", &r.probe),
                                std::make_pair("condensed", &r.condensed),
                                std::make_pair("elastic", &r.elastic),
                                std::make_pair("condensed_elastic", &r.condensed_elastic)})
    operators.emplace_back(
        name, [c = c](const Eigen::Vector2d &d) { return voigt_strain_response(*c, d); });
  rve::ElastoPlasticLaw ep;
  rve::HypoplasticLaw   hp;
  if (st.fits.elastoplastic)
    {
      const rve::EnvelopeFit &f = *st.fits.elastoplastic;
      ep.elastic.youngs_modulus = f.youngs_modulus;
      ep.elastic.poisson_ratio  = f.poisson_ratio;
      ep.elastic.coupling       = f.coupling;
      ep.flow.yield_direction   = f.yield_direction_deg * M_PI / 180;
      ep.flow.flow_direction    = f.flow_direction_deg * M_PI / 180;
      ep.flow.plastic_modulus   = f.plastic_modulus;
      operators.emplace_back("elastoplastic",
                             [&ep](const Eigen::Vector2d &d) { return ep.strain(d); });
    }
  if (st.fits.hypoplastic)
    {
      hp.linear = st.fits.hypoplastic->linear;
      hp.shift  = st.fits.hypoplastic->shift;
      operators.emplace_back("hypoplastic",
                             [&hp](const Eigen::Vector2d &d) { return hp.strain(d); });
    }
  r.theta = rve::uniform_directions(st.directions);
  for (const auto &[name, op] : operators)
    {
      std::vector<Eigen::Vector2d> response;
      for (double t : r.theta)
        response.push_back(op(r.dsigma * Eigen::Vector2d(std::cos(t), std::sin(t))));
      r.responses.emplace_back(name, std::move(response));
    }

  // --- Newton iterations in the same FE problem ---------------------------------------
  // the FE problem starts from the prepared sample (isotropic) or the checkpoint's state
  r.fe_initial_stress = r.point ? r.point->state.stress : dem::Voigt3(-r.p0, -r.p0, 0);
  if (st.run_fe)
    run_fe_problems(st, up, sample ? &*sample : nullptr, state.stress, r);
  return r;
}

void write_compare_tangents(const CompareTangentsResult &r, const std::filesystem::path &dir)
{
  const CompareTangentsSettings &st = r.settings;
  {
    std::ofstream csv(dir / "direction_response.csv");
    csv << "# strain response (de, dgamma) to (dp, dq) = |dsigma| (cos theta, sin theta); "
           "compression positive, 1 = axial = y\n"
        << "theta_deg,dp_Pa,dq_Pa";
    for (const auto &o : r.responses)
      csv << ',' << o.first << "_de," << o.first << "_dgamma";
    csv << '\n';
    csv.precision(10);
    for (std::size_t k = 0; k < r.theta.size(); ++k)
      {
        csv << r.theta[k] * 180 / M_PI << ',' << r.dsigma * std::cos(r.theta[k]) << ','
            << r.dsigma * std::sin(r.theta[k]);
        for (const auto &o : r.responses)
          csv << ',' << o.second[k][0] << ',' << o.second[k][1];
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
  if (r.point)
    {
      j.field("checkpoint", st.checkpoint);
      j.field("point", r.point->point);
      j.field("checkpoint_points", r.point->n_points);
      j.field("checkpoint_step", r.point->step);
      j.key("fe_strain");
      write_vector(j, Eigen::Vector3d(r.point->strain[0], r.point->strain[1], r.point->strain[2]));
    }
  else
    {
      j.field("cells", static_cast<long long>(st.cells));
      j.field("seed", static_cast<unsigned long long>(st.seed));
      j.field("shrink_factor", st.shrink);
    }
  j.field("p0_Pa", r.p0);
  j.field("grains", r.grains);
  j.field("contacts", r.contacts);
  j.field("sliding_fraction", r.sliding_fraction);
  j.field("void_ratio", r.void_ratio);
  j.key("strain");
  write_vector(j, r.strain);
  j.key("stress_Pa");
  write_vector(j, r.stress);
  const Eigen::Vector2d pq = thesis_stress(r.stress);
  j.field("p_Pa", pq[0]);
  j.field("q_Pa", pq[1]);
  j.end_object();

  const dem::CondensedTangentResult &cc = r.condensed_result;
  const dem::CondensedTangentResult &ce = r.condensed_elastic_result;
  j.key("tangents");
  j.begin_object();
  j.key("probe");
  j.matrix(r.probe);
  j.key("condensed");
  j.matrix(r.condensed);
  j.key("elastic");
  j.matrix(r.elastic);
  j.key("condensed_elastic");
  j.matrix(r.condensed_elastic);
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
  j.field("elastic_message", ce.ok ? std::string() : ce.message + "; elastic probe tangent used");
  j.end_object();
  j.key("tangent_times_us");
  j.begin_object();
  j.field("probe", 1e6 * r.t_probe);
  j.field("condensed", 1e6 * r.t_condensed);
  j.field("elastic", 1e6 * r.t_elastic);
  j.field("condensed_elastic", 1e6 * r.t_condensed_elastic);
  j.end_object();
  j.key("probe_steps");
  j.begin_object();
  j.field("probe", r.probe_steps);
  j.field("elastic", r.elastic_steps);
  j.end_object();
  j.key("frobenius_differences");
  j.begin_object();
  j.field("condensed_vs_probe", dem::relative_frobenius_difference(r.condensed, r.probe));
  j.field("elastic_vs_probe", dem::relative_frobenius_difference(r.elastic, r.probe));
  j.field("condensed_vs_elastic", dem::relative_frobenius_difference(r.condensed, r.elastic));
  j.field("condensed_elastic_vs_elastic",
          dem::relative_frobenius_difference(r.condensed_elastic, r.elastic));
  j.field("affine_vs_elastic", dem::relative_frobenius_difference(cc.affine, r.elastic));
  j.end_object();

  j.key("fits");
  j.begin_object();
  for (const auto &[name, fit] : {std::make_pair("elastoplastic", st.fits.elastoplastic),
                                  std::make_pair("hypoplastic", st.fits.hypoplastic)})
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
      for (int i = 0; i < 2; ++i)
        write_vector(j, fit->linear.row(i).transpose());
      j.end_array();
      j.key("m_per_Pa");
      write_vector(j, fit->shift);
      j.field("residual", fit->residual);
      j.end_object();
    }
  j.end_object();

  j.field("direction_stress_increment_Pa", r.dsigma);
  j.key("direction_response");
  j.begin_array();
  for (std::size_t k = 0; k < r.theta.size(); ++k)
    {
      j.begin_object();
      j.field("theta_deg", r.theta[k] * 180 / M_PI);
      j.field("dp_Pa", r.dsigma * std::cos(r.theta[k]));
      j.field("dq_Pa", r.dsigma * std::sin(r.theta[k]));
      for (const auto &o : r.responses)
        {
          j.key(o.first);
          write_vector(j, o.second[k]);
        }
      j.end_object();
    }
  j.end_array();
  j.key("direction_differences");
  j.begin_object();
  {
    std::vector<std::pair<std::string, std::string>> pairs = {
        {"condensed", "probe"}, {"elastic", "probe"}, {"condensed_elastic", "elastic"}};
    for (const auto &[law, fit] : {std::make_pair("elastoplastic", st.fits.elastoplastic),
                                   std::make_pair("hypoplastic", st.fits.hypoplastic)})
      if (fit)
        for (const char *t : {"probe", "condensed", "elastic", "condensed_elastic"})
          pairs.emplace_back(t, law);
    if (st.fits.elastoplastic && st.fits.hypoplastic)
      pairs.emplace_back("hypoplastic", "elastoplastic");
    for (const auto &[a, b] : pairs)
      j.field(a + "_vs_" + b, r.direction_difference(a, b));
  }
  j.end_object();

  j.key("newton_iterations");
  j.begin_object();
  for (const auto &[name, rec] : r.newton)
    {
      j.key(name);
      if (rec.ok)
        j.value(rec.total());
      else
        j.null();
    }
  if (!r.hypoplastic_not_run.empty())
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
              (r.point ? "the 4 RVEs are clones of the checkpoint's state, the initial "
                         "stress is its stress, held on the sides as tractions sigma0.n"
                       : "initial and lateral stress -p0, the RVEs start from the prepared "
                         "sample (not the --strain state: the FE problem starts isotropic)"));
  j.key("initial_stress_Pa");
  write_vector(j, r.fe_initial_stress);
  j.field("fe_strain", st.fe_strain);
  j.field("fe_steps", static_cast<long long>(st.fe_steps));
  for (const auto &[name, rec] : r.newton)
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
  if (!r.hypoplastic_not_run.empty())
    j.field("hypoplastic", r.hypoplastic_not_run);
  j.end_object();
  j.end_object();
  std::ofstream(dir / "summary.json") << json.str() << '\n';
}
} // namespace studies
