// Unit tests of the shear-band measurement (fem/band_analysis.h) on synthetic fields with a
// known angle, width and position, and on fields without a band.
#include "band_analysis.h"
#include "hdf5_io.h"
#include "run_summary.h"
#include "util/atomic_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

using namespace fem;

namespace
{
struct Field
{
  std::vector<double> x, y, v;
};

/// The field f(x, y) on an nx × ny grid of cell centres over [0, W] × [0, H].
Field sample(const unsigned int                           nx,
             const unsigned int                           ny,
             const double                                 W,
             const double                                 H,
             const std::function<double(double, double)> &f)
{
  Field s;
  for (unsigned int j = 0; j < ny; ++j)
    for (unsigned int i = 0; i < nx; ++i)
      {
        const double x = (i + 0.5) * W / nx, y = (j + 0.5) * H / ny;
        s.x.push_back(x);
        s.y.push_back(y);
        s.v.push_back(f(x, y));
      }
  return s;
}

/// Signed distance of (x, y) from the line through (x0, y0) at `angle_deg` from +x.
double
distance(const double x, const double y, const double x0, const double y0, const double angle_deg)
{
  const double a = angle_deg * M_PI / 180.;
  return -(x - x0) * std::sin(a) + (y - y0) * std::cos(a);
}

/// Difference of two axis angles in [0°, 180°), folded to [0°, 90°].
double angle_error(const double a, const double b)
{
  const double d = std::fmod(std::abs(a - b), 180.);
  return std::min(d, 180. - d);
}
} // namespace

TEST(BandAnalysis, TopHatBandAngleWidthAndPosition)
{
  // a 5 cm x 10 cm specimen, background 0.01, band of width 8 mm at 60° through its centre
  const double W = 0.05, H = 0.1, w = 0.008;
  for (const double angle : {60., 120., 30., 150.})
    {
      const Field           f = sample(250, 500, W, H, [&](double x, double y) {
        return std::abs(distance(x, y, 0.02, 0.055, angle)) < w / 2 ? 0.05 : 0.01;
      });
      const BandMeasurement m = measure_band(f.x, f.y, f.v);
      ASSERT_TRUE(m.detected) << m.reason;
      EXPECT_LT(angle_error(m.angle_deg, angle), 0.2) << "angle " << m.angle_deg << " vs " << angle;
      EXPECT_GE(m.angle_deg, 0.);
      EXPECT_LT(m.angle_deg, 180.);
      EXPECT_NEAR(m.width, w, 0.02 * w) << "top-hat: sqrt(12) std = the width";
      EXPECT_NEAR(distance(m.center_x, m.center_y, 0.02, 0.055, angle), 0., 0.05 * w)
          << "the centroid lies on the band's axis";
      EXPECT_NEAR(m.background, 0.01, 1e-15);
      EXPECT_NEAR(m.maximum, 0.05, 1e-15);
    }
}

TEST(BandAnalysis, GaussianProfileGivesTheFullWidthAtHalfMaximum)
{
  const double          W = 0.05, H = 0.1, sigma = 0.004, angle = 55.;
  const Field           f = sample(250, 500, W, H, [&](double x, double y) {
    const double d = distance(x, y, 0.025, 0.05, angle);
    return 0.02 + 0.1 * std::exp(-d * d / (2 * sigma * sigma));
  });
  const BandMeasurement m = measure_band(f.x, f.y, f.v);
  ASSERT_TRUE(m.detected) << m.reason;
  // the background is the median, slightly above 0.02 (the tails of the profile): the
  // threshold sits a little above half the peak excess, so allow 3 %
  const double fwhm = 2. * std::sqrt(2. * std::log(2.)) * sigma;
  EXPECT_NEAR(m.width, fwhm, 0.03 * fwhm) << "width " << m.width << " vs FWHM " << fwhm;
  EXPECT_LT(angle_error(m.angle_deg, angle), 0.2) << m.angle_deg;
}

