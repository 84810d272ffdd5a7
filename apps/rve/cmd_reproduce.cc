/// `rve reproduce`: runs the experiments that measure every row of TARGETS.md, each as a
/// stage (one `rve` command in DIR/<stage>/), and writes DIR/report.md and DIR/summary.json
/// with the verdicts of lab/reproduce.h. Stages that finished with the same arguments
/// are not run again (a run can be continued, or split over several processes with
/// --stages); --force reruns them.
#include "apps/cli/cli.h"
#include "apps/rve/experiment_options.h"
#include "lab/experiment.h"
#include "lab/reproduce.h"

#include <iostream>
#include <set>
#include <sstream>

namespace
{
using namespace rve;

/// Runs the stage's `rve` command with `args` in this process; a bad command line is exit
/// code 2.
int run_command(const ReproduceStage &st, const std::vector<std::string> &args)
{
  const auto it = commands().find(st.command);
  if (it == commands().end())
    throw std::logic_error("rve reproduce: no command '" + st.command + "'");
  try
    {
      return it->second.run(args);
    }
  catch (const UsageError &e)
    {
      std::cerr << "rve reproduce: stage " << st.name << ": " << e.what() << '\n';
      return exit_usage;
    }
}

int run_reproduce(const std::vector<std::string> &args)
{
  ArgumentParser p(
      "rve reproduce",
      "Runs every row of TARGETS.md (V1, B1-B5, E1-E5, C1) as stages of the other commands in\n"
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
  const ReproducePlan defaults;
  p.add_int("cyclic-cycles", "load cycles of the cyclic stage (C1)", defaults.cyclic_cycles);
  p.add_double("cyclic-t0",
               "half period t0 of the cyclic stage [s] (the thesis's t0/ts = 1e4)",
               defaults.cyclic_t0);
  p.add_int("cyclic-samples", "samples of the cyclic stage", defaults.cyclic_samples);
  p.add_int("cyclic-control-cycles",
            "mu = infinity control cycles of every cyclic sample",
            defaults.cyclic_control_cycles);
  p.add_int("cyclic-prep-cycles",
            "wall-load cycles of the cyclic stage's preparation",
            defaults.cyclic_prep_cycles);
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
  const long long prep_cycles = p.get_int("cyclic-prep-cycles");
  if (prep_cycles < 0 || prep_cycles > 1000000)
    throw UsageError("argument --cyclic-prep-cycles: " + std::to_string(prep_cycles) +
                     " is outside the allowed range [0, 1000000]");
  const long long control_cycles = p.get_int("cyclic-control-cycles");
  if (control_cycles < 0 || control_cycles > 100000)
    throw UsageError("argument --cyclic-control-cycles: " + std::to_string(control_cycles) +
                     " is outside the allowed range [0, 100000]");
  ReproducePlan plan;
  plan.seed                        = o.seed;
  plan.samples                     = o.samples;
  plan.threads                     = o.threads;
  plan.plot                        = o.plot;
  plan.quick                       = o.quick;
  plan.cyclic_cycles               = static_cast<int>(cycles);
  plan.cyclic_t0                   = t0;
  plan.cyclic_samples              = static_cast<int>(cyclic_samples);
  plan.cyclic_control_cycles       = static_cast<int>(control_cycles);
  plan.cyclic_prep_cycles          = static_cast<int>(prep_cycles);
  plan.biaxial_samples             = static_cast<int>(biaxial_samples);
  std::vector<ReproduceStage> list = make_reproduce_stages(plan);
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
      const bool                  done   = load_finished_stage(dir, st);
      const bool                  wanted = selected.empty() || selected.count(st.name);
      if (!report_only && wanted && (!done || force))
        run_reproduce_stage(dir, st, run_command);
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
