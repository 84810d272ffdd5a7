// Condensed tangent of MODEL.md §9 (dem/condensed_tangent.h): analytic contact networks
// (a square lattice without fluctuations, a two-grain periodic chain in series), rattler
// removal, singular networks and the fallback to the probe tangent, and agreement with the
// probe tangent of a prepared periodic sample at μ = ∞.
#include "dem/condensed_tangent.h"

#include "dem/sample_preparation.h"
#include "dem/state_io.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

using namespace dem;

namespace
{
/// A contact with its application point and chord midpoint at the same arms.
LinearContact contact(int i, int j, const Vec2 &d, const Vec2 &arm_i, double kn, double kt)
{
  LinearContact c;
  c.i      = i;
  c.j      = j;
  c.branch = c.reference_branch = d;
  c.point_arm_i = c.midpoint_arm_i = arm_i;
  c.point_arm_j = c.midpoint_arm_j = arm_i - d;
  c.normal                         = d.normalized();
  c.tangent                        = perp(c.normal);
  c.normal_stiffness               = kn;
  c.tangential_stiffness           = kt;
  c.friction                       = 0.25;
  return c;
}

/// n × n grains of spacing L, each with a contact to its right and upper neighbour at
/// mid-distance (a square lattice of tip-to-tip diamonds).
ContactNetwork square_lattice(int n, double spacing, double kn, double kt)
{
  ContactNetwork net;
  net.n_grains       = n * n;
  net.rotation_scale = 0.4 * spacing;
  net.volume         = n * n * spacing * spacing;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      {
        const int g     = x + n * y;
        const int right = (x + 1) % n + n * y, up = x + n * ((y + 1) % n);
        net.contacts.push_back(contact(g, right, Vec2(spacing, 0), Vec2(0.5 * spacing, 0), kn, kt));
        net.contacts.push_back(contact(g, up, Vec2(0, spacing), Vec2(0, 0.5 * spacing), kn, kt));
      }
  return net;
}

Matrix3 diagonal(double a, double b, double c)
{
  return Eigen::Vector3d(a, b, c).asDiagonal();
}

void print(const char *title, const Matrix3 &m, double unit = 1e6)
{
  std::printf("%s\n", title);
  for (int r = 0; r < 3; ++r)
    std::printf("  %11.4f %11.4f %11.4f\n", m(r, 0) / unit, m(r, 1) / unit, m(r, 2) / unit);
}

/// Diamond (square turned by 45°) of half-diagonal a centred at c.
std::vector<Vec2> diamond(const Vec2 &c, double a)
{
  return {c + Vec2(a, 0), c + Vec2(0, a), c + Vec2(-a, 0), c + Vec2(0, -a)};
}

/// Periodic assembly of nx × ny diamonds of half-diagonal a at spacings (sx, sy), after one
/// step (contacts evaluated), with its strain-controlled cell at E = 0.
PeriodicRveState diamond_lattice(int nx, int ny, double a, double sx, double sy, double friction)
{
  SimulationParameters sp;
  sp.contact.friction = friction;
  Assembly asm_(sp);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x)
      asm_.add_grain(diamond(Vec2((x + 0.5) * sx, (y + 0.5) * sy), a));
  Mat2 cell;
  cell << nx * sx, 0, 0, ny * sy;
  asm_.set_periodic_cell(cell);
  EXPECT_TRUE(asm_.step().ok());
  PeriodicCellControl control(asm_);
  for (int c = 0; c < 3; ++c)
    control.set_strain_target(static_cast<CellComponent>(c), 0.0, 0.0);
  return PeriodicRveState{asm_, control, Voigt3::Zero(), voigt_cell_stress(asm_)};
}

/// The 5×5 sample of the coupling tests (ℓ = 1 cm, p0 = 160 kPa, μ = 0.25), prepared once.
const PeriodicRveState &prepared()
{
  static const PeriodicRveState s = [] {
    VoronoiParameters vp;
    vp.cells_x = 5;
    vp.cells_y = 5;
    vp.seed    = 3;
    return initial_rve_state(prepare_periodic_sample(generate_voronoi_tessellation(vp),
                                                     SimulationParameters(),
                                                     PeriodicPreparationParameters()));
  }();
  return s;
}

PeriodicRveState with_friction(const PeriodicRveState &s, double mu)
{
  PeriodicRveState     out = s;
  SimulationParameters sp  = out.assembly.parameters();
  sp.contact.friction      = mu;
  out.assembly.set_parameters(sp);
  return out;
}

