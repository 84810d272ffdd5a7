/// `rve reproduce`: runs the experiments that measure every row of TARGETS.md, each as a
/// stage (one `rve` command in DIR/<stage>/), and writes DIR/report.md and DIR/summary.json
/// with the verdicts of lab/reproduce.h. Stages that finished with the same arguments
/// are not run again (a run can be continued, or split over several processes with
/// --stages); --force reruns them.
#include "apps/cli/cli.h"
#include "apps/rve/experiment_options.h"
#include "lab/experiment.h"
#include "lab/reproduce.h"

#include "util/json_writer.h"

#include <algorithm>
#include <sys/resource.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace
{
using namespace rve;

/// CPU time of this process and of its finished children (plot scripts) [s].
double cpu_seconds()
{
  auto seconds = [](const rusage &u) {
    return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
           1e-6 * u.ru_stime.tv_usec;
  };
  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  return seconds(self) + seconds(children);
}

/// The stages of a full run (the sizes are the choices documented in lab/README.md)
/// or of the reduced run of --quick.
ReproduceStage
stage(std::string name, std::string command, std::vector<std::string> args, std::string rows)
{
  ReproduceStage s;
  s.name    = std::move(name);
  s.command = std::move(command);
  s.args    = std::move(args);
  s.rows    = std::move(rows);
  return s;
}

std::vector<ReproduceStage> make_stages(const ExperimentOptions &o,
                                        int                      cyclic_cycles,
                                        double                   cyclic_t0,
                                        int                      cyclic_samples,
                                        int                      cyclic_control_cycles,
                                        int                      biaxial_samples)
{
  const std::string        seed = std::to_string(o.seed), samples = std::to_string(o.samples);
  const std::string        threads = std::to_string(o.threads);
  std::vector<std::string> common  = {"--seed", seed, "--samples", samples, "--threads", threads};
  if (!o.plot)
    common.push_back("--no-plot");
  auto with = [&](std::vector<std::string> a, const std::vector<std::string> &base) {
    a.insert(a.end(), base.begin(), base.end());
    return a;
  };
  std::vector<ReproduceStage>    s;
  const std::vector<std::string> voronoi_common = {
      "--a", "1", "--seed", seed, "--samples", samples};
  if (!o.quick)
    {
      s.push_back(stage("voronoi", "voronoi", with({"--cells", "60"}, voronoi_common), "V1"));
      s.push_back(stage("envelope",
                        "envelope",
                        with({"--sigma1", "200e3", "--sigma2", "120e3", "--path-check"}, common),
                        "E1"));
      s.push_back(stage("response",
                        "response",
                        with({"--pressures",
                              "160e3,1280e3",
                              "--ratios",
                              "0,0.1,0.2,0.3,0.4,0.5,0.6,0.7",
                              "--directions",
                              "18"},
                             common),
                        "E2 E3 E4 E5"));
      // One sample more than the others: a membrane that fails before the peak leaves a run
      // out (B1), and the pass rule needs five seeds.
      std::vector<std::string> b = {"--pressures",
                                    "40,80,160,320,640,1280",
                                    "--cells",
                                    "20",
                                    "--strain",
                                    "0.08",
                                    "--seed",
                                    seed,
                                    "--samples",
                                    std::to_string(biaxial_samples),
                                    "--threads",
                                    threads};
      if (!o.plot)
        b.push_back("--no-plot");
      s.push_back(stage("biaxial", "biaxial", b, "B1 B2 B3"));
      s.push_back(stage("critical", "critical-state", with({"--strain", "0.5"}, common), "B4"));
      // One thread per sample when more than one is allowed: the samples' runs are equally
      // long, so on 2 cores five threads finish in 2.5 run lengths instead of 3 (the results
      // do not depend on the thread count).
      const int cyclic_threads   = o.threads > 1 ? std::max(o.threads, cyclic_samples) : 1;
      std::vector<std::string> c = {"--cycles",
                                    std::to_string(cyclic_cycles),
                                    "--t0",
                                    util::JsonWriter::format_number(cyclic_t0),
                                    "--seed",
                                    seed,
                                    "--samples",
                                    std::to_string(cyclic_samples),
                                    "--control-cycles",
                                    std::to_string(cyclic_control_cycles),
                                    "--threads",
                                    std::to_string(cyclic_threads)};
      if (!o.plot)
        c.push_back("--no-plot");
      s.push_back(stage("cyclic", "cyclic", c, "C1"));
    }
  else
    {
      s.push_back(stage("voronoi", "voronoi", with({"--cells", "20"}, voronoi_common), "V1"));
      s.push_back(stage(
          "envelope",
          "envelope",
          with({"--cells", "6", "--directions", "8", "--qs-directions", "1", "--no-elastic-check"},
               common),
          "E1"));
      s.push_back(stage("response",
                        "response",
                        with({"--cells",
                              "6",
                              "--pressures",
                              "160e3,1280e3",
                              "--ratios",
                              "0,0.4,0.7",
                              "--directions",
                              "8",
                              "--qs-directions",
                              "1"},
                             common),
                        "E2 E3 E4 E5"));
      s.push_back(stage(
          "biaxial", "biaxial", with({"--quick", "--pressures", "160,640"}, common), "B1 B2 B3"));
      s.push_back(stage("critical", "critical-state", with({"--quick"}, common), "B4"));
      std::vector<std::string> c = {
          "--quick", "--control-cycles", "2", "--seed", seed, "--threads", threads};
      if (!o.plot)
        c.push_back("--no-plot");
      s.push_back(stage("cyclic", "cyclic", c, "C1"));
    }
  return s;
}

nlohmann::json read_json(const std::filesystem::path &path)
{
  std::ifstream in(path);
  if (!in)
    return nullptr;
  try
    {
      return nlohmann::json::parse(in);
    }
  catch (const nlohmann::json::exception &e)
    {
      std::cerr << "rve reproduce: '" << path.string() << "' is not valid JSON (" << e.what()
                << "); the stage counts as not run\n";
      return nullptr;
    }
}

/// The arguments that decide a stage's results: all but `--threads N` (the commands give
/// bit-identical results for any thread count).
std::vector<std::string> result_args(const std::vector<std::string> &args)
{
  std::vector<std::string> r;
  for (std::size_t i = 0; i < args.size(); ++i)
    if (args[i] == "--threads" && i + 1 < args.size())
      ++i;
    else
      r.push_back(args[i]);
  return r;
}

/// Reads DIR/<stage>/stage.json: cost and exit code of an earlier run with the same
/// command and arguments (thread count aside). Returns false when there is none or it
/// differs.
bool load_finished(const std::filesystem::path &dir, ReproduceStage &st)
{
  const nlohmann::json meta = read_json(dir / "stage.json");
  if (!meta.is_object() || meta.value("command", "") != st.command ||
      result_args(meta.value("args", std::vector<std::string>{})) != result_args(st.args))
    return false;
  st.args      = meta.value("args", st.args); // as run
  st.cpu_s     = meta.value("cpu_s", 0.0);
  st.wall_s    = meta.value("wall_s", 0.0);
  st.exit_code = meta.value("exit_code", -1);
  st.summary   = read_json(dir / "summary.json");
  return st.exit_code >= 0;
}

void run_stage(const std::filesystem::path &dir, ReproduceStage &st)
{
  const auto it = commands().find(st.command);
  if (it == commands().end())
    throw std::logic_error("rve reproduce: no command '" + st.command + "'");
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / "summary.json");
  std::vector<std::string> args = st.args;
  args.push_back("--out");
  args.push_back(dir.string());
  std::cerr << "[rve reproduce] stage " << st.name << " (" << st.rows << "): rve " << st.command;
  for (const std::string &a : st.args)
    std::cerr << ' ' << a;
  std::cerr << '\n';
  const double cpu0  = cpu_seconds();
  const auto   wall0 = std::chrono::steady_clock::now();
  try
    {
      st.exit_code = it->second.run(args);
    }
  catch (const UsageError &e)
    {
      std::cerr << "rve reproduce: stage " << st.name << ": " << e.what() << '\n';
      st.exit_code = exit_usage;
    }
  catch (const std::exception &e)
    {
      std::cerr << "rve reproduce: stage " << st.name << " failed: " << e.what() << '\n';
      st.exit_code = 1;
    }
  st.cpu_s   = cpu_seconds() - cpu0;
  st.wall_s  = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  st.summary = read_json(dir / "summary.json");
  nlohmann::json meta = {{"command", st.command},
                         {"args", st.args},
                         {"rows", st.rows},
                         {"cpu_s", st.cpu_s},
                         {"wall_s", st.wall_s},
                         {"exit_code", st.exit_code}};
  std::ofstream(dir / "stage.json") << meta.dump(2) << '\n';
  std::cerr << "[rve reproduce] stage " << st.name << ": exit " << st.exit_code << ", " << st.cpu_s
            << " s CPU, " << st.wall_s << " s wall\n";
}

