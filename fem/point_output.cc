#include "solver_impl.h"
#include "util/atomic_file.h"

#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>
#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <vector>

namespace fem
{
namespace
{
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
  util::check_written(f, path);
}

} // namespace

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
  write_on_root([this] {
    std::ostringstream pvd;
    DataOutBase::write_pvd_record(pvd, pvd_records);
    util::write_file_atomically(settings.output_directory + "/solution.pvd", pvd.str());
  });
}

void QuasiStaticSolver::Impl::write_on_root(const std::function<void()> &write)
{
  std::string error;
  if (rank == 0)
    try
      {
        write();
      }
    catch (const std::exception &e)
      {
        error = e.what();
      }
  error = Utilities::MPI::broadcast(comm, error, 0);
  if (!error.empty())
    throw std::runtime_error(error);
}

void QuasiStaticSolver::Impl::step_indicators(StepRecord &record) const
{
  // Two minima over the points, each as (value, x, y, index, then what the record keeps):
  // the normalised determinant of the acoustic tensor and the normalised second-order work.
  // Ties go to the smaller (x, y), so that the point does not depend on how the points are
  // distributed over ranks. The values (normalised to [-1, 1]) are compared rounded to 1e-10:
  // points that are mirror images of each other differ in the last digits only, by an amount
  // that changes with the libraries' rounding, and must tie
  const double        inf = std::numeric_limits<double>::infinity();
  std::vector<double> det_mine(8, 0.), d2w_mine(10, 0.);
  det_mine[0] = d2w_mine[0] = inf;
  unsigned int neg          = 0;
  const auto   before       = [](const std::vector<double> &a, const std::vector<double> &b) {
    const auto rounded = [](const double v) { return std::isfinite(v) ? std::round(v * 1e10) : v; };
    const double ra = rounded(a[0]), rb = rounded(b[0]);
    return std::tie(ra, a[1], a[2]) < std::tie(rb, b[1], b[2]);
  };
  for (std::size_t i = 0; i < qps.size(); ++i)
    {
      const QuadraturePointState   &qp     = *qps[i];
      const LocalizationIndicators &ind    = qp.indicators;
      const Voigt                   stress = qp.material->committed_stress();
      if (ind.second_order_work < 0.)
        ++neg;
      const double        index = static_cast<double>(qp_offset + i);
      std::vector<double> det{ind.normalized_min_det,
                              qp_points[i][0],
                              qp_points[i][1],
                              index,
                              ind.critical_angle,
                              stress[0],
                              stress[1],
                              stress[2]};
      if (before(det, det_mine))
        det_mine = det;
      // d²W / (|Δσ| |Δε|) of the Voigt vectors (γ engineering, as second_order_work): the cosine
      // of the angle between the increments; a point without an increment is no candidate
      const Voigt        &ds    = qp.last_stress_increment;
      const double        norms = ds.norm() * qp.last_strain_increment.norm();
      std::vector<double> d2w{norms > 0. ? ind.second_order_work / norms : inf,
                              qp_points[i][0],
                              qp_points[i][1],
                              index,
                              stress[0],
                              stress[1],
                              stress[2],
                              ds[0],
                              ds[1],
                              ds[2]};
      if (before(d2w, d2w_mine))
        d2w_mine = d2w;
    }
  const auto global_min = [&](const std::vector<double> &mine) {
    std::vector<double> best = mine;
    for (const std::vector<double> &other : Utilities::MPI::all_gather(comm, mine))
      if (before(other, best))
        best = other;
    return best;
  };
  const std::vector<double> det = global_min(det_mine), d2w = global_min(d2w_mine);
  record.negative_second_order_work_qps = Utilities::MPI::sum(neg, comm);
  record.min_normalized_det_acoustic    = det[0];
  record.min_det_x                      = det[1];
  record.min_det_y                      = det[2];
  record.min_det_point                  = static_cast<unsigned int>(det[3]);
  record.min_det_angle                  = det[4];
  record.min_d2w_normalized             = d2w[0];
  record.min_d2w_x                      = d2w[1];
  record.min_d2w_y                      = d2w[2];
  record.min_d2w_point                  = static_cast<unsigned int>(d2w[3]);
  for (unsigned int c = 0; c < 3; ++c)
    {
      record.min_det_stress[c]           = det[5 + c];
      record.min_d2w_stress[c]           = d2w[4 + c];
      record.min_d2w_stress_increment[c] = d2w[7 + c];
    }
}

void QuasiStaticSolver::Impl::write_csv_row(const std::size_t step, const StepRecord &r)
{
  if (rank == 0 && csv.is_open())
    {
      csv << step << ',' << r.stage << ',' << programme.stages[r.stage].name << ','
          << std::setprecision(12) << r.lambda << ',' << r.boundary_displacement << ','
          << r.reaction_force << ',' << r.newton_iterations << ',' << r.cuts << '\n';
      util::check_written(csv, settings.output_directory + "/load_displacement.csv");
    }
}

void QuasiStaticSolver::Impl::write_point_output(const double time)
{
  // the law's values, the shear strain of every law that does not give it (the field the
  // band of a biaxial run is measured in, fem/run_summary.h), and the localisation
  // indicators of the last accepted step (fem/localization.h)
  std::vector<std::string> names = prototype->output_names();
  const bool               add_shear_strain =
      std::find(names.begin(), names.end(), "shear_strain") == names.end();
  if (add_shear_strain)
    names.push_back("shear_strain");
  names.insert(names.end(), {"min_det_acoustic_normalized", "second_order_work"});
  if (!settings.point_output)
    return;
  // rank-major, point-major local block: x, y, then the values of each point
  std::string mine;
  for (std::size_t i = 0; i < qps.size(); ++i)
    {
      append_bytes(mine, qp_points[i][0]);
      append_bytes(mine, qp_points[i][1]);
      std::vector<double> v = qps[i]->material->output_values();
      if (add_shear_strain) // sqrt((ε_xx − ε_yy)² + γ_xy²): the in-plane Mohr circle's diameter
        v.push_back(std::hypot(qps[i]->strain[0] - qps[i]->strain[1], qps[i]->strain[2]));
      v.push_back(qps[i]->indicators.normalized_min_det);
      v.push_back(qps[i]->indicators.second_order_work);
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
        std::ostringstream pvd;
        DataOutBase::write_pvd_record(pvd, point_pvd_records);
        util::write_file_atomically(settings.output_directory + "/points.pvd", pvd.str());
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

} // namespace fem
