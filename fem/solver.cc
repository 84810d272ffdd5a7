#include "solver.h"

#include "hdf5_io.h"
#include "util/json_writer.h"
#include "util/parallel_for.h"

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/function.h>
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/parallel.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_index_access.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

namespace fem
{
using namespace dealii;

namespace
{
/// Prescribed displacement increment u_D(x, λ1) − u_D(x, λ0) (zero if homogeneous).
class IncrementFunction : public Function<2>
{
public:
  IncrementFunction(const LoadFunction &u, const double l0, const double l1, const bool homogeneous)
      : Function<2>(2), u_(u), l0_(l0), l1_(l1), homogeneous_(homogeneous)
  {
  }
  double value(const Point<2> &x, const unsigned int c) const override
  {
    if (homogeneous_ || !u_)
      return 0.;
    return u_(x, l1_)[c] - u_(x, l0_)[c];
  }

private:
  const LoadFunction &u_;
  double              l0_, l1_;
  bool                homogeneous_;
};

class VectorFieldFunction : public Function<2>
{
public:
  explicit VectorFieldFunction(const std::function<Tensor<1, 2>(const Point<2> &)> &f)
      : Function<2>(2), f_(f)
  {
  }
  double value(const Point<2> &x, const unsigned int c) const override { return f_(x)[c]; }

private:
  const std::function<Tensor<1, 2>(const Point<2> &)> &f_;
};

/// Voigt strain of shape function i (component c, gradient g).
Voigt shape_strain(const unsigned int c, const Tensor<1, 2> &g)
{
  return c == 0 ? Voigt{{g[0], 0., g[1]}} : Voigt{{0., g[1], g[0]}};
}

enum class Attempt
{
  converged,
  material_failure,
  diverged,
  not_converged
};

double seconds_since(const std::chrono::steady_clock::time_point &t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Threads of the material pass: the setting, else DEAL_II_NUM_THREADS, else the hardware.
unsigned int material_threads(const unsigned int setting)
{
  if (setting > 0)
    return setting;
  if (const char *env = std::getenv("DEAL_II_NUM_THREADS"))
    if (std::atoi(env) > 0)
      return static_cast<unsigned int>(std::atoi(env));
  return std::max(1u, std::thread::hardware_concurrency());
}

void append_string(std::string &out, const std::string &text)
{
  append_bytes(out, static_cast<std::uint64_t>(text.size()));
  out += text;
}

std::string read_string(const std::string &in, std::size_t &k)
{
  std::uint64_t n = 0;
  read_bytes(in, k, n);
  if (k + n > in.size())
    throw std::runtime_error("checkpoint: string beyond the end of its blob");
  std::string t = in.substr(k, n);
  k += n;
  return t;
}

template <typename T> void append_vector(std::string &out, const std::vector<T> &v)
{
  append_bytes(out, static_cast<std::uint64_t>(v.size()));
  for (const T &x : v)
    append_bytes(out, x);
}

template <typename T> std::vector<T> read_vector(const std::string &in, std::size_t &k)
{
  std::uint64_t n = 0;
  read_bytes(in, k, n);
  if (n > in.size())
    throw std::runtime_error("checkpoint: vector longer than its blob");
  std::vector<T> v(n);
  for (T &x : v)
    read_bytes(in, k, x);
  return v;
}

void append_record(std::string &out, const StepRecord &r)
{
  append_bytes(out, r.stage);
  append_bytes(out, r.lambda);
  append_bytes(out, r.newton_iterations);
  append_bytes(out, r.cuts);
  append_vector(out, r.residual_norms);
  append_vector(out, r.pattern_changes);
  for (const double x : {r.reaction_force,
                         r.boundary_displacement,
                         r.assembly_time,
                         r.solve_time,
                         r.material_time,
                         r.slowest_evaluation})
    append_bytes(out, x);
  for (const unsigned int x :
       {r.linear_iterations, r.n_assemblies, r.n_solves, r.n_material_passes})
    append_bytes(out, x);
}

StepRecord read_record(const std::string &in, std::size_t &k)
{
  StepRecord r;
  read_bytes(in, k, r.stage);
  read_bytes(in, k, r.lambda);
  read_bytes(in, k, r.newton_iterations);
  read_bytes(in, k, r.cuts);
  r.residual_norms  = read_vector<double>(in, k);
  r.pattern_changes = read_vector<unsigned int>(in, k);
  for (double *x : {&r.reaction_force,
                    &r.boundary_displacement,
                    &r.assembly_time,
                    &r.solve_time,
                    &r.material_time,
                    &r.slowest_evaluation})
    read_bytes(in, k, *x);
  for (unsigned int *x : {&r.linear_iterations, &r.n_assemblies, &r.n_solves, &r.n_material_passes})
    read_bytes(in, k, *x);
  return r;
}

/// One quadrature point of a checkpoint's rank block (the layout of save_checkpoint).
struct PointRecord
{
  Voigt       strain, last_stress_increment, last_strain_increment, stress;
  double      stress_zz = 0.;
  VoigtMatrix tangent;
  bool        inelastic = false, previous_inelastic = false;
  LocalizationIndicators indicators;
  std::string            material_state; ///< Material::save_committed_state()
};

void append_point_record(std::string &out, const PointRecord &q)
{
  for (const Voigt *v : {&q.strain, &q.last_stress_increment, &q.last_strain_increment, &q.stress})
    append_voigt(out, *v);
  append_bytes(out, q.stress_zz);
  for (unsigned int a = 0; a < 3; ++a)
    for (unsigned int b = 0; b < 3; ++b)
      append_bytes(out, q.tangent[a][b]);
  append_bytes(out, q.inelastic);
  append_bytes(out, q.previous_inelastic);
  for (const double x : {q.indicators.min_det_acoustic,
                         q.indicators.normalized_min_det,
                         q.indicators.critical_angle,
                         q.indicators.second_order_work})
    append_bytes(out, x);
  append_string(out, q.material_state);
}

PointRecord read_point_record(const std::string &in, std::size_t &k)
{
  PointRecord q;
  for (Voigt *v : {&q.strain, &q.last_stress_increment, &q.last_strain_increment, &q.stress})
    read_voigt(in, k, *v);
  read_bytes(in, k, q.stress_zz);
  for (unsigned int a = 0; a < 3; ++a)
    for (unsigned int b = 0; b < 3; ++b)
      read_bytes(in, k, q.tangent[a][b]);
  read_bytes(in, k, q.inelastic);
  read_bytes(in, k, q.previous_inelastic);
  for (double *x : {&q.indicators.min_det_acoustic,
                    &q.indicators.normalized_min_det,
                    &q.indicators.critical_angle,
                    &q.indicators.second_order_work})
    read_bytes(in, k, *x);
  q.material_state = read_string(in, k);
  return q;
}

/// A rank block of a checkpoint: the owned displacement dofs and the points, in order.
struct RankBlock
{
  std::vector<double>      dofs;
  std::vector<PointRecord> points;
};

RankBlock read_rank_block(const std::string &in)
{
  RankBlock     b;
  std::size_t   k = 0;
  std::uint64_t n = 0;
  read_bytes(in, k, n);
  if (n > in.size())
    throw std::runtime_error("rank block: more dofs than bytes");
  b.dofs.resize(n);
  for (double &x : b.dofs)
    read_bytes(in, k, x);
  read_bytes(in, k, n);
  if (n > in.size())
    throw std::runtime_error("rank block: more points than bytes");
  for (std::uint64_t i = 0; i < n; ++i)
    b.points.push_back(read_point_record(in, k));
  if (k != in.size())
    throw std::runtime_error("rank block of unexpected length");
  return b;
}

/// Position in the load programme: where the stage loop continues.
struct Position
{
  unsigned int stage  = 0;
  double       lambda = 0., dl = -1.; ///< dl < 0: the nominal step of the stage
  unsigned int successes = 0, cuts = 0, step = 0;
};

/// Reads the Position at offset k of a checkpoint's "position" blob (the layout the
/// checkpoint writer appends), advancing k.
Position read_position(const std::string &blob, std::size_t &k)
{
  Position p;
  read_bytes(blob, k, p.stage);
  read_bytes(blob, k, p.lambda);
  read_bytes(blob, k, p.dl);
  read_bytes(blob, k, p.successes);
  read_bytes(blob, k, p.cuts);
  read_bytes(blob, k, p.step);
  return p;
}

/// ASCII VTU of a point set with one scalar per name (ParaView).
void write_point_vtu(const std::string              &path,
                     const std::vector<double>      &xy,
                     const std::vector<std::string> &names,
                     const std::vector<double>      &values)
{
  const std::size_t n = xy.size() / 2;
  std::ofstream     f(path);
  f << std::setprecision(17);
  f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
       "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\""
    << n << "\" NumberOfCells=\"" << n << "\">\n<Points>\n<DataArray type=\"Float64\" "
    << "NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    f << xy[2 * i] << ' ' << xy[2 * i + 1] << " 0\n";
  f << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
       "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    f << i << '\n';
  f << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    f << i + 1 << '\n';
  f << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i)
    f << "1\n";
  f << "</DataArray>\n</Cells>\n<PointData>\n";
  for (std::size_t k = 0; k < names.size(); ++k)
    {
      f << "<DataArray type=\"Float64\" Name=\"" << names[k] << "\" format=\"ascii\">\n";
      for (std::size_t i = 0; i < n; ++i)
        f << values[k * n + i] << '\n';
      f << "</DataArray>\n";
    }
  f << "</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!f)
    throw std::runtime_error("cannot write '" + path + "'");
}

/// Gathers every rank's bytes on rank 0 (in rank order); other ranks get an empty list.
std::vector<std::string> gather_bytes(MPI_Comm comm, const std::string &mine)
{
  const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
  const unsigned int rank    = Utilities::MPI::this_mpi_process(comm);
  int                size    = static_cast<int>(mine.size());
  std::vector<int>   sizes(n_ranks), displacements(n_ranks);
  MPI_Gather(&size, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, comm);
  std::string all;
  if (rank == 0)
    {
      int total = 0;
      for (unsigned int r = 0; r < n_ranks; ++r)
        {
          displacements[r] = total;
          total += sizes[r];
        }
      all.resize(total);
    }
  MPI_Gatherv(mine.data(),
              size,
              MPI_CHAR,
              all.data(),
              sizes.data(),
              displacements.data(),
              MPI_CHAR,
              0,
              comm);
  std::vector<std::string> out;
  if (rank == 0)
    for (unsigned int r = 0; r < n_ranks; ++r)
      out.push_back(all.substr(displacements[r], sizes[r]));
  return out;
}
} // namespace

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
  void final_indicators(RunSummary &summary) const;
  std::string checkpoint_header() const;
  std::string checkpoint_path() const;
  void        save_checkpoint(const Position &position, const RunSummary &summary);
  void        load_checkpoint(Position &position, RunSummary &summary);
};

