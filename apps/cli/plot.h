#pragma once
/// The optional plot scripts of the programs. scripts/plot_*.py are copied to
/// <build>/share/fedem/scripts at build time (and installed to <prefix>/share/fedem/scripts);
/// a program finds them at ../share/fedem/scripts relative to its executable's directory.

#include <filesystem>
#include <string>

namespace rve
{
class ArgumentParser;

/// Declares --no-plot (help `no_plot_help`) and --python (the interpreter, see
/// python_interpreter) on `p`.
void add_plot_options(ArgumentParser &p, const std::string &no_plot_help);

/// The checked --threads of `p` (1 to 256; UsageError naming the argument otherwise).
int read_thread_count(const ArgumentParser &p);

/// Directory of the running executable (from /proc/self/exe); empty when unknown.
std::filesystem::path executable_directory();

/// <executable directory>/../share/fedem/scripts (normalised).
std::filesystem::path plot_script_directory();

/// The Python interpreter: `option` when not empty, else $FEDEM_PYTHON when set and not
/// empty, else /usr/bin/python3 when it exists; empty when there is none.
std::string python_interpreter(const std::string &option = "");

/// True when `python` is not empty and imports matplotlib.
bool matplotlib_available(const std::string &python);

/// Runs `<python> <plot_script_directory()>/<script> DIR` when the script exists and
/// matplotlib is available (a note on stderr otherwise, or when the script fails). `python`
/// is the --python option (see python_interpreter). Returns true when it ran successfully.
/// `program` prefixes the messages.
bool run_plot_script(const std::string           &program,
                     const std::string           &script,
                     const std::filesystem::path &dir,
                     const std::string           &python = "");
} // namespace rve
