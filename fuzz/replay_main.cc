// Replays fuzz inputs through the entry points of targets.h, with the default compiler.
//   fuzz_replay TARGET PATH...     every file (directories: every file inside, sorted) once;
//                                  a file whose name starts with "valid" must be accepted.
//                                  Exit 0 when every input ended as it must, 1 otherwise.
//   fuzz_replay load TARGET FILE   one file: exit 0 when accepted, 2 (with the reason on
//                                  stderr) when refused, as a program reading it would.
//   fuzz_replay seed-state FILE    writes the seed state file of the corpus: a 3 x 3-grain
//                                  periodic sample, prepared (contacts, Verlet list, cell).
#include "targets.h"

#include "dem/sample_preparation.h"
#include "dem/state_io.h"
#include "dem/voronoi_packing.h"
#include "util/atomic_file.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace
{
int usage()
{
  std::cerr << "usage: fuzz_replay TARGET PATH...\n       fuzz_replay load TARGET FILE\n"
               "       fuzz_replay seed-state FILE\n"
               "targets:\n";
  for (const fuzz::Target &t : fuzz::targets())
    std::cerr << "  " << t.name << ": " << t.help << '\n';
  return 2;
}

std::vector<std::filesystem::path> inputs(const std::vector<std::string> &paths)
{
  std::vector<std::filesystem::path> files;
  for (const std::string &p : paths)
    if (std::filesystem::is_directory(p))
      {
        std::vector<std::filesystem::path> inside;
        for (const auto &e : std::filesystem::recursive_directory_iterator(p))
          if (e.is_regular_file())
            inside.push_back(e.path());
        std::sort(inside.begin(), inside.end());
        files.insert(files.end(), inside.begin(), inside.end());
      }
    else
      files.emplace_back(p);
  return files;
}
} // namespace

int main(int argc, char **argv)
{
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 2 && args[0] == "seed-state")
    {
      dem::VoronoiParameters vp;
      vp.cells_x = 3;
      vp.cells_y = 3;
      vp.seed    = 1;
      const dem::PreparedSample s =
          dem::prepare_periodic_sample(dem::generate_voronoi_tessellation(vp),
                                       dem::SimulationParameters(),
                                       dem::PeriodicPreparationParameters());
      dem::save_state(s.assembly, args[1]);
      std::cout << "fuzz_replay: wrote " << args[1] << " (" << s.assembly.n_grains() << " grains, "
                << s.steps << " preparation steps)\n";
      return 0;
    }
  if (args.size() == 3 && args[0] == "load")
    {
      const fuzz::Target *t = fuzz::find_target(args[1]);
      if (!t)
        {
          std::cerr << "fuzz_replay: unknown target '" << args[1] << "'\n";
          return usage();
        }
      try
        {
          const fuzz::Outcome o = t->run(util::read_file(args[2]));
          if (o.accepted)
            return 0;
          std::cerr << "fuzz_replay: " << t->name << " refused '" << args[2] << "': " << o.message
                    << '\n';
        }
      catch (const std::exception &e)
        {
          std::cerr << "fuzz_replay: " << e.what() << '\n';
        }
      return 2;
    }
  if (args.size() < 2)
    return usage();
  const fuzz::Target *t = fuzz::find_target(args[0]);
  if (!t)
    {
      std::cerr << "fuzz_replay: unknown target '" << args[0] << "'\n";
      return usage();
    }
  const auto files = inputs({args.begin() + 1, args.end()});
  if (files.empty())
    {
      std::cerr << "fuzz_replay: no input files\n";
      return 1;
    }
  std::size_t accepted = 0, refused = 0, wrong = 0;
  for (const auto &f : files)
    {
      const fuzz::Outcome o           = t->run(util::read_file(f.string()));
      const bool          must_accept = f.filename().string().rfind("valid", 0) == 0;
      (o.accepted ? accepted : refused) += 1;
      if (must_accept && !o.accepted)
        {
          ++wrong;
          std::cerr << "fuzz_replay: " << f.string() << " must be accepted, refused: " << o.message
                    << '\n';
        }
    }
  std::cout << "fuzz_replay " << t->name << ": " << files.size() << " inputs, " << accepted
            << " accepted, " << refused << " refused" << (wrong ? ", WRONG " : "")
            << (wrong ? std::to_string(wrong) : "") << '\n';
  return wrong ? 1 : 0;
}
