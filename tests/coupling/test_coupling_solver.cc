// The FE solver with DEM RVEs at its quadrature points (MODEL.md §9): bit-identical results
// for 1 and 2 material threads, checkpoint/restart bit-identical to the uninterrupted run,
// damaged and mismatched checkpoints refused, an RVE failure cutting the step and ending
// the run with a message naming the point, per-point output files and the summary keys;
// per-point seeds: different RVEs per point, bit-identical for 1 and 2 threads; the secant
// tangent: fewer DEM steps, thread and restart bit-identity.
#include "coupling/dem_rve_material.h"
#include "coupling/parameters.h"

#include "coupling_test_sample.h"
#include "dem/sample_preparation.h"
#include "fem/load_programme.h"
#include "fem/solver.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>

using coupling::DemRveMaterial;
using coupling::DemRveParameters;

namespace
{
/// The shared 5×5 sample (coupling_test_sample.h).
const dem::PreparedSample &sample()
{
  return coupling_test::five_by_five_sample();
}

/// One Q1 element (4 RVEs) of a smooth-platen biaxial test, 2 steps of 2e-4 axial strain.
fem::LoadProgramme programme(unsigned int cells_x = 1)
{
  fem::BiaxialSetup b;
  b.width         = 0.05 * cells_x;
  b.height        = 0.05;
  b.cells_x       = cells_x;
  b.cells_y       = 1;
  b.rough_platens = false;
  b.axial_strain  = 4e-4;
  b.axial_steps   = 2;
  return fem::make_biaxial(b);
}

fem::SolverSettings settings()
{
  fem::SolverSettings s;
  s.degree                    = 1;
  s.linear_solver             = fem::LinearSolverType::direct;
  s.newton_tolerance          = 1e-4; // above the RVE noise (README)
  s.newton_absolute_tolerance = 1e-6;
  s.threads                   = 1;
  s.verbose                   = false;
  s.progress                  = false;
  return s;
}

struct Outcome
{
  fem::RunSummary         summary;
  std::vector<fem::Voigt> stresses;
  std::vector<double>     solution;
  std::string             log;
};

Outcome run(const fem::SolverSettings &s,
            const DemRveParameters    &p       = {},
            const fem::LoadProgramme  &problem = programme())
{
  const auto             t0 = std::chrono::steady_clock::now();
  std::ostringstream     log;
  fem::QuasiStaticSolver solver(
      MPI_COMM_WORLD, s, problem, std::make_shared<DemRveMaterial>(sample(), p), log);
  Outcome o;
  o.summary  = solver.run();
  o.stresses = solver.committed_stresses();
  o.solution = solver.owned_solution();
  o.log      = log.str();
  std::printf("run (%u threads, stop %u, restart '%s'): %s, %zu steps, %.2f s\n",
              s.threads,
              s.stop_after_steps,
              s.restart_file.c_str(),
              o.summary.status.c_str(),
              o.summary.steps.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return o;
}

void expect_identical(const Outcome &a, const Outcome &b, const std::string &what)
{
  ASSERT_TRUE(a.summary.ok && b.summary.ok)
      << what << ": " << a.summary.status << " / " << b.summary.status;
  ASSERT_EQ(a.summary.steps.size(), b.summary.steps.size()) << what;
  for (std::size_t i = 0; i < a.summary.steps.size(); ++i)
    {
      EXPECT_EQ(a.summary.steps[i].residual_norms, b.summary.steps[i].residual_norms)
          << what << ": Newton residual history of step " << i;
      EXPECT_EQ(a.summary.steps[i].reaction_force, b.summary.steps[i].reaction_force)
          << what << ": reaction force of step " << i;
    }
  EXPECT_EQ(a.solution, b.solution) << what << ": displacement dofs";
  ASSERT_EQ(a.stresses.size(), b.stresses.size()) << what;
  for (std::size_t q = 0; q < a.stresses.size(); ++q)
    for (unsigned int c = 0; c < 3; ++c)
      EXPECT_EQ(a.stresses[q][c], b.stresses[q][c])
          << what << ": stress component " << c << " of point " << q;
}

/// The uninterrupted 2-step reference run, shared by the tests below.
const Outcome &reference()
{
  static const Outcome o = run(settings());
  return o;
}

std::string scratch(const std::string &name)
{
  const std::string dir = "coupling_solver_" + name;
  std::filesystem::remove_all(dir);
  return dir;
}
} // namespace

TEST(CouplingSolver, OneAndTwoThreadsBitIdentical)
{
  fem::SolverSettings s = settings();
  s.threads             = 2;
  const Outcome two     = run(s);
  expect_identical(reference(), two, "1 vs 2 material threads");
  EXPECT_GT(reference().summary.steps[0].newton_iterations, 0u);
}

TEST(CouplingSolver, RestartIsBitIdenticalAndDamageIsRefused)
{
  const std::string   dir = scratch("restart");
  fem::SolverSettings s   = settings();
  s.output_directory      = dir;
  s.checkpoint_interval   = 1;
  s.stop_after_steps      = 1;
  const Outcome first     = run(s);
  ASSERT_TRUE(first.summary.ok) << first.summary.status;
  EXPECT_EQ(first.summary.status, "stopped after step 1");
  ASSERT_EQ(first.summary.steps.size(), 1u);
  const std::string checkpoint = dir + "/checkpoint.h5";
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  EXPECT_FALSE(std::filesystem::exists(checkpoint + ".tmp")) << "temporary file renamed";
  const std::string saved = dir + "/checkpoint_step1.h5";
  std::filesystem::copy_file(checkpoint, saved);

  fem::SolverSettings r = settings();
  r.output_directory    = dir;
  r.restart_file        = saved;
  const Outcome resumed = run(r);
  EXPECT_EQ(resumed.summary.first_step, 1u);
  expect_identical(reference(), resumed, "restart after step 1 vs uninterrupted");

  // damaged: one byte changed in the middle, and a truncated copy
  std::string bytes;
  {
    std::ifstream f(saved, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 4096u);
  const auto refused =
      [&](const std::string &content, const std::string &name, const std::string &expect) {
        const std::string path = dir + "/" + name;
        {
          std::ofstream f(path, std::ios::binary);
          f << content;
        }
        fem::SolverSettings d = settings();
        d.restart_file        = path;
        std::ostringstream     log;
        fem::QuasiStaticSolver solver(
            MPI_COMM_WORLD, d, programme(), std::make_shared<DemRveMaterial>(sample()), log);
        try
          {
            solver.run();
            ADD_FAILURE() << name << " accepted";
          }
        catch (const std::runtime_error &e)
          {
            const std::string what = e.what();
            std::printf("%s: %s\n", name.c_str(), what.c_str());
            EXPECT_NE(what.find("refused"), std::string::npos) << what;
            EXPECT_NE(what.find(expect), std::string::npos) << what;
            EXPECT_NE(what.find(path), std::string::npos) << "names the file: " << what;
          }
      };
  std::string flipped = bytes;
  // a byte inside the largest blob (the RVE states): the hash no longer matches
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x5a);
  refused(flipped, "flipped.h5", "damaged: the content does not match its hash");
  refused(bytes.substr(0, bytes.size() / 2), "truncated.h5", "truncated or damaged");
  refused("not a checkpoint", "garbage.h5", "not a fedem checkpoint (no header)");

  // mismatched: the checkpoint of a 1-element problem for a 2-element one
  fem::SolverSettings m = settings();
  m.restart_file        = saved;
  std::ostringstream     log;
  fem::QuasiStaticSolver solver(
      MPI_COMM_WORLD, m, programme(2), std::make_shared<DemRveMaterial>(sample()), log);
  try
    {
      solver.run();
      ADD_FAILURE() << "mismatched checkpoint accepted";
    }
  catch (const std::runtime_error &e)
    {
      const std::string what = e.what();
      std::printf("mismatch: %s\n", what.c_str());
      EXPECT_NE(what.find("refused: it was written for 'n_cells 1', this run has 'n_cells 2'"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find(saved), std::string::npos) << "names the file: " << what;
    }
}

// Tangent = secant with DEM RVEs: the law is asked for the stress only once a point has its
// stiffness (no tangent probes after the first evaluation), and the carried secant is part of
// the checkpoint: 1 and 2 threads and a restart after step 1 are bit-identical; a restart with
// another tangent setting is refused by name.
TEST(CouplingSolver, SecantTangentIsThreadAndRestartIdentical)
{
  const std::string   dir = scratch("secant");
  fem::SolverSettings s   = settings();
  s.tangent               = fem::TangentKind::elastic;
  s.secant_tangent        = true;
  const Outcome one       = run(s);
  ASSERT_TRUE(one.summary.ok) << one.summary.status << '\n' << one.log;

  fem::SolverSettings e = settings();
  e.tangent             = fem::TangentKind::elastic;
  const Outcome elastic = run(e);
  ASSERT_TRUE(elastic.summary.ok) << elastic.summary.status;
  unsigned long long secant_work = 0, elastic_work = 0;
  for (const auto &r : one.summary.steps)
    secant_work += r.material_work_units;
  for (const auto &r : elastic.summary.steps)
    elastic_work += r.material_work_units;
  std::printf("DEM steps: secant %llu, elastic %llu; Newton iterations: secant %u+%u, elastic "
              "%u+%u\n",
              secant_work,
              elastic_work,
              one.summary.steps[0].newton_iterations,
              one.summary.steps[1].newton_iterations,
              elastic.summary.steps[0].newton_iterations,
              elastic.summary.steps[1].newton_iterations);
  EXPECT_LT(secant_work, elastic_work)
      << "no elastic tangent probes after each point's first evaluation";
  EXPECT_NEAR(one.summary.steps.back().reaction_force,
              elastic.summary.steps.back().reaction_force,
              1e-3 * std::abs(elastic.summary.steps.back().reaction_force))
      << "both converge to the same solution within the Newton tolerance";

  s.threads = 2;
  expect_identical(one, run(s), "secant tangent, 1 vs 2 material threads");

  s.threads             = 1;
  s.output_directory    = dir;
  s.checkpoint_interval = 1;
  s.stop_after_steps    = 1;
  const Outcome first   = run(s);
  ASSERT_EQ(first.summary.status, "stopped after step 1");
  fem::SolverSettings r = settings();
  r.tangent             = fem::TangentKind::elastic;
  r.secant_tangent      = true;
  r.restart_file        = dir + "/checkpoint.h5";
  expect_identical(one, run(r), "secant tangent, restart after step 1 vs uninterrupted");

  r.secant_tangent = false;
  try
    {
      run(r);
      ADD_FAILURE() << "a secant checkpoint accepted by an elastic-tangent run";
    }
  catch (const std::runtime_error &x)
    {
      EXPECT_NE(std::string(x.what()).find(
                    "it was written for 'tangent secant', this run has 'tangent elastic'"),
                std::string::npos)
          << x.what();
    }
}

TEST(CouplingSolver, RveFailureCutsTheStepAndEndsWithAMessage)
{
  DemRveParameters p;
  p.protocol.max_steps    = 50; // shorter than the update's ramp: never relaxes
  fem::SolverSettings s   = settings();
  s.minimum_step_fraction = 0.2;
  s.progress              = true;
  const Outcome o         = run(s, p);
  EXPECT_FALSE(o.summary.ok);
  EXPECT_TRUE(o.summary.steps.empty());
  const std::string &m = o.summary.status;
  std::printf("status: %s\n", m.c_str());
  EXPECT_NE(m.find("load step below the minimum"), std::string::npos) << m;
  EXPECT_NE(m.find("not converged at quadrature point 0"), std::string::npos) << m;
  EXPECT_NE(m.find("not relaxed"), std::string::npos) << "the RVE's own message: " << m;
  EXPECT_NE(o.log.find("cutting the load step to 0.25 of nominal"), std::string::npos)
      << "the step was cut before giving up:\n"
      << o.log;
}

TEST(CouplingSolver, PointOutputSnapshotsAndSummary)
{
  const std::string   dir = scratch("output");
  fem::SolverSettings s   = settings();
  s.output_directory      = dir;
  s.snapshot_corners      = true;
  s.stop_after_steps      = 1;
  s.progress              = true;
  DemRveParameters every; // every point measures the noise at every step start
  every.noise_sample_interval = 1;
  const Outcome o             = run(s, every);
  ASSERT_TRUE(o.summary.ok) << o.summary.status;
  for (const char *f : {"points.pvd",
                        "points_0000.vtu",
                        "points_0001.vtu",
                        "points.h5",
                        "rve_point0_0001.svg",
                        "rve_point3_0001.svg",
                        "rve_point0_0001_grains.csv",
                        "rve_point0_0001_contacts.csv",
                        "solution.pvd"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  std::ifstream     vtu(dir + "/points_0001.vtu");
  const std::string vtu_text((std::istreambuf_iterator<char>(vtu)),
                             std::istreambuf_iterator<char>());
  for (const char *name :
       {"sigma_yy", "void_ratio", "coordination", "sliding_fraction", "fabric_a2"})
    EXPECT_NE(vtu_text.find(std::string("Name=\"") + name + "\""), std::string::npos) << name;
  EXPECT_NE(o.log.find("step 1 (stage 0"), std::string::npos) << "progress line:\n" << o.log;

  const fem::RunSummary &r      = o.summary;
  auto                   number = [&r](const std::string &key) {
    for (const auto &[k, x] : r.material_entries.numbers)
      if (k == key)
        return x;
    return -1.;
  };
  auto text = [&r](const std::string &key) {
    for (const auto &[k, t] : r.material_entries.texts)
      if (k == key)
        return t;
    return std::string("(none)");
  };
  EXPECT_EQ(number("grains_per_rve"), 25.);
  EXPECT_EQ(text("tangent_method"), "probe");
  EXPECT_EQ(number("n_rves"), static_cast<double>(r.n_quadrature_points));
  ASSERT_EQ(r.material_entries.lists.size(), 1u);
  EXPECT_EQ(r.material_entries.lists[0].second.size(), r.steps.size())
      << "one rve_dem_steps_per_step entry per load step";
  EXPECT_EQ(r.material_evaluations, r.material.evaluations);
  EXPECT_GT(r.material.evaluations, 4u);
  EXPECT_GT(r.material.work_units, 0u);
  EXPECT_GT(r.material.noise_level, 0.) << "evaluate(0) at the step start measures the noise";
  // The fast protocol (the default) stops at 1e-2 of max(|dsigma|, 1e-4 p0): from the prepared
  // state it moves 31 Pa (measured); bound 1e-3 p0.
  EXPECT_LT(r.material.noise_level, 160.) << "within the protocol's reach";
  std::printf("noise %.3g Pa, %llu RVE updates, %llu DEM steps, %.3g updates/s\n",
              r.material.noise_level,
              r.material.evaluations,
              r.material.work_units,
              r.material_evaluations / r.material_time);
  fem::write_summary_json(
      dir + "/summary.json", r, "dem_rve", 1, 1, {"Material/Type = dem rve", {}});
  std::ifstream     json(dir + "/summary.json");
  const std::string j((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  for (const char *key : {"n_rves",
                          "grains_per_rve",
                          "rve_updates",
                          "rve_updates_per_s",
                          "tangent_method",
                          "rve_noise_Pa",
                          "newton_tolerance",
                          "step_wall_time_s",
                          "rve_dem_steps_per_step",
                          "peak_rss_MiB",
                          "provenance",
                          "commit",
                          "build_type",
                          "compiler"})
    EXPECT_NE(j.find(std::string("\"") + key + "\""), std::string::npos) << key << "\n" << j;
}

// Seed policy 'per point': every quadrature point prepares its own 5×5 sample from
// point_seed(3, point key). Different points get different RVEs; the run is bit-identical
// for 1 and 2 material threads (the key comes from CellId and quadrature index). The
// programme's uniform initial stress differs from each RVE's own by its preparation
// scatter, which initial_stress_tolerance bounds (set_initial_stress keeps the RVE stress).
TEST(CouplingSolver, PerPointSeedsDifferAndAreThreadIndependent)
{
  coupling::RvePreparationParameters prep;
  prep.seed       = 1;
  prep.pressure   = fem::BiaxialSetup().initial_pressure;
  const auto t0   = std::chrono::steady_clock::now();
  const auto base = std::make_shared<DemRveMaterial>(coupling::prepare_rve_template(prep));
  base->set_point_sampler([prep](const std::uint64_t key) {
    coupling::RvePreparationParameters q = prep;
    q.seed                               = coupling::point_seed(prep.seed, key);
    return coupling::prepare_rve_template(q);
  });

  const std::string cell = "0_0:";
  const auto        a    = std::unique_ptr<DemRveMaterial>(static_cast<DemRveMaterial *>(
      base->clone_for_point(fem::point_key(cell, 0), dealii::Point<2>()).release()));
  const auto        b    = std::unique_ptr<DemRveMaterial>(static_cast<DemRveMaterial *>(
      base->clone_for_point(fem::point_key(cell, 1), dealii::Point<2>()).release()));
  std::printf("2 point preparations: %.2f s; e = %.6f / %.6f, sigma_xx = %.1f / %.1f Pa\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              a->void_ratio(),
              b->void_ratio(),
              a->committed_stress()[0],
              b->committed_stress()[0]);
  EXPECT_NE(a->void_ratio(), b->void_ratio());
  EXPECT_NE(a->committed_stress()[0], b->committed_stress()[0]);
  // without a sampler clone_for_point is clone()
  const DemRveMaterial shared(sample());
  EXPECT_EQ(
      static_cast<DemRveMaterial &>(*shared.clone_for_point(7, dealii::Point<2>())).void_ratio(),
      shared.void_ratio());

  fem::SolverSettings s = settings();
  s.stop_after_steps    = 1;
  const auto go         = [&](const unsigned int threads) {
    s.threads = threads;
    std::ostringstream     log;
    fem::QuasiStaticSolver solver(MPI_COMM_WORLD, s, programme(), base, log);
    Outcome                o;
    o.summary  = solver.run();
    o.stresses = solver.committed_stresses();
    o.solution = solver.owned_solution();
    return o;
  };
  const Outcome one = go(1), two = go(2);
  expect_identical(one, two, "per-point seeds, 1 vs 2 material threads");
  ASSERT_EQ(one.stresses.size(), 4u);
  EXPECT_NE(one.stresses[0][0], one.stresses[1][0]) << "the points carry different RVEs";
  std::printf("per point, after step 1: sigma_yy = %.1f / %.1f / %.1f / %.1f Pa; total %.2f s\n",
              one.stresses[0][1],
              one.stresses[1][1],
              one.stresses[2][1],
              one.stresses[3][1],
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}
