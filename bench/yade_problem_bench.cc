// The peer's problem (examples/coupling/yade_biaxial.prm, bench/README.md "The peer's
// problem"), run rather than extrapolated, with the accuracy of its RVE updates measured on
// the run's own points: the run goes to its last step but one with a checkpoint, then
// resumes from it (a bit-identical restart) and checkpoints the last step. For a sample of
// quadrature points the committed RVE of the last-but-one checkpoint takes the point's last
// strain increment Δε (the difference of the two checkpoints' strains) twice: with the
// run's own update protocol (it must give the run's stress bit for bit) and with the
// reference protocol of `rve update-pareto` (dem::protocol_preset("reference"), Gear at
// 0.05 ts). The error
// of the update is |σ_run − σ_ref| / |σ_ref − σ_start| (Frobenius norms of the stress
// tensors), the measure of `rve update-pareto`. Prints one JSON document:
// seconds_per_load_step, newton_iterations, rve_update_error (mean over the sample) and
// rve_update_error_max, with machine, load and date.
//
//   build/bin/yade_problem_bench examples/coupling/yade_biaxial.prm [--cells-x N --cells-y M]
//       [--sample K] [--threads T] [--work DIR] [--out FILE] [--sample-only]
// --sample-only measures the errors on the checkpoints an earlier run left in DIR (no step times).
#include "coupling/dem_rve_material.h"
#include "coupling/parameters.h"

#include "dem/relaxation.h"
#include "fem/parameters.h"
#include "fem/solver.h"
#include "util/json_writer.h"
#include "util/parallel_for.h"
#include "util/resources.h"

#include "bench_common.h"

#include <deal.II/base/mpi.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using namespace bench;
using util::thread_cpu_seconds;

struct Options
{
  std::string  prm;
  unsigned int cells_x = 0, cells_y = 0; ///< 0: the .prm's
  unsigned int sample  = 8;
  unsigned int threads = 0; ///< of the sample's reference updates (0: hardware)
  std::string  work    = "yade_problem_bench";
  std::string  out;
  bool         sample_only = false; ///< reuse the checkpoints of an earlier run in `work`
};

int usage(const std::string &why)
{
  std::cerr << "yade_problem_bench: " << why
            << "\nusage: yade_problem_bench PARAMS.prm [--cells-x N] [--cells-y M] [--sample K] "
               "[--threads T] [--work DIR] [--out FILE] [--sample-only]\n";
  return 2;
}

double stress_norm(const fem::Voigt &s)
{
  return dem::voigt_stress_norm(Eigen::Vector3d(s[0], s[1], s[2]));
}

/// One run of the problem from the prototype `material` (prepared once for all runs).
fem::RunSummary run(const fem::RunParameters                   &p,
                    const std::shared_ptr<const fem::Material> &material)
{
  const fem::LoadProgramme programme = coupling::make_programme_at_material_stress(p, *material);
  fem::QuasiStaticSolver   solver(MPI_COMM_WORLD, p.settings, programme, material, std::cout);
  return solver.run();
}
} // namespace

