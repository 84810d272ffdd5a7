#include "restart_refused.h"
#include "solver_impl.h"

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cstdint>
#include <sstream>
#include <stdexcept>

namespace fem
{
namespace
{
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
                         r.slowest_evaluation,
                         r.wall_time})
    append_bytes(out, x);
  append_bytes(out, r.material_work_units);
  append_bytes(out, r.material_reduced_points);
  for (const unsigned int x : {r.linear_iterations,
                               r.n_assemblies,
                               r.n_solves,
                               r.n_material_passes,
                               r.negative_second_order_work_qps,
                               r.min_det_point,
                               r.min_d2w_point})
    append_bytes(out, x);
  for (const double x : {r.min_normalized_det_acoustic,
                         r.min_det_x,
                         r.min_det_y,
                         r.min_det_angle,
                         r.min_d2w_normalized,
                         r.min_d2w_x,
                         r.min_d2w_y})
    append_bytes(out, x);
  for (const Voigt *v : {&r.min_det_stress, &r.min_d2w_stress, &r.min_d2w_stress_increment})
    for (unsigned int c = 0; c < 3; ++c)
      append_bytes(out, (*v)[c]);
  // bit 0: an arc-length step, bit 1: accepted at the noise floor
  append_bytes(out, static_cast<unsigned char>((r.arc_length ? 1 : 0) | (r.noise_floor ? 2 : 0)));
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
                    &r.slowest_evaluation,
                    &r.wall_time})
    read_bytes(in, k, *x);
  read_bytes(in, k, r.material_work_units);
  read_bytes(in, k, r.material_reduced_points);
  for (unsigned int *x : {&r.linear_iterations,
                          &r.n_assemblies,
                          &r.n_solves,
                          &r.n_material_passes,
                          &r.negative_second_order_work_qps,
                          &r.min_det_point,
                          &r.min_d2w_point})
    read_bytes(in, k, *x);
  for (double *x : {&r.min_normalized_det_acoustic,
                    &r.min_det_x,
                    &r.min_det_y,
                    &r.min_det_angle,
                    &r.min_d2w_normalized,
                    &r.min_d2w_x,
                    &r.min_d2w_y})
    read_bytes(in, k, *x);
  for (Voigt *v : {&r.min_det_stress, &r.min_d2w_stress, &r.min_d2w_stress_increment})
    for (unsigned int c = 0; c < 3; ++c)
      read_bytes(in, k, (*v)[c]);
  unsigned char arc = 0;
  read_bytes(in, k, arc);
  r.arc_length  = (arc & 1) != 0;
  r.noise_floor = (arc & 2) != 0;
  return r;
}

/// One quadrature point of a checkpoint's rank block (the layout of save_checkpoint).
struct PointRecord
{
  Voigt                  strain, last_stress_increment, last_strain_increment, stress;
  double                 stress_zz = 0.;
  VoigtMatrix            tangent;
  bool                   inelastic = false, previous_inelastic = false;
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

} // namespace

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
    << (settings.mean_dilatation ? "volumetric_strain mean dilatation\n" : "")
    << (settings.one_point_per_cell ? "one material point per cell, hourglass shear modulus " +
                                          std::to_string(settings.hourglass_shear_modulus) + "\n"
                                    : std::string())
    << "n_quadrature_points " << Utilities::MPI::sum(static_cast<unsigned int>(qps.size()), comm)
    << '\n'
    << "n_stages " << programme.stages.size() << '\n'
    << "tangent "
    << (settings.secant_tangent                    ? "secant"
        : settings.tangent == TangentKind::elastic ? "elastic"
                                                   : "consistent")
    << '\n'
    << "layout 7\n"; // 2: step records carry their wall time and material work; 3: and the
                     // localisation indicators of the step; 4: the header names the tangent;
                     // 5: step records carry the points of a reduced model; 6: the position
                     // carries the continuation (nominal arc length, steps of the stage), the
                     // step records whether they were arc-length steps (the mode itself may
                     // change at a restart: a run that failed at its peak goes on with it);
                     // 7: step records carry the stress of the localisation indicators'
                     // points and the point of the most negative second-order work
  return h.str();
}

void QuasiStaticSolver::Impl::save_checkpoint(const LoadStepper &stepper, const RunSummary &summary)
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
      stepper.save(pos);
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
  pcout << "  checkpoint written: " << checkpoint_path() << " (step " << stepper.step() << ", "
        << seconds_since(t0) << " s)\n";
}

void QuasiStaticSolver::Impl::load_checkpoint(LoadStepper &stepper, RunSummary &summary)
{
  BlobFile f;
  try
    {
      f = read_blob_file(settings.restart_file);
    }
  catch (const std::runtime_error &e)
    {
      throw RestartRefused(e.what());
    }
  const auto refuse = [this](const std::string &why) {
    throw RestartRefused("checkpoint '" + settings.restart_file + "' refused: " + why);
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
      stepper.load(pos, k);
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
          // a checkpoint follows an accepted step: with a secant tangent every point has its
          // stiffness, the one of its last evaluation (update_secant_tangent)
          q.secant = q.step_start_secant = r.tangent;
          q.has_secant = q.step_start_has_secant = settings.secant_tangent;
          q.has_secant_pair                      = false;
        }
    }
  catch (const RestartRefused &)
    {
      throw;
    }
  catch (const std::exception &e)
    {
      refuse(e.what());
    }
  summary.first_step = stepper.step();
  pcout << "restarted from " << settings.restart_file << " after step " << stepper.step()
        << " (stage " << stepper.stage() << ", lambda " << stepper.lambda() << ")\n";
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
      LoadStepper        position({}); // no programme: the stage is not checked
      position.load(pos, k);
      c.step = position.step();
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
