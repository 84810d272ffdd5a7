#include "plot.h"

#include "cli.h"

#include <cstdlib>
#include <iostream>
#include <system_error>

namespace rve
{
namespace
{
/// `text` in single quotes for /bin/sh (a quote inside becomes '\'').
std::string shell_quote(const std::string &text)
{
  std::string q = "'";
  for (const char c : text)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
} // namespace

void add_plot_options(ArgumentParser &p, const std::string &no_plot_help)
{
  p.add_flag("no-plot", no_plot_help);
  p.add_string("python",
               "Python interpreter of the plot script (default: $FEDEM_PYTHON, else "
               "/usr/bin/python3 when it exists)",
               "");
}

int read_thread_count(const ArgumentParser &p)
{
  const long long threads = p.get_int("threads");
  if (threads < 1 || threads > 256)
    throw UsageError("argument --threads: " + std::to_string(threads) +
                     " is outside the allowed range [1, 256]");
  return static_cast<int>(threads);
}

std::filesystem::path executable_directory()
{
  std::error_code             ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

std::filesystem::path plot_script_directory()
{
  const std::filesystem::path bin = executable_directory();
  if (bin.empty())
    return {};
  return (bin / ".." / "share" / "fedem" / "scripts").lexically_normal();
}

std::string python_interpreter(const std::string &option)
{
  if (!option.empty())
    return option;
  if (const char *env = std::getenv("FEDEM_PYTHON"); env && *env)
    return env;
  std::error_code ec;
  return std::filesystem::exists("/usr/bin/python3", ec) ? "/usr/bin/python3" : "";
}

bool matplotlib_available(const std::string &python)
{
  if (python.empty())
    return false;
  const std::string cmd = shell_quote(python) + " -c 'import matplotlib' > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

bool run_plot_script(const std::string           &program,
                     const std::string           &script,
                     const std::filesystem::path &dir,
                     const std::string           &python_option)
{
  const std::filesystem::path path = plot_script_directory() / script;
  std::error_code             ec;
  if (!std::filesystem::is_regular_file(path, ec))
    {
      std::cerr << program << ": plot script " << path.string() << " not found, no PNG plots "
                << "(the data in " << dir.string() << " are complete)\n";
      return false;
    }
  const std::string python = python_interpreter(python_option);
  if (!matplotlib_available(python))
    {
      std::cerr << program << ": no Python with matplotlib ("
                << (python.empty() ? std::string("none found; set --python or FEDEM_PYTHON")
                                   : python)
                << "), no PNG plots (the data in " << dir.string() << " are complete)\n";
      return false;
    }
  const std::string cmd =
      shell_quote(python) + ' ' + shell_quote(path.string()) + ' ' + shell_quote(dir.string());
  if (std::system(cmd.c_str()) != 0)
    {
      std::cerr << program << ": " << script << " failed; the data in " << dir.string()
                << " are complete\n";
      return false;
    }
  return true;
}
} // namespace rve
