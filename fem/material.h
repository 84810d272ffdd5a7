#pragma once

#include "util/hash.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

/// Plane-strain quasi-static finite elements (deal.II); knows nothing about grains.
namespace fem
{
/// Voigt vector of MODEL.md §0: strains (ε_xx, ε_yy, γ_xy = 2ε_xy) [-],
/// stresses (σ_xx, σ_yy, σ_xy) [Pa]; tension positive.
using Voigt = dealii::Tensor<1, 3>;

/// 3×3 Voigt matrix; a tangent holds C_ij = ∂σ_i/∂ε_j [Pa].
using VoigtMatrix = dealii::Tensor<2, 3>;

/// Outcome of a material evaluation (STYLE.md: numerical failure is a status).
enum class MaterialStatus
{
  ok,            ///< stress and tangent are valid
  not_converged, ///< the law's own iteration (substepping, RVE relaxation) did not converge
  failed         ///< no admissible response (e.g. tensile state of a granular law)
};

/// Which incremental stiffness the solver asks for.
enum class TangentKind
{
  consistent, ///< exact derivative of the law's integration scheme for this increment
  elastic,    ///< elastic stiffness at the committed state
  none        ///< stress only: the solver does not use this response's tangent (a law may skip it)
};

/// Result of Material::evaluate for one quadrature point.
struct MaterialResponse
{
  Voigt  stress; ///< σ after the increment [Pa]
  double stress_zz =
      std::numeric_limits<double>::quiet_NaN(); ///< σ_zz [Pa]; NaN if the law does not give it
  VoigtMatrix    tangent; ///< ∂σ/∂Δε for this increment [Pa], possibly non-symmetric
  MaterialStatus status = MaterialStatus::ok;
  double         residual =
      0.; ///< law-specific failure measure (substep error, RVE unbalanced force ratio) [-]
  bool inelastic =
      false;           ///< the increment loads the inelastic mechanism (plastic loading, sliding)
  std::string message; ///< human-readable reason when status != ok
};

/// What a law tells the run summary about its work so far (summed or maximised over the
/// quadrature points by the solver, in a fixed order).
struct MaterialStatistics
{
  unsigned long long evaluations        = 0;  ///< evaluate() calls since construction or restart
  unsigned long long work_units         = 0;  ///< law-specific work of those calls (DEM steps)
  double             evaluation_time    = 0.; ///< wall time spent in evaluate() [s]
  double             slowest_evaluation = 0.; ///< longest single evaluate() [s]
  double             noise_level = 0.; ///< largest stress drift of evaluate(0) seen [Pa] (0: exact)
  /// 1 when the committed state came from a reduced model of the law (e.g. an RVE's elastic
  /// surrogate, coupling/adaptive_rve_material.h), else 0; summed: the points that ran it
  unsigned long long reduced_points  = 0;
  unsigned long long audits          = 0;  ///< reduced-model results checked against the full law
  unsigned long long audit_failures  = 0;  ///< of those, the ones outside the law's tolerance
  double             audit_max_error = 0.; ///< largest relative error an audit measured (max) [-]
};

/// The run totals the solver hands to Material::summary_entries(), over all points and ranks.
struct MaterialRunTotals
{
  unsigned int                    n_points    = 0;  ///< quadrature points of the mesh
  unsigned long long              evaluations = 0;  ///< evaluate() calls of the solver
  double                          time        = 0.; ///< wall time of the material passes [s]
  MaterialStatistics              statistics; ///< of the points, summed (max for slowest and noise)
  std::vector<unsigned long long> step_work_units; ///< work_units of each accepted load step
  /// reduced_points at the end of each accepted load step
  std::vector<unsigned long long> step_reduced_points;
  /// The run's communicator: a law that keeps counts of its own sums them over it (every
  /// rank calls summary_entries(), so a reduction there is collective).
  MPI_Comm communicator = MPI_COMM_SELF;
};

/// Entries a law adds to summary.json (Material::summary_entries): numbers, texts and lists
/// with one value per accepted load step, each under its key, in this order.
struct SummaryEntries
{
  std::vector<std::pair<std::string, double>>              numbers;
  std::vector<std::pair<std::string, std::string>>         texts;
  std::vector<std::pair<std::string, std::vector<double>>> lists;
  std::vector<std::pair<std::string, unsigned long long>>  seeds; ///< for the provenance
};

/// Appends the bytes of a trivially copyable value (checkpoint helpers).
template <typename T> void append_bytes(std::string &out, const T &value)
{
  static_assert(std::is_trivially_copyable<T>::value, "plain values only");
  out.append(reinterpret_cast<const char *>(&value), sizeof(T));
}

/// Reads a value written by append_bytes at `offset` and advances it; throws
/// std::runtime_error when the buffer is too short.
template <typename T> void read_bytes(const std::string &in, std::size_t &offset, T &value)
{
  static_assert(std::is_trivially_copyable<T>::value, "plain values only");
  if (offset + sizeof(T) > in.size())
    throw std::runtime_error("material state: buffer too short (" + std::to_string(in.size()) +
                             " bytes)");
  std::memcpy(&value, in.data() + offset, sizeof(T));
  offset += sizeof(T);
}

/// append_bytes for the three components of a Voigt vector.
inline void append_voigt(std::string &out, const Voigt &v)
{
  for (unsigned int i = 0; i < 3; ++i)
    append_bytes(out, v[i]);
}

/// read_bytes for the three components of a Voigt vector.
inline void read_voigt(const std::string &in, std::size_t &offset, Voigt &v)
{
  for (unsigned int i = 0; i < 3; ++i)
    read_bytes(in, offset, v[i]);
}

/**
 * The one constitutive interface of the solver (MODEL.md §9); the DEM RVE of
 * the coupling implements it unchanged.
 *
 * Protocol, per quadrature point and load step:
 *  - the step starts from the committed state (stress, internal variables);
 *  - every Newton iteration calls evaluate() with the *total* strain increment
 *    of the step Δε (Voigt, MODEL.md §0). The law restarts from the committed
 *    state each time (an RVE deforms its cell gradually to Δε and relaxes) and
 *    keeps the result as its trial state;
 *  - whenever Newton has converged the solver asks correct_converged_trial();
 *    if any point answers true it evaluates every point again and iterates on;
 *  - when the step is accepted the solver calls commit() (the trial state of
 *    the last evaluate() becomes the committed state); when the step is
 *    rejected (step cut) it calls rollback().
 *
 * Threading: the solver evaluates all quadrature points of the locally owned
 * cells in one pass before assembly, in parallel threads, exactly once per
 * Newton iteration (and once per line-search trial). evaluate() may therefore
 * run concurrently on *different* objects: an implementation must not mutate
 * state shared between objects (shared read-only data such as a parameter
 * table is fine). Results must not depend on the evaluation order.
 */
/// Key of quadrature point q of the cell with CellId string `cell_id` (CellId::to_string():
/// level-0 index and child path): 64-bit FNV-1a of the string and q. Independent of the MPI
/// partition, the thread count and the local loop order.
inline std::uint64_t point_key(const std::string &cell_id, const unsigned int q)
{
  const char index[5] = {'/',
                         static_cast<char>(q & 0xffu),
                         static_cast<char>((q >> 8) & 0xffu),
                         static_cast<char>((q >> 16) & 0xffu),
                         static_cast<char>((q >> 24) & 0xffu)};
  return util::fnv1a64(util::fnv1a64(cell_id), index, sizeof index);
}

class Material
{
public:
  virtual ~Material() = default;

