#include "solver_impl.h"
#include "util/atomic_file.h"
#include "util/resources.h"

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
#include <numeric>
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

/// The cell mean Σ_q v_q JxW_q / Σ_q JxW_q of the values `v` (a scalar or a Voigt vector) at
/// the points of the cell of `fe_values`.
template <typename T> T cell_mean(const std::vector<T> &v, const FEValues<2> &fe_values)
{
  T      sum{};
  double area = 0.;
  for (unsigned int q = 0; q < v.size(); ++q)
    {
      sum += v[q] * fe_values.JxW(q);
      area += fe_values.JxW(q);
    }
  return sum / area;
}

/// The strain rows B_i(q) of the shape functions of the cell of `fe_values` (b[q][i], Voigt):
/// the symmetric gradient, or with `mean_dilatation` B̄_i(q) = B_i(q) + ½ (b̄_i − b_i(q)) [1 1 0],
/// b_i(q) = ∂N_i/∂x_c the divergence of shape function i (component c) at q and b̄_i its cell
/// mean (fem/README.md, "Volumetric strain"; Hughes 1980, in the in-plane split).
void strain_rows(const FEValues<2>               &fe_values,
                 const std::vector<unsigned int> &comp,
                 const bool                       mean_dilatation,
                 std::vector<std::vector<Voigt>> &b)
{
  const unsigned int nq = fe_values.n_quadrature_points, n = comp.size();
  b.resize(nq, std::vector<Voigt>(n));
  for (unsigned int q = 0; q < nq; ++q)
    for (unsigned int i = 0; i < n; ++i)
      b[q][i] = shape_strain(comp[i], fe_values.shape_grad(i, q));
  if (!mean_dilatation)
    return;
  std::vector<double> div(nq);
  for (unsigned int i = 0; i < n; ++i)
    {
      for (unsigned int q = 0; q < nq; ++q)
        div[q] = b[q][i][0] + b[q][i][1];
      const double mean = cell_mean(div, fe_values);
      for (unsigned int q = 0; q < nq; ++q)
        {
          const double c = 0.5 * (mean - div[q]);
          b[q][i][0] += c;
          b[q][i][1] += c;
        }
    }
}

/// The cell means B̄_i = (1/A) Σ_q B_i(q) JxW_q of the strain rows `b` (b[q][i]) of the cell
/// of `fe_values`: the rows of the cell's mean strain.
std::vector<Voigt> mean_rows(const std::vector<std::vector<Voigt>> &b, const FEValues<2> &fe_values)
{
  std::vector<Voigt> mean(b[0].size()), row(b.size());
  for (unsigned int i = 0; i < mean.size(); ++i)
    {
      for (unsigned int q = 0; q < b.size(); ++q)
        row[q] = b[q][i];
      mean[i] = cell_mean(row, fe_values);
    }
  return mean;
}

/// The hourglass stabilisation's stiffness: in-plane deviatoric, shear modulus g (Voigt,
/// engineering shear): σ = g (ε_xx − ε_yy, ε_yy − ε_xx, γ); zero on a volumetric strain.
VoigtMatrix hourglass_stiffness(const double g)
{
  VoigtMatrix c;
  c[0][0] = c[1][1] = g;
  c[0][1] = c[1][0] = -g;
  c[2][2]           = g;
  return c;
}

} // namespace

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
      fe(FE_Q<2>(settings_.degree), 2),
      quadrature(settings_.one_point_per_cell ? 1 : settings_.degree + 1),
      integration(settings_.degree + 1), face_quadrature(settings_.degree + 1)
{
  if (settings.one_point_per_cell && settings.degree != 1)
    throw std::invalid_argument("one material point per cell needs degree 1 (Q1), not " +
                                std::to_string(settings.degree));
  if (settings.one_point_per_cell && !(settings.hourglass_shear_modulus > 0.))
    throw std::invalid_argument(
        "one material point per cell needs a hourglass shear modulus > 0 Pa, not " +
        std::to_string(settings.hourglass_shear_modulus));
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
  // the couplings that tie conditions add (a tied dof's row goes to its master's)
  AffineConstraints<double> ties;
  ties.reinit(relevant);
  for (const Stage &stage : programme.stages)
    add_ties(stage, ties);
  ties.close();
  DoFTools::make_sparsity_pattern(dof_handler, sp, ties, true);
  sp.compress();
  matrix.reinit(sp);

  for (auto *v : {&solution,
                  &du,
                  &delta,
                  &rhs,
                  &residual,
                  &internal_force,
                  &body_force,
                  &load_direction,
                  &delta_lambda})
    v->reinit(owned, comm);
  solution_ghosted.reinit(owned, relevant, comm);
  du_ghosted.reinit(owned, relevant, comm);

  symmetric = prototype->has_symmetric_tangent() && !settings.secant_tangent;

  FEValues<2> fe_values(fe, quadrature, update_quadrature_points | update_JxW_values);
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
            qp_jxw.push_back(fe_values.JxW(q));
          }
        cells.push_back(cell);
      }
  domain_area = Utilities::MPI::sum(std::accumulate(qp_jxw.begin(), qp_jxw.end(), 0.), comm);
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
  add_ties(stage, c);
  c.close();
  return c;
}

