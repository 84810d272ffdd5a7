#pragma once
/// The command line shared by the studies of one boundary-value problem (`fedem pareto`,
/// `fedem mesh-study`, ...): `fedem NAME PARAMS.prm --out DIR [--quick] [--no-plot]
/// [--python P]`.

#include <functional>
#include <string>
#include <vector>

namespace fedem
{
/// What a study command says about itself.
struct StudyCommand
{
  const char              *program = ""; ///< e.g. "fedem pareto"
  std::string              description;  ///< the --help text
  std::string              default_out;  ///< default of --out
  std::string              quick_help;   ///< help of --quick
  std::string              plot_script;  ///< scripts/NAME.py run on DIR after the study
  std::vector<std::string> wrote;        ///< the files written in DIR, for the closing line
};

/// Parses `args` (PARAMS.prm first), runs `study(prm, out, quick)`, which returns one line per
/// run that failed, then the plot script unless --no-plot. Exit codes: 0 ok, 1 a run failed
/// (its lines printed), 2 a problem that cannot be read (studies::ProblemInputError,
/// fem::RestartRefused), rve::exit_usage a bad command line.
int run_study_command(
    const StudyCommand             &command,
    const std::vector<std::string> &args,
    const std::function<std::vector<std::string>(const std::string &, const std::string &, bool)>
        &study);
} // namespace fedem
