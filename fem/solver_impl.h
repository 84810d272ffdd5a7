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
  QGauss<2>                               quadrature;
  QGauss<1>                               face_quadrature;
  DoFHandler<2>                           dof_handler;
  IndexSet                                owned, relevant;

  TrilinosWrappers::SparseMatrix matrix;
  TrilinosWrappers::MPI::Vector  solution, solution_ghosted, du, du_ghosted, delta, rhs, residual,
      internal_force, body_force;

  CellDataStorage<typename Triangulation<2>::cell_iterator, QuadraturePointState> storage;
  std::vector<typename DoFHandler<2>::active_cell_iterator>                       cells;
  std::vector<QuadraturePointState *>                                             qps;
  std::vector<bool>         previous_inelastic;
  bool                      symmetric = true;
  std::vector<Point<2>>     qp_points;                 ///< location of each local quadrature point
  std::vector<std::string>  qp_cells;                  ///< CellId of its cell
  std::vector<unsigned int> qp_in_cell;                ///< its index in the cell
  unsigned int              qp_offset = 0;             ///< global index of the first local point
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
  void         assemble(bool                             with_matrix,
                        const AffineConstraints<double> &constraints,
                        const Stage                     &stage,
                        double                           lambda);
  unsigned int solve(const AffineConstraints<double> &constraints);
  Attempt
       attempt(const Stage &stage, double l0, double l1, StepRecord &record, std::string &reason);
  void commit_step();
  void rollback_step();
  void boundary_state(double &force, double &displacement) const;
  void write_output(unsigned int step, double time);
  void write_point_output(double time);
  void write_csv_row(std::size_t step, const StepRecord &record);
  /// Runs `write` (an output of rank 0) on rank 0 and rethrows its error on every rank, so
  /// that a failed write ends the run everywhere (no rank left waiting in a collective).
  void write_on_root(const std::function<void()> &write);
  /// The localisation indicators of all points after an accepted step (collective).
  void        step_indicators(StepRecord &record) const;
  std::string checkpoint_header() const;
  std::string checkpoint_path() const;
  void        save_checkpoint(const LoadStepper &stepper, const RunSummary &summary);
  void        load_checkpoint(LoadStepper &stepper, RunSummary &summary);
  /// Statistics of every point summed (time, counts) or maximised (slowest, noise) over the
  /// points and ranks, in point order.
  MaterialStatistics material_totals() const;
};

} // namespace fem