QuasiStaticSolver::Impl::Impl(MPI_Comm                        comm_,
                              const SolverSettings           &settings_,
                              const LoadProgramme            &programme_,
                              std::shared_ptr<const Material> prototype_,
                              std::ostream                   &log)
    : comm(comm_), settings(settings_), programme(programme_), prototype(std::move(prototype_)),
      pcout(log, Utilities::MPI::this_mpi_process(comm_) == 0 && settings_.verbose),
      progress_out(log, Utilities::MPI::this_mpi_process(comm_) == 0 && settings_.progress),
      rank(Utilities::MPI::this_mpi_process(comm_)),
      n_material_threads(material_threads(settings_.threads)), tria(comm_),
      fe(FE_Q<2>(settings_.degree), 2), quadrature(settings_.degree + 1),
      face_quadrature(settings_.degree + 1)
{
  // choice: deal.II runs single-threaded. With more than one thread its FEValues skip the
  // cell-similarity shortcut (shape gradients of a translated cell copied from the previous
  // cell), which changes the last bits of the assembly with the thread count. The material
  // pass has its own threads (evaluate_materials).
  MultithreadInfo::set_thread_limit(1);
  setup();
}

void QuasiStaticSolver::Impl::setup()
{
  Triangulation<2> coarse;
  programme.make_coarse_grid(coarse);
  tria.copy_triangulation(coarse);
  if (programme.global_refinements > 0)
    tria.refine_global(programme.global_refinements);

  dof_handler.reinit(tria);
  dof_handler.distribute_dofs(fe);
  owned = dof_handler.locally_owned_dofs();
  DoFTools::extract_locally_relevant_dofs(dof_handler, relevant);

  TrilinosWrappers::SparsityPattern sp(owned, owned, relevant, comm);
  DoFTools::make_sparsity_pattern(dof_handler, sp);
  sp.compress();
  matrix.reinit(sp);

  for (auto *v : {&solution, &du, &delta, &rhs, &residual, &internal_force, &body_force})
    v->reinit(owned, comm);
  solution_ghosted.reinit(owned, relevant, comm);
  du_ghosted.reinit(owned, relevant, comm);

  symmetric = prototype->has_symmetric_tangent();

  FEValues<2> fe_values(fe, quadrature, update_quadrature_points);
  for (const auto &cell : dof_handler.active_cell_iterators())
    if (cell->is_locally_owned())
      {
        storage.initialize(cell, quadrature.size());
        fe_values.reinit(cell);
        const auto data = storage.get_data(cell);
        for (unsigned int q = 0; q < quadrature.size(); ++q)
          {
            qps.push_back(data[q].get());
            qp_points.push_back(fe_values.quadrature_point(q));
            qp_cells.push_back(cell->id().to_string());
            qp_in_cell.push_back(q);
          }
        cells.push_back(cell);
      }
  create_point_materials();
  previous_inelastic.assign(qps.size(), false);
  {
    const unsigned int n_local = qps.size();
    MPI_Exscan(&n_local, &qp_offset, 1, MPI_UNSIGNED, MPI_SUM, comm);
    if (rank == 0)
      qp_offset = 0;
    snapshot_global = settings.snapshot_points;
    if (settings.snapshot_corners)
      {
        std::vector<double> xy;
        for (const auto &x : qp_points)
          xy.insert(xy.end(), {x[0], x[1]});
        std::vector<double> all;
        for (const auto &v : Utilities::MPI::all_gather(comm, xy))
          all.insert(all.end(), v.begin(), v.end());
        const std::size_t n     = all.size() / 2;
        double            lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
        for (std::size_t i = 0; i < n; ++i)
          for (unsigned int d = 0; d < 2; ++d)
            {
              lo[d] = std::min(lo[d], all[2 * i + d]);
              hi[d] = std::max(hi[d], all[2 * i + d]);
            }
        for (const auto &corner : {std::array<double, 2>{{lo[0], lo[1]}},
                                   std::array<double, 2>{{hi[0], lo[1]}},
                                   std::array<double, 2>{{hi[0], hi[1]}},
                                   std::array<double, 2>{{lo[0], hi[1]}}})
          {
            std::size_t best = 0;
            double      d2   = 1e300;
            for (std::size_t i = 0; i < n; ++i)
              {
                const double dx = all[2 * i] - corner[0], dy = all[2 * i + 1] - corner[1];
                if (dx * dx + dy * dy < d2)
                  {
                    d2   = dx * dx + dy * dy;
                    best = i;
                  }
              }
            if (std::find(snapshot_global.begin(), snapshot_global.end(), best) ==
                snapshot_global.end())
              snapshot_global.push_back(static_cast<unsigned int>(best));
          }
      }
  }

  std::set<types::global_dof_index> rdofs;
  owned_component.assign(owned.n_elements(), 0);
  owned_point.assign(owned.n_elements(), Point<2>());
  Quadrature<2>                        support(fe.get_unit_support_points());
  FEValues<2>                          support_values(fe, support, update_quadrature_points);
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell()), face_dofs(fe.n_dofs_per_face());
  for (const auto &cell : cells)
    {
      support_values.reinit(cell);
      cell->get_dof_indices(dofs);
      for (unsigned int i = 0; i < dofs.size(); ++i)
        if (owned.is_element(dofs[i]))
          {
            const auto k       = owned.index_within_set(dofs[i]);
            owned_component[k] = fe.system_to_component_index(i).first;
            owned_point[k]     = support_values.quadrature_point(i);
          }
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary() &&
            cell->face(f)->boundary_id() == programme.reaction_boundary)
          {
            cell->face(f)->get_dof_indices(face_dofs);
            for (unsigned int i = 0; i < face_dofs.size(); ++i)
              if (fe.face_system_to_component_index(i).first == programme.reaction_component &&
                  owned.is_element(face_dofs[i]))
                rdofs.insert(face_dofs[i]);
          }
    }
  reaction_dofs.assign(rdofs.begin(), rdofs.end());

  const Epetra_Map &map = matrix.trilinos_matrix().RowMap();
  null_space            = std::make_unique<Epetra_MultiVector>(map, 3);
  for (int i = 0; i < map.NumMyElements(); ++i)
    {
      const auto  gid     = TrilinosWrappers::global_index(map, i);
      const auto  k       = owned.index_within_set(gid);
      const auto  c       = owned_component[k];
      const auto &x       = owned_point[k];
      (*null_space)[0][i] = c == 0 ? 1. : 0.;
      (*null_space)[1][i] = c == 1 ? 1. : 0.;
      (*null_space)[2][i] = c == 0 ? -x[1] : x[0];
    }
}

