// The ParameterHandler adapter: defaults parse, bad values are rejected with a
// message naming the entry, the value and the allowed range.
#include "parameters.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

using namespace fem;

namespace
{
/// Expects read_parameters_from_string to throw with every fragment in its message.
void expect_rejected(const std::string &text, const std::vector<std::string> &fragments)
{
  try
    {
      read_parameters_from_string(text, ".");
      ADD_FAILURE() << "accepted:\n" << text;
    }
  catch (const std::runtime_error &e)
    {
      for (const auto &f : fragments)
        EXPECT_NE(std::string(e.what()).find(f), std::string::npos)
            << "message lacks '" << f << "':\n"
            << e.what();
    }
}
} // namespace

TEST(Parameters, DefaultsParse)
{
  const RunParameters p = read_parameters_from_string("", ".");
  EXPECT_EQ(p.problem, "biaxial") << "default problem";
  EXPECT_EQ(p.settings.degree, 2u) << "default degree";
  EXPECT_EQ(p.material, "linear elastic") << "default material";
  EXPECT_NE(default_parameters().find("Young's modulus"), std::string::npos)
      << "print-parameters lists the entries";
}

TEST(Parameters, OutOfRangeValuesNameTheEntryAndRange)
{
  expect_rejected("subsection Material\n  set Young's modulus = -5\nend\n",
                  {"Young's modulus", "-5", "1"});
  expect_rejected("subsection Finite element\n  set Degree = 3\nend\n", {"Degree", "3", "2"});
  expect_rejected("subsection Material\n  set Poisson's ratio = 0.5\nend\n",
                  {"Poisson's ratio", "0.5", "0.49"});
  expect_rejected("subsection Loading\n  set Platens = sticky\nend\n",
                  {"Platens", "sticky", "rough"});
}

TEST(Parameters, UnknownEntriesAndInconsistentValuesAreRejected)
{
  expect_rejected("subsection Material\n  set Youngs modulus = 5\nend\n", {"Youngs modulus"});
  expect_rejected("subsection Problem\n  set Type = footing\nend\n"
                  "subsection Geometry\n  set Width = 1\n  set Footing width = 2\nend\n",
                  {"Footing width", "Width"});
  expect_rejected("subsection Material\n  set Type = elastoplastic\nend\n", {"Response table"});
  expect_rejected("subsection Material\n  set Type = elastoplastic\n"
                  "  set Response table = table.csv\nend\n"
                  "subsection Loading\n  set Initial pressure = 0\nend\n",
                  {"Initial pressure", "Minimum pressure"});
}

TEST(Parameters, CheckpointAndOutputSection)
{
  const RunParameters p = read_parameters_from_string("subsection Checkpoint and output\n"
                                                      "  set Checkpoint interval = 5\n"
                                                      "  set Restart file = run/checkpoint.h5\n"
                                                      "  set Stop after steps = 7\n"
                                                      "  set Snapshot points = 3, corners, 12\n"
                                                      "  set Point output = false\nend\n",
                                                      ".");
  EXPECT_EQ(p.settings.checkpoint_interval, 5u);
  EXPECT_EQ(p.settings.restart_file, "run/checkpoint.h5");
  EXPECT_EQ(p.settings.stop_after_steps, 7u);
  EXPECT_EQ(p.settings.snapshot_points, (std::vector<unsigned int>{3, 12}));
  EXPECT_TRUE(p.settings.snapshot_corners);
  EXPECT_FALSE(p.settings.point_output);
  expect_rejected("subsection Checkpoint and output\n  set Snapshot points = 3, edges\nend\n",
                  {"Snapshot points", "edges"});
  expect_rejected("subsection Checkpoint and output\n  set Checkpoint interval = -1\nend\n",
                  {"Checkpoint interval", "-1"});
}

// parameter_file_text expands `include FILE` as deal.II reads it: the expanded text parses to
// the same parameters as the file, nested includes are expanded, a cycle is refused.
TEST(Parameters, IncludesExpandedForTheProvenance)
{
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "fem_test_parameter_includes";
  std::filesystem::create_directories(dir);
  const auto write = [&](const char *name, const std::string &text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::string inner  = write("inner.prm", "subsection Geometry\n  set Cells x = 7\nend\n");
  const std::string middle = write("middle.prm",
                                   "  include " + inner + "  # the mesh\nsubsection Geometry\n" +
                                       "  set Cells y = 9\nend\n");
  const std::string outer  = write(
      "outer.prm", "include " + middle + "\nsubsection Problem\n" + "  set Type = biaxial\nend\n");
  const std::string   text = parameter_file_text(outer);
  const RunParameters a    = read_parameters(outer);
  const RunParameters b    = read_parameters_from_string(text, dir.string());
  EXPECT_EQ(a.biaxial.cells_x, 7u);
  EXPECT_EQ(a.biaxial.cells_y, 9u);
  EXPECT_EQ(b.biaxial.cells_x, 7u);
  EXPECT_EQ(b.biaxial.cells_y, 9u);
  EXPECT_EQ(text.find("\ninclude"), std::string::npos) << text;
  EXPECT_NE(text.find("set Cells x = 7"), std::string::npos) << text;
  EXPECT_NE(text.find("# end of " + inner), std::string::npos) << text;

  const std::string loop = write("loop.prm", "include " + (dir / "loop.prm").string() + "\n");
  EXPECT_THROW(parameter_file_text(loop), std::runtime_error);
  EXPECT_THROW(parameter_file_text((dir / "missing.prm").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}
