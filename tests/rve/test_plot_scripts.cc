// The plot scripts of the programs (apps/cli/plot.h): found under share/fedem/scripts relative
// to the executable (the build tree copies them there), the interpreter from the option, then
// FEDEM_PYTHON, then /usr/bin/python3; a fake interpreter records how it is called.
#include "apps/cli/plot.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace
{
namespace fs = std::filesystem;

/// A shell script that appends its arguments to `log` and exits with `code`.
fs::path fake_python(const fs::path &dir, const fs::path &log, int code)
{
  fs::create_directories(dir);
  const fs::path exe = dir / ("python_" + std::to_string(code));
  std::ofstream  f(exe);
  f << "#!/bin/sh\necho \"$@\" >> '" << log.string() << "'\nexit " << code << "\n";
  f.close();
  fs::permissions(exe, fs::perms::owner_all);
  return exe;
}

std::string read(const fs::path &path)
{
  std::ifstream      f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(PlotScripts, FoundUnderShareRelativeToTheExecutable)
{
  const fs::path dir = rve::plot_script_directory();
  EXPECT_EQ(
      dir, (rve::executable_directory() / ".." / "share" / "fedem" / "scripts").lexically_normal());
  EXPECT_EQ(dir.filename(), "scripts");
  EXPECT_TRUE(fs::is_regular_file(dir / "plot_cyclic.py")) << dir;
  EXPECT_TRUE(fs::is_regular_file(dir / "plot_envelope.py")) << dir;
}

TEST(PlotScripts, InterpreterFromOptionThenEnvironmentThenDefault)
{
  ::setenv("FEDEM_PYTHON", "/from/environment", 1);
  EXPECT_EQ(rve::python_interpreter("/from/option"), "/from/option");
  EXPECT_EQ(rve::python_interpreter(""), "/from/environment");
  ::setenv("FEDEM_PYTHON", "", 1);
  const std::string fallback = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "";
  EXPECT_EQ(rve::python_interpreter(""), fallback);
  ::unsetenv("FEDEM_PYTHON");
  EXPECT_EQ(rve::python_interpreter(""), fallback);
}

TEST(PlotScripts, RunsTheScriptWithTheInterpreter)
{
  const fs::path work = fs::absolute("plot_scripts_test");
  fs::remove_all(work);
  const fs::path log = work / "calls.txt";
  const fs::path ok  = fake_python(work, log, 0);
  const fs::path out = work / "out dir";
  fs::create_directories(out);
  EXPECT_TRUE(rve::run_plot_script("test", "plot_cyclic.py", out, ok.string()));
  const std::string calls = read(log);
  EXPECT_NE(calls.find("-c import matplotlib\n"), std::string::npos) << calls;
  EXPECT_NE(calls.find((rve::plot_script_directory() / "plot_cyclic.py").string() + ' ' +
                       out.string() + '\n'),
            std::string::npos)
      << calls;

  // The interpreter from FEDEM_PYTHON when no option is given.
  fs::remove(log);
  ::setenv("FEDEM_PYTHON", ok.c_str(), 1);
  EXPECT_TRUE(rve::run_plot_script("test", "plot_envelope.py", out));
  ::unsetenv("FEDEM_PYTHON");
  EXPECT_NE(read(log).find("plot_envelope.py"), std::string::npos);

  // A missing script is not run; an interpreter without matplotlib runs nothing else.
  fs::remove(log);
  EXPECT_FALSE(rve::run_plot_script("test", "plot_missing.py", out, ok.string()));
  EXPECT_FALSE(fs::exists(log));
  const fs::path bad = fake_python(work, log, 1);
  EXPECT_FALSE(rve::run_plot_script("test", "plot_cyclic.py", out, bad.string()));
  EXPECT_EQ(read(log), "-c import matplotlib\n");
}
} // namespace