AffineConstraints<double> QuasiStaticSolver::Impl::make_constraints(const Stage &stage,
                                                                    const double l0,
                                                                    const double l1,
                                                                    const bool   homogeneous) const
{
  AffineConstraints<double> c;
  c.reinit(relevant);
  for (const DirichletCondition &d : stage.dirichlet)
    {
      if (d.vertex)
        {
          const double tol = 1e-10 * std::max(1., d.vertex->norm());
          for (const auto &cell : dof_handler.active_cell_iterators())
            if (!cell->is_artificial())
              for (const auto v : cell->vertex_indices())
                if (cell->vertex(v).distance(*d.vertex) < tol)
                  for (unsigned int comp = 0; comp < 2; ++comp)
                    if ((comp == 0 && d.constrain_x) || (comp == 1 && d.constrain_y))
                      {
                        const auto dof = cell->vertex_dof_index(v, comp);
                        if (!c.is_constrained(dof))
                          {
                            c.add_line(dof);
                            if (!homogeneous && d.displacement)
                              c.set_inhomogeneity(dof,
                                                  d.displacement(*d.vertex, l1)[comp] -
                                                      d.displacement(*d.vertex, l0)[comp]);
                          }
                      }
          continue;
        }
      IncrementFunction f(d.displacement, l0, l1, homogeneous);
      VectorTools::interpolate_boundary_values(
          dof_handler,
          d.boundary_id,
          f,
          c,
          ComponentMask(std::vector<bool>{d.constrain_x, d.constrain_y}));
    }
  c.close();
  return c;
}

/// Creates the material of every local quadrature point with
/// prototype->clone_for_point(point_key(CellId, q)) on the material threads (each point by
/// one thread, stored at its index: independent of the thread count), then sets the
/// programme's initial stress serially in point order.
void QuasiStaticSolver::Impl::create_point_materials()
{
  const std::size_t n = qps.size();
  util::parallel_for(n_material_threads, n, [&](const std::size_t i, unsigned int) {
    qps[i]->material = prototype->clone_for_point(point_key(qp_cells[i], qp_in_cell[i]));
  });
  for (std::size_t i = 0; i < n; ++i)
    {
      const Point<2> &x = qp_points[i];
      qps[i]->material->set_initial_stress(
          programme.initial_stress ? programme.initial_stress(x) : Voigt(),
          programme.initial_stress_zz ? programme.initial_stress_zz(x) : 0.);
      qps[i]->response.stress = qps[i]->material->committed_stress();
    }
}

MaterialStatus QuasiStaticSolver::Impl::evaluate_materials(StepRecord   &record,
                                                           std::string  &message,
                                                           unsigned int &changes)
{
  const auto                         t0 = std::chrono::steady_clock::now();
  FEValues<2>                        fe_values(fe, quadrature, update_gradients);
  const FEValuesExtractors::Vector   u(0);
  std::vector<SymmetricTensor<2, 2>> eps(quadrature.size());
  std::size_t                        k = 0;
  for (const auto &cell : cells)
    {
      fe_values.reinit(cell);
      fe_values[u].get_function_symmetric_gradients(du_ghosted, eps);
      for (unsigned int q = 0; q < quadrature.size(); ++q, ++k)
        qps[k]->strain_increment = Voigt{{eps[q][0][0], eps[q][1][1], 2. * eps[q][0][1]}};
    }
  const TangentKind               tangent = settings.tangent;
  const std::size_t               n       = qps.size();
  std::vector<double>             seconds(n, 0.);
  std::atomic<std::size_t>        done{0};
  auto                            last_report = std::chrono::steady_clock::now();
  // Each point's result is stored at its index, so the outcome does not depend on the thread
  // count or the schedule; worker 0 (this thread) reports progress.
  util::parallel_for(n_material_threads, n, [&](const std::size_t i, const unsigned int worker) {
    const auto t     = std::chrono::steady_clock::now();
    qps[i]->response = qps[i]->material->evaluate(qps[i]->strain_increment, tangent);
    seconds[i]       = seconds_since(t);
    ++done;
    if (worker == 0 && seconds_since(last_report) >= 2.)
      {
        last_report = std::chrono::steady_clock::now();
        progress_out << "    material pass: " << done << '/' << n << " points of rank 0 done, "
                     << std::fixed << std::setprecision(1) << seconds_since(t0)
                     << std::defaultfloat << std::endl;
      }
  });
  material_evaluations += n;
  for (const double t : seconds)
    record.slowest_evaluation = std::max(record.slowest_evaluation, t);

  int         worst = 0;
  std::string local_message;
  changes = 0;
  for (std::size_t i = 0; i < qps.size(); ++i)
    {
      const MaterialResponse &r = qps[i]->response;
      if (static_cast<int>(r.status) > worst)
        {
          worst = static_cast<int>(r.status);
          std::ostringstream m;
          m << (r.status == MaterialStatus::failed ? "failed" : "not converged")
            << " at quadrature point " << qp_offset + i << " (cell " << qp_cells[i] << ", point "
            << qp_in_cell[i] << ", x = (" << qp_points[i][0] << ", " << qp_points[i][1]
            << ") m): " << r.message << " (residual " << r.residual << ')';
          local_message = m.str();
        }
      if (r.inelastic != previous_inelastic[i])
        ++changes;
      previous_inelastic[i] = r.inelastic;
    }
  worst   = Utilities::MPI::max(worst, comm);
  changes = Utilities::MPI::sum(changes, comm);
  if (worst != 0)
    {
      for (const auto &m : Utilities::MPI::all_gather(comm, local_message))
        if (!m.empty())
          {
            message = m;
            break;
          }
    }
  record.material_time += seconds_since(t0);
  material_time += seconds_since(t0);
  ++record.n_material_passes;
  return static_cast<MaterialStatus>(worst);
}

