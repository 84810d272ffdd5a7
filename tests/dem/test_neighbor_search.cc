// Broad phase (neighbor_search.h): the cell-list search equals the O(N²) reference
// exactly (same sorted list) on random open and periodic configurations, rectangular and
// sheared cells, several grain counts; both equal the definition |x_j + H k − x_i| <
// r_i + r_j + skin checked over all images; the list is canonical (sorted, unique, i < j).
#include "dem/neighbor_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <sstream>

using dem::CandidatePair;
using dem::Mat2;
using dem::Vec2;

namespace
{
struct Configuration
{
  std::vector<Vec2>   position;
  std::vector<double> radius;
  double              skin     = 0;
  bool                periodic = false;
  Mat2                cell     = Mat2::Identity();
};

/// n grains with radii in [r_min, r_max], uniform in the cell (periodic) or in a box of
/// size box (open), skin = skin_fraction · r_max.
Configuration random_configuration(int           n,
                                   bool          periodic,
                                   const Mat2   &cell,
                                   double        box,
                                   double        r_min,
                                   double        r_max,
                                   double        skin_fraction,
                                   std::uint64_t seed)
{
  std::mt19937_64                        rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Configuration                          c;
  c.periodic = periodic;
  c.cell     = cell;
  c.skin     = skin_fraction * r_max;
  for (int i = 0; i < n; ++i)
    {
      const Vec2 s(u(rng), u(rng));
      c.position.push_back(periodic ? Vec2(cell * s) : Vec2(box * s));
      c.radius.push_back(r_min + (r_max - r_min) * u(rng));
    }
  return c;
}

/// All (i < j, k) with |x_j + H k − x_i| < r_i + r_j + skin over images k ∈ [−2, 2]².
std::vector<CandidatePair> by_definition(const Configuration &c)
{
  std::vector<CandidatePair> out;
  const int                  n  = static_cast<int>(c.position.size());
  const int                  kr = c.periodic ? 2 : 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int kx = -kr; kx <= kr; ++kx)
        for (int ky = -kr; ky <= kr; ++ky)
          {
            const Vec2   d   = c.position[j] + c.cell * Vec2(kx, ky) - c.position[i];
            const double cut = c.radius[i] + c.radius[j] + c.skin;
            if (d.squaredNorm() < cut * cut)
              out.push_back({i, j, static_cast<std::int8_t>(kx), static_cast<std::int8_t>(ky)});
          }
  std::sort(out.begin(), out.end());
  return out;
}

std::string describe(const std::vector<CandidatePair> &a, const std::vector<CandidatePair> &b)
{
  std::ostringstream s;
  s << a.size() << " vs " << b.size() << " pairs";
  for (std::size_t k = 0; k < std::max(a.size(), b.size()); ++k)
    if (k >= a.size() || k >= b.size() || !(a[k] == b[k]))
      {
        s << "; first difference at " << k;
        if (k < a.size())
          s << ": (" << a[k].i << ", " << a[k].j << ", " << int(a[k].kx) << ", " << int(a[k].ky)
            << ")";
        if (k < b.size())
          s << " vs (" << b[k].i << ", " << b[k].j << ", " << int(b[k].kx) << ", " << int(b[k].ky)
            << ")";
        break;
      }
  return s.str();
}

void check_canonical(const std::vector<CandidatePair> &p)
{
  for (std::size_t k = 0; k < p.size(); ++k)
    {
      EXPECT_LT(p[k].i, p[k].j) << "pair " << k;
      if (k > 0)
        {
          EXPECT_TRUE(p[k - 1] < p[k]) << "not strictly increasing at " << k;
        }
    }
}

void check_configuration(const Configuration &c, const std::string &what)
{
  SCOPED_TRACE(what);
  std::vector<CandidatePair> fast, brute;
  dem::find_candidate_pairs(c.position, c.radius, c.skin, c.periodic, c.cell, fast);
  dem::find_candidate_pairs_brute_force(c.position, c.radius, c.skin, c.periodic, c.cell, brute);
  EXPECT_TRUE(fast == brute) << "cell list vs brute force: " << describe(fast, brute);
  const auto def = by_definition(c);
  EXPECT_TRUE(brute == def) << "brute force vs definition: " << describe(brute, def);
  check_canonical(fast);
}

Mat2 cell_matrix(double lx, double ly, double shear)
{
  Mat2 h;
  h << lx, shear * ly, 0, ly;
  return h;
}
} // namespace

