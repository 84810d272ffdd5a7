// Continuation past the peak (fem/README.md, "Continuation past the peak"): arc-length steps
// trace a snap-back that a prescribed displacement cannot follow, every accepted state on the
// analytic equilibrium path of a softening column; after a peak without snap-back the
// continuation ends where displacement control ends; a restart in the middle of a
// continuation goes on bit for bit.
//
// The column: W × H under uniaxial compression between smooth platens, sides free, H/h rows
// of one Q1 element, a law whose axial stress s = −σ_yy depends on e = −ε_yy only (σ_xx =
// E ε_xx and σ_xy = G γ_xy, uncoupled), linear elastic everywhere but in the bottom row of
// height h, where it softens after the peak s_p = E e_p at the rate H_s down to s_r, then
// hardens again at H_r. The stress is uniform (s on every row), so on the equilibrium path
// the platen shortening is δ = (H − h) s/E + h e_w with s = f(e_w) in the weak row: the
// path turns back (a snap-back) when (H − h)/E > h/H_s.
#include "load_programme.h"
#include "solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <unistd.h>

using namespace fem;

namespace
{
struct Column
{
  double       W = 0.2, H = 1., h = 0.2; ///< [m]; the weak row is 0 ≤ y ≤ h
  double       E = 100e6, G = 50e6;      ///< [Pa]
  double       e_c          = 1.3e-3;    ///< strain scale of the weak row's softening [-]
  double       H_reharden   = 1e6;       ///< the weak row's stiffness at large strain [Pa]
  unsigned int steps        = 40;
  double       axial_strain = 4e-3; ///< platen shortening / H at the end [-]

