#include "dem/state_io.h"

#include "dem/biaxial_sample.h"
#include "dem/sample_preparation.h"

#include <hdf5.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace
{
using dem::Assembly;
using dem::load_state;
using dem::save_state;
using dem::Vec2;
namespace fs = std::filesystem;

constexpr long n_before = 300; ///< steps before the save
constexpr long n_after  = 300; ///< steps after it

/// Regular n-gon of circumradius r around c, counter-clockwise.
std::vector<Vec2> regular_polygon(const Vec2 &c, double r, int n, double phase)
{
  std::vector<Vec2> v;
  for (int k = 0; k < n; ++k)
    {
      const double a = phase + 2 * M_PI * k / n;
      v.push_back(c + r * Vec2(std::cos(a), std::sin(a)));
    }
  return v;
}

/// 12 polygons (5 to 8 vertices) overlapping slightly in a box of 4 walls; the right and top
/// walls are servo-controlled at a target stress over the span of the opposite pair.
Assembly box_assembly(const std::string &integrator, const std::string &clip = "sutherland-hodgman")
{
  dem::SimulationParameters p;
  p.integrator    = integrator;
  p.clip          = clip;
  p.skin_fraction = 0.05;
  Assembly     a(p);
  const double r = 0.0105, h = 0.0185, margin = 0.01;
  for (int iy = 0; iy < 4; ++iy)
    for (int ix = 0; ix < 3; ++ix)
      {
        const int id = a.add_grain(regular_polygon(
            Vec2(margin + ix * h, margin + iy * h), r, 5 + (ix + iy) % 4, 0.1 * (ix + 2 * iy)));
        a.set_grain_velocity(
            id, Vec2(0.8 * std::sin(1.3 * id), 0.8 * std::cos(0.7 * id)), 5 * std::sin(id));
      }
  a.set_external_force(0, Vec2(0.5, -3.0), 0.01);
  const double lx = 2 * margin + 2 * h, ly = 2 * margin + 3 * h;
  dem::Wall    left, right, bottom, top;
  left.normal     = Vec2(-1, 0);
  left.position   = 0;
  right.normal    = Vec2(1, 0);
  right.position  = lx;
  bottom.normal   = Vec2(0, -1);
  bottom.position = 0;
  top.normal      = Vec2(0, 1);
  top.position    = ly;
  for (dem::Wall *w : {&right, &top})
    {
      w->control       = dem::WallControl::force;
      w->target_stress = 1e5;
      w->mass          = 0.5;
      w->damping       = 50;
    }
  right.span_walls[0] = 2;
  right.span_walls[1] = 3;
  top.span_walls[0]   = 0;
  top.span_walls[1]   = 1;
  a.add_wall(left);
  a.add_wall(right);
  a.add_wall(bottom);
  a.add_wall(top);
  return a;
}

/// 9 polygons in a periodic cell, drifting so that grains cross the cell boundary after
/// the save (wrapped at a neighbour-list rebuild).
Assembly periodic_assembly(const std::string &integrator,
                           const std::string &clip = "sutherland-hodgman")
{
  dem::SimulationParameters p;
  p.integrator    = integrator;
  p.clip          = clip;
  p.skin_fraction = 0.05;
  Assembly     a(p);
  const double r = 0.0105, h = 0.0185;
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 0; ix < 3; ++ix)
      {
        const int id = a.add_grain(regular_polygon(
            Vec2(0.0005 + ix * h, 0.0004 + iy * h), r, 6 + (ix + 2 * iy) % 3, 0.2 * (ix + iy)));
        a.set_grain_velocity(id,
                             Vec2(-0.5 + 0.6 * std::sin(1.7 * id), -0.4 + 0.6 * std::cos(0.9 * id)),
                             3 * std::cos(id));
      }
  dem::Mat2 cell;
  cell << 3 * h, 0.002, 0, 3 * h;
  a.set_periodic_cell(cell);
  return a;
}