Voigt3 dem_increment(const PeriodicRveState    &s,
                     const Voigt3              &de,
                     const std::vector<double> &fluct,
                     std::vector<double>       *force = nullptr);

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

// Identical grains on a square lattice: every grain is a centre of symmetry, so no
// fluctuation is excited and C equals the affine stiffness (1/V) Σ Bᵀ k B:
// C = diag(k_n, k_n, k_t/2) for one right and one upper contact per grain of area L².
TEST(CondensedTangent, SquareLatticeIsAffine)
{
  const double           kn = 3e7, kt = 1e7, L = 0.01;
  CondensedTangentResult r = condense_contact_network(square_lattice(3, L, kn, kt));
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.n_grains, 9);
  EXPECT_EQ(r.n_rattlers, 0);
  EXPECT_EQ(r.n_contacts, 18);
  const Matrix3 expected = diagonal(kn, kn, 0.5 * kt);
  EXPECT_LT(relative_frobenius_difference(r.affine, expected), 1e-13);
  EXPECT_LT(relative_frobenius_difference(r.tangent, expected), 1e-12);
}

// Two grains in a periodic chain along x (contacts A: 0→1 and B: 1→image of 0), each also
// touching its own image along y. Along x the chain acts as two springs in series,
// C_xx = Lx² k_A k_B/(k_A + k_B)/V; along y the self contacts act in parallel,
// C_yy = (k_0 + k_1) Ly²/V; the shear modulus is that of the least-squares problem of the
// four tangential springs over (ũ_y relative, θ0, θ1), solved here densely.
TEST(CondensedTangent, TwoGrainChainInSeries)
{
  const double dA = 0.018, dB = 0.017, Ly = 0.02, a0 = 0.0095, b1 = 0.008;
  const double kA = 2e7, kB = 5e7, k0 = 3e7, k1 = 4e7, kt = 1e7;
  const double Lx = dA + dB, V = Lx * Ly;

  ContactNetwork net;
  net.n_grains       = 2;
  net.rotation_scale = 0.005;
  net.volume         = V;
  net.contacts.push_back(contact(0, 1, Vec2(dA, 0), Vec2(a0, 0), kA, kt));
  net.contacts.push_back(contact(1, 0, Vec2(dB, 0), Vec2(b1, 0), kB, kt));
  net.contacts.push_back(contact(0, 0, Vec2(0, Ly), Vec2(0, 0.5 * Ly), k0, kt));
  net.contacts.push_back(contact(1, 1, Vec2(0, Ly), Vec2(0, 0.5 * Ly), k1, kt));
  const CondensedTangentResult r = condense_contact_network(net);
  ASSERT_TRUE(r.ok) << r.message;

  // Tangential measures δ = A z − c γ, z = (ũ0y − ũ1y, θ0, θ1); δ_t = t·δ with t = perp(n).
  Eigen::Matrix<double, 4, 3> A;
  Eigen::Vector4d             c;
  A << 1, a0, dA - a0, //
      -1, dB - b1, b1, //
      0, Ly, 0,        // t = (−1, 0) for n = (0, 1): δ_t = Ly θ0 + (Ly/2) γ
      0, 0, Ly;
  c << 0.5 * dA, 0.5 * dB, -0.5 * Ly, -0.5 * Ly;
  const Eigen::Vector3d z   = (A.transpose() * A).ldlt().solve(A.transpose() * c);
  const double          c33 = kt * (c - A * z).squaredNorm() / V;

  const Matrix3 expected =
      diagonal(Lx * Lx * kA * kB / (kA + kB) / V, (k0 + k1) * Ly * Ly / V, c33);
  print("two-grain chain, condensed [MPa]", r.tangent);
  print("expected [MPa]", expected);
  EXPECT_LT(relative_frobenius_difference(r.tangent, expected), 1e-12);
  // Without the condensation the chain is stiffer: (k_A dA² + k_B dB²)/V along x.
  EXPECT_NEAR(r.affine(0, 0), (kA * dA * dA + kB * dB * dB) / V, 1e-9 * r.affine(0, 0));
  EXPECT_GT(r.affine(0, 0), 1.05 * r.tangent(0, 0));
  EXPECT_GT(r.tangent(2, 2), 0.0);
}

