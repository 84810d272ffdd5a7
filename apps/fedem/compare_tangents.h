#pragma once
/// `fedem compare-tangents` (issue 6): at one RVE state, the probe, condensed and elastic
/// tangents of MODEL.md §9, the fitted envelope laws of MODEL.md §7 (from `rve envelope`),
/// their differences (Frobenius and per loading direction) and the Newton iterations each
/// tangent needs in the same small FE problem.

#include "dem/periodic_rve.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace fedem
{
/// One row of `rve envelope`'s fits.csv (MODEL.md §7, compression positive, 1 = axial = y).
/// Missing or empty fields are NaN.
struct EnvelopeFit
{
  double          youngs_modulus      = 0;            ///< E [Pa]
  double          poisson_ratio       = 0;            ///< ν [-]
  double          coupling            = 0;            ///< α [-]
  double          yield_direction_deg = 0;            ///< φ [°]
  double          flow_direction_deg  = 0;            ///< ψ [°]
  double          plastic_modulus     = 0;            ///< h [Pa]
  Eigen::Matrix2d linear   = Eigen::Matrix2d::Zero(); ///< M [1/Pa]: (dp, dq) → (de, dγ)
  Eigen::Vector2d shift    = Eigen::Vector2d::Zero(); ///< m [1/Pa]
  double          residual = 0;
};

/// The two fitted laws of fits.csv.
struct EnvelopeFits
{
  std::optional<EnvelopeFit> elastoplastic;
  std::optional<EnvelopeFit> hypoplastic;
};

/// Reads DIR/fits.csv (header `law,E_Pa,nu,alpha,phi_deg,psi_deg,h_Pa,M11,M12,M21,M22,m1,m2,
/// residual`, columns in any order, rows `elastoplastic` and `hypoplastic`); throws
/// std::runtime_error naming the file and line on bad input.
EnvelopeFits read_envelope_fits(const std::string &filename);

/// Strain response (de, dγ) [-] of a Voigt tangent C to the thesis stress increment
/// (dp, dq) [Pa] (MODEL.md §0: σ_yy = −(p + q), σ_xx = −(p − q), de = −(dε_xx + dε_yy),
/// dγ = −(dε_yy − dε_xx)), with C restricted to the xx/yy subspace (γ_xy = 0: the 2×2
/// block). **choice:** the shear strain is held, not the shear stress, as in a biaxial test
/// with fixed principal axes. Returns NaN when the block is singular.
Eigen::Vector2d voigt_strain_response(const dem::Matrix3 &tangent, const Eigen::Vector2d &dsigma);

/// `fedem compare-tangents [options]`; exit codes 0 ok, 1 run-time failure, 2 bad command
/// line (the message names the argument).
int compare_tangents_command(const std::vector<std::string> &args);
} // namespace fedem
