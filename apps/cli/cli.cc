// The command registry and dispatch of apps/cli/cli.h.
#include "apps/cli/cli.h"

#include "dem/types.h"

#include <exception>
#include <iostream>

namespace rve
{
namespace
{
std::map<std::string, Command> &registry()
{
  static std::map<std::string, Command> r;
  return r;
}

void print_usage(std::ostream &out, const std::string &program)
{
  out << "usage: " << program << " <command> [--option value ...]\n"
      << "       " << program << " <command> --help\n\ncommands:\n";
  for (const auto &[name, c] : commands())
    out << "  " << name << std::string(name.size() < 12 ? 12 - name.size() : 1, ' ') << c.summary
        << '\n';
}
} // namespace

const std::map<std::string, Command> &commands()
{
  return registry();
}

CommandRegistration::CommandRegistration(const char *name, const char *summary, CommandFunction run)
{
  registry()[name] = Command{name, summary, run};
}

int dispatch(const std::string &program, int argc, char **argv)
{
  if (argc < 2)
    {
      print_usage(std::cerr, program);
      return exit_usage;
    }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help")
    {
      print_usage(std::cout, program);
      return 0;
    }
  const auto it = commands().find(name);
  if (it == commands().end())
    {
      std::cerr << program << ": unknown command '" << name << "'\n";
      print_usage(std::cerr, program);
      return exit_usage;
    }
  const std::vector<std::string> args(argv + 2, argv + argc);
  try
    {
      return it->second.run(args);
    }
  catch (const UsageError &e)
    {
      std::cerr << program << ' ' << name << ": " << e.what() << " (see '" << program << ' ' << name
                << " --help')\n";
      return exit_usage;
    }
  catch (const dem::ParameterError &e)
    {
      std::cerr << program << ' ' << name << ": " << e.what() << '\n';
      return exit_usage;
    }
  catch (const std::exception &e)
    {
      std::cerr << program << ' ' << name << ": error: " << e.what() << '\n';
      return 1;
    }
}
} // namespace rve
