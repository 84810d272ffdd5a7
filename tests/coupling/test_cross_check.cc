// Cross-check of MODEL.md §9 (issue 6): one RVE driven along a strain path by the standalone
// driver itself (lab/strain_path.h, the code of `rve strain-path`: its sample, its update
// parameters, its calls) against a one-element homogeneous FE problem (fem::QuasiStaticSolver,
// one Q1 element, all four sides under the affine displacement of the same path,
// DemRveMaterial at its 4 quadrature points). Every quadrature point owns its own RVE copy; all
// must give the driver's stress and tangent: along the nominal path within the rounding of the
// FE strain (1e-10 stress), and bit for bit when the driver replays the strains the points
// committed.
#include "coupling/dem_rve_material.h"

#include "dem/periodic_rve.h"
#include "fem/load_programme.h"
#include "fem/solver.h"
#include "lab/strain_path.h"

#include <deal.II/base/mpi.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <sstream>
#include <vector>

namespace
{
/// What a quadrature point committed at one load step.
struct Record
{
  int                 point = 0; ///< which copy (creation order of the clones)
  dem::Voigt3         strain;    ///< total strain of the committed RVE
  dem::Voigt3         increment; ///< the FE strain increment of the committed step
  dem::Voigt3         stress;    ///< committed stress [Pa]
  fem::VoigtMatrix    tangent;   ///< tangent of the last evaluation before the commit [Pa]
  fem::MaterialStatus status = fem::MaterialStatus::ok;
};

struct RecordLog
{
  std::mutex          mutex;
  std::vector<Record> records;
  int                 n_points = 0;
};

/// DemRveMaterial that logs what each copy commits (test instrumentation only).
class RecordingMaterial final : public fem::Material
{
public:
  RecordingMaterial(std::shared_ptr<coupling::DemRveMaterial> inner, std::shared_ptr<RecordLog> log)
      : inner_(std::move(inner)), log_(std::move(log))
  {
  }
  std::unique_ptr<fem::Material> clone() const override
  {
    auto c = std::make_unique<RecordingMaterial>(
        std::make_shared<coupling::DemRveMaterial>(*inner_), log_);
    std::lock_guard<std::mutex> lock(log_->mutex);
    c->point_ = log_->n_points++;
    return c;
  }
  std::string name() const override { return inner_->name(); }
  void        set_initial_stress(const fem::Voigt &s, double zz) override
  {
    inner_->set_initial_stress(s, zz);
  }
  fem::Voigt            committed_stress() const override { return inner_->committed_stress(); }
  fem::MaterialResponse evaluate(const fem::Voigt &d, fem::TangentKind k) override
  {
    last_           = inner_->evaluate(d, k);
    last_increment_ = dem::Voigt3(d[0], d[1], d[2]);
    return last_;
  }
  void commit() override
  {
    inner_->commit();
    Record r;
    r.point            = point_;
    const fem::Voigt e = inner_->committed_strain(), s = inner_->committed_stress();
    r.strain    = dem::Voigt3(e[0], e[1], e[2]);
    r.stress    = dem::Voigt3(s[0], s[1], s[2]);
    r.increment = last_increment_;
    r.tangent   = last_.tangent;
    r.status    = last_.status;
    std::lock_guard<std::mutex> lock(log_->mutex);
    log_->records.push_back(r);
  }
  void rollback() override { inner_->rollback(); }
  bool has_symmetric_tangent() const override { return false; }

private:
  std::shared_ptr<coupling::DemRveMaterial> inner_;
  std::shared_ptr<RecordLog>                log_;
  fem::MaterialResponse                     last_;
  dem::Voigt3                               last_increment_ = dem::Voigt3::Zero();
  int                                       point_          = -1;
};

/// Total Voigt strains of the path (tension positive): compression, shear, partial unloading.
std::vector<dem::Voigt3> strain_path()
{
  return {dem::Voigt3(1e-4, -3e-4, 0.),
          dem::Voigt3(1.5e-4, -6e-4, 2e-4),
          dem::Voigt3(1e-4, -4e-4, 1e-4)};
}

/// The driver's settings: `rve strain-path --cells 5 --seed 3 --p0 160e3 --tangent --path ...`.
rve::StrainPathSettings driver_settings()
{
  rve::StrainPathSettings settings;
  settings.cells   = 5;
  settings.seed    = 3;
  settings.p0      = 160e3;
  settings.path    = strain_path();
  settings.tangent = true;
  return settings;
}

const dem::PreparedSample &sample()
{
  static const dem::PreparedSample s = rve::strain_path_sample(driver_settings());
  return s;
}

/// u = ε·x for the Voigt strain ε (γ_xy = 2ε_xy) [m].
dealii::Tensor<1, 2> affine(const dem::Voigt3 &e, const dealii::Point<2> &x)
{
  dealii::Tensor<1, 2> u;
  u[0] = e[0] * x[0] + 0.5 * e[2] * x[1];
  u[1] = 0.5 * e[2] * x[0] + e[1] * x[1];
  return u;
}

/// One stage per path point, all four sides under the affine displacement of the increment.
fem::LoadProgramme homogeneous_programme(const std::vector<dem::Voigt3> &path,
                                         const dem::Voigt3              &sigma0)
{
  fem::LoadProgramme lp;
  lp.name             = "homogeneous strain path";
  lp.make_coarse_grid = [](dealii::Triangulation<2, 2> &tria) {
    dealii::GridGenerator::hyper_rectangle(
        tria, dealii::Point<2>(0., 0.), dealii::Point<2>(0.05, 0.05), true);
  };
  lp.initial_stress = [sigma0](const dealii::Point<2> &) {
    fem::Voigt s;
    for (unsigned int i = 0; i < 3; ++i)
      s[i] = sigma0[i];
    return s;
  };
  lp.reaction_boundary  = 3;
  lp.reaction_component = 1;
  dem::Voigt3 previous  = dem::Voigt3::Zero();
  for (std::size_t k = 0; k < path.size(); ++k)
    {
      const dem::Voigt3 increment = path[k] - previous;
      previous                    = path[k];
      fem::Stage stage;
      stage.name    = "point " + std::to_string(k + 1);
      stage.n_steps = 1;
      for (dealii::types::boundary_id id = 0; id < 4; ++id)
        stage.dirichlet.push_back(
            {id, std::nullopt, true, true, [increment](const dealii::Point<2> &x, double l) {
               return l * affine(increment, x);
             }});
      lp.stages.push_back(stage);
    }
  return lp;
}

double relative_difference(const dem::Voigt3 &a, const dem::Voigt3 &b)
{
  return (a - b).norm() / b.norm();
}

double relative_difference(const fem::VoigtMatrix &a, const dem::Matrix3 &b)
{
  double d = 0;
  for (unsigned int i = 0; i < 3; ++i)
    for (unsigned int j = 0; j < 3; ++j)
      d += (a[i][j] - b(i, j)) * (a[i][j] - b(i, j));
  return std::sqrt(d) / b.norm();
}
} // namespace