// A dangling pair (grain 10 touches only grain 9, which touches the lattice) and a free
// grain are removed iteratively; the lattice's tangent is unchanged.
TEST(CondensedTangent, RattlersRemovedIteratively)
{
  const double   kn = 3e7, kt = 1e7, L = 0.01;
  ContactNetwork net = square_lattice(3, L, kn, kt);
  net.n_grains       = 12;
  net.contacts.push_back(contact(0, 9, Vec2(0.3 * L, 0.3 * L), Vec2(0.2 * L, 0.2 * L), kn, kt));
  net.contacts.push_back(contact(9, 10, Vec2(0.2 * L, 0), Vec2(0.1 * L, 0), kn, kt));
  const CondensedTangentResult r = condense_contact_network(net);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.n_rattlers, 3);
  EXPECT_EQ(r.n_grains, 9);
  EXPECT_EQ(r.n_contacts, 18);
  EXPECT_LT(relative_frobenius_difference(r.tangent, diagonal(kn, kn, 0.5 * kt)), 1e-12);

  ContactNetwork alone;
  alone.n_grains = 3;
  alone.volume   = 1;
  alone.contacts.push_back(contact(0, 1, Vec2(L, 0), Vec2(0.5 * L, 0), kn, kt));
  const CondensedTangentResult none = condense_contact_network(alone);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.message.find("rattlers"), std::string::npos) << none.message;
}

// A chain without the vertical contacts is a mechanism (the grains roll on each other);
// a chain whose contacts all slide cannot resist rotations either. Both are reported.
TEST(CondensedTangent, MechanismIsSingular)
{
  ContactNetwork net;
  net.n_grains       = 2;
  net.rotation_scale = 0.005;
  net.volume         = 0.035 * 0.02;
  net.contacts.push_back(contact(0, 1, Vec2(0.018, 0), Vec2(0.0095, 0), 2e7, 1e7));
  net.contacts.push_back(contact(1, 0, Vec2(0.017, 0), Vec2(0.008, 0), 5e7, 1e7));
  CondensedTangentResult r = condense_contact_network(net);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("singular"), std::string::npos) << r.message;
  std::printf("mechanism: %s\n", r.message.c_str());

  ContactNetwork sliding = square_lattice(3, 0.01, 3e7, 1e7);
  for (LinearContact &c : sliding.contacts)
    {
      c.sliding      = true;
      c.sliding_sign = 1;
    }
  r = condense_contact_network(sliding);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("singular"), std::string::npos) << r.message;
  std::printf("all sliding: %s\n", r.message.c_str());
}

// The adapter on a real assembly: 3×3 tip-to-tip (4×4 would have a checkerboard rolling
// mechanism, neighbours turning in opposite senses) diamonds of half-diagonal a at spacing L.
// The overlap of two tips is a square of diagonal δ = 2a − L, its chord |C| = δ, so
// k_n,eff = kn δ/R (R the equal-area radius, 1/Lc = 1/R). The condensed tangent is
// diag(k_n,eff, k_n,eff, kt/2) (no fluctuations by symmetry), and the DEM's response to an
// affine increment agrees within the geometric terms. The tips' chord turns by δ_t/δ when they
// slide on each other, which softens the shear by ≈ (kn/kt) δ/(2R) ×(…): 19 % at δ = 5 % of L, so
// the overlap here is δ = 0.1 % of L.
TEST(CondensedTangent, DiamondLatticeMatchesAnalyticAndDem)
{
  const double           L = 0.01, a = 0.5 * L + 5e-6;
  const PeriodicRveState s =
      diamond_lattice(3, 3, a, L, L, std::numeric_limits<double>::infinity());
  ASSERT_EQ(s.assembly.contacts().size(), 18u);
  const ContactParameters cp;
  const double            R        = std::sqrt(2 * a * a / M_PI);
  const double            kne      = cp.normal_stiffness * (2 * a - L) / R;
  const Matrix3           expected = diagonal(kne, kne, 0.5 * cp.tangential_stiffness);

  // The plain linearisation (fixed frame, fixed application point, fixed stress geometry) is
  // the analytic one; the full one agrees with the DEM's own first-order response.
  CondensationOptions plain;
  plain.point_motion = plain.frame_rotation = plain.stress_geometry = false;
  const CondensedTangentResult r0                                   = condensed_tangent(s, plain);
  ASSERT_TRUE(r0.ok) << r0.message;
  EXPECT_LT(relative_frobenius_difference(r0.tangent, expected), 1e-6);
  const CondensedTangentResult r = condensed_tangent(s);
  ASSERT_TRUE(r.ok) << r.message;
  print("diamond lattice, condensed [MPa]", r.tangent);

  Matrix3 dem;
  for (int j = 0; j < 3; ++j)
    dem.col(j) = dem_increment(s, 1e-6 * Voigt3::Unit(j), std::vector<double>(27, 0.0)) / 1e-6;
  print("diamond lattice, DEM increment [MPa]", dem);

  // The DEM's own first-order response (one undamped step, dem_increment below); the
  // relaxation criteria of the probes are scaled for 160 kPa and do not settle this
  // nearly stress-free lattice, so the probes are checked on the prepared sample instead.
  EXPECT_LT(relative_frobenius_difference(r.tangent, dem), 1e-2);
}