  /// The weak row's law s = f(e) = E e / (1 + (e/e_c)⁴) + H_r e (smooth: a peak near
  /// 0.76 e_c, softening at slopes down to −0.55 E, hardening again beyond about 4 e_c) and
  /// its slope.
  double weak(const double e, double &slope) const
  {
    const double x4 = std::pow(e / e_c, 4);
    slope           = E * (1. - 3. * x4) / ((1. + x4) * (1. + x4)) + H_reharden;
    return E * e / (1. + x4) + H_reharden * e;
  }
  /// The steepest softening slope of the weak law over e ∈ [0, 10 e_c] (sampled) [Pa].
  double steepest_softening() const
  {
    double m = 0., slope;
    for (int k = 0; k <= 10000; ++k)
      {
        weak(k * 1e-3 * e_c, slope);
        m = std::min(m, slope);
      }
    return m;
  }
  /// The softening branch of the weak law: its slope negative.
  bool softening(const double e) const
  {
    double slope;
    weak(e, slope);
    return slope < 0.;
  }
  /// The part of the softening branch where the column's path turns back: the shortening
  /// δ = (H − h) f(e)/E + h e falls as e grows, f'(e) < −h E/(H − h).
  bool snapping_back(const double e) const
  {
    double slope;
    weak(e, slope);
    return slope < -h * E / (H - h);
  }
};

/// The column's law at one point: nonlinear elastic (path independent), the weak law below
/// y = h.
class ColumnLaw final : public Material
{
public:
  ColumnLaw(const Column &c, const bool weak) : c_(c), weak_(weak) {}
  std::unique_ptr<Material> clone() const override { return std::make_unique<ColumnLaw>(*this); }
  std::unique_ptr<Material> clone_for_point(std::uint64_t, const dealii::Point<2> &x) const override
  {
    return std::make_unique<ColumnLaw>(c_, x[1] < c_.h);
  }
  std::string      name() const override { return "softening column"; }
  void             set_initial_stress(const Voigt &, double) override {}
  Voigt            committed_stress() const override { return stress(committed_); }
  MaterialResponse evaluate(const Voigt &d, TangentKind) override
  {
    trial_ = committed_ + d;
    MaterialResponse r;
    r.stress = stress(trial_);
    double slope;
    axial(-trial_[1], slope);
    r.tangent[0][0] = c_.E;
    r.tangent[1][1] = slope;
    r.tangent[2][2] = c_.G;
    r.inelastic     = weak_ && c_.softening(-trial_[1]);
    return r;
  }
  void commit() override { committed_ = trial_; }
  void rollback() override { trial_ = committed_; }
  bool has_symmetric_tangent() const override { return true; }
  void save_committed_state(std::string &out) const override { append_voigt(out, committed_); }
  void load_committed_state(const std::string &in) override
  {
    std::size_t k = 0;
    read_voigt(in, k, committed_);
    trial_ = committed_;
  }

private:
  double axial(const double e, double &slope) const
  {
    if (weak_)
      return c_.weak(e, slope);
    slope = c_.E;
    return c_.E * e;
  }
  Voigt stress(const Voigt &strain) const
  {
    double slope;
    return Voigt{{c_.E * strain[0], -axial(-strain[1], slope), c_.G * strain[2]}};
  }
  Column c_;
  bool   weak_ = false;
  Voigt  committed_, trial_;
};

struct ColumnRun
{
  RunSummary  summary;
  std::string log;
};

ColumnRun run(const Column      &c,
              const Continuation continuation,
              const std::string &dir          = "",
              const unsigned int stop_after   = 0,
              const std::string &restart_file = "",
              const unsigned int steps_factor = 20)
{
  BiaxialSetup b;
  b.width              = c.W;
  b.height             = c.H;
  b.cells_x            = 1;
  b.cells_y            = static_cast<unsigned int>(std::lround(c.H / c.h));
  b.rough_platens      = false;
  b.initial_pressure   = 0.;
  b.confining_pressure = 0.;
  b.axial_strain       = c.axial_strain;
  b.axial_steps        = c.steps;
  SolverSettings s;
  s.degree                    = 1;
  s.linear_solver             = LinearSolverType::direct;
  s.newton_tolerance          = 1e-11;
  s.newton_absolute_tolerance = 1e-9;
  s.minimum_step_fraction     = 1e-2;
  s.continuation              = continuation;
  s.continuation_steps_factor = steps_factor;
  s.output_directory          = dir;
  s.point_output              = false;
  s.checkpoint_interval       = dir.empty() ? 0 : 1;
  s.stop_after_steps          = stop_after;
  s.restart_file              = restart_file;
  s.verbose                   = true;
  s.progress                  = false;
  std::ostringstream log;
  QuasiStaticSolver  solver(
      MPI_COMM_WORLD, s, make_biaxial(b), std::make_shared<ColumnLaw>(c, false), log);
  ColumnRun r;
  r.summary = solver.run();
  r.log     = log.str();
  return r;
}

/// The weak row's strain of a state (shortening δ, force F) on the path, and how far the
/// state is from the path: |s − f(e_w)| / (E e_c) with s = |F| / W.
double path_error(const Column &c, const StepRecord &r, double &e_w)
{
  const double s     = std::abs(r.reaction_force) / c.W;
  const double delta = -r.boundary_displacement;
  e_w                = (delta - (c.H - c.h) * s / c.E) / c.h;
  double slope;
  return std::abs(s - c.weak(e_w, slope)) / (c.E * c.e_c);
}
} // namespace

