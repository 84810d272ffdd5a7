// `fedem compare-tangents --checkpoint FILE --point K` (studies/compare_tangents.h): a
// tiny coupled run (one Q1 element, 4 RVEs of 4×4 grains with per-point seeds, 5e-5 axial strain)
// writes a checkpoint and its per-point output; compare-tangents at point K reports that
// point's committed RVE stress (equal to the run's stress and to its per-point VTU to
// 1e-12 relative), the three DEM tangents, and the Newton iterations of every row, the fitted
// hypoplastic law included; bad --checkpoint/--point arguments exit 2 naming the argument.
#include "apps/fedem/compare_tangents.h"
#include "coupling/dem_rve_material.h"
#include "coupling/parameters.h"

#include "fem/linear_elastic.h"
#include "fem/load_programme.h"
#include "fem/solver.h"

#include <deal.II/base/mpi.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <regex>
#include <sstream>

namespace
{
std::string read_text(const std::string &path)
{
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// The numbers of the JSON array that follows "key": after position `from`.
std::vector<double>
json_array(const std::string &json, const std::string &key, std::size_t from = 0)
{
  const std::size_t at = json.find("\"" + key + "\": [", from);
  if (at == std::string::npos)
    return {};
  std::vector<double> v;
  const char         *p = json.c_str() + json.find('[', at) + 1;
  while (true)
    {
      char        *end = nullptr;
      const double x   = std::strtod(p, &end);
      if (end == p)
        break;
      v.push_back(x);
      p = end;
      while (*p == ',' || *p == ' ' || *p == '\n')
        ++p;
    }
  return v;
}

/// The number that follows "key": inside the object "object": {...}; NaN when absent or null.
double json_number(const std::string &json, const std::string &object, const std::string &key)
{
  const std::size_t o = json.find("\"" + object + "\": {");
  if (o == std::string::npos)
    return std::nan("");
  const std::size_t close = json.find('}', o);
  const std::size_t at    = json.find("\"" + key + "\": ", o);
  if (at == std::string::npos || at > close)
    return std::nan("");
  const char  *p   = json.c_str() + at + key.size() + 4;
  char        *end = nullptr;
  const double x   = std::strtod(p, &end);
  return end == p ? std::nan("") : x;
}

/// Values of DataArray `name` of an ASCII VTU written by the solver's per-point output.
std::vector<double> vtu_array(const std::string &vtu, const std::string &name)
{
  const std::size_t at = vtu.find("Name=\"" + name + "\"");
  if (at == std::string::npos)
    return {};
  std::istringstream  in(vtu.substr(vtu.find('>', at) + 1));
  std::vector<double> v;
  double              x;
  while (in >> x)
    v.push_back(x);
  return v;
}

fem::SolverSettings settings(const std::string &dir)
{
  fem::SolverSettings s;
  s.degree                    = 1;
  s.linear_solver             = fem::LinearSolverType::direct;
  s.newton_tolerance          = 1e-4;
  s.newton_absolute_tolerance = 1e-6;
  s.threads                   = 1;
  s.verbose                   = false;
  s.progress                  = false;
  s.output_directory          = dir;
  s.checkpoint_interval       = 1;
  return s;
}

fem::LoadProgramme programme()
{
  fem::BiaxialSetup b;
  b.width = b.height = 0.05;
  b.cells_x = b.cells_y = 1;
  b.rough_platens       = false;
  b.axial_strain        = 5e-5;
  b.axial_steps         = 1;
  return fem::make_biaxial(b);
}

int command(const std::vector<std::string> &args)
{
  const auto t0 = std::chrono::steady_clock::now();
  const int  rc = fedem::compare_tangents_command(args);
  std::printf("compare-tangents %s ...: exit %d, %.2f s\n",
              args.size() > 1 ? args[1].c_str() : "",
              rc,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return rc;
}
} // namespace

TEST(CompareTangentsCheckpoint, PointOfARunAndBadArguments)
{
  const std::string dir = "compare_tangents_checkpoint";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/envelope");

  // the coupled run: 4 RVEs with their own seeds, so that the points differ
  coupling::RvePreparationParameters prep;
  prep.cells    = 4;
  prep.seed     = 7;
  auto material = std::make_shared<coupling::DemRveMaterial>(coupling::prepare_rve_template(prep));
  material->set_point_sampler([prep](const std::uint64_t key) {
    coupling::RvePreparationParameters q = prep;
    q.seed                               = coupling::point_seed(prep.seed, key);
    return coupling::prepare_rve_template(q);
  });
  std::vector<fem::Voigt> stresses;
  std::size_t             steps = 0;
  {
    const auto             t0 = std::chrono::steady_clock::now();
    std::ostringstream     log;
    fem::QuasiStaticSolver solver(
        MPI_COMM_WORLD, settings(dir + "/run"), programme(), material, log);
    const fem::RunSummary r = solver.run();
    ASSERT_TRUE(r.ok) << r.status;
    stresses = solver.committed_stresses();
    steps    = r.steps.size();
    std::printf("coupled run: %zu steps, %.2f s\n",
                r.steps.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  ASSERT_EQ(stresses.size(), 4u);
  ASSERT_NE(stresses[1][0], stresses[2][0]) << "per-point seeds give different points";
  const std::string checkpoint = dir + "/run/checkpoint.h5";
  ASSERT_TRUE(std::filesystem::exists(checkpoint));

  std::ofstream(dir + "/envelope/fits.csv")
      << "law,E_Pa,nu,alpha,phi_deg,psi_deg,h_Pa,M11,M12,M21,M22,m1,m2,residual\n"
         "hypoplastic,,,,,,,5e-8,-1e-8,-1e-8,6e-8,1e-8,2e-8,0.08\n";
  const unsigned int point = 2;
  ASSERT_EQ(command({"--checkpoint",
                     checkpoint,
                     "--point",
                     std::to_string(point),
                     "--directions",
                     "8",
                     "--fe-strain",
                     "2e-5",
                     "--envelope",
                     dir + "/envelope",
                     "--no-plot",
                     "--out",
                     dir + "/at_point"}),
            0);
  const std::string json = read_text(dir + "/at_point/summary.json");
  ASSERT_FALSE(json.empty());

  // the state's stress is that point's stress in the run and in its last per-point VTU
  const std::vector<double> reported = json_array(json, "stress_Pa", json.find("\"state\": {"));
  ASSERT_EQ(reported.size(), 3u);
  std::string last_vtu;
  for (const auto &e : std::filesystem::directory_iterator(dir + "/run"))
    if (std::regex_match(e.path().filename().string(), std::regex("points_[0-9]+\\.vtu")) &&
        e.path().string() > last_vtu)
      last_vtu = e.path().string();
  ASSERT_FALSE(last_vtu.empty()) << "per-point VTU written";
  const std::string vtu      = read_text(last_vtu);
  const char       *names[3] = {"sigma_xx", "sigma_yy", "sigma_xy"};
  const double      scale    = std::abs(stresses[point][0]) + std::abs(stresses[point][1]);
  for (unsigned int c = 0; c < 3; ++c)
    {
      EXPECT_LE(std::abs(reported[c] - stresses[point][c]), 1e-12 * scale) << names[c];
      const std::vector<double> column = vtu_array(vtu, names[c]);
      ASSERT_EQ(column.size(), 4u) << names[c];
      EXPECT_LE(std::abs(reported[c] - column[point]), 1e-12 * scale) << names[c] << " of the VTU";
    }
  EXPECT_EQ(json_number(json, "state", "point"), point);
  EXPECT_EQ(json_number(json, "state", "checkpoint_points"), 4);
  EXPECT_EQ(json_number(json, "state", "checkpoint_step"), steps);
  EXPECT_GT(json_number(json, "state", "grains"), 0);
  for (const char *method : {"probe", "condensed", "elastic"})
    {
      EXPECT_NE(json.find("\"" + std::string(method) + "\": [", json.find("\"tangents\": {")),
                std::string::npos)
          << method << " tangent";
      EXPECT_GT(json_number(json, "newton_iterations", method), 0) << method;
    }
  EXPECT_GT(json_number(json, "newton_iterations", "hypoplastic"), 0)
      << "the fitted hypoplastic law runs in the FE problem";
  EXPECT_EQ(json.find("not run"), std::string::npos);
  // The state of a checkpoint is loaded, not stepped: its condensed tangent needs the
  // predicted vertices that Assembly::restore_last_forces recomputes (without them condensed
  // vs probe read 0.23 or 0.35 and 1/cond 4e-3 or 4e-10, depending on the run).
  const double condensed_vs_probe =
      json_number(json, "frobenius_differences", "condensed_vs_probe");
  const double condensed_elastic =
      json_number(json, "frobenius_differences", "condensed_elastic_vs_elastic");
  const double rcond = json_number(json, "condensed", "reciprocal_condition");
  std::printf("point %u: condensed vs probe %.4f, condensed (mu = inf) vs elastic probe %.4f, "
              "1/cond %.3g\n",
              point,
              condensed_vs_probe,
              condensed_elastic,
              rcond);
  const std::size_t condensed_ok = json.find("\"ok\": ", json.find("\"condensed\": {"));
  ASSERT_NE(condensed_ok, std::string::npos);
  EXPECT_EQ(json.compare(condensed_ok, 10, "\"ok\": true"), 0)
      << "condensed tangent of the loaded state: " << json.substr(condensed_ok, 200);
  // Measured 0.0025; bound 0.004.
  EXPECT_LT(condensed_elastic, 0.004) << "condensed with mu = inf vs the elastic probe tangent";
  // Measured 0.364 with the coupling's default update (the fast protocol; 0.409 with the
  // legacy relaxation): sliding contacts, see coupling/README.md; bound ±0.02.
  EXPECT_NEAR(condensed_vs_probe, 0.364, 0.02) << "condensed vs probe tangent";
  // Measured 3.8e-3 (4e-10 in a run that read unset vertices).
  EXPECT_GT(rcond, 1e-4) << "reciprocal condition of the condensed system";

  // A second invocation on the same point gives the same tangents, condensation and
  // differences, byte for byte.
  ASSERT_EQ(command({"--checkpoint",
                     checkpoint,
                     "--point",
                     std::to_string(point),
                     "--no-fe",
                     "--no-plot",
                     "--out",
                     dir + "/at_point_again"}),
            0);
  const std::string again = read_text(dir + "/at_point_again/summary.json");
  const auto section = [](const std::string &text, const std::string &from, const std::string &to) {
    const std::size_t a = text.find("\"" + from + "\": ");
    const std::size_t b = text.find("\"" + to + "\": ", a);
    return a == std::string::npos || b == std::string::npos ? std::string() : text.substr(a, b - a);
  };
  for (const auto &[from, to] : {std::make_pair("tangents", "tangent_times_us"),
                                 std::make_pair("frobenius_differences", "fits")})
    {
      const std::string first = section(json, from, to), second = section(again, from, to);
      ASSERT_FALSE(first.empty()) << from;
      EXPECT_EQ(first, second) << from << " of two invocations on the same point";
    }
  const std::vector<double> initial = json_array(json, "initial_stress_Pa");
  ASSERT_EQ(initial.size(), 3u);
  for (unsigned int c = 0; c < 3; ++c)
    EXPECT_EQ(initial[c], reported[c]) << "the FE problem starts from the point's stress";

  // a checkpoint of another material: exit 2 naming --checkpoint
  {
    fem::SolverSettings    s = settings(dir + "/elastic");
    std::ostringstream     log;
    fem::QuasiStaticSolver solver(
        MPI_COMM_WORLD, s, programme(), std::make_shared<fem::LinearElastic>(40e6, 0.2), log);
    ASSERT_TRUE(solver.run().ok);
  }
  std::ofstream(dir + "/garbage.h5") << "not a checkpoint";
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--checkpoint", dir + "/missing.h5", "--point", "0"}, "--checkpoint"},
      {{"--checkpoint", dir + "/garbage.h5", "--point", "0"}, "--checkpoint"},
      {{"--checkpoint", dir + "/elastic/checkpoint.h5", "--point", "0"}, "--checkpoint"},
      {{"--checkpoint", checkpoint, "--point", "4"}, "--point"},
      {{"--checkpoint", checkpoint, "--point", "-1"}, "--point"},
      {{"--checkpoint", checkpoint}, "--point"},
      {{"--point", "0"}, "--point"},
      {{"--checkpoint", checkpoint, "--point", "0", "--cells", "5"}, "--cells"},
      {{"--checkpoint", checkpoint, "--point", "0", "--seed", "2"}, "--seed"},
      {{"--checkpoint", checkpoint, "--point", "0", "--strain", "1e-4,0,0"}, "--strain"}};
  for (const auto &[args, names_argument] : bad)
    {
      std::vector<std::string> a = args;
      for (const char *extra : {"--no-fe", "--no-plot", "--out"})
        a.emplace_back(extra);
      a.push_back(dir + "/bad");
      testing::internal::CaptureStderr();
      const int         rc  = fedem::compare_tangents_command(a);
      const std::string err = testing::internal::GetCapturedStderr();
      EXPECT_EQ(rc, 2) << args[0] << " " << (args.size() > 1 ? args[1] : "") << ": " << err;
      EXPECT_NE(err.find(names_argument), std::string::npos) << err;
      std::printf("%s", err.c_str());
    }
}
