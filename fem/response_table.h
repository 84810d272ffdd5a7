#pragma once

#include <array>
#include <string>
#include <vector>

namespace fem
{
/**
 * Parameters of the thesis elasto-plastic law (MODEL.md §7) as functions of
 * the thesis-style stress state (p, q/p), read from a plain-text table.
 *
 * File format (the format `rve response` writes; see fem/README.md):
 *  - UTF-8 text; lines whose first non-blank character is '#' and blank lines
 *    are ignored;
 *  - the first other line is a header of comma-separated column names; the
 *    columns below are required, in any order; other columns are ignored:
 *      p_Pa      mean pressure p = −(σ1 + σ2)/2, compression positive [Pa]
 *      q_over_p  stress ratio q/p, q = −(σ1 − σ2)/2, 1 = axial [-]
 *      E_Pa      Young's modulus of the elastic envelope (T6.14) [Pa]
 *      nu        Poisson ratio of the elastic envelope [-]
 *      alpha     compression–shear coupling α of the elastic envelope [-]
 *      phi_deg   yield direction φ in the (dp, dq) plane [degrees]
 *      psi_deg   flow direction ψ in the (de, dγ) plane [degrees]
 *      h_Pa      plastic modulus h [Pa]
 *  - then one comma-separated row of numbers per state. The states must form
 *    a complete tensor grid: every distinct p_Pa with every distinct q_over_p,
 *    each exactly once (rows in any order). A single p or a single q/p value
 *    is allowed (the table is then constant in that variable).
 *
 * Interpolation: bilinear in (p, q/p) on that grid (φ, ψ in degrees);
 * outside the grid each variable is clamped to the nearest grid line
 * (constant extrapolation; derivatives across the clamp are zero).
 */
class ResponseTable
{
public:
  /// One state of the table, angles in degrees.
  struct Row
  {
    double p_Pa, q_over_p, E_Pa, nu, alpha, phi_deg, psi_deg, h_Pa;
  };

  /// Number of interpolated quantities (E, ν, α, φ, ψ, h).
  static constexpr unsigned int n_values = 6;

  /// Interpolated values in the order E [Pa], ν, α, φ [rad], ψ [rad], h [Pa].
  using Values = std::array<double, n_values>;

  /// Builds the grid from rows; throws std::invalid_argument when they are not a full grid.
  explicit ResponseTable(const std::vector<Row> &rows);

  /// Reads a table file; throws std::runtime_error naming the file and line on bad input.
  static ResponseTable read(const std::string &filename);

  /// Values at (p, q/p) and their partial derivatives with respect to p and q/p.
  void
  interpolate(double p, double q_over_p, Values &values, Values &d_dp, Values &d_dq_over_p) const;

  /// Distinct pressures of the grid, ascending [Pa].
  const std::vector<double> &pressures() const { return p_; }

  /// Distinct stress ratios of the grid, ascending [-].
  const std::vector<double> &stress_ratios() const { return r_; }

private:
  std::vector<double> p_;
  std::vector<double> r_;
  std::vector<Values> values_; ///< values_[i * r_.size() + j] at (p_[i], r_[j])
};
} // namespace fem
