#pragma once
/// Command-line layer of the programs (`rve`, `fedem`, the examples): a subcommand registry
/// and a small `--name value` option parser (target apps_cli).
///
/// A subcommand of `rve` lives in its own apps/rve/cmd_<name>.cc and registers itself with
/// one line at namespace scope:
///
///     RVE_COMMAND(biaxial, "biaxial test with membrane sides (MODEL.md §3)", run_biaxial);
///
/// where `int run_biaxial(const std::vector<std::string> &args)` receives the arguments
/// after the subcommand name and returns the exit code. Exit codes: 0 success, 1 run-time
/// failure, 2 bad command line (UsageError, or dem::ParameterError from a validate()).

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rve
{
/// Bad command line; the message names the argument. main prints it and exits with 2.
class UsageError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Exit code for a bad command line.
constexpr int exit_usage = 2;

using CommandFunction = int (*)(const std::vector<std::string> &args);

struct Command
{
  std::string     name;
  std::string     summary;
  CommandFunction run = nullptr;
};

/// All registered subcommands, by name.
const std::map<std::string, Command> &commands();

/// Registers a subcommand at static-initialisation time (use RVE_COMMAND).
struct CommandRegistration
{
  CommandRegistration(const char *name, const char *summary, CommandFunction run);
};

#define RVE_COMMAND(name, summary, function)                                                       \
  static const ::rve::CommandRegistration rve_command_registration_##name(#name, summary, function)

/// Runs `<program> <command> args…` over the registered commands: dispatches, prints errors
/// to stderr prefixed by `program`, returns the exit code.
int dispatch(const std::string &program, int argc, char **argv);

/// Parser of `--name value` (or `--name=value`) options and `--flag` switches with
/// typed values. Values are checked when parsed: unknown, repeated, missing or
/// malformed arguments throw UsageError naming the argument.
class ArgumentParser
{
public:
  /// `program` is the command line prefix shown in the help, e.g. "rve voronoi".
  ArgumentParser(std::string program, std::string description);

  /// Declares an option; without a default it is required unless `optional` is used.
  void add_int(const std::string &name, const std::string &help, std::optional<long long> def);
  void
  add_uint64(const std::string &name, const std::string &help, std::optional<std::uint64_t> def);
  void add_double(const std::string &name, const std::string &help, std::optional<double> def);
  void add_string(const std::string &name, const std::string &help, std::optional<std::string> def);
  /// Declares an option that may be absent and has no default (query with has()).
  void add_optional_int(const std::string &name, const std::string &help);
  void add_optional_double(const std::string &name, const std::string &help);
  /// Declares a switch without value.
  void add_flag(const std::string &name, const std::string &help);

  /// Parses the arguments. Returns false when --help was given (the help has then been
  /// printed to stdout and the command should return 0).
  bool parse(const std::vector<std::string> &args);

  /// True when the option was given or has a default.
  bool          has(const std::string &name) const;
  long long     get_int(const std::string &name) const;
  std::uint64_t get_uint64(const std::string &name) const;
  double        get_double(const std::string &name) const;
  std::string   get_string(const std::string &name) const;
  bool          get_flag(const std::string &name) const;

  std::string help() const;

private:
  enum class Type
  {
    integer,
    uint64,
    real,
    string,
    flag
  };
  struct Option
  {
    Type                       type;
    std::string                help;
    bool                       required = false;
    std::optional<std::string> value; ///< given or default, as text
    bool                       given = false;
  };

  void          declare(const std::string         &name,
                        Type                       type,
                        const std::string         &help,
                        bool                       required,
                        std::optional<std::string> def);
  const Option &lookup(const std::string &name, Type type) const;
  void check_value(const std::string &name, const Option &o, const std::string &text) const;

  std::string                   program;
  std::string                   description;
  std::vector<std::string>      order;
  std::map<std::string, Option> options;
};

/// Strict conversions; throw UsageError naming `what` when `text` is not entirely a
/// number of that type (reals must be finite).
long long     parse_int(const std::string &what, const std::string &text);
std::uint64_t parse_uint64(const std::string &what, const std::string &text);
double        parse_double(const std::string &what, const std::string &text);
/// Comma-separated reals "a,b,c"; throws UsageError naming `what` for a malformed item or an
/// empty list.
std::vector<double> parse_double_list(const std::string &what, const std::string &text);

} // namespace rve