void QuasiStaticSolver::Impl::add_ties(const Stage &stage, AffineConstraints<double> &c) const
{
  for (const TieCondition &t : stage.ties)
    {
      // the master's dof, known to the ranks whose cells touch the vertex: the smallest index
      // over the ranks (all of them agree)
      const double            tol    = 1e-10 * std::max(1., t.master.norm());
      types::global_dof_index master = numbers::invalid_dof_index;
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (!cell->is_artificial())
          for (const auto v : cell->vertex_indices())
            if (cell->vertex(v).distance(t.master) < tol)
              master = std::min(master, cell->vertex_dof_index(v, t.component));
      master = Utilities::MPI::min(master, comm);
      if (master == numbers::invalid_dof_index)
        throw std::invalid_argument("tie condition: no vertex at (" + std::to_string(t.master[0]) +
                                    ", " + std::to_string(t.master[1]) + ") m");
      std::vector<types::global_dof_index> face_dofs(fe.n_dofs_per_face());
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (!cell->is_artificial())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == t.boundary_id)
              {
                cell->face(f)->get_dof_indices(face_dofs);
                for (unsigned int i = 0; i < face_dofs.size(); ++i)
                  {
                    const auto dof = face_dofs[i];
                    if (fe.face_system_to_component_index(i).first == t.component &&
                        dof != master && !c.is_constrained(dof) && relevant.is_element(dof))
                      {
                        c.add_line(dof);
                        c.add_entry(dof, master, 1.);
                      }
                  }
              }
    }
}