TEST(Continuation, ArcLengthTracesTheSnapBackOfASofteningColumn)
{
  Column c;
  ASSERT_GT(-c.steepest_softening(), c.h * c.E / (c.H - c.h)) << "the column must snap back";
  const ColumnRun arc = run(c, Continuation::arc_length);
  ASSERT_TRUE(arc.summary.ok) << arc.summary.status << '\n' << arc.log;
  const auto &steps = arc.summary.steps;
  ASSERT_GT(steps.size(), c.steps) << "a snap-back path is longer than the nominal one";
  EXPECT_EQ(steps.back().lambda, 1.) << "the stage ends at its prescribed displacement";
  EXPECT_NEAR(-steps.back().boundary_displacement, c.axial_strain * c.H, 1e-15);
  EXPECT_FALSE(steps.front().arc_length) << "the first step gives the arc length";
  unsigned int on_snap_back = 0, turning_back = 0;
  double       worst = 0.;
  for (std::size_t k = 0; k < steps.size(); ++k)
    {
      double       e_w;
      const double err = path_error(c, steps[k], e_w);
      worst            = std::max(worst, err);
      if (c.snapping_back(e_w))
        ++on_snap_back;
      if (k > 0 && steps[k].lambda < steps[k - 1].lambda)
        ++turning_back;
    }
  std::printf("arc length: %zu steps, %u on the snap-back, %u with falling lambda, largest "
              "distance from the path %.3g E e_c\n",
              steps.size(),
              on_snap_back,
              turning_back,
              worst);
  EXPECT_LT(worst, 1e-8) << "every accepted state lies on the equilibrium path";
  EXPECT_GE(on_snap_back, 3u) << "the snap-back is traced";
  EXPECT_GE(turning_back, 2u) << "the platen moves back along the snap-back";
}

// The guard against an arc that turns back onto the unloading branch: λ falling with no point
// at d²W < 0. On the column's snap-back λ falls too, but its weak row goes on straining on the
// softening branch (d²W < 0 there), so the guard must leave every step of it to the arc.
TEST(Continuation, TheArcTurnsBackOntoUnloadingOnlyWhenEveryPointUnloads)
{
  EXPECT_TRUE(arc_turns_back_onto_unloading(0.9, 0.8, 0));
  EXPECT_FALSE(arc_turns_back_onto_unloading(0.9, 0.8, 3)) << "a snap-back: some points soften";
  EXPECT_FALSE(arc_turns_back_onto_unloading(0.8, 0.9, 0)) << "lambda grows";
  Column          c;
  const ColumnRun arc = run(c, Continuation::arc_length);
  ASSERT_TRUE(arc.summary.ok) << arc.summary.status;
  EXPECT_EQ(arc.log.find("the arc turned back"), std::string::npos) << arc.log;
  unsigned int falling = 0;
  for (std::size_t k = 1; k < arc.summary.steps.size(); ++k)
    if (arc.summary.steps[k].lambda < arc.summary.steps[k - 1].lambda)
      {
        ++falling;
        EXPECT_TRUE(arc.summary.steps[k].arc_length) << "step " << k + 1;
        EXPECT_GT(arc.summary.steps[k].negative_second_order_work_qps, 0u) << "step " << k + 1;
      }
  EXPECT_GT(falling, 0u) << "the snap-back is traced";
}

TEST(Continuation, PrescribedDisplacementJumpsOverTheSnapBack)
{
  // the contrast: with every step's displacement prescribed, no accepted state lies on the
  // snap-back (the path between the peak and the end of the snap-back is skipped, or the run
  // fails there)
  Column          c;
  const ColumnRun none = run(c, Continuation::none);
  std::printf("displacement control: %s; %zu steps\n",
              none.summary.status.c_str(),
              none.summary.steps.size());
  unsigned int on_snap_back = 0;
  double       worst        = 0.;
  for (const StepRecord &r : none.summary.steps)
    {
      double e_w;
      worst = std::max(worst, path_error(c, r, e_w));
      if (c.snapping_back(e_w))
        ++on_snap_back;
      EXPECT_FALSE(r.arc_length);
    }
  EXPECT_EQ(on_snap_back, 0u);
  EXPECT_LT(worst, 1e-8) << "the states it accepts are equilibria";
}