void QuasiStaticSolver::Impl::assemble(const bool                       with_matrix,
                                       const AffineConstraints<double> &constraints,
                                       const Stage                     &stage,
                                       const double                     lambda)
{
  if (with_matrix)
    matrix = 0.;
  rhs            = 0.;
  residual       = 0.;
  internal_force = 0.;
  body_force     = 0.;

  FEValues<2>     fe_values(fe,
                        quadrature,
                        update_values | update_gradients | update_quadrature_points |
                            update_JxW_values);
  FEFaceValues<2> fe_face(
      fe, face_quadrature, update_values | update_quadrature_points | update_JxW_values);
  const unsigned int n = fe.n_dofs_per_cell();
  FullMatrix<double> cell_matrix(n, n);
  Vector<double>     cell_rhs(n), cell_internal(n), cell_body(n), cell_residual(n);
  std::vector<types::global_dof_index> dofs(n);
  std::vector<Voigt>                   b(n);
  std::vector<unsigned int>            comp(n);
  for (unsigned int i = 0; i < n; ++i)
    comp[i] = fe.system_to_component_index(i).first;

  std::size_t k = 0;
  for (const auto &cell : cells)
    {
      fe_values.reinit(cell);
      cell_matrix   = 0.;
      cell_internal = 0.;
      cell_body     = 0.;
      Vector<double> cell_traction(n);
      for (unsigned int q = 0; q < quadrature.size(); ++q, ++k)
        {
          const MaterialResponse &r   = qps[k]->response;
          const double            jxw = fe_values.JxW(q);
          for (unsigned int i = 0; i < n; ++i)
            b[i] = shape_strain(comp[i], fe_values.shape_grad(i, q));
          const Tensor<1, 2> bf = stage.body_force
                                      ? stage.body_force(fe_values.quadrature_point(q), lambda)
                                      : Tensor<1, 2>();
          for (unsigned int i = 0; i < n; ++i)
            {
              cell_internal(i) += (b[i] * r.stress) * jxw;
              cell_body(i) += fe_values.shape_value(i, q) * bf[comp[i]] * jxw;
            }
          if (with_matrix)
            for (unsigned int j = 0; j < n; ++j)
              {
                const Voigt cb = r.tangent * b[j];
                for (unsigned int i = 0; i < n; ++i)
                  cell_matrix(i, j) += (b[i] * cb) * jxw;
              }
        }
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          for (const TractionCondition &t : stage.tractions)
            if (t.boundary_id == cell->face(f)->boundary_id())
              {
                fe_face.reinit(cell, f);
                for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                  {
                    const Tensor<1, 2> tr = t.traction(fe_face.quadrature_point(q), lambda);
                    for (unsigned int i = 0; i < n; ++i)
                      cell_traction(i) += fe_face.shape_value(i, q) * tr[comp[i]] * fe_face.JxW(q);
                  }
              }
      for (unsigned int i = 0; i < n; ++i)
        {
          cell_residual(i) = cell_internal(i) - cell_body(i) - cell_traction(i);
          cell_rhs(i)      = -cell_residual(i);
        }
      cell->get_dof_indices(dofs);
      if (with_matrix)
        constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, matrix, rhs);
      constraints.distribute_local_to_global(cell_residual, dofs, residual);
      internal_force.add(dofs, cell_internal);
      body_force.add(dofs, cell_body);
    }
  if (with_matrix)
    matrix.compress(VectorOperation::add);
  for (auto *v : {&rhs, &residual, &internal_force, &body_force})
    v->compress(VectorOperation::add);
}

unsigned int QuasiStaticSolver::Impl::solve(const AffineConstraints<double> &constraints)
{
  delta                 = 0.;
  const double rhs_norm = rhs.l2_norm();
  unsigned int its      = 0;
  if (rhs_norm > 0.)
    {
      LinearSolverType type = settings.linear_solver;
      if (type == LinearSolverType::automatic)
        type = symmetric ? LinearSolverType::cg : LinearSolverType::gmres;
      SolverControl control(settings.linear_max_iterations, settings.linear_tolerance * rhs_norm);
      if (type == LinearSolverType::direct)
        {
          TrilinosWrappers::SolverDirect direct(control);
          direct.solve(matrix, delta, rhs);
        }
      else
        {
          TrilinosWrappers::PreconditionAMG::AdditionalData data;
          data.elliptic              = true;
          data.higher_order_elements = settings.degree > 1;
          data.smoother_sweeps       = 2;
          data.aggregation_threshold = 0.02;
          Teuchos::ParameterList              list;
          std::unique_ptr<Epetra_MultiVector> unused;
          data.set_parameters(list, unused, matrix);
          list.set("null space: type", "pre-computed");
          list.set("null space: dimension", null_space->NumVectors());
          list.set("null space: vectors", null_space->Values());
          TrilinosWrappers::PreconditionAMG amg;
          amg.initialize(matrix, list);
          if (type == LinearSolverType::cg)
            {
              SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
              cg.solve(matrix, delta, rhs, amg);
            }
          else
            {
              SolverGMRES<TrilinosWrappers::MPI::Vector> gmres(
                  control, SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(100, true));
              gmres.solve(matrix, delta, rhs, amg);
            }
        }
      its = control.last_step();
    }
  constraints.distribute(delta);
  return its;
}

Attempt QuasiStaticSolver::Impl::attempt(
    const Stage &stage, const double l0, const double l1, StepRecord &record, std::string &reason)
{
  du                   = 0.;
  du_ghosted           = du;
  unsigned int changes = 0;
  std::string  message;
  if (evaluate_materials(record, message, changes) != MaterialStatus::ok)
    {
      reason = "material: " + message;
      return Attempt::material_failure;
    }
  const AffineConstraints<double> inhomogeneous     = make_constraints(stage, l0, l1, false);
  const AffineConstraints<double> homogeneous       = make_constraints(stage, l0, l1, true);
  bool                            any_inhomogeneity = false;
  for (const auto i : owned)
    if (inhomogeneous.is_inhomogeneously_constrained(i))
      {
        any_inhomogeneity = true;
        break;
      }
  any_inhomogeneity = Utilities::MPI::logical_or(any_inhomogeneity, comm);

  double first_correction_residual = 0.;
  for (unsigned int it = 0;; ++it)
    {
      const AffineConstraints<double> &c  = it == 0 ? inhomogeneous : homogeneous;
      auto                             t0 = std::chrono::steady_clock::now();
      assemble(true, c, stage, l1);
      record.assembly_time += seconds_since(t0);
      ++record.n_assemblies;
      const double r    = residual.l2_norm();
      const double fref = internal_force.l2_norm();
      record.residual_norms.push_back(r);
      record.pattern_changes.push_back(changes);
      pcout << "    it " << std::setw(2) << it << "  |R| = " << std::scientific
            << std::setprecision(3) << r << "  |R|/|f_int| = " << (fref > 0. ? r / fref : 0.)
            << "  inelastic-pattern changes = " << changes << std::defaultfloat << '\n';
      const bool small =
          r <= settings.newton_tolerance * fref || r <= settings.newton_absolute_tolerance;
      if (small && (it > 0 || !any_inhomogeneity))
        {
          record.newton_iterations = it;
          return Attempt::converged;
        }
      if (!std::isfinite(r))
        {
          reason = "Newton: residual is not finite";
          return Attempt::diverged;
        }
      if (it == 1)
        first_correction_residual = r;
      if (it >= 2 && r > settings.divergence_factor * first_correction_residual)
        {
          reason = "Newton diverged (|R| grew by more than the divergence factor)";
          return Attempt::diverged;
        }
      if (it >= settings.newton_max_iterations)
        {
          reason = "Newton: no convergence in " + std::to_string(it) + " iterations";
          return Attempt::not_converged;
        }

      t0 = std::chrono::steady_clock::now();
      try
        {
          record.linear_iterations += solve(c);
        }
      catch (const std::exception &e)
        {
          std::string what = e.what();
          const auto  info = what.find("Additional information:");
          reason           = "linear solver failed: " +
                   (info == std::string::npos ? what : what.substr(info + 24));
          return Attempt::diverged;
        }
      record.solve_time += seconds_since(t0);
      ++record.n_solves;

      TrilinosWrappers::MPI::Vector base  = du;
      double                        alpha = 1.;
      for (unsigned int ls = 0;; ++ls)
        {
          du = base;
          du.add(alpha, delta);
          du_ghosted             = du;
          const MaterialStatus s = evaluate_materials(record, message, changes);
          if (it == 0 || !settings.line_search)
            {
              if (s != MaterialStatus::ok)
                {
                  reason = "material: " + message;
                  return Attempt::material_failure;
                }
              break;
            }
          if (s == MaterialStatus::ok)
            {
              t0 = std::chrono::steady_clock::now();
              assemble(false, homogeneous, stage, l1);
              record.assembly_time += seconds_since(t0);
              const double r_trial = residual.l2_norm();
              if (r_trial <= (1. - 1e-4 * alpha) * r || ls >= settings.line_search_max_steps)
                {
                  if (alpha < 1.)
                    pcout << "    line search: step length " << alpha << '\n';
                  break;
                }
            }
          else if (ls >= settings.line_search_max_steps)
            {
              reason = "material: " + message;
              return Attempt::material_failure;
            }
          alpha *= 0.5;
        }
    }
}

