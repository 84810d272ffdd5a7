// The RVE size by statistical error (coupling/size_scatter.h): the scatter measures on samples
// of known spread, the choice of the size from a table and its refusals, a measured table
// that does not depend on the thread count and reads back as written, and the .prm entries
// that choose the cells from it.
#include "coupling/parameters.h"
#include "coupling/size_scatter.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace
{
using coupling::SizeScatterRow;
using coupling::SizeScatterTable;

/// The message of the std::runtime_error `f` throws ("" if none).
template <class F> std::string message_of(F &&f)
{
  try
    {
      f();
    }
  catch (const std::runtime_error &e)
    {
      return e.what();
    }
  return "";
}

TEST(SizeScatter, ScatterOfSamplesWithKnownSpread)
{
  // Four increments about the mean (−1000, −2000, 0) Pa, off by 10, −10, 20, −20 Pa in xx:
  // Σ|d|² = 1000 Pa², over n − 1 = 3, against |mean| = √5·1000 Pa.
  const double             expected = std::sqrt(1000. / 3.) / (std::sqrt(5.) * 1000.);
  const double             offset[] = {10, -10, 20, -20};
  std::vector<dem::Voigt3> start, end;
  for (int s = 0; s < 4; ++s)
    {
      // different starts: only the increments count
      start.emplace_back(-160e3 + 7. * s, -160e3 - 3. * s, 11. * s);
      end.push_back(start.back() + dem::Voigt3(-1000. + offset[s], -2000., 0.));
    }
  EXPECT_NEAR(coupling::level_scatter(start, end), expected, 1e-15);

  // The same spread at level 1 and twice it at level 2 (a response proportional to the
  // strain): the path's scatter is the level's.
  std::vector<std::vector<dem::Voigt3>> paths;
  for (int s = 0; s < 4; ++s)
    paths.push_back({start[s], end[s], start[s] + 2. * (end[s] - start[s])});
  EXPECT_NEAR(coupling::path_scatter(paths), expected, 1e-15);

  // A spread in the shear component counts twice in the Frobenius norm.
  std::vector<dem::Voigt3> shear_end;
  for (int s = 0; s < 4; ++s)
    shear_end.push_back(start[s] + dem::Voigt3(-1000., -2000., offset[s]));
  EXPECT_NEAR(coupling::level_scatter(start, shear_end), std::sqrt(2.) * expected, 1e-15);

  // identical samples: zero; one sample: no scatter
  EXPECT_EQ(coupling::level_scatter({start[0], start[0]}, {end[0], end[0]}), 0.);
  EXPECT_TRUE(std::isnan(coupling::level_scatter({start[0]}, {end[0]})));
  EXPECT_TRUE(std::isnan(coupling::path_scatter({paths[0]})));
  EXPECT_THROW(coupling::path_scatter({paths[0], {start[0], end[0]}}), std::invalid_argument);
}

SizeScatterTable table_of(const std::vector<std::pair<int, double>> &rows,
                          const std::string                         &conditions)
{
  SizeScatterTable t;
  t.conditions = conditions;
  for (const auto &[cells, scatter] : rows)
    {
      SizeScatterRow r;
      r.cells                  = cells;
      r.grains                 = cells * cells;
      r.scatter                = scatter;
      r.scatter_standard_error = scatter / 4;
      r.samples.resize(8);
      t.rows.push_back(r);
    }
  return t;
}

TEST(SizeScatter, ChoosesTheSmallestSizeWithinTheTarget)
{
  SizeScatterTable t = table_of({{3, 0.4}, {5, 0.2}, {7, 0.15}, {10, 0.08}}, "a 1\nb 2\n");
  t.rows[1].failed   = 1; // a size whose samples did not all finish is never chosen
  EXPECT_EQ(coupling::choose_rve_size(t, 0.5, "a 1\nb 2\n", "T").cells, 3);
  EXPECT_EQ(coupling::choose_rve_size(t, 0.2, "a 1\nb 2\n", "T").cells, 7);
  EXPECT_EQ(coupling::choose_rve_size(t, 0.15, "a 1\nb 2\n", "T").cells, 7);
  const coupling::SizeChoice c = coupling::choose_rve_size(t, 0.1, "a 1\nb 2\n", "T");
  EXPECT_EQ(c.cells, 10);
  EXPECT_EQ(c.scatter, 0.08);
  EXPECT_NE(c.text.find("10 x 10"), std::string::npos) << c.text;

  const std::string low =
      message_of([&] { coupling::choose_rve_size(t, 0.05, "a 1\nb 2\n", "T"); });
  EXPECT_NE(low.find("Target scatter"), std::string::npos) << low;
  EXPECT_NE(low.find("0.05"), std::string::npos) << low;
  EXPECT_NE(low.find("at least 0.08"), std::string::npos) << low;

  const std::string other =
      message_of([&] { coupling::choose_rve_size(t, 0.2, "a 1\nb 3\n", "T"); });
  EXPECT_NE(other.find("Scatter table"), std::string::npos) << other;
  EXPECT_NE(other.find("'b 3' (table: 'b 2')"), std::string::npos) << other;
}

coupling::DemRveSetup small_setup()
{
  coupling::DemRveSetup s;
  s.preparation.pressure             = 160e3;
  s.preparation.seed                 = 3;
  s.material.relaxation.stress_scale = 1e-4 * s.preparation.pressure;
  return s;
}

coupling::SizeScatterSettings small_settings()
{
  coupling::SizeScatterSettings settings;
  settings.cells   = {3, 4};
  settings.samples = 3;
  settings.levels  = 2;
  return settings;
}

TEST(SizeScatter, MeasuredTableIsThreadIndependentAndReadsBack)
{
  const coupling::DemRveSetup         setup    = small_setup();
  const coupling::SizeScatterSettings settings = small_settings();
  std::ostringstream                  log;
  const SizeScatterTable              one = coupling::measure_size_scatter(setup, settings, 1, log);
  const SizeScatterTable              two = coupling::measure_size_scatter(setup, settings, 2, log);
  ASSERT_EQ(one.rows.size(), 2u);
  ASSERT_EQ(two.rows.size(), 2u);
  for (std::size_t r = 0; r < 2; ++r)
    {
      const SizeScatterRow &a = one.rows[r], &b = two.rows[r];
      EXPECT_EQ(a.grains, settings.cells[r] * settings.cells[r]);
      ASSERT_EQ(a.samples.size(), 3u);
      EXPECT_EQ(a.scatter, b.scatter);
      EXPECT_TRUE(std::isfinite(a.scatter) && a.scatter > 0) << a.scatter;
      EXPECT_EQ(a.level_scatter.size(), 2u);
      for (std::size_t k = 0; k < 3; ++k)
        {
          ASSERT_EQ(a.samples[k].stress.size(), b.samples[k].stress.size());
          for (std::size_t l = 0; l < a.samples[k].stress.size(); ++l)
            EXPECT_EQ(a.samples[k].stress[l], b.samples[k].stress[l]);
          EXPECT_EQ(a.samples[k].seed, b.samples[k].seed);
        }
      // each sample is the pool template of that size: its first stress is the template's
      coupling::RvePreparationParameters prep = setup.preparation;
      prep.cells                              = settings.cells[r];
      prep.template_pool_size                 = settings.samples;
      const dem::PreparedSample t1            = coupling::prepare_pool_template(prep, 1);
      EXPECT_EQ(a.samples[1].stress.front(), dem::initial_rve_state(t1).stress);
      // the path compresses: the axial stress grows in magnitude
      EXPECT_EQ(a.failed, 0);
      EXPECT_LT(a.samples[0].stress.back()[1], a.samples[0].stress.front()[1]);
    }

  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "fedem_test_size_scatter";
  std::filesystem::remove_all(dir);
  coupling::write_size_scatter(one, dir);
  EXPECT_TRUE(std::filesystem::exists(dir / "size_scatter.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "size_scatter_samples.csv"));
  const SizeScatterTable back = coupling::read_size_scatter(dir / "summary.json");
  EXPECT_EQ(back.conditions, coupling::size_scatter_conditions(setup));
  ASSERT_EQ(back.rows.size(), 2u);
  for (std::size_t r = 0; r < 2; ++r)
    {
      EXPECT_EQ(back.rows[r].cells, one.rows[r].cells);
      EXPECT_EQ(back.rows[r].failed, one.rows[r].failed);
      EXPECT_EQ(back.rows[r].scatter, one.rows[r].scatter); // shortest round-trip numbers
    }
  std::filesystem::remove_all(dir);

  // a damaged or foreign file is refused, naming it
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "summary.json") << "{\"kind\": \"pareto\"}\n";
  const std::string foreign =
      message_of([&] { coupling::read_size_scatter(dir / "summary.json"); });
  EXPECT_NE(foreign.find("not a summary.json of fedem size-scatter"), std::string::npos) << foreign;
  std::filesystem::remove_all(dir);
}

/// Subsections "DEM RVE" and "Adaptivity" of `entries` read at 160 kPa.
coupling::DemRveSetup parse(const std::string &entries)
{
  dealii::ParameterHandler prm;
  coupling::declare_dem_rve_parameters(prm);
  prm.parse_input_from_string("subsection DEM RVE\n" + entries + "end\n");
  return coupling::parse_dem_rve_parameters(prm, 160e3);
}

TEST(SizeScatter, TargetScatterChoosesTheCells)
{
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "fedem_test_size_scatter_prm";
  std::filesystem::remove_all(dir);
  const std::string base = "  set Seed = 3\n  set Friction = 0.5\n";
  // a table for this material (the conditions of the file's own setup)
  coupling::write_size_scatter(
      table_of({{5, 0.3}, {7, 0.2}, {10, 0.1}}, coupling::size_scatter_conditions(parse(base))),
      dir);
  const std::string table = (dir / "summary.json").string();

  const coupling::DemRveSetup chosen =
      parse(base + "  set Target scatter = 0.25\n  set Scatter table = " + table + "\n");
  EXPECT_EQ(chosen.preparation.cells, 7);
  EXPECT_EQ(chosen.size_scatter, 0.2);
  EXPECT_NE(chosen.size_choice.find("7 x 7"), std::string::npos) << chosen.size_choice;
  EXPECT_EQ(parse(base).preparation.cells, 5); // no target: the entry Cells

  const std::string no_table = message_of([&] { parse(base + "  set Target scatter = 0.2\n"); });
  EXPECT_NE(no_table.find("needs entry 'Scatter table'"), std::string::npos) << no_table;
  const std::string no_target =
      message_of([&] { parse(base + "  set Scatter table = " + table + "\n"); });
  EXPECT_NE(no_target.find("'Target scatter' > 0"), std::string::npos) << no_target;
  const std::string too_low = message_of(
      [&] { parse(base + "  set Target scatter = 0.05\n  set Scatter table = " + table + "\n"); });
  EXPECT_NE(too_low.find("at least 0.1"), std::string::npos) << too_low;
  // a table measured for another friction is refused, naming the line
  const std::string other = message_of([&] {
    parse("  set Seed = 3\n  set Friction = 0.25\n  set Target scatter = 0.25\n"
          "  set Scatter table = " +
          table + "\n");
  });
  EXPECT_NE(other.find("another material"), std::string::npos) << other;
  EXPECT_NE(other.find("contact"), std::string::npos) << other;
  const std::string missing = message_of([&] {
    parse(base + "  set Target scatter = 0.25\n  set Scatter table = " + table + ".none\n");
  });
  EXPECT_NE(missing.find("cannot be read"), std::string::npos) << missing;
  std::filesystem::remove_all(dir);
}
} // namespace

namespace
{
// The committed table (examples/size_scatter/summary.json, `fedem size-scatter` on the main
// job) was measured for the main job's RVE: its conditions are those of the main job's and
// the footing's input, and the main job's 10 x 10 grains are the size it gives for a scatter
// of 0.1. Fails when the main job's material changes without the table being measured again.
TEST(SizeScatter, CommittedTableServesTheMainJob)
{
  const char *source = std::getenv("FEDEM_SOURCE_DIR");
  ASSERT_NE(source, nullptr) << "FEDEM_SOURCE_DIR (set by tests/coupling/CMakeLists.txt)";
  const std::filesystem::path root(source);
  const SizeScatterTable      table =
      coupling::read_size_scatter(root / "examples/size_scatter/summary.json");
  for (const char *prm :
       {"examples/coupling/biaxial_band.prm", "examples/coupling/footing_dem.prm"})
    {
      const coupling::DemRveProblem p = coupling::read_dem_rve_problem((root / prm).string());
      EXPECT_EQ(table.conditions, coupling::size_scatter_conditions(p.setup)) << prm;
      if (std::string(prm).find("biaxial_band") != std::string::npos)
        {
          EXPECT_EQ(coupling::choose_rve_size(table, 0.1, table.conditions, "committed").cells,
                    p.setup.preparation.cells);
        }
    }
}
} // namespace