TEST(Continuation, AfterThePeakEndsWhereDisplacementControlEnds)
{
  // no snap-back (the weak row half the column: the softening is less steep than h E/(H − h)):
  // displacement control traces the softening, so does the continuation that starts when the
  // load falls, and both end in the same state (the law is path independent, its end state
  // unique)
  Column c;
  c.h = 0.5;
  ASSERT_LT(-c.steepest_softening(), c.h * c.E / (c.H - c.h));
  c.axial_strain        = 6e-3;
  const ColumnRun none  = run(c, Continuation::none);
  const ColumnRun after = run(c, Continuation::after_peak);
  ASSERT_TRUE(none.summary.ok) << none.summary.status;
  ASSERT_TRUE(after.summary.ok) << after.summary.status;
  const auto &steps = after.summary.steps;
  // the first step whose force is below that of the step before it
  std::size_t fall = 0;
  for (std::size_t k = 1; k < steps.size() && fall == 0; ++k)
    if (std::abs(steps[k].reaction_force) < std::abs(steps[k - 1].reaction_force))
      fall = k;
  ASSERT_GT(fall, 0u) << "the load falls";
  std::printf("the load falls in step %zu of %zu\n", fall + 1, steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k)
    {
      // (the last step is prescribed when the arc would have passed the end of the stage)
      if (k + 1 < steps.size())
        {
          EXPECT_EQ(steps[k].arc_length, k > fall) << "step " << k + 1;
        }
      double e_w;
      EXPECT_LT(path_error(c, steps[k], e_w), 1e-8) << "step " << k + 1;
    }
  EXPECT_EQ(steps.back().lambda, 1.);
  const double f_none = none.summary.steps.back().reaction_force;
  EXPECT_NEAR(steps.back().reaction_force, f_none, 1e-9 * std::abs(f_none));
}

TEST(LocalizationIndicators, TheOnsetPointsOfTheSofteningColumnLieInItsWeakRow)
{
  // no snap-back, displacement control: the column is in uniaxial stress, σyy = F/W and
  // σxx = σxy = 0 everywhere (its law has no Poisson coupling), so a point's p = q = |F|/(2W).
  // When the load falls the weak row's strain still grows while the strong rows unload:
  // d²W < 0 exactly in the weak row, with Δε = (0, Δε_yy, 0) parallel to Δσ = (0, Δσ_yy, 0),
  // so d²W / (|Δσ| |Δε|) = −1, and the stress falls along (dp, dq) ∝ (−1, −1): θ = 225°. The
  // weak row's tangent diag(E, f'(e), G) loses ellipticity (det A(n) = 0 at n = y) where f'
  // turns negative, in the same row
  Column c;
  c.h                  = 0.5;
  c.axial_strain       = 6e-3;
  const ColumnRun none = run(c, Continuation::none);
  ASSERT_TRUE(none.summary.ok) << none.summary.status;
  const auto &steps = none.summary.steps;
  std::size_t fall = 0, negative = 0, elliptic_lost = 0;
  for (std::size_t k = 1; k < steps.size() && fall == 0; ++k)
    if (std::abs(steps[k].reaction_force) < std::abs(steps[k - 1].reaction_force))
      fall = k;
  for (std::size_t k = 0; k < steps.size() && negative == 0; ++k)
    if (steps[k].negative_second_order_work_qps > 0)
      negative = k;
  for (std::size_t k = 0; k < steps.size() && elliptic_lost == 0; ++k)
    if (steps[k].min_normalized_det_acoustic <= 0.)
      elliptic_lost = k;
  ASSERT_GT(fall, 0u);
  EXPECT_EQ(negative, fall) << "d2W < 0 first in the first step whose load falls";
  for (std::size_t k = 0; k < steps.size(); ++k)
    {
      const StepRecord &r = steps[k];
      const double      s = std::abs(r.reaction_force) / c.W;
      // the point of smallest det A: its stress is the column's
      EXPECT_NEAR(-(r.min_det_stress[0] + r.min_det_stress[1]) / 2., s / 2., 1e-9 * s) << k;
      EXPECT_NEAR(-(r.min_det_stress[1] - r.min_det_stress[0]) / 2., s / 2., 1e-9 * s) << k;
      if (k < elliptic_lost || elliptic_lost == 0)
        continue;
      EXPECT_LT(r.min_det_y, c.h) << "step " << k + 1 << ": the weak row";
    }
  ASSERT_GT(elliptic_lost, 0u) << "the weak row's tangent loses ellipticity";
  for (std::size_t k = negative; k < steps.size(); ++k)
    {
      const StepRecord &r = steps[k];
      if (r.negative_second_order_work_qps == 0)
        continue;
      const double s = std::abs(r.reaction_force) / c.W;
      EXPECT_LT(r.min_d2w_y, c.h) << "step " << k + 1;
      EXPECT_NEAR(r.min_d2w_normalized, -1., 1e-12) << "step " << k + 1;
      EXPECT_NEAR(-(r.min_d2w_stress[0] + r.min_d2w_stress[1]) / 2., s / 2., 1e-9 * s);
      EXPECT_NEAR(-(r.min_d2w_stress[1] - r.min_d2w_stress[0]) / 2., s / 2., 1e-9 * s);
      const Voigt &ds = r.min_d2w_stress_increment;
      EXPECT_NEAR(std::atan2(-(ds[1] - ds[0]) / 2., -(ds[0] + ds[1]) / 2.), -0.75 * M_PI, 1e-9)
          << "step " << k + 1;
    }
}