// Rows of diamonds touching only along x: each row is a rolling mechanism, K_gg is
// singular, and condensed_rve_tangent falls back to the probe tangent with the reason.
TEST(CondensedTangent, SingularFallsBackToProbe)
{
  const double           L = 0.01;
  const PeriodicRveState s = diamond_lattice(4, 3, 0.5 * L + 2.5e-4, L, 1.5 * L, 0.25);
  RveUpdateParameters    p;
  p.tangent_method = TangentMethod::condensed;
  Matrix3               condensed, probe;
  const RveUpdateResult rc = rve_tangent(p, s, condensed);
  const RveUpdateResult rp = probe_rve_tangent(p, s, probe);
  ASSERT_EQ(rc.status, RveStatus::ok) << rc.message;
  ASSERT_EQ(rp.status, RveStatus::ok) << rp.message;
  std::printf("fallback: %s\n", rc.message.c_str());
  EXPECT_NE(rc.message.find("singular"), std::string::npos) << rc.message;
  EXPECT_NE(rc.message.find("probe tangent used"), std::string::npos) << rc.message;
  EXPECT_EQ(condensed, probe);
  EXPECT_GT(rc.steps, 0);
}

// On a prepared 5×5 periodic sample with μ = ∞, the probe tangent (elastic_rve_tangent:
// forward probes, h = 1e-5) and the condensed tangent agree within 0.2 % (relative
// Frobenius), 4 times better than without the geometric terms; with μ = 0.25 the sliding
// count and the difference of coupling/README.md hold.
TEST(CondensedTangent, AgreesWithProbeOnPreparedSample)
{
  const PeriodicRveState &s = prepared();
  RveUpdateParameters     p;

  const PeriodicRveState elastic_state = with_friction(s, std::numeric_limits<double>::infinity());
  auto                   t0            = std::chrono::steady_clock::now();
  const int              repeat        = 20;
  CondensedTangentResult c;
  for (int k = 0; k < repeat; ++k)
    c = condensed_tangent(elastic_state);
  const double t_condensed = seconds_since(t0) / repeat;
  ASSERT_TRUE(c.ok) << c.message;
  // Deterministic: a clone gives the same bits, and so does the state read back from its
  // state-file bytes (which do not hold the predicted vertices of the last force evaluation:
  // the condensation uses the current vertices; with the predicted ones the tangent of a
  // template read from a cache differed from the prepared one's in the 14th digit)
  const PeriodicRveState clone = elastic_state;
  EXPECT_EQ(condensed_tangent(clone).tangent, c.tangent);
  PeriodicRveState restored = elastic_state;
  restored.assembly         = load_state_bytes(save_state_bytes(elastic_state.assembly));
  EXPECT_EQ(condensed_tangent(restored).tangent, c.tangent) << "after a state-file round trip";

  // elastic_rve_tangent with the condensed method: this condensation, without a DEM step
  RveUpdateParameters pc = p;
  pc.tangent_method      = TangentMethod::condensed;
  Matrix3               condensed_elastic;
  const RveUpdateResult rc = elastic_rve_tangent(pc, s, condensed_elastic);
  EXPECT_EQ(rc.status, RveStatus::ok);
  EXPECT_EQ(rc.steps, 0);
  EXPECT_EQ(condensed_elastic, c.tangent);

  Matrix3 probe_elastic;
  t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(elastic_rve_tangent(p, s, probe_elastic).status, RveStatus::ok);
  const double t_probe = seconds_since(t0);
  print("mu = inf: condensed [MPa]", c.tangent);
  print("mu = inf: probe [MPa]", probe_elastic);
  const double diff_elastic = relative_frobenius_difference(c.tangent, probe_elastic);
  std::printf(
      "mu = inf: %d grains, %d rattlers, %d contacts, rcond %.2e; |C_cond - C_probe|/|C_probe| "
      "= %.4f; affine/probe - 1 = %.3f; condensed %.1f us, probe %.0f us\n",
      c.n_grains,
      c.n_rattlers,
      c.n_contacts,
      c.reciprocal_condition,
      diff_elastic,
      relative_frobenius_difference(c.affine, probe_elastic),
      1e6 * t_condensed,
      1e6 * t_probe);
  // Measured 0.0012 (coupling/README.md); bound 0.002. The probes' own error (forward vs
  // central 4.5e-4) is below that.
  EXPECT_LT(diff_elastic, 0.002) << "condensed (full linearisation) vs probe at mu = inf";
  CondensationOptions plain;
  plain.point_motion = plain.frame_rotation = plain.stress_geometry = false;
  const CondensedTangentResult c0 = condensed_tangent(elastic_state, plain);
  ASSERT_TRUE(c0.ok) << c0.message;
  const double diff_plain = relative_frobenius_difference(c0.tangent, probe_elastic);
  std::printf("mu = inf, plain (fixed frame and stress geometry, bending term k_r only): "
              "|C - C_probe|/|C_probe| = %.4f (%.1f times the full form)\n",
              diff_plain,
              diff_plain / diff_elastic);
  // Measured 0.0093, 7.7 times the full form: the three geometric terms are what brings
  // the condensed tangent to the probe's; bound a factor 4.
  EXPECT_GT(diff_plain, 4 * diff_elastic)
      << "the full linearisation must beat the bending term alone by a clear factor";
  // The fluctuations matter: the affine stiffness is far stiffer.
  EXPECT_GT(relative_frobenius_difference(c.affine, probe_elastic), 0.1);

  // μ = 0.25: the sample as prepared, with its sliding contacts.
  Matrix3                      probe;
  const CondensedTangentResult cf = condensed_tangent(s);
  ASSERT_EQ(probe_rve_tangent(p, s, probe).status, RveStatus::ok);
  print("mu = 0.25: probe [MPa]", probe);
  ASSERT_TRUE(cf.ok) << "mu = 0.25: " << cf.message;
  print("mu = 0.25: condensed [MPa]", cf.tangent);
  const double diff_sliding = relative_frobenius_difference(cf.tangent, probe);
  std::printf("mu = 0.25: %d of %d contacts sliding; |C_cond - C_probe|/|C_probe| = %.4f\n",
              cf.n_sliding,
              cf.n_contacts,
              diff_sliding);
  // The figures of coupling/README.md: 28 of 53 contacts sliding, 47 % (the incremental
  // non-linearity of sliding, not the linearisation); bound ±2 %.
  EXPECT_EQ(cf.n_contacts, 53);
  EXPECT_EQ(cf.n_sliding, 28);
  EXPECT_NEAR(diff_sliding, 0.47, 0.02);
}

