#pragma once
/// The solver's implementation object, shared by the files of the solver: solver.cc (set-up,
/// assembly, Newton, the load loop), material_pass.cc, point_output.cc, checkpoint.cc and
/// run_summary.cc. Not part of the library's interface.

#include "hdf5_io.h"
#include "load_stepper.h"
#include "solver.h"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <Epetra_MultiVector.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fem
{
using namespace dealii;

/// Outcome of one attempt at a load step.
enum class Attempt
{
  converged,
  material_failure,
  diverged,
  not_converged
};

/// An arc-length step of a continuation (fem/README.md, "Continuation past the peak"): its
/// arc length (the RMS strain increment of the step, QuasiStaticSolver::Impl::strain_inner)
/// and λ, at the start of the step on input and reached on output.
struct ArcLengthStep
{
  double arc_length = 0.;
  double lambda     = 0.;
};

inline double seconds_since(const std::chrono::steady_clock::time_point &t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Threads of the material pass: the setting, else DEAL_II_NUM_THREADS, else the hardware.
unsigned int material_threads(unsigned int setting);

/// Gathers every rank's bytes on rank 0 (in rank order); other ranks get an empty list.
std::vector<std::string> gather_bytes(MPI_Comm comm, const std::string &mine);

class QuasiStaticSolver::Impl
{
public:
  Impl(MPI_Comm                        comm,
       const SolverSettings           &settings,
       const LoadProgramme            &programme,
       std::shared_ptr<const Material> prototype,
       std::ostream                   &log);

  RunSummary run();

  MPI_Comm                        comm;
  SolverSettings                  settings;
  LoadProgramme                   programme;
  std::shared_ptr<const Material> prototype;
  ConditionalOStream              pcout;
  ConditionalOStream              progress_out; ///< per-step progress line, rank 0
  unsigned int                    rank;
  unsigned int                    n_material_threads;

  parallel::distributed::Triangulation<2> tria;
  FESystem<2>                             fe;
  QGauss<2>                               quadrature;  ///< the material points of a cell
  QGauss<2>                               integration; ///< the rule of the cell integrals
  QGauss<1>                               face_quadrature;
  DoFHandler<2>                           dof_handler;
  IndexSet                                owned, relevant;

  TrilinosWrappers::SparseMatrix matrix;
  TrilinosWrappers::MPI::Vector  solution, solution_ghosted, du, du_ghosted, delta, rhs, residual,
      internal_force, body_force;
  /// Arc-length steps: the right-hand side of the load direction −K_fd g + ∂f_ext/∂λ (g: the
  /// prescribed displacements per unit λ) and its solution, the displacement per unit λ
  TrilinosWrappers::MPI::Vector load_direction, delta_lambda;

  CellDataStorage<typename Triangulation<2>::cell_iterator, QuadraturePointState> storage;
  std::vector<typename DoFHandler<2>::active_cell_iterator>                       cells;
  std::vector<QuadraturePointState *>                                             qps;
  std::vector<bool>         previous_inelastic;
  bool                      symmetric = true;
  std::vector<Point<2>>     qp_points;                 ///< location of each local quadrature point
  std::vector<std::string>  qp_cells;                  ///< CellId of its cell
  std::vector<unsigned int> qp_in_cell;                ///< its index in the cell
  std::vector<double>       qp_jxw;                    ///< its JxW [m²]
  double                    domain_area = 0.;          ///< Σ JxW over all ranks [m²]
  unsigned int              qp_offset   = 0;           ///< global index of the first local point
  std::vector<unsigned int> snapshot_global;           ///< global indices of the snapshot points
  unsigned long long        material_evaluations = 0;  ///< evaluate() calls on this rank
  double                    material_time        = 0.; ///< material passes [s]

  std::vector<types::global_dof_index> reaction_dofs;
  std::vector<unsigned int>            owned_component;
  std::vector<Point<2>>                owned_point;
  std::unique_ptr<Epetra_MultiVector>  null_space;

  std::vector<std::pair<double, std::string>> pvd_records, point_pvd_records;
  std::ofstream                               csv;
  unsigned int                                output_count = 0;

  void setup();
  void create_point_materials();
  AffineConstraints<double>
  make_constraints(const Stage &stage, double l0, double l1, bool homogeneous) const;
  /// Adds the tie conditions of `stage` (TieCondition) to `c`; collective over the ranks.
  void add_ties(const Stage &stage, dealii::AffineConstraints<double> &c) const;
  MaterialStatus
  evaluate_materials(StepRecord &record, std::string &message, unsigned int &changes);
  /// Assembles the residual (and the matrix) at load factor λ; with `unit` (the constraints
  /// of a unit increase of λ) also load_direction (needs the matrix).
  void assemble(bool                             with_matrix,
                const AffineConstraints<double> &constraints,
                const Stage                     &stage,
                double                           lambda,
                const AffineConstraints<double> *unit = nullptr);
  /// Solves matrix · delta = rhs (distributed by `constraints`) and, with `unit`, matrix ·
  /// delta_lambda = load_direction (distributed by `unit`) with the same preconditioner or
  /// factorisation; returns the Krylov iterations.
  unsigned int solve(const AffineConstraints<double> &constraints,
                     const AffineConstraints<double> *unit = nullptr);
  /// One attempt at a load step from λ = l0 to l1, or with `arc` an arc-length step (l1
  /// unused: λ is an unknown, arc->lambda its value on return).
  Attempt attempt(const Stage   &stage,
                  double         l0,
                  double         l1,
                  StepRecord    &record,
                  std::string   &reason,
                  ArcLengthStep *arc = nullptr);
  /// The arc-length correction of iteration `it` (fem/README.md): with delta (the Newton
  /// correction at fixed λ) and delta_lambda solved, picks dλ so that the step's increment
  /// du + delta + dλ delta_lambda has the step's arc length, adds dλ delta_lambda to delta
  /// and dλ to `lambda`. The predictor (it = 0) goes on along `previous_increment` (the
  /// strains of the last accepted step); later iterations take the root nearest the current
  /// increment. False with `reason` when no λ puts the iterate on the arc; collective.
  bool arc_length_correction(const ArcLengthStep      &arc,
                             unsigned int              it,
                             const std::vector<Voigt> &previous_increment,
                             double                   &lambda,
                             std::string              &reason);
  /// The strain (Voigt) at this rank's points of the displacement field `ghosted`.
  std::vector<Voigt> strain_field(const TrilinosWrappers::MPI::Vector &ghosted) const;
  /// ⟨a, b⟩ = Σ_q (a_q : b_q) JxW_q / Σ JxW over all points of all ranks, a : b the tensor
  /// contraction of Voigt strains (a_xx b_xx + a_yy b_yy + a_γ b_γ / 2); collective [-].
  double strain_inner(const std::vector<Voigt> &a, const std::vector<Voigt> &b) const;
  /// Whether the accepted steps of `summary` start a continuation in SolverSettings'
  /// continuation mode (arc_length: any step; after_peak: the last two of the same stage,
  /// the load falling).
  bool starts_continuation(const RunSummary &summary) const;
  /// The nominal arc length of a continuation that starts after the last accepted step of
  /// `summary` (the RMS strain increment of that step per nominal step); collective.
  double nominal_arc_length(const RunSummary &summary, const LoadStepper &stepper) const;
  void   commit_step();
  void   rollback_step();
  void   boundary_state(double &force, double &displacement) const;
  void   write_output(unsigned int step, double time);
  void   write_point_output(double time);
  void   write_csv_row(std::size_t step, const StepRecord &record);
  /// Runs `write` (an output of rank 0) on rank 0 and rethrows its error on every rank, so
  /// that a failed write ends the run everywhere (no rank left waiting in a collective).
  void write_on_root(const std::function<void()> &write);
  /// The localisation indicators of all points after an accepted step (collective).
  void step_indicators(StepRecord &record) const;
  /// Points of all ranks whose converged trial increment has d²W = Δσ·Δε < 0 (before the
  /// step is committed; collective).
  unsigned int trial_negative_second_order_work() const;
  std::string  checkpoint_header() const;
  std::string  checkpoint_path() const;
  void         save_checkpoint(const LoadStepper &stepper, const RunSummary &summary);
  void         load_checkpoint(LoadStepper &stepper, RunSummary &summary);
  /// Statistics of every point summed (time, counts) or maximised (slowest, noise) over the
  /// points and ranks, in point order.
  MaterialStatistics material_totals() const;
};

} // namespace fem
