#pragma once

#include "material.h"

#include <array>

namespace fem
{
/// Localisation indicators of one quadrature point.
struct LocalizationIndicators
{
  double min_det_acoustic = 0.; ///< min over n of det(A(n)), A_ik = n_j C_ijkl n_l [Pa²]
  double normalized_min_det =
      0.; ///< min_n det A(n) / max_n det A(n) [-]; ≤ 0 means loss of ellipticity
  double critical_angle = 0.; ///< angle of the minimising normal n from the x axis [rad], in [0, π)
  double second_order_work = 0.; ///< Δσ·Δε of the last step (Voigt, γ engineering) [Pa]
};

/// Acoustic tensor A(n) = Nᵀ C N of a Voigt tangent C for the unit normal
/// n = (cos θ, sin θ), returned as (A_xx, A_xy, A_yx, A_yy) [Pa].
std::array<double, 4> acoustic_tensor(const VoigtMatrix &tangent, double angle);

/// Minimum of det A(n) over directions (sampled every 1°, refined by golden
/// section) and the second-order work of the step (MODEL.md §7, T6.37).
LocalizationIndicators localization_indicators(const VoigtMatrix &tangent,
                                               const Voigt       &stress_increment,
                                               const Voigt       &strain_increment);

/// Second-order work Δσ·Δε of a step, Voigt with the engineering γ_xy (MODEL.md §7, T6.37)
/// [Pa].
double second_order_work(const Voigt &stress_increment, const Voigt &strain_increment);

/// The (p, q) of MODEL.md §7 for a plane biaxial stress, compression positive, axis 1 = y
/// (the axial axis): p = −(σxx + σyy)/2, q = −(σyy − σxx)/2 [Pa]. The convention of
/// pq_path.csv and of the onset points in summary.json.
double biaxial_p(const Voigt &stress);
double biaxial_q(const Voigt &stress);

/// Direction θ of a stress increment in the (dp, dq) plane, atan2(dq, dp) in [0°, 360°)
/// (MODEL.md §7: θ = 0 isotropic compression, 90° a deviator increase at constant p).
double stress_increment_direction_deg(const Voigt &stress_increment);
} // namespace fem
