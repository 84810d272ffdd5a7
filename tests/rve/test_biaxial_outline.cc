// The outline of the biaxial test (lab/biaxial_test.h, dem::BiaxialOutline): a short run on a
// small jagged sample ends with a status and finite curves, its summary records the outline,
// and the option reaches the sample (the two outlines start from different samples); the
// volumetric strain follows the grains (no jump between records) and, on the box outline,
// starts as the membrane's area does.
#include "lab/biaxial_experiment.h"
#include "lab/biaxial_test.h"

#include "dem/packing.h"
#include "dem/voronoi_packing.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace rve;

namespace
{
/// 6×6 cells, ε1 up to 0.01 (8000 steps of axial loading).
BiaxialTestParameters small(dem::BiaxialOutline outline)
{
  BiaxialTestParameters p;
  p.cells      = 6;
  p.seed       = 3;
  p.max_strain = 0.01;
  p.outline    = outline;
  return p;
}
} // namespace

TEST(BiaxialOutline, BoxIsTheDefault)
{
  EXPECT_EQ(BiaxialTestParameters().outline, dem::BiaxialOutline::box)
      << "the jagged outline does not settle in half the 20x20 runs (lab/README.md, rve biaxial)";
}

TEST(BiaxialOutline, JaggedRunEndsWithAStatusAndFiniteCurves)
{
  BiaxialExperimentSettings s;
  s.base                    = small(dem::BiaxialOutline::jagged);
  s.pressures               = {160e3};
  s.seeds                   = {3};
  s.threads                 = 2;
  const BiaxialExperiment e = run_biaxial_experiment(s);
  ASSERT_EQ(e.runs.size(), 2u) << "the run and its half-rate check";
  const BiaxialRun &r = e.runs.front();
  EXPECT_FALSE(r.message.empty()) << "a run ends with a status message";
  EXPECT_TRUE(r.ok) << r.message;
  // The grains are the jagged cells of the periodic tessellation: count and area W·H.
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y          = 6;
  vp.seed                          = 3;
  const dem::VoronoiTessellation t = dem::generate_voronoi_tessellation(vp);
  EXPECT_EQ(r.n_grains, static_cast<int>(dem::jagged_cells(t).size()));
  double area = 0;
  for (int i = 0; i < r.final_state.n_grains(); ++i)
    area += r.final_state.grain(i).area;
  EXPECT_NEAR(area, t.width * t.height, 1e-12 * t.width * t.height);
  ASSERT_GT(r.curve.size(), 10u);
  for (const BiaxialRecord &c : r.curve)
    for (double v : {c.eps1,
                     c.eps_v,
                     c.eps_v_membrane,
                     c.sigma1,
                     c.sigma2,
                     c.sliding_fraction,
                     c.coordination})
      ASSERT_TRUE(std::isfinite(v)) << "a non-finite record at eps1 = " << c.eps1;
  // εv is the contour strain of the whole sample summed over the records (biaxial_test.h):
  // it starts at zero and follows the grains, so between two records it moves by no more
  // than the axial strain does (|dεv| = |dε1 + dε2|, with the sides held at σ2 at most a few
  // dε1), whereas the area enclosed by the membrane jumps when its point set changes.
  EXPECT_EQ(r.curve.front().eps_v, 0.0);
  double largest_step = 0, largest_membrane_step = 0, eps1_step = 0;
  for (std::size_t k = 1; k < r.curve.size(); ++k)
    {
      largest_step = std::max(largest_step, std::abs(r.curve[k].eps_v - r.curve[k - 1].eps_v));
      largest_membrane_step =
          std::max(largest_membrane_step,
                   std::abs(r.curve[k].eps_v_membrane - r.curve[k - 1].eps_v_membrane));
      eps1_step = std::max(eps1_step, r.curve[k].eps1 - r.curve[k - 1].eps1);
    }
  std::cout << "largest change between records: eps1 " << eps1_step << ", eps_v " << largest_step
            << ", the membrane's area " << largest_membrane_step << "\n";
  EXPECT_LT(largest_step, 3 * eps1_step);
  EXPECT_NEAR(r.curve.back().eps1, 0.01, 1e-3) << "loaded to the requested strain";
  EXPECT_GT(r.peak.sigma1_peak, 1.5 * 160e3) << "the axial loading raises sigma1";
  EXPECT_TRUE(std::isfinite(r.peak.initial_poisson_ratio));

  const nlohmann::json j = nlohmann::json::parse(biaxial_summary_json(e, 3, 1));
  ASSERT_TRUE(j.contains("outline"));
  EXPECT_EQ(j["outline"], "jagged");
}

TEST(BiaxialOutline, TheOptionReachesTheSample)
{
  // Same cells and seed, compression only (ε1 up to 10⁻⁴): the jagged sample stands taller
  // than the box (its top and bottom grains reach out of [0, H]), the box sample is the box.
  BiaxialTestParameters jagged = small(dem::BiaxialOutline::jagged);
  BiaxialTestParameters box    = small(dem::BiaxialOutline::box);
  jagged.max_strain = box.max_strain = 1e-4;
  const BiaxialRun rj = run_biaxial_test(jagged), rb = run_biaxial_test(box);
  ASSERT_TRUE(rj.ok) << rj.message;
  ASSERT_TRUE(rb.ok) << rb.message;
  const double H = 6 * 0.01;
  EXPECT_LT(rb.h0, H) << "box: the walls on the flat sides, compressed";
  EXPECT_GT(rj.h0, H + 0.1 * 0.01) << "jagged: the walls on the outermost vertices";
  EXPECT_NE(rj.v0, rb.v0);
}

TEST(BiaxialOutline, ContourStrainStartsAsTheMembraneArea)
{
  // On the box outline the membrane lies on the flat sides of the outer grains, so before
  // its point set first changes the area it encloses and the contour of the grains change
  // alike: at the first records (ε1 ≤ 10⁻³) the two volumetric strains agree within 10 %
  // of εv (they are different areas: the membrane bridges the gaps at the outer corners).
  BiaxialTestParameters p = small(dem::BiaxialOutline::box);
  p.max_strain            = 1e-3;
  const BiaxialRun r      = run_biaxial_test(p);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_GE(r.curve.size(), 4u);
  for (std::size_t k = 1; k < r.curve.size(); ++k)
    {
      const BiaxialRecord &c = r.curve[k];
      std::cout << "eps1 " << c.eps1 << ": eps_v " << c.eps_v << ", membrane " << c.eps_v_membrane
                << "\n";
      EXPECT_NEAR(c.eps_v, c.eps_v_membrane, 0.1 * std::abs(c.eps_v_membrane) + 1e-7)
          << "at eps1 = " << c.eps1;
    }
}
