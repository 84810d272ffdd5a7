// The update protocol of dem/relaxation.h against analytic cases: Cundall's local damping and
// FIRE on a single mass-spring, the critical time step of velocity Verlet, the inertial
// number conversion, the affine start of a ramp, and the protocol's ramp length and status
// on a small prepared sample.
#include "dem/periodic_rve.h"
#include "dem/relaxation.h"
#include "dem/sample_preparation.h"
#include "dem/voronoi_packing.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace dem;

namespace
{
/// Linear spring on the x DOF of every grain towards x = 0: F_x = −k x.
class Spring final : public ForceField
{
public:
  explicit Spring(double k) : k_(k) {}
  std::unique_ptr<ForceField> clone() const override { return std::make_unique<Spring>(*this); }
  std::string                 name() const override { return "spring"; }
  void                        add_forces(const Assembly &a, std::vector<double> &force) override
  {
    for (int i = 0; i < a.n_grains(); ++i)
      force[3 * i] -= k_ * a.position(i).x();
  }
  ForceFieldState state() const override { return {}; }
  void            restore(const ForceFieldState &) override {}

private:
  double k_;
};

/// One square grain of side 1 cm (mass 0.1 kg/m) centred at (x0, 0), on the spring k, no
/// contacts, Verlet with `steps_per_period` steps per period of the undamped spring.
Assembly mass_spring(double x0, double k, int steps_per_period)
{
  SimulationParameters p;
  p.integrator = "verlet";
  Assembly     probe(p);
  const double h = 0.005;
  probe.add_grain({{x0 - h, -h}, {x0 + h, -h}, {x0 + h, h}, {x0 - h, h}});
  const double m = probe.grain(0).mass;
  p.time_step    = 2 * M_PI * std::sqrt(m / k) / steps_per_period;
  Assembly a(p);
  a.add_grain({{x0 - h, -h}, {x0 + h, -h}, {x0 + h, h}, {x0 - h, h}});
  a.add_force_field(std::make_unique<Spring>(k));
  return a;
}

const PreparedSample &small_sample()
{
  static const PreparedSample s = [] {
    VoronoiParameters vp;
    vp.cells_x = vp.cells_y = 5;
    PeriodicPreparationParameters prep;
    prep.relaxation.stress_scale = 1600;
    return prepare_periodic_sample(generate_voronoi_tessellation(vp), SimulationParameters(), prep);
  }();
  return s;
}
} // namespace

// Local damping F −= α|F| sign(v) on x'' = −ω² x: moving towards the origin the spring is
// softened by (1 − α), moving away stiffened by (1 + α), so by energy each half period scales
// the amplitude by √((1 − α)/(1 + α)).
TEST(LocalDamping, HalfPeriodAmplitudeRatio)
{
  for (double alpha : {0.3, 0.7})
    {
      Assembly a = mass_spring(1e-3, 1e4, 4000);
      a.add_force_field(std::make_unique<LocalDamping>(alpha));
      std::vector<double> extremes;
      double              prev_v = 0;
      for (int s = 0; s < 20000 && extremes.size() < 4; ++s)
        {
          ASSERT_TRUE(a.step().ok());
          const double v = a.velocity(0).x();
          if (s > 0 && (v > 0) != (prev_v > 0))
            extremes.push_back(std::abs(a.position(0).x()));
          prev_v = v;
        }
      ASSERT_EQ(extremes.size(), 4u);
      const double expected = std::sqrt((1 - alpha) / (1 + alpha));
      EXPECT_NEAR(extremes[0] / 1e-3, expected, 5e-3) << "alpha " << alpha;
      for (int k = 1; k < 4; ++k)
        EXPECT_NEAR(extremes[k] / extremes[k - 1], expected, 5e-3) << "alpha " << alpha;
    }
}

TEST(LocalDamping, ValidatesAlpha)
{
  EXPECT_THROW(LocalDamping(1.0), ParameterError);
  EXPECT_THROW(LocalDamping(-0.1), ParameterError);
}

// FIRE on a 1D mass-spring: F̂ is parallel to v while the mass runs downhill, so the mixing
// leaves the exact motion; the first step past the origin has P = F·v < 0 and stops the
// mass there, |x| ≤ ω dt x0 (it moved at most v_max dt = ω x0 dt past the origin). Each
// later pass repeats this with a smaller amplitude, so the energy falls geometrically.
TEST(Fire, QuenchesMassSpring)
{
  const double   x0 = 1e-3, k = 1e4;
  Assembly       a     = mass_spring(x0, k, 200);
  const double   dt    = a.parameters().time_step;
  const double   omega = std::sqrt(k / a.grain(0).mass);
  FireParameters fp;
  FireRelaxation fire(fp, dt);
  int            first_quench = -1;
  for (int s = 0; s < 400; ++s)
    {
      ASSERT_TRUE(a.step().ok());
      fire.apply(a);
      if (first_quench < 0 && a.position(0).x() < 0)
        {
          first_quench = s;
          EXPECT_EQ(a.velocity(0).x(), 0.0);
          EXPECT_LE(std::abs(a.position(0).x()), omega * dt * x0);
          EXPECT_LT(fire.time_step(), dt);
        }
    }
  ASSERT_GT(first_quench, 0);
  // Undamped, the first crossing is at a quarter period (50 steps).
  EXPECT_NEAR(first_quench, 50, 2);
  const double energy = 0.5 * k * std::pow(a.position(0).x(), 2) +
                        0.5 * a.grain(0).mass * a.velocity(0).squaredNorm();
  EXPECT_LT(energy, 1e-6 * 0.5 * k * x0 * x0);
}