namespace
{
/// One undamped DEM step that moves every grain by u_i = G x_i + ũ_i and turns it by θ_i
/// while the cell goes from H to (I + G) H (G = dE for the symmetric Voigt increment
/// dE): returns the change of the cell stress. The force law is evaluated at the moved
/// state, and the tangential springs are incremented by exactly the relative tangential
/// displacement, so this is the DEM's own first-order response to the increment.
Voigt3 dem_increment(const PeriodicRveState    &s,
                     const Voigt3              &de,
                     const std::vector<double> &fluct,
                     std::vector<double>       *force)
{
  Assembly             a    = s.assembly;
  SimulationParameters sp   = a.parameters();
  sp.contact.normal_damping = sp.contact.tangential_damping = 0;
  a.set_parameters(sp);
  const double dt = sp.time_step;
  Mat2         g;
  g << de[0], 0.5 * de[2], 0.5 * de[2], de[1];
  MotionState &m = a.grain_motion();
  for (int i = 0; i < a.n_grains(); ++i)
    {
      const Vec2 u      = g * a.position(i) + Vec2(fluct[3 * i], fluct[3 * i + 1]);
      m.d[1][3 * i]     = u.x() / dt;
      m.d[1][3 * i + 1] = u.y() / dt;
      m.d[1][3 * i + 2] = fluct[3 * i + 2] / dt;
      for (int k = 2; k < max_derivatives; ++k)
        for (int c = 0; c < 3; ++c)
          m.d[k][3 * i + c] = 0;
    }
  a.set_cell((Mat2::Identity() + g) * a.cell());
  a.set_cell_velocity_gradient(g / dt);
  EXPECT_TRUE(a.step().ok());
  if (force)
    {
      *force = a.grain_forces();
      for (std::size_t k = 0; k < force->size(); ++k)
        (*force)[k] -= s.assembly.grain_forces()[k];
    }
  return voigt_cell_stress(a) - voigt_cell_stress(s.assembly);
}
} // namespace