TEST(BandAnalysis, CoarseQuadratureGridResolvesTheAngleToItsSpacing)
{
  // the 8 x 16 Gauss points of 4 x 8 Q1 cells (2 x 2 points each) of the example
  Field        f;
  const double W = 0.05, H = 0.1, g = 0.5 - 0.5 / std::sqrt(3.);
  for (unsigned int cy = 0; cy < 8; ++cy)
    for (unsigned int cx = 0; cx < 4; ++cx)
      for (const double ey : {g, 1. - g})
        for (const double ex : {g, 1. - g})
          {
            const double x = (cx + ex) * W / 4, y = (cy + ey) * H / 8;
            f.x.push_back(x);
            f.y.push_back(y);
            const double d = distance(x, y, 0.025, 0.05, 60.);
            f.v.push_back(0.01 + 0.08 * std::exp(-d * d / (2 * 0.005 * 0.005)));
          }
  const BandMeasurement m = measure_band(f.x, f.y, f.v);
  ASSERT_TRUE(m.detected) << m.reason;
  EXPECT_LT(angle_error(m.angle_deg, 60.), 5.) << m.angle_deg;
  const double fwhm = 2. * std::sqrt(2. * std::log(2.)) * 0.005;
  EXPECT_NEAR(m.width, fwhm, 0.35 * fwhm) << "within about one point spacing (6 mm)";
}

TEST(BandAnalysis, ConjugatePairIsMeasuredArmByArm)
{
  // two crossing top-hat bands at ±55° through the centre (a symmetric specimen's X): no single
  // band, four arms, each at 55° (folded into [0°, 90°]) and 8 mm wide
  const double W = 0.05, H = 0.1, w = 0.008, angle = 55.;
  const Field  f = sample(250, 500, W, H, [&](double x, double y) {
    const bool in = std::abs(distance(x, y, 0.025, 0.05, angle)) < w / 2 ||
                    std::abs(distance(x, y, 0.025, 0.05, 180. - angle)) < w / 2;
    return in ? 0.05 : 0.01;
  });
  EXPECT_FALSE(measure_band(f.x, f.y, f.v).detected) << "crossing bands are not one band";
  const BandArms arms = measure_band_arms(f.x, f.y, f.v, W, H);
  EXPECT_FALSE(arms.single);
  ASSERT_EQ(arms.arms.size(), 4u) << arms.reason;
  for (const BandMeasurement &b : arms.arms)
    {
      const double incl = b.angle_deg <= 90. ? b.angle_deg : 180. - b.angle_deg;
      EXPECT_NEAR(incl, angle, 0.5) << b.angle_deg;
      EXPECT_NEAR(b.width, w, 0.05 * w);
    }
  EXPECT_NEAR(arms.inclination_deg, angle, 0.5);
  EXPECT_NEAR(arms.width, w, 0.05 * w);

  // a pair whose one arm is the stronger (0.05 against 0.025 on a background of 0.01): over the
  // whole field only the stronger passes the threshold and is one band, but the quadrants hold
  // arms on both diagonals, so it is measured as a pair
  const Field h = sample(250, 500, W, H, [&](double x, double y) {
    if (std::abs(distance(x, y, 0.025, 0.05, angle)) < w / 2)
      return 0.05;
    return std::abs(distance(x, y, 0.025, 0.05, 180. - angle)) < w / 2 ? 0.025 : 0.01;
  });
  ASSERT_TRUE(measure_band(h.x, h.y, h.v).detected)
      << "the case: the pair passes the single-band test";
  const BandArms pair = measure_band_arms(h.x, h.y, h.v, W, H);
  EXPECT_FALSE(pair.single) << "one band at " << pair.whole.angle_deg << " deg";
  EXPECT_GE(pair.arms.size(), 3u) << pair.reason;
  EXPECT_NEAR(pair.inclination_deg, angle, 2.);

  // one band: measured as one, not as arms
  const Field    g   = sample(250, 500, W, H, [&](double x, double y) {
    return std::abs(distance(x, y, 0.025, 0.05, angle)) < w / 2 ? 0.05 : 0.01;
  });
  const BandArms one = measure_band_arms(g.x, g.y, g.v, W, H);
  EXPECT_TRUE(one.single);
  ASSERT_EQ(one.arms.size(), 1u);
  EXPECT_NEAR(one.inclination_deg, angle, 0.2);

  // no band at all: the reason names both attempts, inclination and width are NaN
  const Field    u    = sample(50, 100, W, H, [](double, double) { return 0.02; });
  const BandArms none = measure_band_arms(u.x, u.y, u.v, W, H);
  EXPECT_TRUE(none.arms.empty());
  EXPECT_NE(none.reason.find("no arm in a quadrant"), std::string::npos) << none.reason;
  EXPECT_TRUE(std::isnan(none.inclination_deg));
  EXPECT_TRUE(std::isnan(none.width));
}

