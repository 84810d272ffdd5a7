#pragma once
/// Contact fabric (MODEL.md §6, thesis Eqs. (6.10) and (6.31)).
///
/// Ω(ϕ) is the distribution of the orientations ϕ of the branch vectors (centroid to
/// centroid; optionally the contact normals), measured from axis 1
/// (the axial y axis, MODEL.md §0), of the contacts of N_g grains, each contact seen from
/// both of its grains (ϕ and ϕ + π): Ω(ϕ) = (2π/N_g) Σ_ends δ(ϕ − ϕ_e), normalised so that
/// (1/2π) ∫ Ω dϕ = N = N_ends/N_g, the mean coordination. Its truncated Fourier series
/// Ω ≈ N0 [a0 + a1 cos 2ϕ + a2 cos 4ϕ] (N0 = the initial coordination) has the exact
/// projections
///   a0 = (1/2π N0) ∫ Ω dϕ            = N/N0,
///   a1 = (1/π N0)  ∫ Ω cos 2ϕ dϕ     = (2/(N0 N_g)) Σ_ends cos 2ϕ_e = 2 a0 ⟨cos 2ϕ⟩,
///   a2 = (1/π N0)  ∫ Ω cos 4ϕ dϕ     = 2 a0 ⟨cos 4ϕ⟩,
/// ⟨·⟩ the mean over the contact ends; with b = (b_x, b_y), cos 2ϕ = (b_y² − b_x²)/|b|²,
/// so branch vectors along axis 1 give a1 > 0. Odd harmonics vanish (ϕ and ϕ + π both
/// count). The sine terms b1, b2 (same formulas with sin, ϕ counter-clockwise from y) are
/// zero for fabrics coaxial with the sample axes; the thesis drops them.
/// Ωs is the same over the sliding contacts, Ωs ≈ N0 [c0 + c1 cos 2ϕ + c2 cos 4ϕ],
/// c0 = N_s,ends/(N0 N_g), c_k = (2/(N0 N_g)) Σ_sliding ends cos 2kϕ_e.
/// Anisotropy variable a = (N0 − N)/N (thesis Eq. (6.31)).

#include "assembly.h"

#include <vector>

namespace dem
{
/// Fourier coefficients of Ω and Ωs and the coordination they come from.
struct Fabric
{
  int    n_grains             = 0; ///< N_g
  int    n_ends               = 0; ///< contact ends (2 per contact of two counted grains)
  int    n_sliding_ends       = 0; ///< ends of sliding contacts
  double coordination         = 0; ///< N = n_ends/N_g
  double initial_coordination = 0; ///< N0
  double a0 = 0, a1 = 0, a2 = 0;   ///< Ω ≈ N0 [a0 + a1 cos 2ϕ + a2 cos 4ϕ]
  double b1 = 0, b2 = 0;           ///< sine coefficients of Ω (sin 2ϕ, sin 4ϕ)
  double c0 = 0, c1 = 0, c2 = 0;   ///< Ωs ≈ N0 [c0 + c1 cos 2ϕ + c2 cos 4ϕ]
  double d1 = 0, d2 = 0;           ///< sine coefficients of Ωs
  double anisotropy = 0;           ///< a = (N0 − N)/N (0 when N = 0)

  /// Truncated series N0 [a0 + a1 cos 2ϕ + a2 cos 4ϕ + b1 sin 2ϕ + b2 sin 4ϕ] at ϕ from axis 1.
  double omega(double phi) const;
  /// The same for Ωs.
  double omega_sliding(double phi) const;
};

/// Orientation from axis 1 (y), counter-clockwise, of a vector b: atan2(−b_x, b_y) [rad].
double orientation_from_axis1(const Vec2 &b);

/// Fabric of `branches` (one per contact, either direction) among n_grains grains, each
/// contact counted at both of its grains; sliding[c] marks the sliding contacts (empty:
/// none). N0 must be positive.
Fabric fabric(const std::vector<Vec2> &branches,
              const std::vector<bool> &sliding,
              int                      n_grains,
              double                   initial_coordination);

/// Which vector of a contact gives its orientation ϕ.
enum class FabricDirection
{
  branch, ///< d = x_j + H k − x_i joining the centroids (Contact::branch), MODEL.md §6
  normal  ///< the contact normal n ⟂ C (Contact::normal)
};

/// Fabric of the grain–grain contacts of the grains `grains` of a (every grain when
/// empty): a contact counts once for each of its grains in the set; wall contacts are
/// excluded.
Fabric fabric(const Assembly         &a,
              double                  initial_coordination,
              const std::vector<int> &grains    = {},
              FabricDirection         direction = FabricDirection::branch);
} // namespace dem