// The affine stiffness (1/V) K_EE against the DEM's own force law under an affine
// increment of the prepared sample (μ = ∞): equal up to the omitted geometric terms.
TEST(CondensedTangent, AffineStiffnessMatchesDemIncrement)
{
  const PeriodicRveState s = with_friction(prepared(), std::numeric_limits<double>::infinity());
  const CondensedTangentResult c = condensed_tangent(s);
  ASSERT_TRUE(c.ok) << c.message;
  const double        h = 1e-6;
  std::vector<double> zero(3 * s.assembly.n_grains(), 0.0);
  Matrix3             dem;
  for (int j = 0; j < 3; ++j)
    dem.col(j) = dem_increment(s, h * Voigt3::Unit(j), zero) / h;
  print("affine, DEM increment [MPa]", dem);
  print("affine, K_EE/V [MPa]", c.affine);
  EXPECT_LT(relative_frobenius_difference(c.affine, dem), 1e-2);
}

namespace
{
/// First-order response of a linearised network, contact by contact (an independent
/// evaluation of MODEL.md §9's linearisation): generalised force increments (f_x, f_y,
/// torque per grain) and the stress increment for an increment dE and fluctuations
/// (ũ_x, ũ_y, θ) per grain.
Voigt3 network_increment(const ContactNetwork      &net,
                         const Voigt3              &de,
                         const std::vector<double> &q,
                         std::vector<double>       &force,
                         const CondensationOptions &options = {})
{
  Mat2 g;
  g << de[0], 0.5 * de[2], 0.5 * de[2], de[1];
  force.assign(3 * net.n_grains, 0.0);
  Mat2 dsigma = Mat2::Zero(), sigma = Mat2::Zero();
  for (const LinearContact &c : net.contacts)
    {
      auto moved = [&](int grain, const Vec2 &r) {
        return Vec2(Vec2(q[3 * grain], q[3 * grain + 1]) + spin_cross(q[3 * grain + 2], r));
      };
      auto rel = [&](const Vec2 &ri, const Vec2 &rj) {
        return Vec2(moved(c.i, ri) - moved(c.j, rj) - g * c.reference_branch);
      };
      const double dn = c.normal_stiffness * c.normal.dot(rel(c.midpoint_arm_i, c.midpoint_arm_j));
      const double dt =
          c.sliding ? c.sliding_sign * c.friction * dn
                    : c.tangential_stiffness * c.tangent.dot(rel(c.point_arm_i, c.point_arm_j));
      Vec2 df = -dn * c.normal - dt * c.tangent;
      if (options.frame_rotation && c.frame_data)
        {
          Vec2 dx[2];
          for (int e = 0; e < 2; ++e)
            {
              // X + dX lies on both moved edges: X + dX = w_i + s e_i = w_j + r e_j.
              const Vec2 wi = moved(c.i, c.crossing_arm_i[e]);
              const Vec2 wj = moved(c.j, c.crossing_arm_j[e]) + g * c.reference_branch;
              Mat2       m;
              m.col(0)      = c.edge_i[e];
              m.col(1)      = -c.edge_j[e];
              const Vec2 sr = m.inverse() * (wj - wi);
              dx[e]         = wi + sr[0] * c.edge_i[e];
            }
          const double turn = cross(c.contact_line, dx[1] - dx[0]) / c.contact_line.squaredNorm();
          df += turn * perp(c.force);
        }
      force[3 * c.i] += df.x();
      force[3 * c.i + 1] += df.y();
      force[3 * c.i + 2] += cross(c.point_arm_i, df);
      force[3 * c.j] -= df.x();
      force[3 * c.j + 1] -= df.y();
      force[3 * c.j + 2] -= cross(c.point_arm_j, df);
      const double turn = q[3 * c.i + 2] - q[3 * c.j + 2];
      if (options.point_motion && c.overlap_data)
        {
          const double len    = c.contact_line.norm();
          const Vec2   t      = c.contact_line / len;
          const Vec2   dp_rel = (c.cap_area * rel(c.cap_arm_i, c.cap_arm_j) +
                               (c.midpoint_arm_i - c.point_arm_i) * len *
                                   c.normal.dot(rel(c.midpoint_arm_i, c.midpoint_arm_j)) +
                               t * perp(t).dot(c.normal) * turn * len * len * len / 12) /
                              c.area;
          const Vec2 uj = Vec2(q[3 * c.j], q[3 * c.j + 1]) + g * c.reference_branch;
          const Vec2 dp = uj + spin_cross(q[3 * c.j + 2], c.point_arm_j) + dp_rel;
          force[3 * c.i + 2] += cross(dp - Vec2(q[3 * c.i], q[3 * c.i + 1]), c.force);
          force[3 * c.j + 2] -= cross(dp - uj, c.force);
        }
      else
        {
          force[3 * c.i + 2] -= c.rotational_stiffness * turn;
          force[3 * c.j + 2] += c.rotational_stiffness * turn;
        }
      dsigma += c.branch * df.transpose();
      sigma += c.branch * c.force.transpose();
      if (options.stress_geometry)
        {
          const Vec2 dd = g * c.reference_branch + Vec2(q[3 * c.j], q[3 * c.j + 1]) -
                          Vec2(q[3 * c.i], q[3 * c.i + 1]);
          dsigma += dd * c.force.transpose();
        }
    }
  if (options.stress_geometry)
    dsigma -= sigma * (de[0] + de[1]);
  dsigma /= net.volume;
  return Voigt3(dsigma(0, 0), dsigma(1, 1), 0.5 * (dsigma(0, 1) + dsigma(1, 0)));
}
} // namespace