void QuasiStaticSolver::Impl::commit_step()
{
  for (QuadraturePointState *qp : qps)
    {
      const Voigt old_stress = qp->material->committed_stress();
      qp->material->commit();
      qp->strain += qp->strain_increment;
      qp->last_strain_increment = qp->strain_increment;
      qp->last_stress_increment = qp->response.stress - old_stress;
      qp->indicators            = localization_indicators(
          qp->response.tangent, qp->last_stress_increment, qp->last_strain_increment);
    }
  solution += du;
  solution_ghosted = solution;
}

void QuasiStaticSolver::Impl::rollback_step()
{
  for (QuadraturePointState *qp : qps)
    {
      qp->material->rollback();
      qp->response.stress = qp->material->committed_stress();
    }
  du = 0.;
}

void QuasiStaticSolver::Impl::boundary_state(double &force, double &displacement) const
{
  double f = 0., u = 0.;
  for (const auto i : reaction_dofs)
    {
      f += internal_force[i] - body_force[i];
      u += solution[i];
    }
  force              = Utilities::MPI::sum(f, comm);
  const double count = Utilities::MPI::sum(static_cast<double>(reaction_dofs.size()), comm);
  displacement       = count > 0. ? Utilities::MPI::sum(u, comm) / count : 0.;
}

void QuasiStaticSolver::Impl::write_output(const unsigned int step, const double time)
{
  DataOut<2> data_out;
  data_out.attach_dof_handler(dof_handler);
  std::vector<DataComponentInterpretation::DataComponentInterpretation> vector_kind(
      2, DataComponentInterpretation::component_is_part_of_vector);
  data_out.add_data_vector(solution_ghosted,
                           std::vector<std::string>{"displacement", "displacement"},
                           DataOut<2>::type_dof_data,
                           vector_kind);
  static const char         *names[]  = {"eps_xx",
                                         "eps_yy",
                                         "gamma_xy",
                                         "sigma_xx",
                                         "sigma_yy",
                                         "sigma_xy",
                                         "sigma_zz",
                                         "p_thesis",
                                         "q_thesis",
                                         "min_det_acoustic",
                                         "min_det_acoustic_normalized",
                                         "second_order_work",
                                         "second_order_work_sign",
                                         "inelastic_fraction"};
  constexpr unsigned int     n_fields = 14;
  std::vector<Vector<float>> fields(n_fields, Vector<float>(tria.n_active_cells()));
  std::size_t                k  = 0;
  const double               nq = quadrature.size();
  for (const auto &cell : cells)
    {
      const auto c = cell->active_cell_index();
      for (unsigned int q = 0; q < quadrature.size(); ++q, ++k)
        {
          const QuadraturePointState &s                = *qps[k];
          const Voigt                 sg               = s.material->committed_stress();
          const double                values[n_fields] = {s.strain[0],
                                                          s.strain[1],
                                                          s.strain[2],
                                                          sg[0],
                                                          sg[1],
                                                          sg[2],
                                                          s.response.stress_zz,
                                                          -0.5 * (sg[1] + sg[0]),
                                                          -0.5 * (sg[1] - sg[0]),
                                                          s.indicators.min_det_acoustic,
                                                          s.indicators.normalized_min_det,
                                                          s.indicators.second_order_work,
                                           s.indicators.second_order_work > 0.   ? 1.
                                                          : s.indicators.second_order_work < 0. ? -1.
                                                                                                : 0.,
                                           s.response.inelastic ? 1. : 0.};
          for (unsigned int f = 0; f < n_fields; ++f)
            fields[f][c] += values[f] / nq;
        }
    }
  for (unsigned int f = 0; f < n_fields; ++f)
    data_out.add_data_vector(fields[f], names[f], DataOut<2>::type_cell_data);
  Vector<float> subdomain(tria.n_active_cells());
  for (const auto &cell : cells)
    subdomain[cell->active_cell_index()] = rank;
  data_out.add_data_vector(subdomain, "subdomain", DataOut<2>::type_cell_data);
  data_out.build_patches(settings.degree);
  const std::string pvtu = data_out.write_vtu_with_pvtu_record(
      settings.output_directory + "/", "solution", output_count++, comm, 4, 0);
  (void)step;
  pvd_records.emplace_back(time, pvtu);
  if (rank == 0)
    {
      std::ofstream pvd(settings.output_directory + "/solution.pvd");
      DataOutBase::write_pvd_record(pvd, pvd_records);
    }
}

void QuasiStaticSolver::Impl::final_indicators(RunSummary &summary) const
{
  double       m   = std::numeric_limits<double>::max();
  unsigned int neg = 0;
  for (const auto *qp : qps)
    {
      m = std::min(m, qp->indicators.normalized_min_det);
      if (qp->indicators.second_order_work < 0.)
        ++neg;
    }
  summary.min_normalized_det_acoustic = Utilities::MPI::min(m, comm);
  summary.negative_second_order_work  = Utilities::MPI::sum(neg, comm);
}

void QuasiStaticSolver::Impl::write_csv_row(const std::size_t step, const StepRecord &r)
{
  if (rank == 0 && csv.is_open())
    csv << step << ',' << r.stage << ',' << programme.stages[r.stage].name << ','
        << std::setprecision(12) << r.lambda << ',' << r.boundary_displacement << ','
        << r.reaction_force << ',' << r.newton_iterations << ',' << r.cuts << std::endl;
}