int run_bench(int argc, char **argv)
{
  Options o;
  try
    {
      for (int k = 1; k < argc; ++k)
        {
          const std::string a    = argv[k];
          const auto        next = [&]() -> std::string {
            if (k + 1 >= argc)
              throw std::invalid_argument("argument " + a + ": expected a value");
            return argv[++k];
          };
          if (a == "--cells-x")
            o.cells_x = static_cast<unsigned int>(std::stoul(next()));
          else if (a == "--cells-y")
            o.cells_y = static_cast<unsigned int>(std::stoul(next()));
          else if (a == "--sample")
            o.sample = static_cast<unsigned int>(std::stoul(next()));
          else if (a == "--threads")
            o.threads = static_cast<unsigned int>(std::stoul(next()));
          else if (a == "--work")
            o.work = next();
          else if (a == "--out")
            o.out = next();
          else if (a == "--sample-only")
            o.sample_only = true;
          else if (!a.empty() && a[0] != '-' && o.prm.empty())
            o.prm = a;
          else
            return usage("unknown argument '" + a + "'");
        }
    }
  catch (const std::exception &e)
    {
      return usage(e.what());
    }
  if (o.prm.empty())
    return usage("expected PARAMS.prm");
  if (o.sample == 0)
    return usage("argument --sample: 0 is outside [1, number of points]");

  const fem::MaterialPlugins plugins = {coupling::dem_rve_material_plugin(std::cout)};
  fem::RunParameters         p;
  try
    {
      p = fem::read_parameters(o.prm, plugins);
    }
  catch (const std::exception &e)
    {
      std::cerr << "yade_problem_bench: " << e.what() << '\n';
      return 2;
    }
  if (p.problem != "biaxial" || !p.material_factory)
    return usage(o.prm + " is not a biaxial problem with a DEM RVE material");
  if (o.cells_x > 0)
    p.biaxial.cells_x = o.cells_x;
  if (o.cells_y > 0)
    p.biaxial.cells_y = o.cells_y;
  const unsigned int n_steps = p.biaxial.confinement_steps + p.biaxial.axial_steps;
  if (n_steps < 2)
    return usage("the problem has " + std::to_string(n_steps) + " load steps; at least 2 needed");

  const std::string load_start = load_average(), date = utc_now();
  // the template is prepared once: both runs and the sample clone this prototype
  const std::shared_ptr<const fem::Material> prototype = fem::make_material(p);
  p.settings.output_directory                          = o.work + "/run";
  const std::string before                             = o.work + "/checkpoint_before_last.h5";
  fem::RunSummary   all;
  if (!o.sample_only)
    {
      std::filesystem::remove_all(o.work);
      std::filesystem::create_directories(o.work);
      p.settings.checkpoint_interval = 1;
      p.settings.point_output        = false;
      p.settings.verbose             = false;
      p.settings.stop_after_steps    = n_steps - 1;
      const fem::RunSummary first    = run(p, prototype);
      if (first.steps.size() != n_steps - 1)
        {
          std::cerr << "yade_problem_bench: the run ended with '" << first.status << "' after "
                    << first.steps.size() << " steps\n";
          return 1;
        }
      std::filesystem::copy_file(p.settings.output_directory + "/checkpoint.h5", before);
      p.settings.stop_after_steps = 0;
      p.settings.restart_file     = before;
      all                         = run(p, prototype);
      if (!all.ok || all.steps.size() != n_steps)
        {
          std::cerr << "yade_problem_bench: the resumed run ended with '" << all.status << "'\n";
          return 1;
        }
    }

  // The sample: evenly spaced global point indices.
  const fem::CheckpointContents a = fem::read_checkpoint(before);
  const fem::CheckpointContents b =
      fem::read_checkpoint(p.settings.output_directory + "/checkpoint.h5");
  const std::size_t n_points      = a.points.size();
  const std::size_t k_sample      = std::min<std::size_t>(o.sample, n_points);
  const auto       *dem_prototype = dynamic_cast<const coupling::DemRveMaterial *>(prototype.get());
  if (!dem_prototype)
    return usage("the material is not a DEM RVE");
  coupling::DemRveParameters reference = dem_prototype->parameters();
  reference.use_protocol               = true;
  reference.protocol                   = dem::protocol_preset("reference");
  // the reference's own rate convergence: the same reference with a ramp twice as slow
  coupling::DemRveParameters slower = reference;
  slower.protocol.inertial_number *= 0.5;
  slower.protocol.max_steps *= 2;
  // the reference of `rve update-pareto`: Gear at 0.05 ts, half the thesis's dt of the
  // template (MODEL.md: dt = ts/10); the run's RVEs carry the fast protocol's Verlet dt
  const double reference_dt = 0.5 * dem_prototype->committed_assembly().parameters().time_step;

  struct Sampled
  {
    std::size_t point = 0;
    double      error = 0, replay_difference = 0, increment_Pa = 0, run_cpu_s = 0, ref_cpu_s = 0;
    double      replay_error = 0; ///< the replay's own error (the .prm's protocol)
    /// |σ_ref(I/2) − σ_ref| / |σ_ref − σ0|: how far the reference is from its rate limit
    double      reference_half_rate_difference = 0;
    long        run_steps = 0, ref_steps = 0, slower_steps = 0;
    std::string status;
  };
  std::vector<Sampled> sampled(k_sample);
  // the states are restored serially (HDF5 is not thread-safe), the updates run in parallel
  std::vector<std::unique_ptr<fem::Material>>            runs(k_sample);
  std::vector<std::unique_ptr<coupling::DemRveMaterial>> references(k_sample), slowers(k_sample);
  for (std::size_t i = 0; i < k_sample; ++i)
    {
      sampled[i].point = i * n_points / k_sample;
      runs[i]          = prototype->clone();
      runs[i]->load_committed_state(a.points[sampled[i].point].material_state);
      references[i] = dynamic_cast<const coupling::DemRveMaterial &>(*runs[i]).with_parameters(
          reference, reference_dt);
      slowers[i] = dynamic_cast<const coupling::DemRveMaterial &>(*runs[i]).with_parameters(
          slower, reference_dt);
    }
  const unsigned int threads =
      o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  util::parallel_for(threads, k_sample, [&](const std::size_t i, unsigned int) {
    Sampled                    &s  = sampled[i];
    const fem::CheckpointPoint &pa = a.points[s.point], &pb = b.points[s.point];
    const fem::Voigt            de  = pb.strain - pa.strain;
    auto                       &m   = runs[i];
    auto                       &ref = references[i];
    const auto                  t0  = thread_cpu_seconds();
    const fem::MaterialResponse r   = m->evaluate(de, fem::TangentKind::none);
    s.run_cpu_s                     = thread_cpu_seconds() - t0;
    s.run_steps = dynamic_cast<const coupling::DemRveMaterial &>(*m).last_relaxation_steps();
    const auto                  t1 = thread_cpu_seconds();
    const fem::MaterialResponse q  = ref->evaluate(de, fem::TangentKind::none);
    s.ref_cpu_s                    = thread_cpu_seconds() - t1;
    s.ref_steps                    = ref->last_relaxation_steps();
    s.status = q.status == fem::MaterialStatus::ok ? (q.message.empty() ? "ok" : "stagnated")
                                                   : "not converged: " + q.message;
    s.replay_difference              = stress_norm(r.stress - pb.stress);
    s.increment_Pa                   = stress_norm(q.stress - pa.stress);
    s.error                          = stress_norm(pb.stress - q.stress) / s.increment_Pa;
    s.replay_error                   = stress_norm(r.stress - q.stress) / s.increment_Pa;
    const fem::MaterialResponse h    = slowers[i]->evaluate(de, fem::TangentKind::none);
    s.slower_steps                   = slowers[i]->last_relaxation_steps();
    s.reference_half_rate_difference = h.status == fem::MaterialStatus::ok
                                           ? stress_norm(h.stress - q.stress) / s.increment_Pa
                                           : std::nan("");
  });

  double mean = 0, worst = 0, replay = 0, replay_mean = 0, half_rate = 0;
  for (const Sampled &s : sampled)
    {
      half_rate += s.reference_half_rate_difference / k_sample;
      mean += s.error / k_sample;
      replay_mean += s.replay_error / k_sample;
      worst  = std::max(worst, s.error);
      replay = std::max(replay, s.replay_difference);
    }
  std::vector<double>       step_time;
  std::vector<unsigned int> iterations;
  for (const fem::StepRecord &r : all.steps)
    {
      step_time.push_back(r.wall_time);
      iterations.push_back(r.newton_iterations);
    }
  double mean_step = 0;
  for (const double t : step_time)
    mean_step += t / step_time.size();

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("benchmark", "yade_problem");
  j.field("cpu", cpu_model());
  j.field("nproc", static_cast<int>(std::thread::hardware_concurrency()));
  j.field("date", date);
  j.field("build_type", build_type());
  j.field("load_average_start", load_start);
  j.field("load_average_end", load_average());
  j.field("parameters", o.prm);
  j.field("cells_x", p.biaxial.cells_x);
  j.field("cells_y", p.biaxial.cells_y);
  j.field("n_rves", static_cast<unsigned long long>(n_points));
  j.field("material_threads", p.settings.threads);
  j.key("seconds_per_load_step");
  j.begin_array();
  for (const double t : step_time)
    j.value(t);
  j.end_array();
  j.key("mean_seconds_per_load_step");
  if (step_time.empty())
    j.null(); // --sample-only: no run timed
  else
    j.value(mean_step);
  j.key("newton_iterations");
  j.begin_array();
  for (const unsigned int n : iterations)
    j.value(n);
  j.end_array();
  j.field("rve_update_error", mean);
  j.field("rve_update_error_max", worst);
  j.field("replay_max_difference_Pa", replay);
  // the error of this .prm's protocol on the run's own increments (= rve_update_error when
  // the replay is exact; with --sample-only on another run's checkpoints, a protocol study)
  j.field("replay_update_error", replay_mean);
  j.field("reference_protocol", "reference");
  j.field("reference_time_step_s", reference_dt);
  // the reference itself at half its ramp rate, against the reference (mean over the
  // sample): an error below it is not resolved by this reference
  j.field("reference_half_rate_difference", half_rate);
  j.key("sample");
  j.begin_array();
  for (const Sampled &s : sampled)
    {
      j.begin_object();
      j.field("point", static_cast<unsigned long long>(s.point));
      j.field("error_of_increment", s.error);
      j.field("replay_error_of_increment", s.replay_error);
      j.field("increment_Pa", s.increment_Pa);
      j.field("steps", s.run_steps);
      j.field("cpu_s", s.run_cpu_s);
      j.field("reference_steps", s.ref_steps);
      j.field("reference_cpu_s", s.ref_cpu_s);
      j.field("reference_status", s.status);
      j.field("reference_half_rate_difference", s.reference_half_rate_difference);
      j.field("reference_half_rate_steps", s.slower_steps);
      j.end_object();
    }
  j.end_array();
  j.end_object();
  json << '\n';
  std::cout << json.str();
  if (!o.out.empty())
    std::ofstream(o.out) << json.str();
  return replay == 0 ? 0 : 1;
}

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  try
    {
      return run_bench(argc, argv);
    }
  catch (const std::exception &e)
    {
      // e.g. the template that cannot be prepared (its relaxation's diagnosis)
      std::cerr << "yade_problem_bench: " << e.what() << '\n';
      return 1;
    }
}