// The linearisation against the DEM's own force law for a random increment of strain and
// fluctuations of the prepared sample (μ = ∞): generalised forces and stress agree up to
// the omitted geometric terms.
TEST(CondensedTangent, LinearisationMatchesDemIncrement)
{
  const PeriodicRveState s   = with_friction(prepared(), std::numeric_limits<double>::infinity());
  const ContactNetwork   net = linearise_contacts(s.assembly, s.control.strain());
  const int              n   = s.assembly.n_grains();
  std::vector<double>    q(3 * n);
  const double           scale = 1e-8; // [m]; strain 1e-6 over 1 cm
  for (int k = 0; k < 3 * n; ++k)
    q[k] = scale * std::sin(1.3 * k + 0.2) * (k % 3 == 2 ? 1.0 / 0.005 : 1.0);
  const Voigt3 de(0.4e-6, -0.7e-6, 0.5e-6);

  std::vector<double> f_lin;
  const Voigt3        ds_lin = network_increment(net, de, q, f_lin);
  std::vector<double> f_dem;
  const Voigt3        ds_dem = dem_increment(s, de, q, &f_dem);
  double              f_norm = 0, f_diff = 0;
  for (int k = 0; k < 3 * n; ++k)
    {
      const double w = k % 3 == 2 ? 1.0 / 0.005 : 1.0; // torques over a grain radius
      f_norm += std::pow(w * f_dem[k], 2);
      f_diff += std::pow(w * (f_dem[k] - f_lin[k]), 2);
    }
  const double force_difference = std::sqrt(f_diff / f_norm);
  std::printf("generalised forces: relative difference %.4f\n", force_difference);
  std::printf("stress increment: linear (%.2f, %.2f, %.2f), DEM (%.2f, %.2f, %.2f) Pa\n",
              ds_lin[0],
              ds_lin[1],
              ds_lin[2],
              ds_dem[0],
              ds_dem[1],
              ds_dem[2]);
  // Measured 1e-4 and 1e-3 (what is left: the O(p/kn) parts of the torque arms and the
  // second order of the increment).
  EXPECT_LT(force_difference, 1e-3);
  EXPECT_LT((ds_lin - ds_dem).norm(), 5e-3 * ds_dem.norm());
  // With a fixed application point (the bending term k_r alone) the torques are 4 % off,
  // with no moment at all 17 %.
  CondensationOptions fixed_point;
  fixed_point.point_motion = false;
  network_increment(net, de, q, f_lin, fixed_point);
  double f_diff_no_moment = 0;
  for (int k = 0; k < 3 * n; ++k)
    f_diff_no_moment += std::pow((k % 3 == 2 ? 1.0 / 0.005 : 1.0) * (f_dem[k] - f_lin[k]), 2);
  std::printf("fixed application point: relative difference %.4f\n",
              std::sqrt(f_diff_no_moment / f_norm));
  EXPECT_GT(std::sqrt(f_diff_no_moment / f_norm), 10 * force_difference);
}