bool same_bits(double a, double b)
{
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

void expect_same_values(const std::vector<double> &a,
                        const std::vector<double> &b,
                        const std::string         &what)
{
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_TRUE(same_bits(a[k], b[k])) << what << "[" << k << "]: " << a[k] << " vs " << b[k];
}

void expect_same(const Vec2 &a, const Vec2 &b, const std::string &what)
{
  EXPECT_TRUE(same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()))
      << what << ": (" << a.transpose() << ") vs (" << b.transpose() << ")";
}

void expect_same(const dem::MotionState &a, const dem::MotionState &b, const std::string &what)
{
  for (int k = 0; k < dem::max_derivatives; ++k)
    expect_same_values(a.d[k], b.d[k], what + ".d[" + std::to_string(k) + "]");
  expect_same_values(a.inv_mass, b.inv_mass, what + ".inv_mass");
}

/// Every stored double of the two assemblies has the same bits; every other field is equal.
void expect_bit_identical(const Assembly &a, const Assembly &b)
{
  EXPECT_TRUE(same_bits(a.time(), b.time())) << "time";
  EXPECT_EQ(a.step_count(), b.step_count());
  EXPECT_EQ(a.parameters().integrator, b.parameters().integrator);
  EXPECT_EQ(a.parameters().clip, b.parameters().clip);
  ASSERT_EQ(a.n_grains(), b.n_grains());
  for (int i = 0; i < a.n_grains(); ++i)
    {
      const dem::Grain &ga = a.grain(i), &gb = b.grain(i);
      const std::string g = "grain " + std::to_string(i);
      ASSERT_EQ(ga.shape.size(), gb.shape.size()) << g;
      for (std::size_t v = 0; v < ga.shape.size(); ++v)
        expect_same(ga.shape[v], gb.shape[v], g + " vertex");
      expect_same_values({ga.area, ga.mass, ga.inertia, ga.radius, ga.circumradius},
                         {gb.area, gb.mass, gb.inertia, gb.radius, gb.circumradius},
                         g + " mass properties");
    }
  expect_same(a.grain_motion(), b.grain_motion(), "grain motion");
  expect_same(a.wall_motion(), b.wall_motion(), "wall motion");
  expect_same_values(a.state().external_force, b.state().external_force, "external forces");
  expect_same_values(a.grain_forces(), b.grain_forces(), "grain forces");
  expect_same_values(a.state().wall_force, b.state().wall_force, "wall forces");
  expect_same_values(a.accumulated_slip(), b.accumulated_slip(), "accumulated slip");

  ASSERT_EQ(a.n_walls(), b.n_walls());
  for (int w = 0; w < a.n_walls(); ++w)
    {
      const dem::Wall  &wa = a.wall(w), &wb = b.wall(w);
      const std::string s = "wall " + std::to_string(w);
      expect_same(wa.normal, wb.normal, s + " normal");
      expect_same_values({wa.position,
                          wa.velocity,
                          wa.target_force,
                          wa.target_stress,
                          wa.mass,
                          wa.damping,
                          a.wall_load(w)},
                         {wb.position,
                          wb.velocity,
                          wb.target_force,
                          wb.target_stress,
                          wb.mass,
                          wb.damping,
                          b.wall_load(w)},
                         s + " fields");
      EXPECT_EQ(wa.control, wb.control) << s;
      EXPECT_EQ(wa.span_walls[0], wb.span_walls[0]) << s;
      EXPECT_EQ(wa.span_walls[1], wb.span_walls[1]) << s;
    }
  ASSERT_EQ(a.wall_contacts().size(), b.wall_contacts().size());
  for (std::size_t k = 0; k < a.wall_contacts().size(); ++k)
    {
      const dem::WallContact &ca = a.wall_contacts()[k], &cb = b.wall_contacts()[k];
      EXPECT_EQ(ca.grain, cb.grain);
      EXPECT_EQ(ca.wall, cb.wall);
      expect_same(ca.point, cb.point, "wall contact point");
      expect_same(ca.force, cb.force, "wall contact force");
    }

  ASSERT_EQ(a.contacts().size(), b.contacts().size());
  for (std::size_t k = 0; k < a.contacts().size(); ++k)
    {
      const dem::Contact &ca = a.contacts()[k], &cb = b.contacts()[k];
      const std::string   s = "contact " + std::to_string(k);
      EXPECT_TRUE(ca.key == cb.key) << s;
      expect_same_values({ca.history.tangential_displacement, ca.area, ca.normal_elastic, ca.slip},
                         {cb.history.tangential_displacement, cb.area, cb.normal_elastic, cb.slip},
                         s + " scalars");
      expect_same(ca.history.tangent, cb.history.tangent, s + " tangent");
      expect_same(ca.point, cb.point, s + " point");
      expect_same(ca.normal, cb.normal, s + " normal");
      expect_same(ca.force, cb.force, s + " force");
      expect_same(ca.branch, cb.branch, s + " branch");
      expect_same(ca.contact_line, cb.contact_line, s + " contact line");
      expect_same(ca.chord_midpoint, cb.chord_midpoint, s + " chord midpoint");
      EXPECT_EQ(ca.history.sliding, cb.history.sliding) << s;
      EXPECT_EQ(ca.sliding, cb.sliding) << s;
      EXPECT_EQ(ca.n_crossings, cb.n_crossings) << s;
    }

  EXPECT_EQ(a.periodic(), b.periodic());
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(same_bits(a.cell()(k), b.cell()(k))) << "cell entry " << k;
  const dem::AssemblyState sa = a.state(), sb = b.state();
  EXPECT_EQ(sa.neighbors_valid, sb.neighbors_valid);
  EXPECT_TRUE(same_bits(a.state().neighbor_skin, b.state().neighbor_skin)) << "skin";
  EXPECT_TRUE(a.state().neighbor_candidates == b.state().neighbor_candidates) << "candidate pairs";
  ASSERT_EQ(sa.neighbor_build_positions.size(), sb.neighbor_build_positions.size());
  for (std::size_t k = 0; k < sa.neighbor_build_positions.size(); ++k)
    expect_same(
        sa.neighbor_build_positions[k], sb.neighbor_build_positions[k], "neighbour build position");
}