  /// A fresh object with the same parameters and the same committed state.
  virtual std::unique_ptr<Material> clone() const = 0;

  /// The material of one quadrature point at `position` [m], created from this prototype.
  /// `point_key` is deterministic and independent of the MPI partition and the thread count
  /// (the solver derives it from the cell's CellId and the quadrature index,
  /// fem::point_key()). Materials with per-point variability (e.g. an RVE with its own seed,
  /// or a weaker zone) override it; the default is clone(). Called concurrently on one
  /// prototype: must be thread safe.
  virtual std::unique_ptr<Material> clone_for_point(std::uint64_t           point_key,
                                                    const dealii::Point<2> &position) const
  {
    (void)point_key;
    (void)position;
    return clone();
  }

  /// Short name for logs and summary.json.
  virtual std::string name() const = 0;

  /// Sets the committed stress (initial stress state, e.g. geostatic or confined) [Pa].
  virtual void set_initial_stress(const Voigt &stress, double stress_zz) = 0;

  /// Committed stress [Pa].
  virtual Voigt committed_stress() const = 0;

  /// Stress, tangent and status for the total strain increment of the step
  /// from the committed state; stores the result as the trial state.
  virtual MaterialResponse evaluate(const Voigt &strain_increment, TangentKind tangent) = 0;

  /// The trial state of the last evaluate() becomes the committed state.
  virtual void commit() = 0;

  /// Discards the trial state; the committed state is unchanged.
  virtual void rollback() = 0;

  /// Newton converged on the trial state of the last evaluate(). A law with a reduced model
  /// may return true to have the solver evaluate it once more at the same increment, where it
  /// replaces its reduced response by that of its full law, and iterate on to convergence
  /// again (coupling/adaptive_rve_material.h: the DEM at the converged strain, the reduced
  /// model for the correction). Asked at every convergence of a step's attempt, until every
  /// point answers false (its full law's response stands); the default is false.
  virtual bool correct_converged_trial() { return false; }

  /// Whether every tangent this law returns is symmetric (CG may be used).
  virtual bool has_symmetric_tangent() const = 0;

  /// Appends the committed state (opaque bytes) to `out`; load_committed_state() on a clone
  /// of the same prototype restores it so that the run continues bit-identically
  /// (checkpoints). The default throws std::logic_error: the law cannot be checkpointed.
  virtual void save_committed_state(std::string &out) const
  {
    (void)out;
    throw std::logic_error("material " + name() + " cannot be checkpointed");
  }

  /// Restores a state written by save_committed_state(); the trial state is dropped.
  /// Throws std::runtime_error when the bytes do not hold a state of this law.
  virtual void load_committed_state(const std::string &in)
  {
    (void)in;
    throw std::logic_error("material " + name() + " cannot be checkpointed");
  }

  /// Names of the per-point output values (constant per law; empty: none).
  virtual std::vector<std::string> output_names() const { return {}; }

  /// Values of the committed state in the order of output_names().
  virtual std::vector<double> output_values() const { return {}; }

  /// Writes pictures of the committed state to files named `prefix` + suffix (e.g. an RVE
  /// snapshot) and returns their names; none by default.
  virtual std::vector<std::string> write_snapshot(const std::string &prefix) const
  {
    (void)prefix;
    return {};
  }

  /// Work and noise statistics of this point (see MaterialStatistics).
  virtual MaterialStatistics statistics() const { return {}; }

  /// The law's own summary.json entries for a run with these totals (called on the
  /// prototype); none by default.
  virtual SummaryEntries summary_entries(const MaterialRunTotals &totals) const
  {
    (void)totals;
    return {};
  }
};
} // namespace fem
