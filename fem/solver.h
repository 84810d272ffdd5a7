#pragma once

#include "load_programme.h"
#include "load_stepper.h"
#include "localization.h"
#include "material.h"
#include "util/provenance.h"

#include <deal.II/base/mpi.h>

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace fem
{
/// Linear solver of each Newton iteration.
enum class LinearSolverType
{
  automatic, ///< CG + AMG for symmetric tangents, GMRES + AMG otherwise
  cg,
  gmres,
  direct ///< Trilinos Amesos (KLU) through TrilinosWrappers::SolverDirect
};

/// How a stage's load steps are controlled (fem/README.md, "Continuation past the peak").
enum class Continuation
{
  none,       ///< every step prescribes its load factor λ (displacement or load control)
  arc_length, ///< after the first accepted step of a stage, arc-length steps
  /// load control with step cuts until the load falls (|F| of the reaction boundary drops
  /// from one accepted step to the next) or a step cannot be cut further; then arc-length
  /// steps for the rest of the stage
  after_peak
};

/// The name of a continuation mode as in the .prm ("none", "arc length", "after peak").
std::string continuation_name(Continuation c);

/// Numerical controls of QuasiStaticSolver.
struct SolverSettings
{
  unsigned int degree = 2; ///< FE_Q degree (1 or 2)
  /// Mean dilatation (B̄, fem/README.md "Volumetric strain"): the points of a cell see the
  /// cell's mean volumetric strain θ̄ = ⟨ε_xx + ε_yy⟩ in place of their own, ε̄ = ε + ½ (θ̄ − θ) I
  /// (the in-plane deviatoric strain unchanged, ε_zz = 0 kept). Removes the volumetric locking
  /// and the pressure mode of fully integrated elements under an incompressible or dilatant
  /// flow; false: the strain of the displacement gradient.
  bool mean_dilatation = false;
  /// One material point per cell (fem/README.md "One material point per cell"): the law is
  /// evaluated once per cell, at the cell's mean strain ε̄ = (1/A) ∫ ε dA, and its stress acts
  /// through the mean strain rows B̄ = (1/A) ∫ B dA; the hourglass modes that this leaves
  /// without stiffness are held by an elastic, deviatoric stabilisation of shear modulus
  /// `hourglass_shear_modulus` on ε − ε̄ (zero on linear fields). Degree 1 only.
  bool        one_point_per_cell      = false;
  double      hourglass_shear_modulus = 0.; ///< G_hg of that stabilisation [Pa], > 0 when used
  TangentKind tangent                 = TangentKind::consistent;
  /// Tangent = secant (fem/README.md, "Secant tangent"): each point's stiffness starts from
  /// the law's `tangent` at its first evaluation, is then updated after every evaluation by
  /// Broyden's rank-one secant condition C (Δε − Δε') = σ − σ' on the point's last two
  /// evaluations of the step, and is carried into the next step; the law is asked for the
  /// stress only (TangentKind::none) once a point has its stiffness.
  bool secant_tangent = false;
  /// An update is made only when |Δε − Δε'| ≥ this fraction of |Δε| (Voigt norms): smaller
  /// differences of two evaluations are dominated by the law's noise (an RVE's relaxation).
  double           secant_minimum_change     = 0.;
  LinearSolverType linear_solver             = LinearSolverType::automatic;
  double           linear_tolerance          = 1e-12; ///< relative to |rhs| [-]
  unsigned int     linear_max_iterations     = 5000;
  double           newton_tolerance          = 1e-10; ///< |R_free| / |f_int| [-]
  double           newton_absolute_tolerance = 1e-9;  ///< |R_free| [N/m]
  unsigned int     newton_max_iterations     = 25;
  /// Acceptance at the material's noise floor (0: off). A law whose σ(Δε) is not smooth at
  /// the scale of the Newton corrections (a DEM RVE: contacts that start or stop sliding
  /// between two evaluations) puts a floor under |R| that no iteration removes. When the
  /// smallest |R| of the last `stagnation_iterations` iterations is no less than 0.9 times the
  /// smallest before them, or their mean no less than 0.9 times the mean of the window before
  /// (no progress), an iterate with |R| <= this fraction of |f_int| is accepted, and the step
  /// is marked (StepRecord::noise_floor, summary noise_floor_steps).
  double       noise_floor_tolerance = 0.; ///< |R_free| / |f_int| [-], above newton_tolerance
  unsigned int stagnation_iterations = 5;  ///< the window of that test [iterations]
  double       divergence_factor =
      1e6; ///< |R| growth over the first correction that counts as divergence
  bool         line_search           = true;
  unsigned int line_search_max_steps = 5;    ///< halvings of the Newton step
  double       minimum_step_fraction = 1e-3; ///< smallest Δλ / nominal Δλ before giving up
  Continuation continuation          = Continuation::none;
  /// A stage in continuation fails after this many times its nominal steps (a snap-back
  /// path is longer than the nominal one, but not without bound).
  unsigned int continuation_steps_factor = 20;
  /// Material evaluation threads per rank (0: DEAL_II_NUM_THREADS if set, else the
  /// hardware concurrency). deal.II itself always runs single-threaded (fem/README.md).
  unsigned int threads = 0;
  std::string  output_directory;       ///< empty: no files
  unsigned int output_interval = 1;    ///< write VTU every n accepted steps (and the last)
  bool         verbose         = true; ///< per-iteration log on rank 0
  bool         progress        = true; ///< per-step progress line on rank 0 (and every ~2 s)

  /// Checkpoint every n accepted steps (0: never) to checkpoint_file (fem/README.md).
  unsigned int checkpoint_interval = 0;
  std::string  checkpoint_file; ///< empty: output_directory + "/checkpoint.h5"
  std::string  restart_file;    ///< continue from this checkpoint (empty: start afresh)
  /// Stop after this many accepted steps in total, with a checkpoint if checkpoints are
  /// on (0: run to the end); status "stopped after step n" (restart tests).
  unsigned int stop_after_steps = 0;
  /// Per-quadrature-point output (material output values) to VTU/PVD and HDF5 at every
  /// output step, when the material has output values and output_directory is set.
  bool point_output = true;
  /// Quadrature points (global indices, rank-major in cell order) whose RVE snapshot is
  /// written at every output step; "corners" adds the points nearest the corners of the
  /// domain's bounding box.
  std::vector<unsigned int> snapshot_points;
  bool                      snapshot_corners = false;
};

/// What happened in one accepted load step.
struct StepRecord
{
  unsigned int stage             = 0;
  double       lambda            = 0.; ///< load factor of the stage at the end of the step
  unsigned int newton_iterations = 0;  ///< corrections solved in the accepted attempt
  unsigned int cuts              = 0;  ///< rejected attempts before acceptance
  bool arc_length = false; ///< an arc-length step (continuation): λ was an unknown of the step
  /// accepted at the noise floor (SolverSettings::noise_floor_tolerance), not at the tolerance
  bool                noise_floor = false;
  std::vector<double> residual_norms; ///< |R_free| per iteration of the accepted attempt [N/m]
  std::vector<unsigned int> pattern_changes; ///< qps whose inelastic flag changed, per iteration
  double       reaction_force = 0.; ///< force on the reaction boundary [N/m], tension positive
  double       boundary_displacement = 0.; ///< mean displacement of the reaction boundary [m]
  double       assembly_time     = 0.; ///< matrix + residual assembly of the accepted attempt [s]
  double       solve_time        = 0.; ///< AMG set-up and Krylov (or direct) solves [s]
  double       material_time     = 0.; ///< material evaluation passes [s]
  unsigned int linear_iterations = 0;  ///< Krylov iterations summed over the solves of the attempt
  unsigned int n_assemblies = 0, n_solves = 0, n_material_passes = 0; ///< counts behind those times
  double       slowest_evaluation = 0.; ///< longest single material evaluation of the attempt [s]
  double       wall_time          = 0.; ///< the step, its rejected attempts included [s]
  unsigned long long material_work_units = 0; ///< MaterialStatistics::work_units of the step
  /// MaterialStatistics::reduced_points after the step (points that ran a reduced model)
  unsigned long long material_reduced_points = 0;
  /// Localisation indicators of all points after the step (MODEL.md §7; fem/localization.h).
  unsigned int negative_second_order_work_qps = 0; ///< points with d²W = Δσ·Δε < 0
  double       min_normalized_det_acoustic = 0.;   ///< min over points of min_n det A / max_n det A
  /// The point of that minimum: global index (rank-major, so it depends on the rank count),
  /// position [m] (it does not) and the angle of its critical normal from x [rad].
  unsigned int min_det_point = 0;
  double       min_det_x = 0., min_det_y = 0., min_det_angle = 0.;
  Voigt        min_det_stress{}; ///< that point's committed stress (σxx, σyy, σxy) [Pa]
  /// The point of the most negative normalised second-order work d²W / (|Δσ| |Δε|) of the
  /// step (in [-1, 1]; its smallest value over all points, chosen as min_det_point is): index,
  /// position, the normalised value, its committed stress and its last stress increment.
  unsigned int min_d2w_point = 0;
  double       min_d2w_x = 0., min_d2w_y = 0., min_d2w_normalized = 0.;
  Voigt        min_d2w_stress{}, min_d2w_stress_increment{};
};

/**
 * Whether a converged arc-length step from λ0 to λ1 has turned back onto the unloading
 * branch (fem/README.md, "Continuation past the peak"): λ falls while no point has negative
 * second-order work d²W = Δσ·Δε. On a snap-back the load falls too, but the points that
 * localise go on straining on their softening branch (d²W < 0); with every point unloading
 * the iterate has left the equilibrium path the continuation was following (seen on a DEM
 * plateau, examples/stability/band_dem.prm), and the solver takes a prescribed step instead.
 */
bool arc_turns_back_onto_unloading(double       lambda_before,
                                   double       lambda_after,
                                   unsigned int negative_second_order_work_points);

/**
 * The no-progress test of the noise-floor acceptance (SolverSettings::noise_floor_tolerance)
 * on the |R| of a step's iterations so far (iteration 0, the residual before the correction of
 * the load, left out): true when the smallest of the last `window` is at least 0.9 times the
 * smallest before them, or their mean at least 0.9 times the mean of the `window` before them
 * (with noise the smallest |R| alone keeps falling now and then). False with fewer than
 * window + 2 norms (or 2 window + 1 for the mean).
 */
bool newton_stagnated(const std::vector<double> &residual_norms, unsigned int window);

/// Result of QuasiStaticSolver::run().
struct RunSummary
{
  bool                    ok = false;
  std::string             status; ///< "ok" or the reason of the failure
  unsigned int            n_dofs = 0, n_cells = 0, n_quadrature_points = 0;
  bool                    mean_dilatation    = false; ///< SolverSettings::mean_dilatation
  bool                    one_point_per_cell = false; ///< SolverSettings::one_point_per_cell
  std::vector<StepRecord> steps;
  double                  wall_time                   = 0.; ///< [s]
  double                  solution_l2_norm            = 0.; ///< |u| of the dof vector [m]
  double                  min_normalized_det_acoustic = 0.; ///< over all qps, last step [-]
  unsigned int            negative_second_order_work  = 0;  ///< qps with d²W < 0, last step
  unsigned int            first_step = 0;   ///< steps taken before a restart (0 without restart)
  MaterialStatistics      material;         ///< summed (max for slowest/noise) over all points
  SummaryEntries          material_entries; ///< Material::summary_entries() of the run
  double                  peak_rss_mib         = 0.; ///< largest peak resident set of a rank [MiB]
  unsigned long long      material_evaluations = 0;  ///< evaluate() calls of the solver, all points
  double                  material_time        = 0.; ///< material passes, wall time [s]
  double                  newton_tolerance = 0., newton_absolute_tolerance = 0.; ///< of the run
  Continuation            continuation = Continuation::none;                     ///< of the run
};

/// Per-quadrature-point data held in CellDataStorage.
struct QuadraturePointState
{
  std::unique_ptr<Material> material;
  Voigt                     strain;           ///< committed total strain since the start [-]
  Voigt                     strain_increment; ///< trial Δε of the current step [-]
  MaterialResponse          response;         ///< of the last evaluation
  Voigt last_stress_increment, last_strain_increment; ///< of the last accepted step
  LocalizationIndicators indicators;                  ///< after the last accepted step
  /// Secant tangent (SolverSettings::secant_tangent): the stiffness assembled at this point,
  /// the one at the start of the step (restored by a step cut), and the last evaluation of
  /// the step (Δε', σ') that the next update pairs with.
  VoigtMatrix secant, step_start_secant;
  bool        has_secant = false, step_start_has_secant = false;
  Voigt       secant_strain, secant_stress;
  bool        has_secant_pair = false;
};

/// The Broyden update of a point's secant tangent after an evaluation of the total step
/// increment `strain_increment` with the response `r` (SolverSettings::secant_tangent):
/// the first evaluation adopts r.tangent; later ones correct the stiffness along
/// Δε − Δε' so that C (Δε − Δε') = σ − σ' exactly, when |Δε − Δε'| ≥ minimum_change |Δε|.
/// Sets r.tangent to the result. Nothing is changed for a failed response.
void update_secant_tangent(QuadraturePointState &qp,
                           const Voigt          &strain_increment,
                           MaterialResponse     &r,
                           double                minimum_change);

/**
 * Small-strain quasi-static incremental plane-strain solver: FESystem of two
 * FE_Q(degree), parallel::distributed::Triangulation, Trilinos algebra,
 * AMG with the three rigid-body modes, Newton–Raphson with line search and
 * adaptive load stepping over the stages of a LoadProgramme.
 */
class QuasiStaticSolver
{
public:
  QuasiStaticSolver(MPI_Comm                        comm,
                    const SolverSettings           &settings,
                    const LoadProgramme            &programme,
                    std::shared_ptr<const Material> prototype,
                    std::ostream                   &log);
  ~QuasiStaticSolver();

  /// Runs all stages; never throws for numerical failure (see RunSummary::status).
  RunSummary run();

  /// L2 error of the displacement against an exact field u(x) [m·m].
  double l2_error(const std::function<dealii::Tensor<1, 2>(const dealii::Point<2> &)> &exact) const;

  /// Max nodal error of the displacement against u(x) [m] (over all ranks).
  double
  max_nodal_error(const std::function<dealii::Tensor<1, 2>(const dealii::Point<2> &)> &exact) const;

  /// Max |σ − σ_exact| over the quadrature points [Pa] (over all ranks).
  double max_stress_error(const Voigt &exact) const;

  /// Committed stresses of this rank's quadrature points, in cell order [Pa].
  std::vector<Voigt> committed_stresses() const;

  /// This rank's entries of the displacement dof vector, in index order [m].
  std::vector<double> owned_solution() const;

private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// One quadrature point of a checkpoint.
struct CheckpointPoint
{
  Voigt       strain;         ///< committed total strain since the start [-]
  Voigt       stress;         ///< committed stress (σ_xx, σ_yy, σ_xy) [Pa]
  std::string material_state; ///< the bytes of Material::save_committed_state()
};

/// The quadrature-point states of a checkpoint, read without a solver.
struct CheckpointContents
{
  std::string                  header;   ///< "key value" lines (programme, material, n_ranks, ...)
  std::string                  material; ///< the material name of the header
  unsigned int                 step = 0; ///< accepted steps before the checkpoint
  std::vector<CheckpointPoint> points;   ///< in the global point numbering
};

/// Reads a checkpoint written by QuasiStaticSolver (SolverSettings::checkpoint_interval)
/// through read_blob_file (fem/hdf5_io.h). Points are in the global numbering of the solver:
/// rank-major (rank blocks in rank order), cell order within a rank, quadrature order within a
/// cell, the numbering of the per-point VTU/HDF5 output and of SolverSettings::snapshot_points.
/// Throws std::runtime_error naming the file when it is missing, damaged or not a checkpoint.
CheckpointContents read_checkpoint(const std::string &path);

/// Writes summary.json (keys listed in fem/README.md): the run, the material's own entries
/// (Material::summary_entries), and the provenance (build, `provenance.parameters`, the seeds
/// of `provenance` and of the material). Throws std::runtime_error naming the file.
void write_summary_json(const std::string      &filename,
                        const RunSummary       &summary,
                        const std::string      &material_name,
                        unsigned int            degree,
                        unsigned int            n_ranks,
                        const util::Provenance &provenance);
} // namespace fem