TEST(BandAnalysis, UniformFieldWithNoiseHasNoBand)
{
  const Field           f = sample(8, 16, 0.05, 0.1, [](double x, double y) {
    return 0.02 * (1. + 0.1 * std::sin(1e3 * x + 7e2 * y)); // ±10 % "noise"
  });
  const BandMeasurement m = measure_band(f.x, f.y, f.v);
  EXPECT_FALSE(m.detected);
  EXPECT_NE(m.reason.find("max / median"), std::string::npos) << m.reason;
}

TEST(BandAnalysis, ZeroFieldAndCrossingBandsAreNotDetected)
{
  const Field           zero = sample(8, 16, 0.05, 0.1, [](double, double) { return 0.; });
  const BandMeasurement z    = measure_band(zero.x, zero.y, zero.v);
  EXPECT_FALSE(z.detected);
  EXPECT_NE(z.reason.find("not positive"), std::string::npos) << z.reason;

  // two conjugate bands (an X) through the centre: no single band axis
  const Field           cross = sample(100, 200, 0.05, 0.1, [](double x, double y) {
    const bool in = std::abs(distance(x, y, 0.025, 0.05, 60.)) < 0.003 ||
                    std::abs(distance(x, y, 0.025, 0.05, 120.)) < 0.003;
    return in ? 0.05 : 0.01;
  });
  const BandMeasurement c     = measure_band(cross.x, cross.y, cross.v);
  EXPECT_FALSE(c.detected) << "angle " << c.angle_deg;
  EXPECT_NE(c.reason.find("elongated"), std::string::npos) << c.reason;

  // a blob (one hot point region, round): not a band either
  const Field blob = sample(50, 100, 0.05, 0.1, [](double x, double y) {
    return std::hypot(x - 0.025, y - 0.05) < 0.008 ? 0.05 : 0.01;
  });
  EXPECT_FALSE(measure_band(blob.x, blob.y, blob.v).detected);
}

TEST(BandAnalysis, RejectsVectorsOfDifferentLengths)
{
  EXPECT_THROW(measure_band({0., 1.}, {0., 1.}, {1.}), std::invalid_argument);
  const BandMeasurement nan = measure_band({0., 1., 2.}, {0., 1., 2.}, {1., NAN, 2.});
  EXPECT_FALSE(nan.detected);
  EXPECT_NE(nan.reason.find("non-finite"), std::string::npos);
}

