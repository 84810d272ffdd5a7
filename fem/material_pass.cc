#include "solver_impl.h"
#include "util/parallel_for.h"

#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <iomanip>
#include <sstream>
#include <thread>

namespace fem
{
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

/// Creates the material of every local quadrature point with
/// prototype->clone_for_point(point_key(CellId, q), x_q) on the material threads (each point by
/// one thread, stored at its index: independent of the thread count), then sets the
/// programme's initial stress serially in point order.
void QuasiStaticSolver::Impl::create_point_materials()
{
  const std::size_t n = qps.size();
  util::parallel_for(n_material_threads, n, [&](const std::size_t i, unsigned int) {
    qps[i]->material =
        prototype->clone_for_point(point_key(qp_cells[i], qp_in_cell[i]), qp_points[i]);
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
  const auto               t0  = std::chrono::steady_clock::now();
  const std::vector<Voigt> eps = strain_field(du_ghosted);
  for (std::size_t k = 0; k < qps.size(); ++k)
    qps[k]->strain_increment = eps[k];
  const TangentKind        tangent = settings.tangent;
  const bool               secant  = settings.secant_tangent;
  const std::size_t        n       = qps.size();
  std::vector<double>      seconds(n, 0.);
  std::atomic<std::size_t> done{0};
  auto                     last_report = std::chrono::steady_clock::now();
  // Each point's result is stored at its index, so the outcome does not depend on the thread
  // count or the schedule; worker 0 (this thread) reports progress.
  util::parallel_for(n_material_threads, n, [&](const std::size_t i, const unsigned int worker) {
    const auto            t  = std::chrono::steady_clock::now();
    QuadraturePointState &qp = *qps[i];
    qp.response              = qp.material->evaluate(qp.strain_increment,
                                        secant && qp.has_secant ? TangentKind::none : tangent);
    if (secant)
      update_secant_tangent(qp, qp.strain_increment, qp.response, settings.secant_minimum_change);
    seconds[i] = seconds_since(t);
    ++done;
    if (worker == 0 && seconds_since(last_report) >= 2.)
      {
        last_report = std::chrono::steady_clock::now();
        progress_out << "    material pass: " << done << '/' << n << " points of rank 0 done, "
                     << std::fixed << std::setprecision(1) << seconds_since(t0) << std::defaultfloat
                     << std::endl;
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

void update_secant_tangent(QuadraturePointState &qp,
                           const Voigt          &strain_increment,
                           MaterialResponse     &r,
                           const double          minimum_change)
{
  if (r.status != MaterialStatus::ok)
    return;
  if (!qp.has_secant)
    {
      qp.secant     = r.tangent;
      qp.has_secant = true;
    }
  if (qp.has_secant_pair)
    {
      const Voigt  de = strain_increment - qp.secant_strain;
      const double dd = de * de;
      if (dd > 0. && dd >= minimum_change * minimum_change * (strain_increment * strain_increment))
        qp.secant += outer_product(r.stress - qp.secant_stress - qp.secant * de, de) / dd;
    }
  qp.secant_strain   = strain_increment;
  qp.secant_stress   = r.stress;
  qp.has_secant_pair = true;
  r.tangent          = qp.secant;
}

MaterialStatistics QuasiStaticSolver::Impl::material_totals() const
{
  MaterialStatistics total;
  for (const auto *qp : qps)
    {
      const MaterialStatistics m = qp->material->statistics();
      total.evaluations += m.evaluations;
      total.work_units += m.work_units;
      total.evaluation_time += m.evaluation_time;
      total.slowest_evaluation = std::max(total.slowest_evaluation, m.slowest_evaluation);
      total.noise_level        = std::max(total.noise_level, m.noise_level);
      total.reduced_points += m.reduced_points;
      total.audits += m.audits;
      total.audit_failures += m.audit_failures;
      total.audit_max_error = std::max(total.audit_max_error, m.audit_max_error);
    }
  total.evaluations        = Utilities::MPI::sum(total.evaluations, comm);
  total.work_units         = Utilities::MPI::sum(total.work_units, comm);
  total.evaluation_time    = Utilities::MPI::sum(total.evaluation_time, comm);
  total.slowest_evaluation = Utilities::MPI::max(total.slowest_evaluation, comm);
  total.noise_level        = Utilities::MPI::max(total.noise_level, comm);
  total.reduced_points     = Utilities::MPI::sum(total.reduced_points, comm);
  total.audits             = Utilities::MPI::sum(total.audits, comm);
  total.audit_failures     = Utilities::MPI::sum(total.audit_failures, comm);
  total.audit_max_error    = Utilities::MPI::max(total.audit_max_error, comm);
  return total;
}
} // namespace fem