void QuasiStaticSolver::Impl::assemble(const bool                       with_matrix,
                                       const AffineConstraints<double> &constraints,
                                       const Stage                     &stage,
                                       const double                     lambda,
                                       const AffineConstraints<double> *unit)
{
  Assert(unit == nullptr || with_matrix, ExcMessage("the load direction needs the matrix"));
  if (unit)
    load_direction = 0.;
  if (with_matrix)
    matrix = 0.;
  rhs            = 0.;
  residual       = 0.;
  internal_force = 0.;
  body_force     = 0.;

  FEValues<2>     fe_values(fe,
                        integration,
                        update_values | update_gradients | update_quadrature_points |
                            update_JxW_values);
  FEFaceValues<2> fe_face(
      fe, face_quadrature, update_values | update_quadrature_points | update_JxW_values);
  const unsigned int n = fe.n_dofs_per_cell();
  FullMatrix<double> cell_matrix(n, n);
  Vector<double>     cell_rhs(n), cell_internal(n), cell_body(n), cell_residual(n), cell_load(n);
  std::vector<types::global_dof_index> dofs(n);
  std::vector<std::vector<Voigt>>      rows;
  std::vector<Voigt>                   mean, d(n);
  std::vector<unsigned int>            comp(n);
  for (unsigned int i = 0; i < n; ++i)
    comp[i] = fe.system_to_component_index(i).first;
  const bool        one_point = settings.one_point_per_cell;
  const VoigtMatrix c_hg      = hourglass_stiffness(settings.hourglass_shear_modulus);
  Vector<double>    u_cell(n), du_cell(n);

  std::size_t k = 0;
  for (const auto &cell : cells)
    {
      fe_values.reinit(cell);
      strain_rows(fe_values, comp, settings.mean_dilatation, rows);
      if (one_point) // the stabilisation acts on the total displacement of the cell
        {
          mean = mean_rows(rows, fe_values);
          cell->get_dof_values(solution_ghosted, u_cell);
          cell->get_dof_values(du_ghosted, du_cell);
          u_cell += du_cell;
        }
      cell_matrix   = 0.;
      cell_internal = 0.;
      cell_body     = 0.;
      cell_load = 0.; // ∂f_ext/∂λ: the loads at λ + 1 minus those at λ (loads affine in λ)
      Vector<double> cell_traction(n);
      for (unsigned int q = 0; q < integration.size(); ++q)
        {
          const MaterialResponse   &r   = qps[one_point ? k : k + q]->response;
          const double              jxw = fe_values.JxW(q);
          const std::vector<Voigt> &b   = one_point ? mean : rows[q];
          if (one_point) // ∫ (B − B̄)ᵀ C_hg (B − B̄) dA, zero on a linear field
            {
              Voigt eps_hg;
              for (unsigned int i = 0; i < n; ++i)
                {
                  d[i] = rows[q][i] - mean[i];
                  eps_hg += u_cell(i) * d[i];
                }
              const Voigt sigma_hg = c_hg * eps_hg;
              for (unsigned int i = 0; i < n; ++i)
                cell_internal(i) += (d[i] * sigma_hg) * jxw;
              if (with_matrix)
                for (unsigned int j = 0; j < n; ++j)
                  {
                    const Voigt cd = c_hg * d[j];
                    for (unsigned int i = 0; i < n; ++i)
                      cell_matrix(i, j) += (d[i] * cd) * jxw;
                  }
            }
          const Tensor<1, 2> bf = stage.body_force
                                      ? stage.body_force(fe_values.quadrature_point(q), lambda)
                                      : Tensor<1, 2>();
          const Tensor<1, 2> dbf =
              unit && stage.body_force
                  ? stage.body_force(fe_values.quadrature_point(q), lambda + 1.) - bf
                  : Tensor<1, 2>();
          for (unsigned int i = 0; i < n; ++i)
            {
              cell_internal(i) += (b[i] * r.stress) * jxw;
              cell_body(i) += fe_values.shape_value(i, q) * bf[comp[i]] * jxw;
              cell_load(i) += fe_values.shape_value(i, q) * dbf[comp[i]] * jxw;
            }
          if (with_matrix)
            for (unsigned int j = 0; j < n; ++j)
              {
                const Voigt cb = r.tangent * b[j];
                for (unsigned int i = 0; i < n; ++i)
                  cell_matrix(i, j) += (b[i] * cb) * jxw;
              }
        }
      k += quadrature.size();
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          for (const TractionCondition &t : stage.tractions)
            if (t.boundary_id == cell->face(f)->boundary_id())
              {
                fe_face.reinit(cell, f);
                for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                  {
                    const Tensor<1, 2> tr = t.traction(fe_face.quadrature_point(q), lambda);
                    const Tensor<1, 2> dtr =
                        unit ? t.traction(fe_face.quadrature_point(q), lambda + 1.) - tr
                             : Tensor<1, 2>();
                    for (unsigned int i = 0; i < n; ++i)
                      {
                        cell_traction(i) +=
                            fe_face.shape_value(i, q) * tr[comp[i]] * fe_face.JxW(q);
                        cell_load(i) += fe_face.shape_value(i, q) * dtr[comp[i]] * fe_face.JxW(q);
                      }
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
      if (unit) // −K_fd g through the inhomogeneities of the unit increase, + ∂f_ext/∂λ
        unit->distribute_local_to_global(cell_load, dofs, load_direction, cell_matrix);
      internal_force.add(dofs, cell_internal);
      body_force.add(dofs, cell_body);
    }
  if (with_matrix)
    matrix.compress(VectorOperation::add);
  for (auto *v : {&rhs, &residual, &internal_force, &body_force})
    v->compress(VectorOperation::add);
  if (unit)
    load_direction.compress(VectorOperation::add);
}

unsigned int QuasiStaticSolver::Impl::solve(const AffineConstraints<double> &constraints,
                                            const AffineConstraints<double> *unit)
{
  // the systems to solve: (rhs, delta) and, for an arc-length step, (load_direction,
  // delta_lambda); one preconditioner or factorisation for both
  std::vector<std::pair<const TrilinosWrappers::MPI::Vector *, TrilinosWrappers::MPI::Vector *>>
      systems{{&rhs, &delta}};
  if (unit)
    systems.emplace_back(&load_direction, &delta_lambda);
  unsigned int its = 0;
  for (auto &[b, x] : systems)
    *x = 0.;
  if (std::all_of(
          systems.begin(), systems.end(), [](const auto &s) { return s.first->l2_norm() == 0.; }))
    {
      constraints.distribute(delta);
      if (unit)
        unit->distribute(delta_lambda);
      return 0;
    }
  LinearSolverType type = settings.linear_solver;
  if (type == LinearSolverType::automatic)
    type = symmetric ? LinearSolverType::cg : LinearSolverType::gmres;
  if (type == LinearSolverType::direct)
    {
      SolverControl                  control(settings.linear_max_iterations, 0.);
      TrilinosWrappers::SolverDirect direct(control);
      direct.initialize(matrix);
      for (auto &[b, x] : systems)
        if (b->l2_norm() > 0.)
          direct.solve(*x, *b);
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
      for (auto &[b, x] : systems)
        {
          const double b_norm = b->l2_norm();
          if (b_norm == 0.)
            continue;
          SolverControl control(settings.linear_max_iterations, settings.linear_tolerance * b_norm);
          if (type == LinearSolverType::cg)
            {
              SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
              cg.solve(matrix, *x, *b, amg);
            }
          else
            {
              SolverGMRES<TrilinosWrappers::MPI::Vector> gmres(
                  control, SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(100, true));
              gmres.solve(matrix, *x, *b, amg);
            }
          its += control.last_step();
        }
    }
  constraints.distribute(delta);
  if (unit)
    unit->distribute(delta_lambda);
  return its;
}

Attempt QuasiStaticSolver::Impl::attempt(const Stage   &stage,
                                         const double   l0,
                                         const double   l1,
                                         StepRecord    &record,
                                         std::string   &reason,
                                         ArcLengthStep *arc)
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
  const AffineConstraints<double> inhomogeneous = make_constraints(stage, l0, l1, false);
  const AffineConstraints<double> homogeneous   = make_constraints(stage, l0, l1, true);
  // an arc-length step: the prescribed displacements of a unit increase of λ, and λ itself
  const AffineConstraints<double> unit =
      arc ? make_constraints(stage, l0, l0 + 1., false) : AffineConstraints<double>();
  double lambda = arc ? arc->lambda : l1;
  // the strain increments of the accepted step before this one (the direction of the path)
  std::vector<Voigt> previous_increment;
  if (arc)
    for (const QuadraturePointState *qp : qps)
      previous_increment.push_back(qp->last_strain_increment);
  bool any_inhomogeneity = false;
  for (const auto i : owned)
    if (inhomogeneous.is_inhomogeneously_constrained(i))
      {
        any_inhomogeneity = true;
        break;
      }
  any_inhomogeneity = Utilities::MPI::logical_or(any_inhomogeneity, comm);

  double first_correction_residual    = 0.;
  bool   restart_divergence_reference = false;
  for (unsigned int it = 0;; ++it)
    {
      // an arc-length step applies its load through λ, from the first iteration on
      const AffineConstraints<double> &c  = it == 0 && !arc ? inhomogeneous : homogeneous;
      auto                             t0 = std::chrono::steady_clock::now();
      assemble(true, c, stage, lambda, arc ? &unit : nullptr);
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
      // the noise floor (SolverSettings::noise_floor_tolerance): no progress over the window
      bool floor = false;
      if (!small && settings.noise_floor_tolerance > 0. &&
          r <= settings.noise_floor_tolerance * fref)
        floor = newton_stagnated(record.residual_norms, settings.stagnation_iterations);
      if ((small && (it > 0 || (!any_inhomogeneity && !arc))) || floor)
        {
          // a law with a reduced model may replace its converged trial by its full law's
          // response at the same strain (Material::correct_converged_trial): evaluate again and
          // iterate on (asked at every convergence: a law answers false once its full
          // response stands)
          unsigned int corrected = 0;
          for (QuadraturePointState *qp : qps)
            corrected += qp->material->correct_converged_trial() ? 1u : 0u;
          corrected = Utilities::MPI::sum(corrected, comm);
          if (corrected == 0)
            {
              record.newton_iterations = it;
              record.noise_floor       = floor;
              if (arc)
                arc->lambda = lambda;
              return Attempt::converged;
            }
          pcout << "    " << corrected << " points correct their converged trial\n";
          if (evaluate_materials(record, message, changes) != MaterialStatus::ok)
            {
              reason = "material: " + message;
              return Attempt::material_failure;
            }
          restart_divergence_reference = true;
          continue;
        }
      if (!std::isfinite(r))
        {
          reason = "Newton: residual is not finite";
          return Attempt::diverged;
        }
      if (it == 1 || restart_divergence_reference)
        first_correction_residual = r; // after a corrected trial: its residual
      restart_divergence_reference = false;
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
          record.linear_iterations += solve(c, arc ? &unit : nullptr);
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
      if (arc && !arc_length_correction(*arc, it, previous_increment, lambda, reason))
        return Attempt::not_converged;

      TrilinosWrappers::MPI::Vector base  = du;
      double                        alpha = 1.;
      for (unsigned int ls = 0;; ++ls)
        {
          du = base;
          du.add(alpha, delta);
          du_ghosted             = du;
          const MaterialStatus s = evaluate_materials(record, message, changes);
          if (it == 0 || !settings.line_search || arc) // (the arc constrains the step's length)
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
              assemble(false, homogeneous, stage, lambda);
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

std::vector<Voigt>
QuasiStaticSolver::Impl::strain_field(const TrilinosWrappers::MPI::Vector &ghosted) const
{
  FEValues<2>                      fe_values(fe, integration, update_gradients | update_JxW_values);
  const FEValuesExtractors::Vector u(0);
  std::vector<SymmetricTensor<2, 2>> eps(integration.size());
  std::vector<double>                theta(integration.size());
  std::vector<Voigt>                 strain(integration.size()), field;
  field.reserve(qps.size());
  for (const auto &cell : cells)
    {
      fe_values.reinit(cell);
      fe_values[u].get_function_symmetric_gradients(ghosted, eps);
      for (unsigned int q = 0; q < integration.size(); ++q)
        {
          strain[q] = Voigt{{eps[q][0][0], eps[q][1][1], 2. * eps[q][0][1]}};
          theta[q]  = eps[q][0][0] + eps[q][1][1];
        }
      if (settings.one_point_per_cell) // B̄ u of mean_rows: the cell's mean strain
        {
          field.push_back(cell_mean(strain, fe_values));
          continue;
        }
      // B̄ u: ε + ½ (θ̄ − θ) I (strain_rows)
      const double mean = settings.mean_dilatation ? cell_mean(theta, fe_values) : 0.;
      for (unsigned int q = 0; q < integration.size(); ++q)
        {
          const double c = settings.mean_dilatation ? 0.5 * (mean - theta[q]) : 0.;
          field.push_back(strain[q] + c * Voigt{{1., 1., 0.}});
        }
    }
  return field;
}

double QuasiStaticSolver::Impl::strain_inner(const std::vector<Voigt> &a,
                                             const std::vector<Voigt> &b) const
{
  double sum = 0.;
  for (std::size_t k = 0; k < qp_jxw.size(); ++k)
    sum += (a[k][0] * b[k][0] + a[k][1] * b[k][1] + 0.5 * a[k][2] * b[k][2]) * qp_jxw[k];
  return Utilities::MPI::sum(sum, comm) / domain_area;
}

bool newton_stagnated(const std::vector<double> &residual_norms, const unsigned int window)
{
  const std::size_t n = residual_norms.size(), w = window;
  if (w == 0 || n < w + 2)
    return false;
  const auto end = residual_norms.end(), last = end - w;
  if (*std::min_element(last, end) >= 0.9 * *std::min_element(residual_norms.begin() + 1, last))
    return true;
  // ... or no progress on average: noise now and then gives a new smallest |R| more than 10 %
  // below the last, which the smallest alone would count as progress
  return n >= 2 * w + 1 &&
         std::accumulate(last, end, 0.) >= 0.9 * std::accumulate(last - w, last, 0.);
}

bool arc_turns_back_onto_unloading(const double       lambda_before,
                                   const double       lambda_after,
                                   const unsigned int negative_second_order_work_points)
{
  return lambda_after < lambda_before && negative_second_order_work_points == 0;
}

unsigned int QuasiStaticSolver::Impl::trial_negative_second_order_work() const
{
  unsigned int n = 0;
  for (const QuadraturePointState *qp : qps)
    {
      const Voigt ds = qp->response.stress - qp->material->committed_stress();
      if (second_order_work(ds, qp->strain_increment) < 0.)
        ++n;
    }
  return Utilities::MPI::sum(n, comm);
}

bool QuasiStaticSolver::Impl::arc_length_correction(const ArcLengthStep      &arc,
                                                    const unsigned int        it,
                                                    const std::vector<Voigt> &previous_increment,
                                                    double                   &lambda,
                                                    std::string              &reason)
{
  // w: the increment with this iteration's correction at fixed λ; g: per unit of λ
  TrilinosWrappers::MPI::Vector w(du), ghosted(owned, relevant, comm);
  w += delta;
  ghosted                     = w;
  const std::vector<Voigt> ew = strain_field(ghosted);
  ghosted                     = delta_lambda;
  const std::vector<Voigt> eg = strain_field(ghosted);
  const double ww = strain_inner(ew, ew), wg = strain_inner(ew, eg), gg = strain_inner(eg, eg);
  if (!(gg > 0.))
    {
      reason = "arc length: the load factor does not change the strain field (no prescribed "
               "displacement or load of the stage depends on it)";
      return false;
    }
  // |w + dλ g|² = Δs²: gg dλ² + 2 wg dλ + ww − Δs² = 0
  const double disc = wg * wg - gg * (ww - arc.arc_length * arc.arc_length);
  if (!(disc >= 0.))
    {
      std::ostringstream m;
      m << "arc length: no load factor puts the iterate on the arc (the corrected increment "
           "is "
        << std::sqrt(ww) << " from the arc of " << arc.arc_length << " in RMS strain)";
      reason = m.str();
      return false;
    }
  const double r1 = (-wg + std::sqrt(disc)) / gg, r2 = (-wg - std::sqrt(disc)) / gg;
  // the root whose increment goes farthest along the reference: the previous step's
  // increment for the predictor, the current increment for a correction (Crisfield 1981)
  std::vector<Voigt> current;
  if (it > 0)
    for (const QuadraturePointState *qp : qps)
      current.push_back(qp->strain_increment);
  const std::vector<Voigt> &ref = it == 0 ? previous_increment : current;
  const double              rw = strain_inner(ref, ew), rg = strain_inner(ref, eg);
  const double              dl = rw + r1 * rg >= rw + r2 * rg ? r1 : r2;
  delta.add(dl, delta_lambda);
  lambda += dl;
  pcout << "    arc length: d lambda " << std::scientific << std::setprecision(4) << dl
        << "  lambda " << lambda << std::defaultfloat << '\n';
  return true;
}

double QuasiStaticSolver::Impl::nominal_arc_length(const RunSummary  &summary,
                                                   const LoadStepper &stepper) const
{
  std::vector<Voigt> last;
  for (const QuadraturePointState *qp : qps)
    last.push_back(qp->last_strain_increment);
  const double rms = std::sqrt(strain_inner(last, last));
  // Δλ of that step: λ after it minus λ after the one before it in the stage
  const std::size_t n  = summary.steps.size();
  const double      l1 = n > 0 ? summary.steps[n - 1].lambda : 0.;
  const double      l0 =
      n > 1 && summary.steps[n - 2].stage == stepper.stage() ? summary.steps[n - 2].lambda : 0.;
  const double nominal = 1. / std::max(1u, programme.stages[stepper.stage()].n_steps);
  const double dl      = std::abs(l1 - l0);
  return dl > 0. ? rms * nominal / dl : rms;
}

bool QuasiStaticSolver::Impl::starts_continuation(const RunSummary &summary) const
{
  const std::size_t n = summary.steps.size();
  switch (settings.continuation)
    {
    case Continuation::none:
      return false;
    case Continuation::arc_length:
      return n > 0;
    case Continuation::after_peak:
      return n > 1 && summary.steps[n - 2].stage == summary.steps[n - 1].stage &&
             std::abs(summary.steps[n - 1].reaction_force) <
                 std::abs(summary.steps[n - 2].reaction_force);
    }
  return false;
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
      qp->step_start_secant     = qp->secant;
      qp->step_start_has_secant = qp->has_secant;
      qp->has_secant_pair       = false;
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
      qp->secant          = qp->step_start_secant;
      qp->has_secant      = qp->step_start_has_secant;
      qp->has_secant_pair = false;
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

RunSummary QuasiStaticSolver::Impl::run()
{
  const auto t_start = std::chrono::steady_clock::now();
  RunSummary summary;
  summary.n_dofs              = dof_handler.n_dofs();
  summary.n_cells             = tria.n_global_active_cells();
  summary.n_quadrature_points = Utilities::MPI::sum(static_cast<unsigned int>(qps.size()), comm);
  summary.mean_dilatation     = settings.mean_dilatation;
  summary.one_point_per_cell  = settings.one_point_per_cell;
  summary.newton_tolerance    = settings.newton_tolerance;
  summary.newton_absolute_tolerance = settings.newton_absolute_tolerance;
  summary.continuation              = settings.continuation;
  pcout << "fem: " << programme.name << ", " << summary.n_cells << " cells, " << summary.n_dofs
        << " dofs, Q" << settings.degree << (settings.mean_dilatation ? " mean dilatation" : "")
        << (settings.one_point_per_cell ? ", one material point per cell" : "") << ", material "
        << prototype->name() << ", " << Utilities::MPI::n_mpi_processes(comm) << " rank(s), "
        << n_material_threads << " material thread(s)\n";

  std::vector<unsigned int> steps_per_stage;
  for (const Stage &stage : programme.stages)
    steps_per_stage.push_back(stage.n_steps);
  LoadStepper stepper(steps_per_stage);
  const bool  restart = !settings.restart_file.empty();
  if (restart)
    load_checkpoint(stepper, summary);

  const bool write = !settings.output_directory.empty();
  if (write)
    {
      write_on_root([this] { std::filesystem::create_directories(settings.output_directory); });
      write_on_root([&] {
        // after a restart the rows up to the checkpoint come from its step records (a
        // killed run may have written rows past it); a run's summary.json is written at its
        // end, so one left by an earlier run in this directory goes first
        std::filesystem::remove(settings.output_directory + "/summary.json");
        const std::string path = settings.output_directory + "/load_displacement.csv";
        csv.open(path);
        csv << "# reaction force: y-force the reaction boundary applies to the body [N/m], "
               "tension positive; displacement: mean u_y of that boundary [m]\n"
            << "step,stage,stage_name,lambda,boundary_displacement_m,reaction_force_N_per_m,"
               "newton_iterations,cuts\n";
        util::check_written(csv, path);
        for (std::size_t i = 0; i < summary.steps.size(); ++i)
          write_csv_row(i + 1, summary.steps[i]);
      });
      if (!restart)
        {
          write_output(0, 0.);
          write_point_output(0.);
        }
    }
  const bool checkpoints =
      settings.checkpoint_interval > 0 &&
      (!settings.output_directory.empty() || !settings.checkpoint_file.empty());

  summary.ok     = true;
  summary.status = "ok";
  // a run that cannot go on: the status names the step and the reason, and the last
  // converged state stays, checkpointed when the run checkpoints (its stepper carries the cut
  // step, so a restart goes on from there)
  const auto fail = [&](const std::string &message) {
    summary.ok = false;
    std::ostringstream m;
    m << message;
    if (checkpoints)
      try
        {
          save_checkpoint(stepper, summary); // collective: same outcome on all ranks
          m << "; the last converged state (step " << stepper.step() << ") is in the checkpoint "
            << checkpoint_path();
        }
      catch (const std::exception &e)
        {
          m << "; the last converged state (step " << stepper.step()
            << ") could not be checkpointed: " << e.what();
        }
    else
      m << "; the last converged state is step " << stepper.step()
        << " (not checkpointed: Checkpoint interval = 0)";
    summary.status = m.str();
    pcout << summary.status << '\n';
    progress_out << summary.status << std::endl;
  };
  bool               stop    = false;
  unsigned long long work    = material_totals().work_units;     // collective
  auto               t_first = std::chrono::steady_clock::now(); // first attempt of the step
  for (; !stepper.done() && summary.ok && !stop; stepper.next_stage())
    {
      const unsigned int si    = stepper.stage();
      const Stage       &stage = programme.stages[si];
      pcout << "stage " << si << " (" << stage.name << "), " << stage.n_steps << " steps\n";
      while (stepper.in_stage())
        {
          const auto   t_step = std::chrono::steady_clock::now();
          const double lambda = stepper.lambda();
          const bool   arc    = stepper.continuation();
          if (arc && stepper.stage_steps() >= settings.continuation_steps_factor * stage.n_steps)
            {
              std::ostringstream m;
              m << "failed: continuation did not finish stage " << si << " (" << stage.name
                << ") in " << stepper.stage_steps() << " steps ("
                << settings.continuation_steps_factor << " times its " << stage.n_steps
                << " nominal steps) in step " << stepper.step() + 1 << ", at lambda " << lambda;
              fail(m.str());
              break;
            }
          double     l1 = arc ? lambda : stepper.target();
          StepRecord record;
          record.stage = si;
          if (arc)
            pcout << "  step " << stepper.step() + 1 << "  stage " << si << "  lambda " << lambda
                  << ", arc length " << stepper.arc_length() << '\n';
          else
            pcout << "  step " << stepper.step() + 1 << "  stage " << si << "  lambda " << lambda
                  << " -> " << l1 << '\n';
          std::string   reason;
          ArcLengthStep arc_step{stepper.arc_length(), lambda};
          Attempt       a   = attempt(stage, lambda, l1, record, reason, arc ? &arc_step : nullptr);
          record.arc_length = arc;
          if (arc && a == Attempt::converged && arc_step.lambda > 1. + 1e-12)
            {
              // the arc passed the end of the stage: its rest is prescribed
              pcout << "  the arc passed the end of the stage (lambda " << arc_step.lambda
                    << "): the rest of it prescribed\n";
              rollback_step();
              record       = StepRecord();
              record.stage = si;
              l1           = 1.;
              a            = attempt(stage, lambda, l1, record, reason);
            }
          else if (arc && a == Attempt::converged &&
                   arc_turns_back_onto_unloading(
                       lambda, arc_step.lambda, trial_negative_second_order_work()))
            {
              pcout << "  the arc turned back (lambda " << lambda << " -> " << arc_step.lambda
                    << ") with every point unloading: a prescribed step instead\n";
              progress_out << "step " << stepper.step() + 1
                           << ": the arc-length step turned back onto the unloading branch "
                              "(lambda "
                           << lambda << " -> " << arc_step.lambda
                           << ", no point with d2W < 0); prescribed step to lambda "
                           << stepper.target() << " instead" << std::endl;
              rollback_step();
              record       = StepRecord();
              record.stage = si;
              l1           = stepper.target();
              a            = attempt(stage, lambda, l1, record, reason);
            }
          else if (arc)
            l1 = arc_step.lambda;
          record.lambda = l1;
          if (a == Attempt::converged)
            {
              commit_step();
              record.cuts             = arc ? stepper.accept_at(l1) : stepper.accept();
              const unsigned int step = stepper.step();
              boundary_state(record.reaction_force, record.boundary_displacement);
              step_indicators(record);
              const MaterialStatistics now      = material_totals(); // collective
              const unsigned long long work_now = now.work_units;
              record.material_work_units        = work_now - work;
              record.material_reduced_points    = now.reduced_points;
              work                              = work_now;
              const bool last                   = stepper.finished_programme();
              if (write && (step % std::max(1u, settings.output_interval) == 0 || last))
                {
                  write_output(step, si + stepper.lambda());
                  write_point_output(si + stepper.lambda());
                }
              record.wall_time = Utilities::MPI::max(seconds_since(t_first), comm);
              t_first          = std::chrono::steady_clock::now();
              summary.steps.push_back(record);
              write_on_root([&] { write_csv_row(step, record); });
              if (!stepper.continuation() && stepper.in_stage() && starts_continuation(summary))
                {
                  stepper.start_continuation(nominal_arc_length(summary, stepper));
                  pcout << "  continuation: arc-length steps from step " << step + 1
                        << ", nominal arc length " << stepper.nominal_arc_length() << '\n';
                  progress_out << "step " << step << ": "
                               << (settings.continuation == Continuation::after_peak
                                       ? "the load fell"
                                       : "first step of the stage")
                               << "; arc-length steps from here on (nominal arc length "
                               << stepper.nominal_arc_length() << " in RMS strain)" << std::endl;
                }
              const double slowest = Utilities::MPI::max(record.slowest_evaluation, comm);
              const double fref    = internal_force.l2_norm();
              progress_out << "step " << step << " (stage " << si << ", lambda " << l1
                           << ") accepted: " << record.newton_iterations << " Newton iterations, "
                           << record.cuts << " cuts, |R|/|f_int| = " << std::scientific
                           << std::setprecision(2)
                           << (fref > 0. ? record.residual_norms.back() / fref : 0.)
                           << std::defaultfloat
                           << (record.noise_floor
                                   ? " (at the noise floor: no progress in " +
                                         std::to_string(settings.stagnation_iterations) +
                                         " iterations)"
                                   : "")
                           << "; material: "
                           << record.n_material_passes * summary.n_quadrature_points
                           << " evaluations of " << summary.n_quadrature_points
                           << " points, slowest " << std::setprecision(3) << slowest << " s; step "
                           << seconds_since(t_step) << " s" << std::endl;
              stop = settings.stop_after_steps > 0 && step >= settings.stop_after_steps && !last;
              if (checkpoints && (step % settings.checkpoint_interval == 0 || stop))
                save_checkpoint(stepper, summary);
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
              const bool enough = stepper.cut(settings.minimum_step_fraction);
              pcout << "  step rejected (" << reason << "); cutting the load step to "
                    << stepper.step_fraction() << " of nominal\n";
              progress_out << "step " << stepper.step() + 1 << " rejected: " << reason
                           << "; cutting the load step to " << stepper.step_fraction()
                           << " of nominal" << std::endl;
              if (!enough && settings.continuation == Continuation::after_peak &&
                  !stepper.continuation() && stepper.stage_steps() > 0)
                {
                  // the prescribed load cannot go on: the path may turn back (a snap-back)
                  stepper.start_continuation(nominal_arc_length(summary, stepper));
                  progress_out << "step " << stepper.step() + 1
                               << ": the load step cannot be cut further; arc-length steps "
                                  "from here on (nominal arc length "
                               << stepper.nominal_arc_length() << " in RMS strain)" << std::endl;
                  continue;
                }
              if (!enough)
                {
                  std::ostringstream m;
                  m << "failed: " << (arc ? "arc-length" : "load") << " step below the minimum ("
                    << settings.minimum_step_fraction << " of nominal) in step "
                    << stepper.step() + 1 << ", stage " << si << " (" << stage.name
                    << ") at lambda " << lambda << "; last reason: " << reason;
                  fail(m.str());
                  break;
                }
            }
        }
    }
  // the indicators of the last accepted step (0 without one: the points' initial indicators)
  if (!summary.steps.empty())
    {
      summary.min_normalized_det_acoustic = summary.steps.back().min_normalized_det_acoustic;
      summary.negative_second_order_work  = summary.steps.back().negative_second_order_work_qps;
    }
  summary.solution_l2_norm = solution.l2_norm();

  summary.material = material_totals();
  if (summary.material.noise_level > 0.)
    progress_out << "Newton tolerance " << settings.newton_tolerance << " of |f_int| (absolute "
                 << settings.newton_absolute_tolerance
                 << " N/m); material noise (largest |sigma(0) - "
                 << "sigma_committed|) " << summary.material.noise_level << " Pa" << std::endl;
  summary.material_evaluations = Utilities::MPI::sum(material_evaluations, comm);
  summary.material_time        = Utilities::MPI::max(material_time, comm);
  MaterialRunTotals totals;
  totals.n_points     = summary.n_quadrature_points;
  totals.evaluations  = summary.material_evaluations;
  totals.time         = summary.material_time;
  totals.statistics   = summary.material;
  totals.communicator = comm;
  for (const StepRecord &r : summary.steps)
    {
      totals.step_work_units.push_back(r.material_work_units);
      totals.step_reduced_points.push_back(r.material_reduced_points);
    }
  summary.material_entries = prototype->summary_entries(totals);
  summary.peak_rss_mib     = Utilities::MPI::max(util::peak_rss_mib(), comm);
  summary.wall_time        = seconds_since(t_start);
  return summary;
}

std::string continuation_name(const Continuation c)
{
  switch (c)
    {
    case Continuation::none:
      return "none";
    case Continuation::arc_length:
      return "arc length";
    case Continuation::after_peak:
      return "after peak";
    }
  return "none";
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

} // namespace fem