void QuasiStaticSolver::Impl::write_point_output(const double time)
{
  const std::vector<std::string> names = prototype->output_names();
  if (names.empty() || !settings.point_output)
    return;
  // rank-major, point-major local block: x, y, then the values of each point
  std::string mine;
  for (std::size_t i = 0; i < qps.size(); ++i)
    {
      append_bytes(mine, qp_points[i][0]);
      append_bytes(mine, qp_points[i][1]);
      const std::vector<double> v = qps[i]->material->output_values();
      if (v.size() != names.size())
        throw std::logic_error("material output_values() does not match output_names()");
      for (const double x : v)
        append_bytes(mine, x);
    }
  const std::vector<std::string> blocks = gather_bytes(comm, mine);
  const std::string              tag    = Utilities::int_to_string(point_pvd_records.size(), 4);
  std::string                    error;
  if (rank == 0)
    try
      {
        std::vector<double> xy, flat;
        for (const std::string &b : blocks)
          for (std::size_t k = 0; k < b.size(); k += sizeof(double))
            {
              double x;
              std::memcpy(&x, b.data() + k, sizeof(double));
              flat.push_back(x);
            }
        const std::size_t   stride = 2 + names.size();
        const std::size_t   n      = flat.size() / stride;
        std::vector<double> values(n * names.size());
        for (std::size_t i = 0; i < n; ++i)
          {
            xy.insert(xy.end(), {flat[i * stride], flat[i * stride + 1]});
            for (std::size_t k = 0; k < names.size(); ++k)
              values[k * n + i] = flat[i * stride + 2 + k];
          }
        const std::string vtu = "points_" + tag + ".vtu";
        write_point_vtu(settings.output_directory + "/" + vtu, xy, names, values);
        point_pvd_records.emplace_back(time, vtu);
        std::ofstream pvd(settings.output_directory + "/points.pvd");
        DataOutBase::write_pvd_record(pvd, point_pvd_records);
        append_point_output(
            settings.output_directory + "/points.h5", "output_" + tag, time, xy, names, values);
      }
    catch (const std::exception &e)
      {
        error = e.what();
      }
  if (rank != 0)
    point_pvd_records.emplace_back(time, "");
  // an output error on rank 0 ends the run on every rank (no rank left in a collective)
  error = Utilities::MPI::broadcast(comm, error, 0);
  if (!error.empty())
    throw std::runtime_error(error);
  std::string snapshot_error;
  try
    {
      for (const unsigned int g : snapshot_global)
        if (g >= qp_offset && g < qp_offset + qps.size())
          qps[g - qp_offset]->material->write_snapshot(settings.output_directory + "/rve_point" +
                                                       std::to_string(g) + "_" + tag);
    }
  catch (const std::exception &e)
    {
      snapshot_error = e.what();
    }
  for (const std::string &e : Utilities::MPI::all_gather(comm, snapshot_error))
    if (!e.empty())
      throw std::runtime_error("snapshot: " + e);
}

std::string QuasiStaticSolver::Impl::checkpoint_path() const
{
  return settings.checkpoint_file.empty() ? settings.output_directory + "/checkpoint.h5"
                                          : settings.checkpoint_file;
}

std::string QuasiStaticSolver::Impl::checkpoint_header() const
{
  std::ostringstream h;
  h << "programme " << programme.name << '\n'
    << "material " << prototype->name() << '\n'
    << "n_ranks " << Utilities::MPI::n_mpi_processes(comm) << '\n'
    << "n_cells " << tria.n_global_active_cells() << '\n'
    << "n_dofs " << dof_handler.n_dofs() << '\n'
    << "degree " << settings.degree << '\n'
    << "n_quadrature_points " << Utilities::MPI::sum(static_cast<unsigned int>(qps.size()), comm)
    << '\n'
    << "n_stages " << programme.stages.size() << '\n';
  return h.str();
}

void QuasiStaticSolver::Impl::save_checkpoint(const Position &position, const RunSummary &summary)
{
  const auto  t0 = std::chrono::steady_clock::now();
  std::string mine;
  append_bytes(mine, static_cast<std::uint64_t>(owned.n_elements()));
  for (const auto i : owned)
    append_bytes(mine, static_cast<double>(solution[i]));
  append_bytes(mine, static_cast<std::uint64_t>(qps.size()));
  for (std::size_t i = 0; i < qps.size(); ++i)
    {
      const QuadraturePointState &q = *qps[i];
      PointRecord                 r;
      r.strain                = q.strain;
      r.last_stress_increment = q.last_stress_increment;
      r.last_strain_increment = q.last_strain_increment;
      r.stress                = q.response.stress;
      r.stress_zz             = q.response.stress_zz;
      r.tangent               = q.response.tangent;
      r.inelastic             = q.response.inelastic;
      r.previous_inelastic    = previous_inelastic[i];
      r.indicators            = q.indicators;
      q.material->save_committed_state(r.material_state);
      append_point_record(mine, r);
    }
  const std::vector<std::string> blocks = gather_bytes(comm, mine);
  const std::string              header = checkpoint_header(); // collective
  std::string                    error;
  if (rank == 0)
    {
      BlobFile    f;
      std::string pos;
      append_bytes(pos, position.stage);
      append_bytes(pos, position.lambda);
      append_bytes(pos, position.dl);
      append_bytes(pos, position.successes);
      append_bytes(pos, position.cuts);
      append_bytes(pos, position.step);
      append_bytes(pos, output_count);
      append_bytes(pos, static_cast<std::uint64_t>(pvd_records.size()));
      for (std::size_t k = 0; k < pvd_records.size(); ++k)
        {
          append_bytes(pos, pvd_records[k].first);
          append_string(pos, pvd_records[k].second);
          append_string(pos, k < point_pvd_records.size() ? point_pvd_records[k].second : "");
        }
      append_bytes(pos, static_cast<std::uint64_t>(point_pvd_records.size()));
      append_bytes(pos, static_cast<std::uint64_t>(summary.steps.size()));
      for (const StepRecord &r : summary.steps)
        append_record(pos, r);
      f.header = header;
      f.blobs.emplace_back("position", pos);
      for (std::size_t r = 0; r < blocks.size(); ++r)
        f.blobs.emplace_back("rank_" + std::to_string(r), blocks[r]);
      try
        {
          write_blob_file(checkpoint_path(), f);
        }
      catch (const std::exception &e)
        {
          error = e.what();
        }
    }
  error = Utilities::MPI::broadcast(comm, error, 0);
  if (!error.empty())
    throw std::runtime_error(error);
  pcout << "  checkpoint written: " << checkpoint_path() << " (step " << position.step << ", "
        << seconds_since(t0) << " s)\n";
}

void QuasiStaticSolver::Impl::load_checkpoint(Position &position, RunSummary &summary)
{
  const BlobFile f      = read_blob_file(settings.restart_file);
  const auto     refuse = [this](const std::string &why) {
    throw std::runtime_error("checkpoint '" + settings.restart_file + "' refused: " + why);
  };
  {
    std::istringstream expected(checkpoint_header()), found(f.header);
    std::string        a, b;
    while (std::getline(expected, a))
      {
        if (!std::getline(found, b))
          refuse("its header ends before '" + a + "'");
        if (a != b)
          refuse("it was written for '" + b + "', this run has '" + a + "'");
      }
  }
  try
    {
      const std::string &pos = f.blob("position");
      std::size_t        k   = 0;
      position               = read_position(pos, k);
      read_bytes(pos, k, output_count);
      std::uint64_t n = 0;
      read_bytes(pos, k, n);
      pvd_records.clear();
      std::vector<std::pair<double, std::string>> points;
      for (std::uint64_t i = 0; i < n; ++i)
        {
          double t;
          read_bytes(pos, k, t);
          pvd_records.emplace_back(t, read_string(pos, k));
          points.emplace_back(t, read_string(pos, k));
        }
      read_bytes(pos, k, n);
      point_pvd_records.assign(points.begin(),
                               points.begin() + std::min<std::size_t>(n, points.size()));
      read_bytes(pos, k, n);
      summary.steps.clear();
      for (std::uint64_t i = 0; i < n; ++i)
        summary.steps.push_back(read_record(pos, k));

      const RankBlock mine = read_rank_block(f.blob("rank_" + std::to_string(rank)));
      if (mine.dofs.size() != owned.n_elements())
        refuse("rank " + std::to_string(rank) + " owns " + std::to_string(mine.dofs.size()) +
               " dofs in the file, " + std::to_string(owned.n_elements()) + " here");
      std::size_t d = 0;
      for (const auto i : owned)
        solution[i] = mine.dofs[d++];
      solution.compress(VectorOperation::insert);
      solution_ghosted = solution;
      if (mine.points.size() != qps.size())
        refuse("rank " + std::to_string(rank) + " has " + std::to_string(mine.points.size()) +
               " quadrature points in the file, " + std::to_string(qps.size()) + " here");
      for (std::size_t i = 0; i < qps.size(); ++i)
        {
          QuadraturePointState &q = *qps[i];
          const PointRecord    &r = mine.points[i];
          q.strain                = r.strain;
          q.last_stress_increment = r.last_stress_increment;
          q.last_strain_increment = r.last_strain_increment;
          q.response.stress       = r.stress;
          q.response.stress_zz    = r.stress_zz;
          q.response.tangent      = r.tangent;
          q.response.inelastic    = r.inelastic;
          previous_inelastic[i]   = r.previous_inelastic;
          q.indicators            = r.indicators;
          q.material->load_committed_state(r.material_state);
        }
    }
  catch (const std::runtime_error &e)
    {
      const std::string what = e.what();
      if (what.find("refused") != std::string::npos)
        throw;
      refuse(what);
    }
  summary.first_step = position.step;
  pcout << "restarted from " << settings.restart_file << " after step " << position.step
        << " (stage " << position.stage << ", lambda " << position.lambda << ")\n";
}