int run_reproduce(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve reproduce",
      "Runs every row of TARGETS.md (V1, B1-B4, E1-E5, C1) as stages of the other commands in\n"
      "DIR/<stage>/ and writes DIR/report.md (verdicts under the pass rule: thesis value, band,\n"
      "mean +- standard error, seeds, PASS / MISS / INCONCLUSIVE, quasi-static check, CPU time)\n"
      "and DIR/summary.json. Finished stages with the same arguments are reused (--force reruns\n"
      "them); --stages runs a subset, so two processes can share the work. The full run takes\n"
      "about 1.5 h on 2 cores (lab/README.md). --quick: small samples, few directions\n"
      "(checks the pipeline, judges nothing).");
  add_experiment_options(p, 1, 5);
  p.add_string("stages",
               "comma-separated stages to run (voronoi, envelope, response, biaxial, "
               "critical, cyclic; default all)",
               std::string(""));
  p.add_flag("force", "rerun stages that already finished with the same arguments");
  p.add_flag("report-only", "run nothing; write the report from the finished stages");
  p.add_int("cyclic-cycles", "load cycles of the cyclic stage (C1)", 300);
  p.add_double(
      "cyclic-t0", "half period t0 of the cyclic stage [s] (by its quasi-static check)", 0.025);
  p.add_int("cyclic-samples", "samples of the cyclic stage", 5);
  p.add_int("cyclic-control-cycles", "mu = infinity control cycles of every cyclic sample", 20);
  p.add_int("biaxial-samples", "samples of the biaxial stage (B1-B3)", 6);
  if (!p.parse(args))
    return 0;
  ExperimentOptions o      = read_experiment_options(p);
  const long long   cycles = p.get_int("cyclic-cycles");
  if (cycles < 1 || cycles > 100000)
    throw UsageError("argument --cyclic-cycles: " + std::to_string(cycles) +
                     " is outside the allowed range [1, 100000]");
  const double t0 = p.get_double("cyclic-t0");
  if (!(t0 > 0))
    throw UsageError("argument --cyclic-t0: must be > 0");
  const long long cyclic_samples = p.get_int("cyclic-samples");
  if (cyclic_samples < 1 || cyclic_samples > 1000)
    throw UsageError("argument --cyclic-samples: " + std::to_string(cyclic_samples) +
                     " is outside the allowed range [1, 1000]");
  const long long biaxial_samples = p.get_int("biaxial-samples");
  if (biaxial_samples < 1 || biaxial_samples > 1000)
    throw UsageError("argument --biaxial-samples: " + std::to_string(biaxial_samples) +
                     " is outside the allowed range [1, 1000]");
  const long long control_cycles = p.get_int("cyclic-control-cycles");
  if (control_cycles < 0 || control_cycles > 100000)
    throw UsageError("argument --cyclic-control-cycles: " + std::to_string(control_cycles) +
                     " is outside the allowed range [0, 100000]");
  std::vector<ReproduceStage> list = make_stages(o,
                                                 static_cast<int>(cycles),
                                                 t0,
                                                 static_cast<int>(cyclic_samples),
                                                 static_cast<int>(control_cycles),
                                                 static_cast<int>(biaxial_samples));
  std::set<std::string>       selected;
  {
    std::stringstream ss(p.get_string("stages"));
    std::string       name;
    while (std::getline(ss, name, ','))
      if (!name.empty())
        {
          bool known = false;
          for (const ReproduceStage &st : list)
            known |= st.name == name;
          if (!known)
            throw UsageError("argument --stages: unknown stage '" + name + "'");
          selected.insert(name);
        }
  }
  const bool force = p.get_flag("force"), report_only = p.get_flag("report-only");
  std::map<std::string, ReproduceStage> stages;
  for (ReproduceStage &st : list)
    {
      const std::filesystem::path dir    = o.out / st.name;
      const bool                  done   = load_finished(dir, st);
      const bool                  wanted = selected.empty() || selected.count(st.name);
      if (!report_only && wanted && (!done || force))
        run_stage(dir, st);
      else if (done)
        std::cerr << "[rve reproduce] stage " << st.name << ": finished earlier (" << st.cpu_s
                  << " s CPU), reused\n";
      stages[st.name] = st;
    }
  const std::vector<ReproduceRow> rows = evaluate_rows(stages);
  write_reproduce_report(o.out,
                         stages,
                         rows,
                         o.quick ? "**Reduced run (--quick): small samples, few directions; the "
                                   "verdicts mean nothing.**"
                                 : "Full run: sizes and rates as chosen in lab/README.md "
                                   "(rve reproduce).");
  std::cerr << "rve reproduce:";
  for (const ReproduceRow &r : rows)
    std::cerr << ' ' << r.id << ' ' << to_string(r.verdict) << ';';
  std::cerr << " report in " << (o.out / "report.md").string() << '\n';
  return 0;
}
} // namespace

RVE_COMMAND(reproduce, "all TARGETS.md rows as stages, report.md with the verdicts", run_reproduce);