// Velocity Verlet on x'' = −ω² x is stable for ω dt < 2: bounded just below the estimate,
// growing just above it.
TEST(CriticalTimeStep, VerletOscillatorLimit)
{
  const double k = 4e6, m = 0.25;
  const double dt_c = critical_time_step("verlet", k, m);
  EXPECT_DOUBLE_EQ(dt_c, 2 / std::sqrt(k / m));
  EXPECT_DOUBLE_EQ(critical_time_step("gear", k, m), dt_c * 0.197 / 0.530);
  for (double f : {0.99, 1.01})
    {
      MotionState s;
      s.resize(1);
      s.inv_mass[0] = 1 / m;
      s.d[0][0]     = 1;
      VerletIntegrator    v;
      std::vector<double> force{-k * s.d[0][0]};
      s.d[2][0]      = force[0] / m;
      double largest = 0;
      for (int n = 0; n < 5000; ++n)
        {
          v.predict(s, f * dt_c);
          force[0] = -k * s.d[0][0];
          v.correct(s, force, f * dt_c);
          largest = std::max(largest, std::abs(s.d[0][0]));
        }
      if (f < 1)
        EXPECT_LT(largest, 100) << f;
      else
        EXPECT_GT(largest, 1e6) << f;
    }
  EXPECT_THROW(critical_time_step("euler", k, m), ParameterError);
}

// The Gershgorin estimate of a prepared sample sits below dem_bench's measured limit of
// Verlet on a packing (0.53 ts, bench/README.md), so a fraction of it is a safe dt.
TEST(CriticalTimeStep, SampleEstimateBelowMeasuredLimit)
{
  const Assembly &a  = small_sample().assembly;
  const double    ts = std::sqrt(1e3 * 1e-4 / 160e6);
  const double    e  = critical_time_step(a, "verlet") / ts;
  EXPECT_LT(e, 0.53);
  EXPECT_GT(e, 0.05);
}

// I = γ̇ d √(ρ/p): d = 1 cm, ρ = 1000 kg/m³, p = 100 kPa give d √(ρ/p) = 1 ms.
TEST(InertialNumber, Conversion)
{
  EXPECT_DOUBLE_EQ(inertial_strain_rate(1e-3, 0.01, 1e3, 1e5), 1.0);
  EXPECT_DOUBLE_EQ(inertial_strain_rate(2e-4, 0.02, 1e3, 4e5), 2e-4 / (0.02 * 0.05));
  EXPECT_THROW(inertial_strain_rate(1e-3, 0.01, 1e3, 0), ParameterError);
}

// The start of a ramp adds the affine field L x to the grains (PeriodicCellControl::step), so
// the fluctuation kinetic energy does not jump: it stays at its relaxed level while the
// affine kinetic energy ½ Σ m |L x|² appears in the total.
TEST(AffineStart, NoFluctuationKineticEnergy)
{
  PeriodicRveState s      = initial_rve_state(small_sample());
  const double     before = s.assembly.fluctuation_kinetic_energy();
  s.control.set_strain_target(cell_yy, -1e-3, 100 * s.assembly.parameters().time_step);
  ASSERT_TRUE(s.control.step(s.assembly).ok());
  const double fluct = s.assembly.fluctuation_kinetic_energy();
  const double total = s.assembly.kinetic_energy();
  EXPECT_GT(total, 1e3 * (fluct + before));
  EXPECT_LT(fluct, 1e-3 * total);
}

// The protocol's ramp lasts max|ΔE| / γ̇(I) at the start pressure; the update ends converged
// or stagnated, at the protocol's Verlet dt.
TEST(Protocol, RampLengthAndStatus)
{
  PeriodicRveState s         = initial_rve_state(small_sample());
  UpdateProtocol   pr        = protocol_preset("fast");
  pr.inertial_number         = 1e-3;
  const double          p    = -0.5 * (s.stress[0] + s.stress[1]);
  const double          dt   = pr.dt_fraction * critical_time_step(s.assembly, "verlet");
  const double          rate = inertial_strain_rate(1e-3, mean_grain_diameter(s.assembly), 1e3, p);
  const Eigen::Vector3d target(0.5e-3, -1e-3, 0);
  const ProtocolResult  r = run_protocol(pr, s.assembly, s.control, target, s.stress);
  EXPECT_EQ(r.time_step, dt);
  EXPECT_EQ(s.assembly.parameters().integrator, "verlet");
  EXPECT_NEAR(static_cast<double>(r.ramp_steps), 1e-3 / rate / dt, 1.0);
  EXPECT_TRUE(r.status == ProtocolStatus::converged || r.status == ProtocolStatus::stagnated)
      << r.message;
  EXPECT_EQ(s.assembly.n_force_fields(), 0);
  const Mat2 e = s.control.strain();
  EXPECT_DOUBLE_EQ(e(1, 1), -1e-3);
  EXPECT_DOUBLE_EQ(e(0, 0), 0.5e-3);
}

