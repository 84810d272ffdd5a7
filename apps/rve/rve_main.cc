/// The `rve` program: `rve <command> [--option value …]`. Subcommands register
/// themselves with RVE_COMMAND (apps/cli/cli.h) in the cmd_*.cc files linked with it.

#include "apps/cli/cli.h"

int main(int argc, char **argv)
{
  return rve::dispatch("rve", argc, argv);
}
