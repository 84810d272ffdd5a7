#pragma once
/// Homogenised quantities of an assembly (MODEL.md §3 and §6): stress tensors,
/// coordination number and the fraction of sliding contacts.

#include "assembly.h"

#include <vector>

namespace dem
{
/// Stress of a periodic cell, σ = (1/V) Σ_c d_c ⊗ f_c with d_c = x_j + H k − x_i and f_c
/// the force on i (MODEL.md §3), V = |det H| [Pa]. Compression is negative.
Mat2 cell_stress(const Assembly &a);

/// Branch-vector stress of a set of grains, σ = (1/V) Σ_grains Σ_contacts ℓ ⊗ f
/// (thesis Eq. (5.9)), ℓ from the grain's centroid to the point of application, f the force
/// on that grain; wall contacts included [Pa].
Mat2 branch_vector_stress(const Assembly &a, const std::vector<int> &grains, double volume);

/// Per-grain stress: the branch-vector sum of each grain divided by its area [Pa].
std::vector<Mat2> grain_stresses(const Assembly &a);

/// Number of grain–grain contacts of each grain (wall contacts excluded).
std::vector<int> contact_counts(const Assembly &a);

/// Mean coordination number 2 N_c / N_g over the grains (wall contacts excluded); with
/// exclude_rattlers, over the grains with at least two contacts and their contacts.
double coordination_number(const Assembly &a, bool exclude_rattlers = false);

/// n_s = N_s / N: fraction of the grain–grain contacts that slid in the last step.
double sliding_fraction(const Assembly &a);

/// Fraction of the grain–grain contacts at the Coulomb limit (MODEL.md §2): the elastic
/// tangential force kt |Δx_t| at least (1 − tolerance) μ f_nᵉ. Unlike sliding_fraction() it
/// counts the contacts of a sample at rest that slide as soon as it is loaded further
/// (thesis §6.3.3: "many contacts already slide after the isotropic compression"); 0 for
/// μ = ∞.
double coulomb_limit_fraction(const Assembly &a, double tolerance = 1e-3);

/// Elastic energy stored in the contacts [J/m]: normal ½ f_nᵉ δ with the mean depth
/// δ = A/|C| (√A when |C| = 0), tangential ½ (kt Δx_t)²/kt, vertex–wall ½ |f|²/kn_wall.
double elastic_energy(const Assembly &a);

/// Symmetric and antisymmetric parts of a tensor.
inline Mat2 symmetric_part(const Mat2 &m)
{
  return 0.5 * (m + m.transpose());
}
inline Mat2 antisymmetric_part(const Mat2 &m)
{
  return 0.5 * (m - m.transpose());
}
} // namespace dem
