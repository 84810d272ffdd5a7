#pragma once
/// Condensed tangent of a periodic RVE (MODEL.md §9): every active contact linearised at
/// the current state, the grains' fluctuation degrees of freedom statically condensed onto
/// the three cell strain components, C = (1/V)(K_EE − K_Eg K_gg⁻¹ K_gE).
///
/// Linearisation of one contact (force f on i, MODEL.md §2):
/// - normal: df_n = k_n,eff δ_n with k_n,eff = kn |C|/Lc, δ_n = n·(relative displacement of
///   i with respect to j at the chord midpoint m = (C1 + C2)/2). For rigid polygons the
///   overlap area changes at exactly dA = |C| δ_n to first order (the boundary of i inside j
///   sweeps the chord), so this is the exact derivative of kn A/Lc at fixed n.
/// - tangential, sticking contact: df_t = kt δ_t, δ_t = t·(relative displacement at the
///   application point P = overlap centroid, where the DEM integrates v_t).
/// - tangential, sliding contact (Contact::sliding of the last step, μ finite):
///   df_t = s μ df_n, s = sign of the tangential elastic force (non-symmetric).
/// - df on i = −df_n n − df_t t, applied at P (torque ℓ_i × df on i, −ℓ_j × df on j).
/// - motion of the application point (CondensationOptions::point_motion): the torques
///   ℓ × f change with P. With j fixed, the relative rigid motion w of i changes the first
///   moment of the overlap by the flux through i's boundary inside j, which by the divergence
///   theorem on the cap R_i of i beyond the chord is
///   A dP = A_Ri w(c_Ri) + (m − P) |C| w(m)·n + t (t⊥·n) dθ |C|³/12 (dθ = θ_i − θ_j);
///   then P moves with j as well, and the arms ℓ_i = P − x_i, ℓ_j = P − x_j − H k change by
///   dP minus the grains' translations. **choice:** included (MODEL.md §9 counts it among
///   the small geometric terms, but the last two terms do not scale with the overlap depth:
///   the second is O(|C|/depth) times the displacement for a skewed vertex overlap, the
///   third is the bending stiffness kn |C|³/(12 Lc) of a face-to-face contact). Measured on
///   a prepared 5×5 sample at μ = ∞ (generalised forces of a random increment vs the DEM's
///   own response; condensed vs probe tangent): fixed P 17 % / 17 %; the bending term alone
///   4.3 % / 0.9 %; the full motion with the frame rotation and stress geometry below
///   0.01 % / 0.12 %. Contacts without overlap data (hand-built networks, 4- and 6-point
///   contacts) get the bending term alone (rotational_stiffness).
/// - rotation of the contact frame (CondensationOptions::frame_rotation): n and t turn with
///   the contact line C = X_end − X_start. A crossing X of an edge e_i of i and an edge e_j
///   of j moves by dX = w_i(X) − e_i cross(δ(X), e_j)/cross(e_i, e_j) (w_i the rigid motion of
///   i, δ the relative one), so C turns by dθ_C = cross(C, dC)/|C|² and the force turns with
///   it: df = dθ_C perp(f). **choice:** included: for two grains touching tip to tip C turns
///   by O(δ_t/|C|), which makes this term O((kn/kt) depth/Lc) of the tangential stiffness,
///   not O(p/kn) (4 % of some contact increments on a prepared 5×5 sample, 19 % of the shear
///   stiffness of a lattice of diamonds overlapping by 5 %). Contacts with 4 or 6 crossings
///   keep a fixed frame.
/// - geometry of the stress (CondensationOptions::stress_geometry): σ = (1/V) Σ d ⊗ f also
///   changes through d (dd = G d_ref + ũ_j − ũ_i) and V (dV/V = tr dE): + (1/V) Σ sym(dd ⊗ f)
///   − σ tr dE, O(p) against O(kn).
///
/// **choice:** omitted (MODEL.md §9): changes of contact state within the increment (opening,
/// closing, onset or end of sliding; a sliding contact slides in both directions of the
/// increment: at μ = 0.25 this, not the linearisation, separates the condensed from the
/// forward probe tangent), viscous forces (quasi-static), and for 4- and 6-point contacts
/// the frame rotation, the full motion of P and the second chord's midpoint (|C| is that of
/// the summed contact line, m that of the first chord).

#include "periodic_rve.h"

#include <array>
#include <string>
#include <vector>