RunSummary QuasiStaticSolver::Impl::run()
{
  const auto t_start = std::chrono::steady_clock::now();
  RunSummary summary;
  summary.n_dofs              = dof_handler.n_dofs();
  summary.n_cells             = tria.n_global_active_cells();
  summary.n_quadrature_points = Utilities::MPI::sum(static_cast<unsigned int>(qps.size()), comm);
  summary.newton_tolerance    = settings.newton_tolerance;
  summary.newton_absolute_tolerance = settings.newton_absolute_tolerance;
  pcout << "fem: " << programme.name << ", " << summary.n_cells << " cells, " << summary.n_dofs
        << " dofs, Q" << settings.degree << ", material " << prototype->name() << ", "
        << Utilities::MPI::n_mpi_processes(comm) << " rank(s), " << n_material_threads
        << " material thread(s)\n";

  Position   position;
  const bool restart = !settings.restart_file.empty();
  if (restart)
    load_checkpoint(position, summary);

  const bool write = !settings.output_directory.empty();
  if (write)
    {
      if (rank == 0)
        std::filesystem::create_directories(settings.output_directory);
      MPI_Barrier(comm);
      if (rank == 0)
        {
          // after a restart the rows up to the checkpoint come from its step records (a
          // killed run may have written rows past it)
          csv.open(settings.output_directory + "/load_displacement.csv");
          csv << "# reaction force: y-force the reaction boundary applies to the body [N/m], "
                 "tension positive; displacement: mean u_y of that boundary [m]\n"
              << "step,stage,stage_name,lambda,boundary_displacement_m,reaction_force_N_per_m,"
                 "newton_iterations,cuts\n";
          for (std::size_t i = 0; i < summary.steps.size(); ++i)
            write_csv_row(i + 1, summary.steps[i]);
        }
      if (!restart)
        {
          write_output(0, 0.);
          write_point_output(0.);
        }
    }
  const bool checkpoints =
      settings.checkpoint_interval > 0 &&
      (!settings.output_directory.empty() || !settings.checkpoint_file.empty());

  summary.ok        = true;
  summary.status    = "ok";
  unsigned int step = position.step;
  bool         stop = false;
  for (unsigned int si = position.stage; si < programme.stages.size() && summary.ok && !stop; ++si)
    {
      const Stage &stage     = programme.stages[si];
      const double nominal   = 1. / std::max(1u, stage.n_steps);
      const bool   resumed   = restart && si == position.stage;
      double       lambda    = resumed ? position.lambda : 0.;
      double       dl        = resumed && position.dl > 0. ? position.dl : nominal;
      unsigned int successes = resumed ? position.successes : 0;
      unsigned int cuts      = resumed ? position.cuts : 0;
      pcout << "stage " << si << " (" << stage.name << "), " << stage.n_steps << " steps\n";
      while (lambda < 1. - 1e-12)
        {
          const auto   t_step = std::chrono::steady_clock::now();
          const double l1     = std::min(1., lambda + dl);
          StepRecord   record;
          record.stage  = si;
          record.lambda = l1;
          pcout << "  step " << step + 1 << "  stage " << si << "  lambda " << lambda << " -> "
                << l1 << '\n';
          std::string   reason;
          const Attempt a = attempt(stage, lambda, l1, record, reason);
          if (a == Attempt::converged)
            {
              commit_step();
              lambda = l1;
              ++step;
              record.cuts = cuts;
              cuts        = 0;
              boundary_state(record.reaction_force, record.boundary_displacement);
              summary.steps.push_back(record);
              write_csv_row(step, record);
              const bool last = si + 1 == programme.stages.size() && lambda >= 1. - 1e-12;
              if (write && (step % std::max(1u, settings.output_interval) == 0 || last))
                {
                  write_output(step, si + lambda);
                  write_point_output(si + lambda);
                }
              if (++successes >= 2)
                dl = std::min(nominal, 2. * dl);
              const double slowest = Utilities::MPI::max(record.slowest_evaluation, comm);
              const double fref    = internal_force.l2_norm();
              progress_out << "step " << step << " (stage " << si << ", lambda " << l1
                           << ") accepted: " << record.newton_iterations << " Newton iterations, "
                           << record.cuts << " cuts, |R|/|f_int| = " << std::scientific
                           << std::setprecision(2)
                           << (fref > 0. ? record.residual_norms.back() / fref : 0.)
                           << std::defaultfloat << "; material: "
                           << record.n_material_passes * summary.n_quadrature_points
                           << " evaluations of " << summary.n_quadrature_points
                           << " points, slowest " << std::setprecision(3) << slowest << " s; step "
                           << seconds_since(t_step) << " s" << std::endl;
              stop = settings.stop_after_steps > 0 && step >= settings.stop_after_steps && !last;
              if (checkpoints && (step % settings.checkpoint_interval == 0 || stop))
                {
                  Position p;
                  p.stage     = si;
                  p.lambda    = lambda;
                  p.dl        = dl;
                  p.successes = successes;
                  p.cuts      = cuts;
                  p.step      = step;
                  save_checkpoint(p, summary);
                }
              if (stop)
                {
                  summary.status = "stopped after step " + std::to_string(step);
                  pcout << summary.status << '\n';
                  break;
                }
            }
          else
            {
              rollback_step();
              ++cuts;
              successes = 0;
              dl *= 0.5;
              pcout << "  step rejected (" << reason << "); cutting the load step to "
                    << dl / nominal << " of nominal\n";
              progress_out << "step " << step + 1 << " rejected: " << reason
                           << "; cutting the load step to " << dl / nominal << " of nominal"
                           << std::endl;
              if (dl < settings.minimum_step_fraction * nominal * (1. - 1e-12))
                {
                  summary.ok = false;
                  std::ostringstream m;
                  m << "failed: load step below the minimum (" << settings.minimum_step_fraction
                    << " of nominal) in stage " << si << " (" << stage.name << ") at lambda "
                    << lambda << "; last reason: " << reason;
                  summary.status = m.str();
                  pcout << summary.status << '\n';
                  progress_out << summary.status << std::endl;
                  break;
                }
            }
        }
    }
  final_indicators(summary);
  summary.solution_l2_norm = solution.l2_norm();

  MaterialStatistics total = prototype->statistics();
  total.evaluations = total.work_units = 0;
  total.evaluation_time = total.slowest_evaluation = total.noise_level = 0.;
  for (const auto *qp : qps)
    {
      const MaterialStatistics m = qp->material->statistics();
      total.evaluations += m.evaluations;
      total.work_units += m.work_units;
      total.evaluation_time += m.evaluation_time;
      total.slowest_evaluation = std::max(total.slowest_evaluation, m.slowest_evaluation);
      total.noise_level        = std::max(total.noise_level, m.noise_level);
    }
  total.evaluations        = Utilities::MPI::sum(total.evaluations, comm);
  total.work_units         = Utilities::MPI::sum(total.work_units, comm);
  total.evaluation_time    = Utilities::MPI::sum(total.evaluation_time, comm);
  total.slowest_evaluation = Utilities::MPI::max(total.slowest_evaluation, comm);
  total.noise_level        = Utilities::MPI::max(total.noise_level, comm);
  summary.material         = total;
  if (total.noise_level > 0.)
    progress_out << "Newton tolerance " << settings.newton_tolerance << " of |f_int| (absolute "
                 << settings.newton_absolute_tolerance
                 << " N/m); material noise (largest |sigma(0) - "
                 << "sigma_committed|) " << total.noise_level << " Pa" << std::endl;
  summary.material_evaluations = Utilities::MPI::sum(material_evaluations, comm);
  summary.material_time        = Utilities::MPI::max(material_time, comm);
  summary.wall_time            = seconds_since(t_start);
  return summary;
}