namespace
{
/// Grains with at least two contacts among kept grains (a contact with the own image counting
/// twice), removed iteratively as condense_contact_network() states.
std::vector<bool> kept_grains(const ContactNetwork &net)
{
  std::vector<bool> kept(net.n_grains, true);
  for (bool changed = true; changed;)
    {
      std::vector<int> degree(net.n_grains, 0);
      for (const LinearContact &c : net.contacts)
        if (kept[c.i] && kept[c.j])
          {
            ++degree[c.i];
            ++degree[c.j];
          }
      changed = false;
      for (int g = 0; g < net.n_grains; ++g)
        if (kept[g] && degree[g] < 2)
          {
            kept[g] = false;
            changed = true;
          }
    }
  return kept;
}

/// C by a dense condensation of network_increment()'s own linear map (an assembly
/// independent of condense_contact_network's): its columns for unit fluctuations of the kept
/// grains and unit strains, with the translation of one kept grain held (a rigid translation
/// changes neither forces nor stress, so this replaces the constraint Σ ũ = 0):
/// C = S_E − S_q F_q⁻¹ F_E; `affine` = S_E.
Matrix3
dense_condensation(const ContactNetwork &full, const CondensationOptions &options, Matrix3 &affine)
{
  const std::vector<bool> kept = kept_grains(full);
  ContactNetwork          net  = full;
  net.contacts.clear();
  for (const LinearContact &c : full.contacts)
    if (kept[c.i] && kept[c.j])
      net.contacts.push_back(c);
  std::vector<int> dofs;
  bool             held = false;
  for (int g = 0; g < net.n_grains; ++g)
    if (kept[g])
      {
        if (held)
          {
            dofs.push_back(3 * g);
            dofs.push_back(3 * g + 1);
          }
        dofs.push_back(3 * g + 2);
        held = true;
      }
  const int           n = static_cast<int>(dofs.size());
  Eigen::MatrixXd     fq(n, n), fe(n, 3), sq(3, n);
  std::vector<double> q(3 * net.n_grains, 0.0), force;
  for (int k = 0; k < n; ++k)
    {
      q[dofs[k]]      = 1.0;
      const Voigt3 ds = network_increment(net, Voigt3::Zero(), q, force, options);
      q[dofs[k]]      = 0.0;
      for (int r = 0; r < n; ++r)
        fq(r, k) = force[dofs[r]];
      sq.col(k) = ds;
    }
  for (int j = 0; j < 3; ++j)
    {
      affine.col(j) = network_increment(net, Voigt3::Unit(j), q, force, options);
      for (int r = 0; r < n; ++r)
        fe(r, j) = force[dofs[r]];
    }
  return affine - sq * fq.fullPivLu().solve(fe);
}
} // namespace

// The sparse condensation of condensed_tangent() against a dense condensation of the
// test's own contact-by-contact linearisation (network_increment, checked against the
// DEM's first-order response above), with all geometric terms and without them, at μ = ∞
// and with the sliding contacts of μ = 0.25: the assembled matrix is the linearisation.
TEST(CondensedTangent, AssemblyMatchesContactByContactLinearisation)
{
  CondensationOptions plain;
  plain.point_motion = plain.frame_rotation = plain.stress_geometry = false;
  for (const double mu : {std::numeric_limits<double>::infinity(), 0.25})
    for (const bool full : {true, false})
      {
        const PeriodicRveState       s   = with_friction(prepared(), mu);
        const CondensationOptions    opt = full ? CondensationOptions() : plain;
        const CondensedTangentResult c   = condensed_tangent(s, opt);
        ASSERT_TRUE(c.ok) << c.message;
        Matrix3       affine;
        const Matrix3 dense =
            dense_condensation(linearise_contacts(s.assembly, s.control.strain()), opt, affine);
        const double d = relative_frobenius_difference(c.tangent, dense);
        const double a = relative_frobenius_difference(c.affine, affine);
        std::printf("mu = %g, %s: |C - C_dense|/|C_dense| = %.2e, affine %.2e (%d sliding, %d "
                    "rattlers)\n",
                    mu,
                    full ? "full" : "plain",
                    d,
                    a,
                    c.n_sliding,
                    c.n_rattlers);
        // Measured below 1e-15: round-off of two factorisations; bound 1e-12.
        EXPECT_LT(d, 1e-12) << "mu = " << mu << (full ? ", full" : ", plain") << " linearisation";
        EXPECT_LT(a, 1e-12) << "mu = " << mu << (full ? ", full" : ", plain") << ": affine part";
      }
}