TEST(Continuation, RestartInTheMiddleOfTheContinuationIsBitIdentical)
{
  Column            c;
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("fem_continuation_restart_" + std::to_string(::getpid())))
                              .string();
  const ColumnRun full = run(c, Continuation::arc_length);
  ASSERT_TRUE(full.summary.ok) << full.summary.status;
  std::filesystem::remove_all(dir);
  unsigned int stop = 0; // inside the snap-back: the first step with a falling lambda, + 2
  for (std::size_t k = 1; k < full.summary.steps.size() && stop == 0; ++k)
    if (full.summary.steps[k].lambda < full.summary.steps[k - 1].lambda)
      stop = static_cast<unsigned int>(k + 2);
  ASSERT_GT(stop, 0u);
  const ColumnRun stopped = run(c, Continuation::arc_length, dir, stop);
  ASSERT_EQ(stopped.summary.steps.size(), stop) << stopped.summary.status;
  ASSERT_TRUE(stopped.summary.steps.back().arc_length) << "the stop falls in the continuation";
  const ColumnRun restarted = run(c, Continuation::arc_length, dir, 0, dir + "/checkpoint.h5");
  ASSERT_TRUE(restarted.summary.ok) << restarted.summary.status;
  ASSERT_EQ(restarted.summary.steps.size(), full.summary.steps.size());
  for (std::size_t k = 0; k < full.summary.steps.size(); ++k)
    {
      EXPECT_EQ(restarted.summary.steps[k].lambda, full.summary.steps[k].lambda) << k;
      EXPECT_EQ(restarted.summary.steps[k].reaction_force, full.summary.steps[k].reaction_force)
          << k;
      EXPECT_EQ(restarted.summary.steps[k].arc_length, full.summary.steps[k].arc_length) << k;
      // the records of the steps before the restart come from the checkpoint
      EXPECT_EQ(restarted.summary.steps[k].min_d2w_normalized,
                full.summary.steps[k].min_d2w_normalized)
          << k;
      EXPECT_EQ(restarted.summary.steps[k].min_d2w_point, full.summary.steps[k].min_d2w_point) << k;
      for (unsigned int i = 0; i < 3; ++i)
        {
          EXPECT_EQ(restarted.summary.steps[k].min_det_stress[i],
                    full.summary.steps[k].min_det_stress[i])
              << k;
          EXPECT_EQ(restarted.summary.steps[k].min_d2w_stress_increment[i],
                    full.summary.steps[k].min_d2w_stress_increment[i])
              << k;
        }
    }
  std::filesystem::remove_all(dir);
}

TEST(Continuation, AStageThatCannotFinishEndsWithAMessage)
{
  // a cap of one nominal stage's steps cannot hold the longer snap-back path
  Column c;
  c.steps            = 10;
  const RunSummary r = run(c, Continuation::arc_length, "", 0, "", 1).summary;
  std::printf("status: %s\n", r.status.c_str());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.status.find("continuation did not finish stage 0 (axial) in 10 steps (1 times its "
                          "10 nominal steps)"),
            std::string::npos)
      << r.status;
  EXPECT_NE(r.status.find("the last converged state is step 10"), std::string::npos) << r.status;
}