// biaxial_summary() measures the band in what accumulated after the peak: synthetic outputs
// 0..4 of a run whose platen force peaks at step 2. Before the peak the whole specimen
// strains (a ramp in y, no band); after it a band at 60° collects most of the strain. The field at
// the last output is dominated by the ramp (no band in it), its change since output 2 is
// the band. Without a peak before the last output, the field itself is measured.
TEST(BandAnalysis, BiaxialSummaryMeasuresTheBandSinceThePeak)
{
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("fem_band_since_peak_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const double        W = 0.05, H = 0.1, angle = 60.;
  const Field         grid = sample(20, 40, W, H, [](double, double) { return 0.; });
  std::vector<double> xy;
  for (std::size_t i = 0; i < grid.x.size(); ++i)
    xy.insert(xy.end(), {grid.x[i], grid.y[i]});
  std::ostringstream pvd;
  pvd << "<VTKFile type=\"Collection\">\n<Collection>\n";
  RunSummary   run;
  const double forces[] = {-1., -2., -3., -2.8, -2.5};
  for (unsigned int k = 0; k <= 4; ++k)
    {
      const double        lambda = 0.25 * k;
      std::vector<double> v;
      for (std::size_t i = 0; i < grid.x.size(); ++i)
        {
          const double ramp = 0.02 * std::min(k, 2u) * (1. + 2. * grid.y[i] / H);
          // after the peak: 2e-3 per step everywhere, 1e-2 per step more in the band
          const double after = k > 2 ? k - 2. : 0.;
          const double band =
              2e-3 * after + (std::abs(distance(grid.x[i], grid.y[i], 0.025, 0.05, angle)) < 0.005
                                  ? 0.01 * after
                                  : 0.);
          v.push_back(ramp + band);
        }
      std::ostringstream group;
      group << "output_000" << k;
      append_point_output(
          (dir / "points.h5").string(), group.str(), lambda, xy, {"shear_strain"}, v);
      pvd << "<DataSet timestep=\"" << lambda << "\" group=\"\" part=\"0\" file=\"points_000" << k
          << ".vtu\"/>\n";
      if (k > 0)
        {
          StepRecord r;
          r.stage          = 0;
          r.lambda         = lambda;
          r.reaction_force = forces[k];
          run.steps.push_back(r);
        }
    }
  pvd << "</Collection>\n</VTKFile>\n";
  util::write_file_atomically((dir / "points.pvd").string(), pvd.str());

  const BiaxialSummary b = biaxial_summary(dir.string(), W, H, "shear_strain", run);
  ASSERT_TRUE(b.band.has_value()) << b.band_reason;
  EXPECT_EQ(b.band_group, "output_0004");
  EXPECT_EQ(b.band_reference_group, "output_0002") << "the peak is step 2";
  ASSERT_TRUE(b.band->single) << b.band->whole.reason << "; " << b.band->reason;
  ASSERT_EQ(b.band->arms.size(), 1u);
  EXPECT_LT(angle_error(b.band->whole.angle_deg, angle), 3.) << b.band->whole.angle_deg;
  EXPECT_NEAR(b.band->inclination_deg, angle, 3.);
  EXPECT_FALSE(
      measure_band(
          grid.x,
          grid.y,
          read_point_output((dir / "points.h5").string(), "output_0004", "shear_strain").values)
          .detected)
      << "the last field itself has no detectable band: only its change since the peak has";

  // the peak at the last step: no reference, the field itself
  for (std::size_t k = 0; k < run.steps.size(); ++k)
    run.steps[k].reaction_force = -1. - static_cast<double>(k);
  const BiaxialSummary last = biaxial_summary(dir.string(), W, H, "shear_strain", run);
  EXPECT_TRUE(last.band_reference_group.empty());
  ASSERT_TRUE(last.band.has_value());
  EXPECT_FALSE(last.band->single) << "the ramp of the whole field is no single band";
  EXPECT_FALSE(last.band->whole.detected);
  fs::remove_all(dir);
}

// points.h5 of an earlier run on another mesh in the same output directory is replaced, not
// appended to: its /coordinates would otherwise be read with this run's values (seen when the
// 8 x 16 one-point main job, 128 points, ran where a 4 x 8 run with 2 x 2 points had written);
// the same mesh appends (a restart rewrites its groups)
TEST(PointOutput, AFileOfAnotherMeshIsReplacedTheSameMeshAppended)
{
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("fem_point_output_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string         path = (dir / "points.h5").string();
  const std::vector<double> a{0., 0., 1., 0., 0., 1.}, b{0.5, 0.5, 1.5, 0.5, 0.5, 1.5};
  append_point_output(path, "output_0000", 0., a, {"shear_strain"}, {1., 2., 3.});
  append_point_output(path, "output_0001", 1., a, {"shear_strain"}, {4., 5., 6.});
  EXPECT_EQ(point_output_groups(path).size(), 2u) << "the same mesh appends";

  append_point_output(path, "output_0000", 0., b, {"shear_strain"}, {7., 8., 9.});
  const PointOutputStep s = read_point_output(path, "output_0000", "shear_strain");
  EXPECT_EQ(s.coordinates, b) << "the new mesh's coordinates";
  EXPECT_EQ(s.values, (std::vector<double>{7., 8., 9.}));
  EXPECT_EQ(point_output_groups(path), std::vector<std::string>{"output_0000"})
      << "the other mesh's groups are gone";

  const std::vector<double> c{0., 0., 2., 2.};
  append_point_output(path, "output_0000", 0., c, {"shear_strain"}, {1., 2.});
  EXPECT_EQ(read_point_output(path, "output_0000", "shear_strain").coordinates, c)
      << "another number of points";
  fs::remove_all(dir);
}