TEST(NeighborSearch, OpenConfigurationsMatchBruteForce)
{
  for (int n : {0, 1, 2, 7, 60, 400, 2000})
    for (std::uint64_t seed : {1u, 2u, 3u})
      {
        // Box size so that the packing fraction of the bounding circles is about 0.6.
        const double box = std::sqrt(n * M_PI * 0.56 / 0.6) + 1;
        const auto   c = random_configuration(n, false, Mat2::Identity(), box, 0.5, 1.0, 0.2, seed);
        check_configuration(c, "open, n = " + std::to_string(n) + ", seed " + std::to_string(seed));
      }
}

// A dense cluster and one grain far away (the number of bins is capped); equal radii with
// a zero skin; very different radii.
TEST(NeighborSearch, OpenSpecialCases)
{
  auto c = random_configuration(300, false, Mat2::Identity(), 20, 0.5, 1.0, 0.2, 7);
  c.position.push_back(Vec2(1e6, -3e5));
  c.radius.push_back(1.0);
  check_configuration(c, "scattered");
  check_configuration(random_configuration(500, false, Mat2::Identity(), 25, 0.5, 0.5, 0.0, 8),
                      "equal radii");
  check_configuration(random_configuration(500, false, Mat2::Identity(), 40, 0.05, 3.0, 0.1, 9),
                      "polydisperse");
  // Grains on a line (degenerate bounding box).
  Configuration line;
  for (int i = 0; i < 100; ++i)
    {
      line.position.emplace_back(0.9 * i, 0.0);
      line.radius.push_back(0.5);
    }
  line.skin = 0.05;
  check_configuration(line, "line");
}

TEST(NeighborSearch, PeriodicConfigurationsMatchBruteForce)
{
  for (double shear : {0.0, 0.3, -0.45, 1.2})
    for (int n : {2, 9, 50, 300, 1500})
      for (std::uint64_t seed : {11u, 12u})
        {
          const double side = std::sqrt(n * M_PI * 0.56 / 0.6);
          const Mat2   h    = cell_matrix(side * 1.3, side / 1.3, shear);
          double       h1, h2;
          {
            const double area = std::abs(h.determinant());
            h1                = area / h.col(1).norm();
            h2                = area / h.col(0).norm();
          }
          const double cut_max = std::min(h1, h2) / 1.01;
          const double r_max   = std::min(1.0, cut_max / 2.2);
          const auto   c       = random_configuration(n, true, h, 0, 0.5 * r_max, r_max, 0.2, seed);
          check_configuration(c,
                              "periodic, shear " + std::to_string(shear) +
                                  ", n = " + std::to_string(n) + ", seed " + std::to_string(seed));
        }
}

// Grains on the cell boundary (scaled coordinates 0 and just below 1), pairs across the
// corner, and a cell only just large enough for the cut-off (fewer than three bins).
TEST(NeighborSearch, PeriodicSpecialCases)
{
  const Mat2    h = cell_matrix(10, 8, 0.25);
  Configuration c;
  c.periodic = true;
  c.cell     = h;
  c.skin     = 0.1;
  for (const Vec2 &s : {Vec2(0, 0),
                        Vec2(1 - 1e-16, 0),
                        Vec2(0, 1 - 1e-16),
                        Vec2(1 - 1e-16, 1 - 1e-16),
                        Vec2(0.5, 0),
                        Vec2(0.5, 1 - 1e-12),
                        Vec2(0.02, 0.5),
                        Vec2(0.97, 0.5)})
    {
      c.position.push_back(h * s);
      c.radius.push_back(0.6);
    }
  check_configuration(c, "boundary and corners");
  std::vector<CandidatePair> p;
  dem::find_candidate_pairs(c.position, c.radius, c.skin, c.periodic, c.cell, p);
  EXPECT_GE(p.size(), 6u) << "the four corner grains touch each other through the images";

  const auto tight =
      random_configuration(20, true, cell_matrix(2.5, 2.5, 0.1), 0, 0.4, 0.5, 0.2, 3);
  check_configuration(tight, "cell of fewer than three bins");
}

TEST(NeighborSearch, RejectsInvalidPeriodicInput)
{
  std::vector<CandidatePair> p;
  const Mat2                 h = cell_matrix(10, 10, 0.0);
  EXPECT_THROW(dem::find_candidate_pairs({Vec2(1, 1), Vec2(11, 1)}, {0.5, 0.5}, 0.1, true, h, p),
               std::runtime_error)
      << "grain outside the cell";
  EXPECT_THROW(dem::find_candidate_pairs({Vec2(1, 1), Vec2(2, 1)}, {5.0, 5.0}, 0.1, true, h, p),
               std::runtime_error)
      << "cell smaller than the cut-off";
}