namespace dem
{
/// One contact linearised at the current state. Arms are measured from each grain's centroid
/// (for j: from the centroid of the image x_j + H k).
struct LinearContact
{
  int    i = 0, j = 0; ///< grains (i == j allowed: a grain and its own image)
  Vec2   branch               = Vec2::Zero(); ///< d = x_j + H k − x_i, current [m]
  Vec2   reference_branch     = Vec2::Zero(); ///< (I + E)⁻¹ d [m]
  Vec2   point_arm_i          = Vec2::Zero(); ///< P − x_i [m]
  Vec2   point_arm_j          = Vec2::Zero(); ///< P − x_j − H k [m]
  Vec2   midpoint_arm_i       = Vec2::Zero(); ///< m − x_i [m]
  Vec2   midpoint_arm_j       = Vec2::Zero(); ///< m − x_j − H k [m]
  Vec2   normal               = Vec2::Zero(); ///< n, from i towards j
  Vec2   tangent              = Vec2::Zero(); ///< t
  double normal_stiffness     = 0;            ///< k_n,eff = kn |C|/Lc [N/m²]
  double tangential_stiffness = 0;            ///< kt [N/m²]
  double rotational_stiffness = 0;            ///< k_r = kn |C|³/(12 Lc) [N], without overlap data
  bool   sliding              = false;        ///< df_t = s μ df_n instead of kt δ_t
  double sliding_sign         = 0;            ///< s = ±1 (sign of the tangential elastic force)
  double friction             = 0;            ///< μ [-]
  Vec2   force                = Vec2::Zero(); ///< f on i (elastic, at rest) [N/m]
  /// Frame rotation data (two-crossing contacts): X_start, X_end = m ∓ C/2 measured from x_i
  /// and from x_j + H k, and the edges of i and j through each crossing.
  bool                frame_data = false;
  std::array<Vec2, 2> crossing_arm_i{}, crossing_arm_j{}, edge_i{}, edge_j{};
  Vec2                contact_line = Vec2::Zero(); ///< C = X_end − X_start [m]
  /// Overlap data for the motion of P (two-crossing contacts).
  bool   overlap_data = false;
  double area         = 0; ///< A [m²]
  double cap_area  = 0; ///< A_Ri: the part of the overlap bounded by i's edges and the chord [m²]
  Vec2   cap_arm_i = Vec2::Zero(); ///< c_Ri − x_i [m]
  Vec2   cap_arm_j = Vec2::Zero(); ///< c_Ri − x_j − H k [m]
};

/// Which of the optional first-order terms the condensation includes.
struct CondensationOptions
{
  bool point_motion    = true; ///< the motion of the application point P in the torques
  bool frame_rotation  = true; ///< the turning of n and t with the contact line
  bool stress_geometry = true; ///< the change of d and V in σ = (1/V) Σ d ⊗ f
};

/// The linearised contact network of a periodic cell.
struct ContactNetwork
{
  int                        n_grains       = 0;
  double                     rotation_scale = 1; ///< ℓ̄ [m]
  double                     volume         = 0; ///< V = |det H| [m²]
  std::vector<LinearContact> contacts;
};

/// Outcome of the condensation.
struct CondensedTangentResult
{
  bool        ok = false;
  std::string message;                      ///< the reason when !ok
  Matrix3     tangent    = Matrix3::Zero(); ///< C = (1/V)(K_EE − K_Eg K_gg⁻¹ K_gE), Voigt [Pa]
  Matrix3     affine     = Matrix3::Zero(); ///< (1/V) K_EE: the stiffness without fluctuations [Pa]
  int         n_grains   = 0;               ///< grains kept (rattlers removed)
  int         n_rattlers = 0;      ///< grains removed, iteratively, for fewer than two contacts
  int         n_contacts = 0;      ///< contacts between kept grains
  int         n_sliding  = 0;      ///< of those, sliding
  double reciprocal_condition = 0; ///< estimate of 1/(‖K‖∞ ‖K⁻¹‖) of the bordered K_gg
};

/// Linearises the grain–grain contacts of a periodic assembly at its last force evaluation
/// (MODEL.md §9); `cell_strain` is the cell strain E of its control (H = (I + E) H0).
/// μ = +∞ in the assembly's parameters makes every contact sticking. Throws
/// std::invalid_argument for a non-periodic assembly.
ContactNetwork linearise_contacts(const Assembly &a, const Mat2 &cell_strain);

/// Static condensation of a contact network onto the cell strain: rattlers (fewer than two
/// contacts, a contact of a grain with its own image counting twice) removed iteratively;
/// the mean fluctuation translation constrained to zero by two Lagrange multipliers;
/// K_gg factorised by Eigen::SparseLU. !ok with the reason when no contact remains, the
/// factorisation fails (info()), the reciprocal condition estimate is below 1e-12 (a
/// mechanism, e.g. grains held only by sliding contacts) or the result is not finite.
CondensedTangentResult condense_contact_network(const ContactNetwork      &network,
                                                const CondensationOptions &options = {});

/// linearise_contacts() and condense_contact_network() for an RVE state; !ok also for walls
/// or force fields (not linearised).
CondensedTangentResult condensed_tangent(const PeriodicRveState    &state,
                                         const CondensationOptions &options = {});

/// ‖A − B‖_F / ‖B‖_F (‖A‖_F when B = 0).
double relative_frobenius_difference(const Matrix3 &a, const Matrix3 &b);
} // namespace dem