/// A fresh path in the temporary directory; the file and its .tmp are removed at the end.
class TempPath
{
public:
  explicit TempPath(const std::string &name)
      : path_((fs::temp_directory_path() /
               ("fedem_state_io_" + std::to_string(::getpid()) + "_" + name))
                  .string())
  {
    remove();
  }
  ~TempPath() { remove(); }
  const std::string &str() const { return path_; }

private:
  void remove()
  {
    std::error_code ec;
    fs::remove(path_, ec);
    fs::remove(path_ + ".tmp", ec);
  }
  std::string path_;
};

std::vector<char> file_bytes(const std::string &path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string &path, const std::vector<char> &bytes)
{
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// Runs load_state and returns the message of the runtime_error it must throw.
std::string load_error(const std::string &path)
{
  try
    {
      load_state(path);
    }
  catch (const std::runtime_error &e)
    {
      return e.what();
    }
  ADD_FAILURE() << "load_state('" << path << "') did not throw";
  return "";
}

double max_slip(const Assembly &a)
{
  double s = 0;
  for (double x : a.accumulated_slip())
    s = std::max(s, x);
  return s;
}

/// Run, save, run on (A); load, run as many steps (B); A and B must agree bit for bit.
void check_restart(Assembly a, const std::string &tag)
{
  TempPath file("restart_" + tag + ".h5");
  ASSERT_TRUE(a.run(n_before).ok());
  ASSERT_FALSE(a.contacts().empty()) << "the scenario must have grain contacts at the save";
  save_state(a, file.str());
  EXPECT_FALSE(fs::exists(file.str() + ".tmp"));
  const std::vector<Vec2> built_at_save = a.state().neighbor_build_positions;

  const auto run_a = a.run(n_after);
  ASSERT_TRUE(run_a.ok()) << run_a.message;
  Assembly   b     = load_state(file.str());
  const auto run_b = b.run(n_after);
  ASSERT_TRUE(run_b.ok()) << run_b.message;

  EXPECT_GT(max_slip(a), 0.0) << "the scenario must have sliding contacts";
  bool                    rebuilt     = false;
  const std::vector<Vec2> built_after = a.state().neighbor_build_positions;
  for (std::size_t k = 0; k < built_at_save.size(); ++k)
    rebuilt = rebuilt || built_at_save[k] != built_after[k];
  EXPECT_TRUE(rebuilt) << "the neighbour list must be rebuilt after the save";
  expect_bit_identical(a, b);
}

TEST(StateIo, RestartIsBitIdenticalGearBox)
{
  check_restart(box_assembly("gear"), "gear_box");
}

TEST(StateIo, RestartIsBitIdenticalVerletBox)
{
  check_restart(box_assembly("verlet"), "verlet_box");
}

TEST(StateIo, RestartIsBitIdenticalGearPeriodic)
{
  check_restart(periodic_assembly("gear"), "gear_periodic");
}

TEST(StateIo, RestartIsBitIdenticalVerletPeriodic)
{
  check_restart(periodic_assembly("verlet"), "verlet_periodic");
}

// The walk clip keeps each pair's crossing edges from step to step (a cache the state file
// does not hold): a restart with an empty cache gives the same bits.
TEST(StateIo, RestartIsBitIdenticalWithTheWalkClip)
{
  check_restart(box_assembly("verlet", "walk"), "verlet_box_walk");
  check_restart(periodic_assembly("gear", "walk"), "gear_periodic_walk");
}

// The walk clip is part of the state: a restart continues with it, bit for bit.
TEST(StateIo, RestartIsBitIdenticalWalkClipPeriodic)
{
  Assembly                  a = periodic_assembly("verlet");
  dem::SimulationParameters p = a.parameters();
  p.clip                      = "walk";
  a.set_parameters(p);
  check_restart(a, "walk_periodic");
}

TEST(StateIo, PeriodicRestartCrossesTheCellBoundary)
{
  // The periodic scenario must wrap a grain after the save, or the restart tests above
  // would not cover the key shifts of wrapped contacts.
  Assembly a = periodic_assembly("gear");
  ASSERT_TRUE(a.run(n_before).ok());
  std::vector<Vec2> before;
  for (int i = 0; i < a.n_grains(); ++i)
    before.push_back(a.position(i));
  ASSERT_TRUE(a.run(n_after).ok());
  double largest_jump = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    largest_jump = std::max(largest_jump, (a.position(i) - before[i]).norm());
  EXPECT_GT(largest_jump, 0.5 * a.cell()(0, 0)) << "no grain was wrapped into the cell";
}

TEST(StateIo, SaveLoadSaveGivesIdenticalFiles)
{
  for (const bool periodic : {false, true})
    {
      Assembly a = periodic ? periodic_assembly("gear") : box_assembly("verlet");
      ASSERT_TRUE(a.run(n_before).ok());
      TempPath first("first.h5"), second("second.h5");
      save_state(a, first.str());
      const Assembly b = load_state(first.str());
      expect_bit_identical(a, b);
      // More than a second later: a time stamp anywhere in the file would now differ.
      std::this_thread::sleep_for(std::chrono::milliseconds(1100));
      save_state(b, second.str());
      const std::vector<char> bytes_first = file_bytes(first.str());
      EXPECT_GT(bytes_first.size(), 0u);
      EXPECT_TRUE(bytes_first == file_bytes(second.str()))
          << "save → load → save changed the file (periodic = " << periodic << ")";
    }
}

// The bytes are built and read in memory (HDF5's core driver): with no temporary directory
// they still round trip, equal to the file save_state writes.
TEST(StateIo, StateBytesNeedNoTemporaryDirectory)
{
  Assembly a = periodic_assembly("gear");
  ASSERT_TRUE(a.run(n_before).ok());
  TempPath file("bytes.h5");
  save_state(a, file.str());
  const std::vector<char> on_disk = file_bytes(file.str());
  const char *const       old     = std::getenv("TMPDIR");
  const std::string       kept    = old ? old : "";
  ::setenv("TMPDIR", "/nonexistent_dir_fedem", 1);
  std::string bytes, error;
  Assembly    b;
  try
    {
      bytes = dem::save_state_bytes(a);
      b     = dem::load_state_bytes(bytes, a);
    }
  catch (const std::exception &e)
    {
      error = e.what();
    }
  if (old)
    ::setenv("TMPDIR", kept.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
  ASSERT_EQ(error, "");
  EXPECT_TRUE(std::vector<char>(bytes.begin(), bytes.end()) == on_disk)
      << "save_state_bytes differs from the file save_state writes";
  expect_bit_identical(a, b);
  ASSERT_TRUE(a.run(n_after).ok());
  ASSERT_TRUE(b.run(n_after).ok());
  expect_bit_identical(a, b);
}

TEST(StateIo, EmptyAssemblyRoundTrips)
{
  dem::SimulationParameters p;
  p.integrator       = "gear-3/20";
  p.contact.friction = std::numeric_limits<double>::infinity();
  p.time_step        = 1e-6;
  const Assembly a(p);
  TempPath       file("empty.h5");
  save_state(a, file.str());
  const Assembly b = load_state(file.str());
  EXPECT_EQ(b.parameters().integrator, "gear-3/20");
  EXPECT_EQ(b.parameters().contact.friction, std::numeric_limits<double>::infinity());
  EXPECT_EQ(b.parameters().time_step, 1e-6);
  EXPECT_EQ(b.parameters().clip, "sutherland-hodgman");
  expect_bit_identical(a, b);
}

TEST(StateIo, MissingFileNamesThePath)
{
  const std::string path = "/nonexistent_dir_fedem/state.h5";
  const std::string msg  = load_error(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
}

TEST(StateIo, TextFileIsRejected)
{
  TempPath file("text.h5");
  {
    std::ofstream out(file.str());
    out << "step 12\nthis is not an HDF5 file\n";
  }
  const std::string msg = load_error(file.str());
  EXPECT_NE(msg.find(file.str()), std::string::npos) << msg;
  EXPECT_NE(msg.find("not an HDF5 file"), std::string::npos) << msg;
}

TEST(StateIo, TruncatedFileIsRejected)
{
  Assembly a = box_assembly("gear");
  ASSERT_TRUE(a.run(50).ok());
  TempPath file("truncated.h5");
  save_state(a, file.str());
  std::vector<char> bytes = file_bytes(file.str());
  bytes.resize(bytes.size() / 2);
  write_bytes(file.str(), bytes);
  const std::string msg = load_error(file.str());
  EXPECT_NE(msg.find(file.str()), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST(StateIo, OverwrittenBytesAreDetected)
{
  Assembly a = box_assembly("gear");
  ASSERT_TRUE(a.run(50).ok());
  TempPath file("damaged.h5");
  save_state(a, file.str());
  const std::vector<char> good = file_bytes(file.str());
  ASSERT_GT(good.size(), 256u);
  for (const double where : {0.25, 0.5, 0.75})
    {
      std::vector<char> bad   = good;
      const std::size_t start = static_cast<std::size_t>(where * static_cast<double>(bad.size()));
      for (std::size_t k = start; k < start + 32; ++k)
        bad[k] = static_cast<char>(bad[k] ^ 0x5a);
      write_bytes(file.str(), bad);
      const std::string msg = load_error(file.str());
      EXPECT_NE(msg.find(file.str()), std::string::npos) << "damage at " << where << ": " << msg;
      EXPECT_NE(msg.find("damaged"), std::string::npos) << "damage at " << where << ": " << msg;
    }
}

TEST(StateIo, OtherFormatVersionIsRejected)
{
  const Assembly a = box_assembly("gear");
  TempPath       file("version.h5");
  save_state(a, file.str());
  std::vector<char> bytes = file_bytes(file.str());
  const std::string header(bytes.data(), 512);
  const std::string field = "format_version " + std::to_string(dem::state_format_version);
  const std::size_t at    = header.find(field);
  ASSERT_NE(at, std::string::npos) << "no version in the header";
  bytes[at + field.size() - 1] = static_cast<char>('0' + dem::state_format_version + 1);
  write_bytes(file.str(), bytes);
  const std::string msg = load_error(file.str());
  EXPECT_NE(msg.find(file.str()), std::string::npos) << msg;
  EXPECT_NE(msg.find("format version " + std::to_string(dem::state_format_version + 1)),
            std::string::npos)
      << msg;
}

TEST(StateIo, EditedWithoutSaveStateIsDamaged)
{
  const Assembly a = box_assembly("gear");
  TempPath       file("edited.h5");
  save_state(a, file.str());
  const hid_t h5 = H5Fopen(file.str().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(h5, 0);
  ASSERT_GE(H5Adelete(h5, "magic"), 0);
  ASSERT_GE(H5Fclose(h5), 0);
  const std::string msg = load_error(file.str());
  EXPECT_NE(msg.find(file.str()), std::string::npos) << msg;
  EXPECT_NE(msg.find("damaged"), std::string::npos) << msg;
}

TEST(StateIo, ForeignHdf5FileIsRejected)
{
  TempPath    file("foreign.h5");
  const hid_t h5 = H5Fcreate(file.str().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(h5, 0);
  ASSERT_GE(H5Fclose(h5), 0);
  const std::string msg = load_error(file.str());
  EXPECT_NE(msg.find(file.str()), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a fedem-dem-state file"), std::string::npos) << msg;
}

TEST(StateIo, LoadIntoTemplateChecksTheSystem)
{
  const Assembly a = box_assembly("gear");
  TempPath       file("template.h5");
  save_state(a, file.str());
  EXPECT_NO_THROW(load_state(file.str(), box_assembly("verlet")));

  Assembly fewer = box_assembly("gear");
  fewer.add_grain(regular_polygon(Vec2(0.03, 0.03), 0.005, 4, 0));
  try
    {
      load_state(file.str(), fewer);
      ADD_FAILURE() << "a file with another grain count was accepted";
    }
  catch (const std::runtime_error &e)
    {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(file.str()), std::string::npos) << msg;
      EXPECT_NE(msg.find("12 grains, 13 expected"), std::string::npos) << msg;
    }
  EXPECT_THROW(load_state(file.str(), periodic_assembly("gear")), std::runtime_error);
}

TEST(StateIo, SaveIsAtomic)
{
  Assembly a = box_assembly("gear");
  TempPath file("atomic.h5");
  save_state(a, file.str());
  ASSERT_TRUE(a.run(20).ok());
  save_state(a, file.str());
  EXPECT_TRUE(fs::exists(file.str()));
  EXPECT_FALSE(fs::exists(file.str() + ".tmp"));
  EXPECT_EQ(load_state(file.str()).step_count(), 20);

  const std::string bad = "/nonexistent_dir_fedem/state.h5";
  try
    {
      save_state(a, bad);
      ADD_FAILURE() << "saving into a missing directory succeeded";
    }
  catch (const std::runtime_error &e)
    {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  EXPECT_FALSE(fs::exists(bad + ".tmp"));
}
} // namespace

// A biaxial sample with its floppy membrane (a force field with its own state) restarts
// bit-identically.
TEST(StateIo, MembraneRestartIsBitIdentical)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = 6;
  dem::BiaxialSample s    = dem::make_biaxial_sample(
      dem::box_voronoi_tessellation(vp), dem::SimulationParameters(), dem::BiaxialOptions());
  dem::Assembly &a = s.assembly;
  ASSERT_EQ(a.n_force_fields(), 1);
  ASSERT_TRUE(a.run(250).ok());
  const std::string path = ::testing::TempDir() + "membrane_state.h5";
  dem::save_state(a, path);
  ASSERT_TRUE(a.run(450).ok());
  dem::Assembly b = dem::load_state(path);
  ASSERT_EQ(b.n_force_fields(), 1);
  EXPECT_EQ(b.force_field(0).name(), "membrane");
  ASSERT_TRUE(b.run(450).ok());
  for (int k = 0; k < dem::max_derivatives; ++k)
    ASSERT_EQ(0,
              std::memcmp(a.grain_motion().d[k].data(),
                          b.grain_motion().d[k].data(),
                          a.grain_motion().d[k].size() * sizeof(double)))
        << "derivative " << k;
  const auto sa = a.force_field(0).state(), sb = b.force_field(0).state();
  EXPECT_TRUE(sa.reals == sb.reals);
  EXPECT_TRUE(sa.integers == sb.integers);
  EXPECT_GT(sa.integers.at("point_grain").size(), 0u);
}

// The box of the restart tests under the centripetal gravity of the box preparation (a force
// field with its own state, MODEL.md §5) restarts bit-identically, and the gravity acts: the
// same run without it ends elsewhere.
TEST(StateIo, GravityRestartIsBitIdentical)
{
  const Vec2   centre(0.028, 0.038);
  const double g = 2e4; // [1/s²]
  Assembly     a = box_assembly("gear");
  a.add_force_field(std::make_unique<dem::CentripetalGravity>(centre, g));
  Assembly without = box_assembly("gear");
  ASSERT_TRUE(a.run(n_before).ok());
  ASSERT_TRUE(without.run(n_before).ok());
  const std::string path = ::testing::TempDir() + "gravity_state.h5";
  save_state(a, path);
  ASSERT_TRUE(a.run(n_after).ok());
  ASSERT_TRUE(without.run(n_after).ok());
  Assembly b = load_state(path);
  ASSERT_EQ(b.n_force_fields(), 1);
  EXPECT_EQ(b.force_field(0).name(), "centripetal_gravity");
  ASSERT_TRUE(b.run(n_after).ok());
  expect_bit_identical(a, b);
  const auto sa = a.force_field(0).state(), sb = b.force_field(0).state();
  EXPECT_TRUE(sa.reals == sb.reals) << "centre and g";
  EXPECT_EQ(sb.reals.at("g"), std::vector<double>{g});
  double moved = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    moved = std::max(moved, (a.position(i) - without.position(i)).norm());
  std::printf(
      "largest displacement by the gravity over %ld steps: %.3g m\n", n_before + n_after, moved);
  EXPECT_GT(moved, 1e-7) << "the gravity changes the run";
}

// The reading of Lc (MODEL.md §2) is part of the state: a restart continues with it, bit for
// bit, and a state of the default reading has the bytes it had before the readings existed
// (the entry is written only for another reading, so the two files differ in size).
TEST(StateIo, ContactLengthReadingIsRestored)
{
  for (dem::ContactLength c :
       {dem::ContactLength::harmonic_diameter, dem::ContactLength::printed_centimetres})
    {
      Assembly                  a = periodic_assembly("gear");
      dem::SimulationParameters p = a.parameters();
      p.contact.contact_length    = c;
      a.set_parameters(p);
      check_restart(a, std::string("lc_") + dem::contact_length_name(c));
      const Assembly b = dem::load_state_bytes(dem::save_state_bytes(a));
      EXPECT_EQ(b.parameters().contact.contact_length, c);
    }
  Assembly       a = periodic_assembly("gear");
  const Assembly b = dem::load_state_bytes(dem::save_state_bytes(a));
  EXPECT_EQ(b.parameters().contact.contact_length, dem::ContactLength::harmonic_radius);
  dem::SimulationParameters p = a.parameters();
  p.contact.contact_length    = dem::ContactLength::harmonic_diameter;
  Assembly other              = a;
  other.set_parameters(p);
  EXPECT_GT(dem::save_state_bytes(other).size(), dem::save_state_bytes(a).size());
}

// Debian's HDF5 is not thread-safe: states saved and read by several threads at once (the
// prepared samples and mid-run states of `rve cyclic`, three threads at the same moment)
// crashed it. util::hdf5::QuietErrors holds the process's HDF5 lock; every thread here gets
// its own bytes back.
TEST(StateIo, StatesSavedAndReadByManyThreadsAtOnce)
{
  Assembly a = periodic_assembly("gear");
  ASSERT_TRUE(a.run(n_before).ok());
  const std::string        reference = dem::save_state_bytes(a);
  std::vector<std::thread> threads;
  std::vector<int>         good(4, 0);
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t]() {
      for (int k = 0; k < 25; ++k)
        {
          const std::string bytes = dem::save_state_bytes(a);
          const Assembly    b     = dem::load_state_bytes(bytes);
          good[t] += bytes == reference && dem::save_state_bytes(b) == reference;
        }
    });
  for (std::thread &t : threads)
    t.join();
  for (int t = 0; t < 4; ++t)
    EXPECT_EQ(good[t], 25) << "thread " << t;
}
