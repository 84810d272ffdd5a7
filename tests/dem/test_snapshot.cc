// Snapshot writers (dem/snapshot.h): CSV content against a two-square case with a known
// overlap force and wall forces, well-formed and deterministic SVG, file naming.

#include "dem/snapshot.h"

#include "dem/homogenization.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace
{
using dem::Vec2;

const double ell        = 0.01; // side of the squares [m]
const double delta      = 1e-4; // overlap of the squares along x [m]
const double wall_depth = 5e-5; // penetration of the bottom vertices into the wall [m]

/// Two fixed unit squares overlapping by delta along x, on a wall penetrated by wall_depth,
/// after one step (zero velocities: the forces are purely elastic).
dem::Assembly two_squares()
{
  dem::Assembly a;
  a.add_grain({{0, 0}, {ell, 0}, {ell, ell}, {0, ell}});
  const double x = ell - delta;
  a.add_grain({{x, 0}, {x + ell, 0}, {x + ell, ell}, {x, ell}});
  dem::Wall w;
  w.normal   = Vec2(0, -1);
  w.position = -wall_depth; // the wall is the line y = wall_depth
  a.add_wall(w);
  a.set_grain_fixed(0, true);
  a.set_grain_fixed(1, true);
  const dem::StepResult r = a.step();
  EXPECT_TRUE(r.ok()) << r.message;
  return a;
}

std::string read(const std::string &path)
{
  std::ifstream      f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> split(const std::string &line, char sep)
{
  std::vector<std::string> out;
  std::stringstream        s(line);
  std::string              field;
  while (std::getline(s, field, sep))
    out.push_back(field);
  return out;
}

/// Data rows of a snapshot CSV (after the '#' line and the header), split into fields.
std::vector<std::vector<std::string>> rows(const std::string &path, std::string &header)
{
  std::ifstream f(path);
  std::string   line;
  std::getline(f, line);
  EXPECT_EQ(line.rfind("# ", 0), 0u) << path << ": first line is not a '#' comment";
  std::getline(f, header);
  std::vector<std::vector<std::string>> r;
  while (std::getline(f, line))
    r.push_back(split(line, ','));
  return r;
}

std::filesystem::path fresh_dir(const std::string &name)
{
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("test_snapshot_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Minimal XML check: tags are balanced and properly nested; returns the first problem.
std::string xml_problem(const std::string &s)
{
  std::vector<std::string> stack;
  for (std::size_t p = s.find('<'); p != std::string::npos; p = s.find('<', p + 1))
    {
      const std::size_t q = s.find('>', p);
      if (q == std::string::npos)
        return "unterminated tag at " + std::to_string(p);
      const std::string tag = s.substr(p + 1, q - p - 1);
      if (tag.empty())
        return "empty tag";
      if (tag.back() == '/')
        continue;
      const std::string name =
          tag.substr(tag[0] == '/', tag.find_first_of(" \n") - (tag[0] == '/'));
      if (tag[0] == '/')
        {
          if (stack.empty() || stack.back() != name)
            return "unexpected </" + name + ">";
          stack.pop_back();
        }
      else
        stack.push_back(name);
    }
  return stack.empty() ? "" : "unclosed <" + stack.back() + ">";
}

std::size_t count(const std::string &s, const std::string &what)
{
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1))
    ++n;
  return n;
}

TEST(Snapshot, CsvOfTwoSquaresHasTheKnownForces)
{
  const dem::Assembly a = two_squares();
  ASSERT_EQ(a.contacts().size(), 1u);
  const auto               dir   = fresh_dir("csv");
  const dem::SnapshotFiles files = dem::write_snapshot_csv(a, (dir / "state").string());
  EXPECT_EQ(files.grains, (dir / "state_grains.csv").string());
  EXPECT_EQ(files.contacts, (dir / "state_contacts.csv").string());

  // f_n = kn A / Lc with A = delta ell and 1/Lc = 1/R, R = sqrt(ell²/π) (MODEL.md §2).
  const double kn = dem::SimulationParameters{}.contact.normal_stiffness;
  const double fn = kn * delta * ell / std::sqrt(ell * ell / M_PI);

  std::string header;
  const auto  c = rows(files.contacts, header);
  EXPECT_EQ(header, "kind,i,j,x,y,nx,ny,fx,fy,fn,ft,sliding");
  ASSERT_EQ(c.size(), 5u) << "one grain contact and four vertex–wall contacts";
  for (const auto &r : c)
    ASSERT_EQ(r.size(), 12u);
  EXPECT_EQ(c[0][0], "grain");
  EXPECT_EQ(c[0][1], "0");
  EXPECT_EQ(c[0][2], "1");
  EXPECT_NEAR(std::stod(c[0][3]), ell - delta / 2, 1e-12) << "overlap centroid x";
  EXPECT_NEAR(std::stod(c[0][4]), ell / 2, 1e-12) << "overlap centroid y";
  EXPECT_NEAR(std::stod(c[0][5]), 1, 1e-12) << "normal from 0 to 1";
  EXPECT_NEAR(std::stod(c[0][7]), -fn, 1e-9 * fn) << "force on grain 0 pushes it to −x";
  EXPECT_NEAR(std::stod(c[0][8]), 0, 1e-9 * fn);
  EXPECT_NEAR(std::stod(c[0][9]), fn, 1e-9 * fn) << "fn is compression positive";
  EXPECT_EQ(c[0][11], "0");

  const double fw = dem::SimulationParameters{}.wall_stiffness * wall_depth;
  for (std::size_t k = 1; k < c.size(); ++k)
    {
      EXPECT_EQ(c[k][0], "wall");
      EXPECT_EQ(c[k][2], "0") << "wall index";
      EXPECT_NEAR(std::stod(c[k][4]), 0, 1e-15) << "penetrating vertex on y = 0";
      EXPECT_NEAR(std::stod(c[k][8]), fw, 1e-9 * fw) << "wall pushes the grain up";
      EXPECT_NEAR(std::stod(c[k][9]), fw, 1e-9 * fw);
    }

  // Per-grain pressure of grain 0: σ = ℓ ⊗ f / A_g with ℓ from its centroid to the contact
  // point and to the two wall vertices.
  const double lx  = ell / 2 - delta / 2;
  const double sxx = lx * -fn / (ell * ell), syy = 2 * (-ell / 2) * fw / (ell * ell);
  const double p0 = -(sxx + syy) / 2;
  const auto   g  = rows(files.grains, header);
  EXPECT_EQ(header, "grain,vertex,x,y,cx,cy,slip,pressure");
  ASSERT_EQ(g.size(), 8u) << "two squares, four vertices each";
  for (std::size_t k = 0; k < g.size(); ++k)
    {
      ASSERT_EQ(g[k].size(), 8u);
      EXPECT_EQ(std::stoul(g[k][0]), k / 4);
      EXPECT_EQ(std::stoul(g[k][1]), k % 4);
      EXPECT_EQ(std::stod(g[k][6]), 0.0) << "no slip";
    }
  EXPECT_NEAR(std::stod(g[0][7]), p0, 1e-9 * std::abs(p0));
  EXPECT_NEAR(std::stod(g[0][4]), ell / 2, 1e-15) << "centroid x of grain 0";
  EXPECT_NEAR(std::stod(g[4][7]), dem::grain_pressures(a)[1], 1e-9 * std::abs(p0));
}

TEST(Snapshot, DirectoryNamingAndDeterminism)
{
  const dem::Assembly a  = two_squares();
  const auto          d1 = fresh_dir("det1"), d2 = fresh_dir("det2");
  const auto          f1 = dem::write_snapshot_csv(a, d1.string());
  const auto          f2 = dem::write_snapshot_csv(dem::Assembly(a), d2.string() + "/");
  EXPECT_EQ(f1.grains, (d1 / "grains.csv").string());
  EXPECT_EQ(f2.contacts, (d2 / "contacts.csv").string());
  EXPECT_EQ(read(f1.grains), read(f2.grains));
  EXPECT_EQ(read(f1.contacts), read(f2.contacts));

  dem::SvgOptions o;
  o.title = "two squares <test> & walls";
  dem::write_snapshot_svg(a, (d1 / "s.svg").string(), o);
  dem::write_snapshot_svg(a, (d2 / "s.svg").string(), o);
  EXPECT_EQ(read((d1 / "s.svg").string()), read((d2 / "s.svg").string()));
  EXPECT_THROW(dem::write_snapshot_csv(a, (d1 / "missing" / "x").string()), std::runtime_error);
}

TEST(Snapshot, SvgIsWellFormedWithChainsWallsAndFlippedY)
{
  const dem::Assembly a   = two_squares();
  const auto          dir = fresh_dir("svg");
  dem::SvgOptions     o;
  o.title = "a & b";
  dem::write_snapshot_svg(a, (dir / "default.svg").string(), o);
  const std::string s = read((dir / "default.svg").string());
  EXPECT_EQ(s.rfind("<svg ", 0), 0u);
  EXPECT_EQ(s.substr(s.size() - 7), "</svg>\n");
  EXPECT_EQ(xml_problem(s), "");
  EXPECT_EQ(count(s, "<polygon "), 2u) << "one polygon per grain";
  EXPECT_EQ(count(s, "<line "), 1u) << "one wall";
  EXPECT_EQ(count(s, "<polyline "), 0u) << "a single contact is not above 1 × the mean force";
  EXPECT_NE(s.find("a &amp; b"), std::string::npos) << "title escaped";
  EXPECT_NE(s.find("linearGradient"), std::string::npos) << "colour bar";

  o.force_threshold = 0.5;
  o.field           = dem::SnapshotField::slip;
  dem::write_snapshot_svg(a, (dir / "chains.svg").string(), o);
  const std::string c = read((dir / "chains.svg").string());
  EXPECT_EQ(xml_problem(c), "");
  EXPECT_EQ(count(c, "<polyline "), 1u);
  EXPECT_NE(c.find("accumulated slip"), std::string::npos);

  // y up in the model, down in SVG: vertex (0, 0) of grain 0 lies below (ell, ell).
  const std::size_t p   = s.find("points=\"", s.find("<polygon ")) + 8;
  const auto        pts = split(s.substr(p, s.find('"', p) - p), ' ');
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_GT(std::stod(split(pts[0], ',')[1]), std::stod(split(pts[2], ',')[1]));
  EXPECT_LT(std::stod(split(pts[0], ',')[0]), std::stod(split(pts[2], ',')[0]));

  o.width_px = 0;
  EXPECT_THROW(dem::write_snapshot_svg(a, (dir / "bad.svg").string(), o), dem::ParameterError);
}
} // namespace