TEST(CrossCheck, SingleElementFeProblemReproducesTheStrainPathDriver)
{
  const std::vector<dem::Voigt3> path = strain_path();
  // The driver: the code of `rve strain-path`; the coupling gets its update parameters.
  std::ostringstream         driver_log;
  const rve::StrainPathRun   driver = rve::run_strain_path(driver_settings(), sample(), driver_log);
  coupling::DemRveParameters p;
  static_cast<dem::RveUpdateParameters &>(p) = driver.update;
  ASSERT_FALSE(p.use_protocol) << "rve strain-path runs the legacy relaxation";
  ASSERT_EQ(p.relaxation.stress_scale, 1e-4 * 160e3);
  ASSERT_TRUE(driver.ok()) << driver_log.str();
  ASSERT_EQ(driver.points.size(), path.size());
  const dem::Voigt3         sigma0 = driver.initial_stress;
  std::vector<dem::Voigt3>  driver_stress;
  std::vector<dem::Matrix3> driver_tangent;
  for (const rve::StrainPathPoint &point : driver.points)
    {
      ASSERT_TRUE(point.tangent && point.tangent_status == "ok") << point.tangent_status;
      driver_stress.push_back(point.stress);
      driver_tangent.push_back(*point.tangent);
    }
  const double driver_time = driver.wall_time_s;

  // The FE problem: no free dof, so each step evaluates at Δε = 0 (iteration 0) and at the
  // prescribed increment, then commits.
  auto log   = std::make_shared<RecordLog>();
  auto proto = std::make_shared<RecordingMaterial>(
      std::make_shared<coupling::DemRveMaterial>(sample(), p), log);
  fem::SolverSettings s;
  s.degree        = 1;
  s.linear_solver = fem::LinearSolverType::direct;
  s.threads       = 2;
  s.verbose       = false;
  std::ostringstream     solver_log;
  const auto             t1 = std::chrono::steady_clock::now();
  fem::QuasiStaticSolver solver(
      MPI_COMM_WORLD, s, homogeneous_programme(path, sigma0), proto, solver_log);
  const fem::RunSummary run = solver.run();
  const double          fe_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::printf("driver %.2f s, FE %.2f s (%u quadrature points)\n",
              driver_time,
              fe_time,
              run.n_quadrature_points);
  ASSERT_TRUE(run.ok) << run.status << "\n" << solver_log.str();
  ASSERT_EQ(run.steps.size(), path.size());
  ASSERT_EQ(run.n_quadrature_points, 4u);
  ASSERT_EQ(log->records.size(), 4 * path.size()) << "every point commits once per step";

  // Per step, in commit order: the quadrature points' strains equal the path (the FE strain
  // of an affine field, up to rounding) and stress and tangent equal the driver's.
  double max_strain = 0, max_stress = 0, max_tangent = 0, max_spread = 0;
  for (std::size_t k = 0; k < path.size(); ++k)
    for (int q = 0; q < 4; ++q)
      {
        const Record &r = log->records[4 * k + q];
        EXPECT_EQ(r.status, fem::MaterialStatus::ok);
        max_strain = std::max(
            max_strain, (r.strain - path[k]).cwiseAbs().maxCoeff() / path[k].cwiseAbs().maxCoeff());
        max_stress  = std::max(max_stress, relative_difference(r.stress, driver_stress[k]));
        max_tangent = std::max(max_tangent, relative_difference(r.tangent, driver_tangent[k]));
        const Record &first = log->records[4 * k];
        max_spread          = std::max(max_spread, relative_difference(r.stress, first.stress));
      }
  std::printf("max relative difference FE vs driver: strain %.3g, stress %.3g, tangent %.3g; "
              "spread over the 4 points %.3g\n",
              max_strain,
              max_stress,
              max_tangent,
              max_spread);
  for (std::size_t k = 0; k < path.size(); ++k)
    std::printf("point %zu: driver stress (%.3f, %.3f, %.3f) Pa, FE qp 0 (%.3f, %.3f, %.3f) Pa\n",
                k + 1,
                driver_stress[k][0],
                driver_stress[k][1],
                driver_stress[k][2],
                log->records[4 * k].stress[0],
                log->records[4 * k].stress[1],
                log->records[4 * k].stress[2]);
  EXPECT_LT(max_strain, 1e-12) << "the FE strain of an affine displacement is the path";
  // The FE strain differs from the path by rounding (≈ 1e-16); the relaxation amplifies it to
  // ≈ 1e-12 of the stress, and the probe tangent divides that by h = 1e-5 (relative to
  // |C|/|σ| ≈ 200): ≈ 1e-9. Bit-identity is checked below by replaying the logged strains.
  EXPECT_LT(max_stress, 1e-10) << "same stress history as the driver along the nominal path";
  EXPECT_LT(max_tangent, 1e-7) << "same tangents as the driver along the nominal path";
  EXPECT_LT(max_spread, 1e-10) << "the four RVE copies of a homogeneous element agree";

  // Exact replay: the driver's calls along the increments each quadrature point committed
  // give its stresses and tangents bit for bit; points with bitwise equal strains are identical.
  for (int q = 0; q < 4; ++q)
    {
      dem::PeriodicRveState c = dem::initial_rve_state(sample());
      for (std::size_t k = 0; k < path.size(); ++k)
        {
          const auto it = std::find_if(log->records.begin() + 4 * k,
                                       log->records.begin() + 4 * (k + 1),
                                       [q](const Record &r) { return r.point == q; });
          ASSERT_NE(it, log->records.begin() + 4 * (k + 1))
              << "point " << q << " committed step " << k;
          const Record         &r     = *it;
          dem::PeriodicRveState trial = c;
          ASSERT_EQ(
              dem::deform_rve(p, trial, c.strain + r.increment, dem::rve_ramp_time(p, r.increment))
                  .status,
              dem::RveStatus::ok);
          dem::Matrix3 t;
          ASSERT_EQ(dem::probe_rve_tangent(p, trial, t).status, dem::RveStatus::ok);
          for (int i = 0; i < 3; ++i)
            {
              EXPECT_EQ(trial.stress[i], r.stress[i]) << "point " << q << ", step " << k;
              for (int j = 0; j < 3; ++j)
                EXPECT_EQ(t(i, j), r.tangent[i][j]) << "point " << q << ", step " << k;
            }
          c = std::move(trial);
        }
    }
  const auto record = [&log](int q, std::size_t k) -> const Record & {
    return *std::find_if(log->records.begin() + 4 * k,
                         log->records.begin() + 4 * (k + 1),
                         [q](const Record &r) { return r.point == q; });
  };
  int identical_pairs = 0;
  for (int q = 1; q < 4; ++q)
    for (std::size_t k = 0; k < path.size(); ++k)
      {
        if (!(record(0, k).increment == record(q, k).increment))
          break; // different rounding from here on
        EXPECT_EQ(record(0, k).stress, record(q, k).stress)
            << "points 0 and " << q << " had equal increments up to step " << k;
        ++identical_pairs;
      }
  std::printf("point pairs with bitwise equal increment histories: %d of %zu\n",
              identical_pairs,
              3 * path.size());
  // The path is not trivial: the stress moves by much more than the tolerance.
  EXPECT_GT(relative_difference(driver_stress[1], sigma0), 1e-3);
}