QuasiStaticSolver::QuasiStaticSolver(MPI_Comm                        comm,
                                     const SolverSettings           &settings,
                                     const LoadProgramme            &programme,
                                     std::shared_ptr<const Material> prototype,
                                     std::ostream                   &log)
    : impl_(std::make_unique<Impl>(comm, settings, programme, std::move(prototype), log))
{
}

QuasiStaticSolver::~QuasiStaticSolver() = default;

RunSummary QuasiStaticSolver::run()
{
  return impl_->run();
}

double QuasiStaticSolver::l2_error(const std::function<Tensor<1, 2>(const Point<2> &)> &exact) const
{
  VectorFieldFunction f(exact);
  Vector<float>       cellwise(impl_->tria.n_active_cells());
  VectorTools::integrate_difference(impl_->dof_handler,
                                    impl_->solution_ghosted,
                                    f,
                                    cellwise,
                                    QGauss<2>(impl_->settings.degree + 3),
                                    VectorTools::L2_norm);
  return VectorTools::compute_global_error(impl_->tria, cellwise, VectorTools::L2_norm);
}

double
QuasiStaticSolver::max_nodal_error(const std::function<Tensor<1, 2>(const Point<2> &)> &exact) const
{
  double      e  = 0.;
  const auto &im = *impl_;
  for (unsigned int k = 0; k < im.owned.n_elements(); ++k)
    {
      const auto i = im.owned.nth_index_in_set(k);
      e = std::max(e, std::abs(im.solution[i] - exact(im.owned_point[k])[im.owned_component[k]]));
    }
  return Utilities::MPI::max(e, im.comm);
}

double QuasiStaticSolver::max_stress_error(const Voigt &exact) const
{
  double e = 0.;
  for (const auto *qp : impl_->qps)
    e = std::max(e, (qp->material->committed_stress() - exact).norm());
  return Utilities::MPI::max(e, impl_->comm);
}

std::vector<Voigt> QuasiStaticSolver::committed_stresses() const
{
  std::vector<Voigt> s;
  for (const auto *qp : impl_->qps)
    s.push_back(qp->material->committed_stress());
  return s;
}

std::vector<double> QuasiStaticSolver::owned_solution() const
{
  std::vector<double> u;
  for (const auto i : impl_->owned)
    u.push_back(impl_->solution[i]);
  return u;
}

void write_summary_json(const std::string &filename,
                        const RunSummary  &s,
                        const std::string &material_name,
                        const unsigned int degree,
                        const unsigned int n_ranks)
{
  std::ofstream    out(filename);
  util::JsonWriter j(out);
  j.begin_object();
  j.field("status", s.status);
  j.field("material", material_name);
  j.field("degree", degree);
  j.field("n_ranks", n_ranks);
  j.field("n_dofs", s.n_dofs);
  j.field("n_cells", s.n_cells);
  j.field("n_quadrature_points", s.n_quadrature_points);
  j.field("n_steps", s.steps.size());
  auto list = [&j, &s](const char *key, auto get) {
    j.key(key);
    j.begin_array();
    for (const StepRecord &r : s.steps)
      j.value(get(r));
    j.end_array();
  };
  list("newton_iterations", [](const StepRecord &r) { return r.newton_iterations; });
  list("step_cuts", [](const StepRecord &r) { return r.cuts; });
  list("linear_iterations", [](const StepRecord &r) { return r.linear_iterations; });
  list("reaction_force_history_N_per_m", [](const StepRecord &r) { return r.reaction_force; });
  list("boundary_displacement_history_m",
       [](const StepRecord &r) { return r.boundary_displacement; });
  j.field("reaction_force_N_per_m", s.steps.empty() ? 0. : s.steps.back().reaction_force);
  j.field("boundary_displacement_m", s.steps.empty() ? 0. : s.steps.back().boundary_displacement);
  j.field("solution_l2_norm", s.solution_l2_norm);
  j.field("min_normalized_det_acoustic", s.min_normalized_det_acoustic);
  j.field("negative_second_order_work_qps", s.negative_second_order_work);
  j.field("newton_tolerance", s.newton_tolerance);
  j.field("newton_absolute_tolerance_N_per_m", s.newton_absolute_tolerance);
  j.field("first_step", s.first_step);
  j.field("material_evaluations", s.material_evaluations);
  j.field("material_time_s", s.material_time);
  const double per_s = s.material_time > 0. ? s.material_evaluations / s.material_time : 0.;
  j.field("material_evaluations_per_s", per_s);
  if (!s.material.tangent_method.empty())
    j.field("tangent_method", s.material.tangent_method);
  j.field("material_noise_Pa", s.material.noise_level);
  if (s.material.grains_per_rve > 0)
    {
      j.field("n_rves", s.n_quadrature_points);
      j.field("grains_per_rve", s.material.grains_per_rve);
      j.field("rve_updates", s.material_evaluations);
      j.field("rve_updates_per_s", per_s);
      j.field("rve_dem_steps", s.material.work_units);
      j.field("rve_noise_Pa", s.material.noise_level);
      j.field("slowest_rve_update_s", s.material.slowest_evaluation);
    }
  j.field("wall_time_s", s.wall_time);
  j.end_object();
  out << '\n';
  if (!out)
    throw std::runtime_error("cannot write '" + filename + "'");
}

CheckpointContents read_checkpoint(const std::string &path)
{
  const BlobFile     f = read_blob_file(path);
  CheckpointContents c;
  c.header = f.header;
  std::istringstream header(f.header);
  std::string        line;
  unsigned int       n_ranks = 0;
  while (std::getline(header, line))
    {
      std::istringstream l(line);
      std::string        key;
      l >> key;
      if (key == "material")
        l >> c.material;
      else if (key == "n_ranks")
        l >> n_ranks;
    }
  try
    {
      if (n_ranks == 0)
        throw std::runtime_error("its header has no n_ranks");
      const std::string &pos = f.blob("position");
      std::size_t        k   = 0;
      c.step                 = read_position(pos, k).step;
      for (unsigned int r = 0; r < n_ranks; ++r)
        for (const PointRecord &q : read_rank_block(f.blob("rank_" + std::to_string(r))).points)
          c.points.push_back({q.strain, q.stress, q.material_state});
    }
  catch (const std::runtime_error &e)
    {
      throw std::runtime_error("checkpoint '" + path + "': " + e.what());
    }
  return c;
}
} // namespace fem
