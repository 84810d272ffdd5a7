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
/// - moment of the moving application point: a relative rotation dθ = θ_i − θ_j about m
///   leaves A unchanged but moves the overlap centroid along t by dθ |C|³/(12 A) (first
///   moment of the linear overlap change along the chord), so the torque of f_n changes:
///   dτ_i = −dτ_j = −k_r dθ, k_r = kn |C|³/(12 Lc) = k_n,eff |C|²/12. **choice:** included;
///   unlike the geometric terms below it does not scale with the overlap depth (it is the
///   bending stiffness of a face-to-face contact; without it the condensed tangent of a
///   prepared 5×5 sample was 17 % below the probe tangent at μ = ∞).
/// Relative displacement of the material points: δ = ũ_i + θ_i × (x − x_i)
/// − ũ_j − θ_j × (x − x_j − H k) − G d_ref, with ũ the fluctuations about the affine field
/// G x of the cell strain increment (G = dE H0 H⁻¹; the image shift of a periodic contact
/// changes by G H k), d_ref = (I + E)⁻¹ d the branch vector in the reference cell.
/// Grain unknowns (ũ_x, ũ_y, ℓ̄θ), ℓ̄ = mean equal-area radius, so all entries of K_gg have
/// units of stiffness.
///
/// **choice:** omitted, as MODEL.md §9 says: the geometric and initial-stress terms (rotation
/// of n and t, the change of the branch vectors and of V in σ = (1/V) Σ d ⊗ f, movement of
/// P and m; relative size O(p/kn) ≈ 10⁻³), changes of contact state within the increment
/// (opening, closing, onset or end of sliding; a sliding contact slides in both directions of
/// the increment), the parts of the motion of P proportional to the relative displacement
/// (O(p/kn) like the others), viscous forces (quasi-static), and for 4- and 6-point contacts the
/// second chord's midpoint (|C| is that of the summed contact line, m that of the first
/// chord).

#include "periodic_rve.h"

#include <string>
#include <vector>

namespace dem
{
/// One contact linearised at the current state. Arms are measured from each grain's centroid
/// (for j: from the centroid of the image x_j + H k).
struct LinearContact
{
  int    i = 0, j = 0;                    ///< grains (i == j allowed: a grain and its own image)
  Vec2   branch           = Vec2::Zero(); ///< d = x_j + H k − x_i, current [m]
  Vec2   reference_branch = Vec2::Zero(); ///< (I + E)⁻¹ d [m]
  Vec2   point_arm_i      = Vec2::Zero(); ///< P − x_i [m]
  Vec2   point_arm_j      = Vec2::Zero(); ///< P − x_j − H k [m]
  Vec2   midpoint_arm_i   = Vec2::Zero(); ///< m − x_i [m]
  Vec2   midpoint_arm_j   = Vec2::Zero(); ///< m − x_j − H k [m]
  Vec2   normal           = Vec2::Zero(); ///< n, from i towards j
  Vec2   tangent          = Vec2::Zero(); ///< t
  double normal_stiffness = 0;            ///< k_n,eff = kn |C|/Lc [N/m²]
  double tangential_stiffness = 0;        ///< kt [N/m²]
  double rotational_stiffness = 0;        ///< k_r = kn |C|³/(12 Lc) [N]
  bool   sliding          = false;        ///< df_t = s μ df_n instead of kt δ_t
  double sliding_sign     = 0;            ///< s = ±1 (sign of the tangential elastic force)
  double friction         = 0;            ///< μ [-]
};

/// The linearised contact network of a periodic cell.
struct ContactNetwork
{
  int                        n_grains = 0;
  double                     rotation_scale = 1; ///< ℓ̄ [m]
  double                     volume         = 0; ///< V = |det H| [m²]
  std::vector<LinearContact> contacts;
};

/// Outcome of the condensation.
struct CondensedTangentResult
{
  bool        ok = false;
  std::string message;                     ///< the reason when !ok
  Matrix3     tangent = Matrix3::Zero();   ///< C = (1/V)(K_EE − K_Eg K_gg⁻¹ K_gE), Voigt [Pa]
  Matrix3     affine  = Matrix3::Zero();   ///< (1/V) K_EE: the stiffness without fluctuations [Pa]
  int         n_grains   = 0; ///< grains kept (rattlers removed)
  int         n_rattlers = 0; ///< grains removed, iteratively, for fewer than two contacts
  int         n_contacts = 0; ///< contacts between kept grains
  int         n_sliding  = 0; ///< of those, sliding
  double      reciprocal_condition = 0; ///< estimate of 1/(‖K‖∞ ‖K⁻¹‖) of the bordered K_gg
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
CondensedTangentResult condense_contact_network(const ContactNetwork &network);

/// linearise_contacts() and condense_contact_network() for an RVE state; !ok also for walls
/// or force fields (not linearised).
CondensedTangentResult condensed_tangent(const PeriodicRveState &state);

/// ‖A − B‖_F / ‖B‖_F (‖A‖_F when B = 0).
double relative_frobenius_difference(const Matrix3 &a, const Matrix3 &b);
} // namespace dem