// A ramp that alone would take the whole budget runs as ⌈N / (max_steps / 2)⌉ sub-ramps of
// the same straight path (N its steps), each relaxed; without sub-ramps (1) it runs into the
// budget, with fewer allowed than needed it is refused at once, no step run and the state
// untouched. Its end state is that of the one ramp of a larger budget within the protocol's
// own tolerance.
TEST(Protocol, LongRampRunsInSubRamps)
{
  const PeriodicRveState s0    = initial_rve_state(small_sample());
  const UpdateProtocol   pr    = protocol_preset("fast");
  const double           p     = -0.5 * (s0.stress[0] + s0.stress[1]);
  PeriodicRveState       probe = s0;
  const double           dt    = pr.dt_fraction * critical_time_step(probe.assembly, "verlet");
  const double           rate =
      inertial_strain_rate(pr.inertial_number, mean_grain_diameter(probe.assembly), 1e3, p);
  const Eigen::Vector3d target(0.5e-3, -1e-3, 0);
  const double          n_ramp = std::ceil(1e-3 / rate / dt);
  ASSERT_GT(n_ramp, 100.);

  // the reference: one ramp within the default budget
  PeriodicRveState     one = s0;
  const ProtocolResult r1  = run_protocol(pr, one.assembly, one.control, target, one.stress);
  ASSERT_TRUE(r1.status == ProtocolStatus::converged || r1.status == ProtocolStatus::stagnated)
      << r1.message;
  ASSERT_LT(r1.steps, pr.max_steps);

  // without sub-ramps the ramp runs into the budget
  UpdateProtocol small       = pr;
  small.max_steps            = static_cast<long>(0.7 * n_ramp); // 3 sub-ramps of <= 0.35 N
  small.max_sub_ramps        = 1;
  PeriodicRveState     alone = s0;
  const ProtocolResult r1s = run_protocol(small, alone.assembly, alone.control, target, s0.stress);
  EXPECT_EQ(r1s.status, ProtocolStatus::not_converged);
  EXPECT_EQ(r1s.steps, small.max_steps);
  EXPECT_NE(r1s.message.find("did not finish within protocol.max_steps"), std::string::npos)
      << r1s.message;

  // two allowed, three needed: refused at once, no step run, the state untouched
  small.max_sub_ramps          = 2;
  PeriodicRveState     refused = s0;
  const ProtocolResult r0 =
      run_protocol(small, refused.assembly, refused.control, target, s0.stress);
  EXPECT_EQ(r0.status, ProtocolStatus::not_converged);
  EXPECT_EQ(r0.steps, 0);
  EXPECT_NE(r0.message.find("3 sub-ramps"), std::string::npos) << r0.message;
  EXPECT_NE(r0.message.find("protocol.max_sub_ramps = 2"), std::string::npos) << r0.message;
  EXPECT_EQ(refused.control.strain()(1, 1), 0.);

  small.max_sub_ramps        = 3;
  PeriodicRveState     split = s0;
  const ProtocolResult r3 = run_protocol(small, split.assembly, split.control, target, s0.stress);
  ASSERT_TRUE(r3.status == ProtocolStatus::converged || r3.status == ProtocolStatus::stagnated)
      << r3.message;
  const Mat2 e = split.control.strain();
  EXPECT_DOUBLE_EQ(e(1, 1), -1e-3);
  EXPECT_DOUBLE_EQ(e(0, 0), 0.5e-3);
  // three ramps of a third each, at their own start pressures: the steps of the one ramp
  EXPECT_NEAR(static_cast<double>(r3.ramp_steps), n_ramp, 0.05 * n_ramp);
  EXPECT_LE(r3.steps, 3 * small.max_steps);
  const Eigen::Vector3d sigma1 = voigt_cell_stress(one.assembly);
  const Eigen::Vector3d sigma3 = voigt_cell_stress(split.assembly);
  const double          change = voigt_stress_norm(sigma1 - s0.stress);
  EXPECT_LT(voigt_stress_norm(sigma3 - sigma1), 0.05 * change)
      << "one ramp " << sigma1.transpose() << ", three " << sigma3.transpose() << ", |dsigma| "
      << change;
}

TEST(Protocol, ValidateNamesEntry)
{
  UpdateProtocol p;
  p.dt_fraction = 1.5;
  try
    {
      p.validate();
      FAIL();
    }
  catch (const ParameterError &e)
    {
      EXPECT_NE(std::string(e.what()).find("protocol.dt_fraction"), std::string::npos);
    }
  EXPECT_THROW(protocol_preset("slow"), ParameterError);
  EXPECT_EQ(parse_relaxation_scheme("x", "fire"), RelaxationScheme::fire);
  EXPECT_THROW(parse_relaxation_scheme("x", "quench"), ParameterError);
}
