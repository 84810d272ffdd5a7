#include "study_command.h"

#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "fem/restart_refused.h"
#include "studies/run_problem.h"

#include <filesystem>
#include <iostream>

namespace fedem
{
int run_study_command(
    const StudyCommand             &command,
    const std::vector<std::string> &args,
    const std::function<std::vector<std::string>(const std::string &, const std::string &, bool)>
        &study)
{
  using rve::UsageError;
  const char *const program = command.program;
  try
    {
      rve::ArgumentParser p(program, command.description);
      p.add_string("out", "output directory (created if missing)", command.default_out);
      p.add_flag("quick", command.quick_help);
      rve::add_plot_options(p, "do not run the plot script " + command.plot_script);
      if (args.empty() || args[0].rfind("--", 0) == 0)
        {
          if (!args.empty() && (args[0] == "--help" || args[0] == "-h"))
            {
              p.parse(args);
              return 0;
            }
          throw UsageError("argument PARAMS.prm: expected the problem's .prm file first");
        }
      if (!p.parse(std::vector<std::string>(args.begin() + 1, args.end())))
        return 0;
      const std::string prm = args[0];
      if (!std::filesystem::is_regular_file(prm))
        throw UsageError("argument PARAMS.prm = '" + prm + "': no such file");
      const std::string        out = p.get_string("out");
      std::vector<std::string> failures;
      try
        {
          failures = study(prm, out, p.get_flag("quick"));
        }
      catch (const studies::ProblemInputError &e)
        {
          std::cerr << program << ": error: " << e.what() << '\n';
          return 2;
        }
      catch (const fem::RestartRefused &e)
        {
          std::cerr << program << ": error: " << e.what() << '\n';
          return 2;
        }
      std::cerr << program << ": wrote";
      for (std::size_t k = 0; k < command.wrote.size(); ++k)
        std::cerr << (k == 0                          ? " "
                      : k + 1 == command.wrote.size() ? " and "
                                                      : ", ")
                  << out << '/' << command.wrote[k];
      std::cerr << '\n';
      if (!p.get_flag("no-plot"))
        rve::run_plot_script(program, command.plot_script, out, p.get_string("python"));
      for (const std::string &f : failures)
        std::cerr << program << ": " << f << '\n';
      return failures.empty() ? 0 : 1;
    }
  catch (const UsageError &e)
    {
      std::cerr << program << ": " << e.what() << '\n';
      return rve::exit_usage;
    }
}
} // namespace fedem
