#include "compare_tangents.h"

#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "studies/compare_tangents.h"

#include <filesystem>
#include <iostream>

namespace fedem
{
namespace
{
using rve::UsageError;
const char *const program = "fedem compare-tangents";

/// Whether option --`name` appears on the command line (as "--name" or "--name=value").
bool given(const std::vector<std::string> &args, const std::string &name)
{
  for (const std::string &a : args)
    if (a == "--" + name || a.rfind("--" + name + "=", 0) == 0)
      return true;
  return false;
}

/// Throws UsageError("argument --name = value: allowed ...") unless lo <= value <= hi.
template <class T> T in_range(const char *name, T value, T lo, T hi, const std::string &allowed)
{
  if (!(value >= lo && value <= hi))
    throw UsageError(std::string("argument --") + name + " = " + std::to_string(value) +
                     ": allowed " + allowed);
  return value;
}

void declare(rve::ArgumentParser &p)
{
  p.add_int("cells", "grains along each side of the RVE", 5);
  p.add_uint64("seed", "seed of the Voronoi tessellation", 1);
  p.add_double("shrink",
               "grain shrink factor of the preparation (0.6: the coupling's periodic route; 1: "
               "the perfect packing of `rve envelope`, so that its fits belong to the same "
               "sample)",
               0.6);
  p.add_double("p0", "confining pressure of the preparation [Pa]", 160e3);
  p.add_string("strain", "total strain 'exx,eyy,gxy' applied before the comparison", "");
  p.add_string("checkpoint",
               "HDF5 checkpoint of `fedem run` with DEM RVE states (excludes --cells, --seed, "
               "--p0, --strain)",
               "");
  p.add_optional_int("point", "quadrature point K of --checkpoint (global numbering)");
  p.add_string("envelope", "directory of `rve envelope` on the same sample (fits.csv)", "");
  p.add_int("directions", "loading directions in the (dp, dq) plane", 36);
  p.add_double("probe-size", "probe size h of the probe tangents [-]", 1e-5);
  p.add_double("fe-strain", "axial strain of the FE problem [-]", 2.5e-4);
  p.add_int("fe-steps", "load steps of the FE problem", 1);
  p.add_flag("no-fe", "skip the FE problem (no Newton iterations)");
  rve::add_plot_options(p, "do not run the plot script plot_tangents.py");
  p.add_string("out", "output directory (created if missing)", std::string("compare_tangents"));
}

studies::CompareTangentsSettings settings(const rve::ArgumentParser      &p,
                                          const std::vector<std::string> &args)
{
  studies::CompareTangentsSettings s;
  s.checkpoint = p.get_string("checkpoint");
  if (!s.checkpoint.empty())
    {
      for (const char *excluded : {"cells", "seed", "p0", "strain", "shrink"})
        if (given(args, excluded))
          throw UsageError(std::string("argument --") + excluded +
                           ": not allowed with --checkpoint (the state comes from the "
                           "checkpoint)");
      if (!p.has("point"))
        throw UsageError("argument --point: required with --checkpoint");
      s.point = p.get_int("point");
    }
  else if (p.has("point"))
    throw UsageError("argument --point: only with --checkpoint");
  s.cells  = static_cast<int>(in_range("cells", p.get_int("cells"), 3LL, 100LL, "3 to 100"));
  s.seed   = p.get_uint64("seed");
  s.p0     = in_range("p0", p.get_double("p0"), 1e-300, 1e9, "(0, 1e9] Pa");
  s.shrink = in_range("shrink", p.get_double("shrink"), 1e-300, 1.0, "(0, 1]");
  s.directions =
      static_cast<int>(in_range("directions", p.get_int("directions"), 4LL, 3600LL, "4 to 3600"));
  s.fe_strain = in_range("fe-strain", p.get_double("fe-strain"), 1e-300, 0.05, "(0, 0.05]");
  s.fe_steps =
      static_cast<unsigned>(in_range("fe-steps", p.get_int("fe-steps"), 1LL, 100LL, "1 to 100"));
  s.run_fe            = !p.get_flag("no-fe");
  s.update.probe_size = p.get_double("probe-size");
  try
    {
      s.update.validate();
    }
  catch (const dem::ParameterError &e)
    {
      throw UsageError(std::string("argument --probe-size: ") + e.what());
    }
  if (!p.get_string("strain").empty())
    {
      const std::vector<double> e = rve::parse_double_list("--strain", p.get_string("strain"));
      if (e.size() != 3)
        throw UsageError("argument --strain = '" + p.get_string("strain") +
                         "': expected three numbers exx,eyy,gxy");
      s.strain = dem::Voigt3(e[0], e[1], e[2]);
      if (s.strain->cwiseAbs().maxCoeff() > 0.05)
        throw UsageError("argument --strain: components beyond 0.05 are not small strains");
    }
  if (!p.get_string("envelope").empty())
    {
      const std::filesystem::path f = std::filesystem::path(p.get_string("envelope")) / "fits.csv";
      if (!std::filesystem::exists(f))
        throw UsageError("argument --envelope: " + f.string() + " does not exist");
      try
        {
          s.fits = rve::read_envelope_fits(f.string());
        }
      catch (const std::runtime_error &e)
        {
          throw UsageError(std::string("argument --envelope: ") + e.what());
        }
    }
  s.progress = [](const std::string &line) { std::cerr << program << ": " << line << '\n'; };
  return s;
}
} // namespace

int compare_tangents_command(const std::vector<std::string> &args)
{
  try
    {
      rve::ArgumentParser p(
          program,
          "At one periodic RVE state (a sample prepared by the periodic route of MODEL.md §5,\n"
          "optionally strained first, or with --checkpoint FILE --point K the committed RVE of\n"
          "quadrature point K of a `fedem run` checkpoint), computes the probe, condensed and "
          "elastic (mu = inf)\n"
          "tangents of MODEL.md §9, compares them with each other and, with --envelope, with\n"
          "the fitted elasto-plastic and hypoplastic laws of `rve envelope` (DIR/fits.csv),\n"
          "per loading direction in the (dp, dq) plane; and counts the Newton iterations each\n"
          "tangent needs in one Q1 element of a biaxial test. Writes OUT/summary.json,\n"
          "OUT/direction_response.csv and, with matplotlib, OUT/tangents.png. Voigt order\n"
          "(xx, yy, xy), tension positive; thesis quantities compression positive, 1 = y.\n"
          "Points K are numbered as in the run's per-point output (points_*.vtu, points.h5):\n"
          "rank-major, cell order within a rank, quadrature order within a cell.");
      declare(p);
      if (!p.parse(args))
        return 0;
      const studies::CompareTangentsSettings s   = settings(p, args);
      const std::filesystem::path            dir = p.get_string("out");
      std::filesystem::create_directories(dir);

      studies::CompareTangentsResult r;
      try
        {
          r = studies::compare_tangents(s);
        }
      catch (const studies::SettingError &e)
        {
          const std::string sep = e.what()[0] == '=' ? " " : ": ";
          throw UsageError("argument --" + e.setting + sep + e.what());
        }
      catch (const studies::StudyError &e)
        {
          std::cerr << program << ": " << e.what() << '\n';
          return 1;
        }
      studies::write_compare_tangents(r, dir);

      std::cerr << program << ": condensed vs probe "
                << dem::relative_frobenius_difference(r.condensed, r.probe)
                << ", condensed (mu = inf) vs elastic "
                << dem::relative_frobenius_difference(r.condensed_elastic, r.elastic);
      for (const auto &[name, rec] : r.newton)
        std::cerr << "; " << name << " " << rec.total() << " Newton iterations";
      std::cerr << '\n' << program << ": wrote " << (dir / "summary.json").string() << '\n';
      if (!p.get_flag("no-plot"))
        rve::run_plot_script(program, "plot_tangents.py", dir, p.get_string("python"));
      for (const auto &[name, rec] : r.newton)
        if (!rec.ok)
          {
            std::cerr << program << ": FE problem with " << name << ": " << rec.status << '\n';
            return 1;
          }
      return 0;
    }
  catch (const UsageError &e)
    {
      std::cerr << program << ": " << e.what() << '\n';
      return rve::exit_usage;
    }
}
} // namespace fedem
