/// dem_demo: wall compression of a Voronoi perfect packing (MODEL.md §1–§5).
///
/// 1. Isotropic compression: the four walls of the box are force controlled at the
///    confining stress p0 (ramped over --iso-ramp, then held until the kinetic energy
///    is below --ke-tol times the elastic energy and every wall stress is within 1 % of
///    p0, or until --iso-max).
/// 2. Axial compression: top wall at constant velocity (axial strain rate --rate of the
///    isotropic height), bottom wall fixed, lateral walls at constant stress p0, up to the
///    axial strain --axial-strain.
///
/// Axes and signs (MODEL.md §0): axis 1 = y (axial), axis 2 = x (lateral); every stress,
/// strain and pressure in the outputs is compression positive. Strains are measured from
/// the unloaded box (ε1 = −ΔH/H0, εv = −ΔV/V0); the summary also gives the increments of
/// the axial phase. Quasi-static check: the largest ratio of kinetic to elastic energy and
/// the largest relative difference of the top and bottom wall stresses during the axial
/// phase are reported. Rate check of MODEL.md §4 for the defaults (20×20, seed 1, gear,
/// 2026-12-14): at --rate 0.05 the deviator σ1 − σ2 differs from the 0.1/s run by less than
/// 0.5 % of its peak over the whole 3 % of axial strain (peak 985 kPa vs 982 kPa at 1.87 % vs
/// 1.85 %), εv by less than 0.01 % strain.
///
/// Outputs in DIR: summary.json, history.csv, snapshot.svg and final_{grains,contacts}.csv
/// (end of the run), isotropic.svg and isotropic_{grains,contacts}.csv, and the PNGs of
/// scripts/plot_demo.py (found in share/fedem/scripts beside the program's bin/) when a
/// Python with matplotlib is available (--python, $FEDEM_PYTHON or /usr/bin/python3).
/// Exit codes: 0 success, 1 run-time failure (a failed step: status in summary.json),
/// 2 bad command line.

#include "apps/cli/cli.h"
#include "apps/cli/plot.h"
#include "dem/homogenization.h"
#include "dem/packing.h"
#include "dem/snapshot.h"
#include "dem/voronoi_packing.h"
#include "util/json_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace
{
using dem::Assembly;
using dem::Vec2;

/// Box dimensions from the wall positions [m].
struct Box
{
  double width = 0, height = 0;
};

Box box(const Assembly &a)
{
  return {a.wall_position(dem::box_left) + a.wall_position(dem::box_right),
          a.wall_position(dem::box_bottom) + a.wall_position(dem::box_top)};
}

/// State of the sample in thesis-style variables (compression positive, 1 = y axial).
struct Measures
{
  double time = 0;
  double eps1 = 0, eps2 = 0, epsv = 0;    ///< strains from the unloaded box
  double sigma1 = 0, sigma2 = 0;          ///< wall stresses [Pa]
  double sigma_top = 0, sigma_bottom = 0; ///< [Pa]
  double sigma1_bv = 0, sigma2_bv = 0;    ///< branch-vector stress [Pa]
  double coordination = 0, sliding = 0;
  double kinetic = 0, elastic = 0; ///< [J/m]
};

Measures measure(const Assembly &a, const Box &box0, const std::vector<int> &all, bool full)
{
  Measures  m;
  const Box b    = box(a);
  m.time         = a.time();
  m.eps1         = (box0.height - b.height) / box0.height;
  m.eps2         = (box0.width - b.width) / box0.width;
  m.epsv         = (box0.width * box0.height - b.width * b.height) / (box0.width * box0.height);
  m.sigma_top    = a.wall_load(dem::box_top) / b.width;
  m.sigma_bottom = a.wall_load(dem::box_bottom) / b.width;
  m.sigma1       = 0.5 * (m.sigma_top + m.sigma_bottom);
  m.sigma2       = 0.5 * (a.wall_load(dem::box_left) + a.wall_load(dem::box_right)) / b.height;
  m.coordination = dem::coordination_number(a);
  m.sliding      = dem::sliding_fraction(a);
  m.kinetic      = a.kinetic_energy();
  m.elastic      = dem::elastic_energy(a);
  if (full)
    {
      const dem::Mat2 s = dem::branch_vector_stress(a, all, b.width * b.height);
      m.sigma1_bv       = -s(1, 1);
      m.sigma2_bv       = -s(0, 0);
    }
  return m;
}

void write_history_row(std::ostream &f, const char *phase, const Measures &m)
{
  using util::JsonWriter;
  const double p = 0.5 * (m.sigma1 + m.sigma2), q = 0.5 * (m.sigma1 - m.sigma2);
  f << phase << ',' << JsonWriter::format_number(m.time) << ',' << JsonWriter::format_number(m.eps1)
    << ',' << JsonWriter::format_number(m.epsv) << ',' << JsonWriter::format_number(m.sigma1) << ','
    << JsonWriter::format_number(m.sigma2) << ',' << JsonWriter::format_number(p > 0 ? q / p : 0.0)
    << ',' << JsonWriter::format_number(m.coordination) << ','
    << JsonWriter::format_number(m.sliding) << ',' << JsonWriter::format_number(m.kinetic) << ','
    << JsonWriter::format_number(m.elastic) << '\n';
}

void write_stresses(util::JsonWriter &j, const std::string &name, const Measures &m)
{
  j.key(name);
  j.begin_object();
  j.field("time", m.time);
  j.field("axial_strain", m.eps1);
  j.field("lateral_strain", m.eps2);
  j.field("volumetric_strain", m.epsv);
  j.field("sigma1_walls", m.sigma1);
  j.field("sigma2_walls", m.sigma2);
  j.field("sigma_top_wall", m.sigma_top);
  j.field("sigma_bottom_wall", m.sigma_bottom);
  j.field("sigma1_branch_vector", m.sigma1_bv);
  j.field("sigma2_branch_vector", m.sigma2_bv);
  j.field("p_walls", 0.5 * (m.sigma1 + m.sigma2));
  j.field("q_walls", 0.5 * (m.sigma1 - m.sigma2));
  j.field("coordination_number", m.coordination);
  j.field("sliding_fraction", m.sliding);
  j.field("kinetic_energy", m.kinetic);
  j.field("elastic_energy", m.elastic);
  j.end_object();
}

/// Switches wall w to velocity control with normal velocity v (ds/dt) [m/s].
void set_wall_velocity(Assembly &a, int w, double v)
{
  a.wall(w).control   = dem::WallControl::velocity;
  a.wall(w).velocity  = v;
  dem::MotionState &s = a.wall_motion();
  s.inv_mass[w]       = 0;
  s.d[1][w]           = v;
  for (int k = 2; k < dem::max_derivatives; ++k)
    s.d[k][w] = 0;
}

int run(const std::vector<std::string> &args)
{
  rve::ArgumentParser p(
      "dem_demo",
      "Isotropic wall compression of a Voronoi perfect packing to p0 (force-controlled walls),\n"
      "then axial compression (top wall at constant velocity, lateral walls at p0).\n"
      "Writes DIR/summary.json, DIR/history.csv, snapshots (SVG, CSV) and, with matplotlib,\n"
      "PNG plots. Stresses and strains are compression positive; axis 1 = y (axial).");
  p.add_string("out", "output directory (created if missing)", std::string("dem_demo_out"));
  p.add_int("cells", "Voronoi lattice cells per side (N x N grains before clipping)", 20);
  p.add_uint64("seed", "seed of the Voronoi tessellation", 1);
  p.add_double("disorder", "a/l: side of the square of random seed positions", 1.0);
  p.add_double("p0", "confining pressure p0 [Pa]", 160e3);
  p.add_string("integrator", "gear, gear-3/20 or verlet", std::string("gear"));
  p.add_double("dt", "time step [s]", dem::SimulationParameters{}.time_step);
  p.add_int("steps-per-frame", "steps between rows of history.csv", 250);
  p.add_double("iso-ramp", "time of the linear ramp of the wall stresses to p0 [s]", 0.01);
  p.add_double("iso-max", "largest time of the isotropic phase (ramp included) [s]", 0.05);
  p.add_double("ke-tol", "isotropic equilibrium: kinetic / elastic energy below this", 1e-4);
  p.add_double("axial-strain", "axial strain of the axial phase (from the isotropic state)", 0.03);
  p.add_double("rate", "axial strain rate of the axial phase [1/s]", 0.1);
  rve::add_plot_options(p, "do not run the plot script plot_demo.py");
  if (!p.parse(args))
    return 0;

  const long long cells = p.get_int("cells");
  dem::check_range("cells", static_cast<double>(cells), 2, 1000);
  const long long spf = p.get_int("steps-per-frame");
  dem::check_range("steps-per-frame", static_cast<double>(spf), 1, 1e9);
  const double p0 = p.get_double("p0");
  dem::check_range("p0", p0, 0, 1e9, true, false);
  const double iso_ramp = p.get_double("iso-ramp"), iso_max = p.get_double("iso-max");
  dem::check_range("iso-ramp", iso_ramp, 0, 1e3);
  dem::check_range("iso-max", iso_max, iso_ramp, 1e3);
  const double ke_tol = p.get_double("ke-tol");
  dem::check_range("ke-tol", ke_tol, 0, 1, true, false);
  const double axial_strain = p.get_double("axial-strain");
  dem::check_range("axial-strain", axial_strain, 0, 0.5);
  const double rate = p.get_double("rate");
  dem::check_range("rate", rate, 0, 1e3, true, false);

  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = static_cast<int>(cells);
  vp.seed                 = p.get_uint64("seed");
  vp.disorder             = p.get_double("disorder");
  vp.validate();
  dem::SimulationParameters sp;
  sp.integrator = p.get_string("integrator");
  sp.time_step  = p.get_double("dt");
  sp.validate();
  dem::BoxOptions bo;
  bo.axial_stress = bo.lateral_stress = 0;
  bo.validate();

  const std::filesystem::path dir = p.get_string("out");
  std::filesystem::create_directories(dir);

  const auto wall_start = std::chrono::steady_clock::now();
  // Whole Voronoi cells tiling the box: no slivers at the walls (packing.h).
  Assembly         a    = dem::make_box_packing(dem::box_voronoi_tessellation(vp), sp, bo);
  const Box        box0 = box(a);
  const double     dt   = sp.time_step;
  std::vector<int> all(a.n_grains());
  for (int g = 0; g < a.n_grains(); ++g)
    all[g] = g;

  std::ofstream hist(dir / "history.csv");
  hist << "# dem_demo history: compression positive, axis 1 = y (axial), 2 = x; strains from "
          "the unloaded box; stresses from the wall loads [Pa]; energies [J/m]\n"
       << "phase,time,eps1,epsv,sigma1,sigma2,q_over_p,coordination,sliding_fraction,"
          "kinetic_energy,elastic_energy\n";

  dem::StepResult result;
  std::string     status     = "ok";
  auto            last_print = wall_start;
  auto            progress   = [&](const char *phase, const Measures &m, bool force) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_print < std::chrono::seconds(2))
      return;
    last_print       = now;
    const double sec = std::chrono::duration<double>(now - wall_start).count();
    std::cerr << "dem_demo: " << phase << " t = " << m.time << " s, eps1 = " << 100 * m.eps1
              << " %, sigma1 = " << m.sigma1 << " Pa, sigma2 = " << m.sigma2
              << " Pa, Z = " << m.coordination << ", " << a.step_count() << " steps, "
              << a.step_count() / std::max(sec, 1e-9) << " steps/s\n";
  };

  // Phase 1: isotropic compression with force-controlled walls.
  const long iso_ramp_steps = std::lround(iso_ramp / dt), iso_max_steps = std::lround(iso_max / dt);
  long       iso_steps     = 0;
  bool       iso_converged = false;
  Measures   m             = measure(a, box0, all, false);
  write_history_row(hist, "isotropic", m);
  while (iso_steps < iso_max_steps && result.ok())
    {
      const long n = std::min<long>(spf, iso_max_steps - iso_steps);
      for (long s = 0; s < n && result.ok(); ++s)
        {
          const double ramp =
              iso_ramp_steps > 0 ? std::min(1.0, double(iso_steps + s + 1) / iso_ramp_steps) : 1.0;
          for (int w = 0; w < 4; ++w)
            a.wall(w).target_stress = ramp * p0;
          result = a.step();
        }
      iso_steps += n;
      m = measure(a, box0, all, false);
      write_history_row(hist, "isotropic", m);
      progress("isotropic", m, false);
      if (iso_steps >= iso_ramp_steps && m.kinetic < ke_tol * m.elastic)
        {
          double    worst = 0;
          const Box b     = box(a);
          for (int w = 0; w < 4; ++w)
            {
              const double len = w < 2 ? b.width : b.height;
              worst            = std::max(worst, std::abs(a.wall_load(w) / len - p0));
            }
          if (worst < 0.01 * p0)
            {
              iso_converged = true;
              break;
            }
        }
    }
  const Measures iso            = measure(a, box0, all, true);
  const long     iso_step_count = a.step_count();
  if (!result.ok())
    status = "failed: " + result.message;
  else
    {
      dem::write_snapshot_csv(a, (dir / "isotropic").string());
      dem::SvgOptions so;
      so.title = "isotropic state, p0 = " + std::to_string(static_cast<long>(p0)) + " Pa";
      dem::write_snapshot_svg(a, (dir / "isotropic.svg").string(), so);
      progress("isotropic", iso, true);
    }

  // Phase 2: axial compression, top wall at constant velocity, lateral walls at p0.
  const Box    box_iso            = box(a);
  const double velocity           = rate * box_iso.height;
  const double t_axial            = axial_strain / rate;
  const long   axial_steps_target = std::lround(t_axial / dt);
  long         axial_steps        = 0;
  double       max_ke_ratio = 0, max_top_bottom = 0, peak_q = -1e300, peak_eps1 = 0;
  Measures     peak;
  if (result.ok())
    {
      set_wall_velocity(a, dem::box_top, -velocity);
      set_wall_velocity(a, dem::box_bottom, 0.0);
      while (axial_steps < axial_steps_target && result.ok())
        {
          const long n = std::min<long>(spf, axial_steps_target - axial_steps);
          result       = a.run(n);
          axial_steps += n;
          m = measure(a, box0, all, false);
          write_history_row(hist, "axial", m);
          progress("axial", m, false);
          if (m.elastic > 0)
            max_ke_ratio = std::max(max_ke_ratio, m.kinetic / m.elastic);
          if (m.sigma1 > 0.5 * p0)
            max_top_bottom =
                std::max(max_top_bottom, std::abs(m.sigma_top - m.sigma_bottom) / m.sigma1);
          if (m.sigma1 - m.sigma2 > peak_q)
            {
              peak_q    = m.sigma1 - m.sigma2;
              peak_eps1 = m.eps1 - iso.eps1;
              peak      = m;
            }
        }
      if (!result.ok())
        status = "failed: " + result.message;
    }
  hist.close();

  const Measures fin = measure(a, box0, all, true);
  const double   wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  progress(result.ok() ? "done" : "failed", fin, true);
  dem::write_snapshot_csv(a, (dir / "final").string());
  {
    dem::SvgOptions so;
    so.title = "end of the axial phase, eps1 = " + std::to_string(100 * (fin.eps1 - iso.eps1)) +
               " % from the isotropic state";
    dem::write_snapshot_svg(a, (dir / "snapshot.svg").string(), so);
  }

  {
    std::ofstream    f(dir / "summary.json");
    util::JsonWriter j(f);
    j.begin_object();
    j.field("program", "dem_demo");
    j.field("sign_convention",
            "compression positive; axis 1 = y (axial), axis 2 = x (lateral); strains from the "
            "unloaded box unless named *_from_isotropic");
    j.key("parameters");
    j.begin_object();
    j.field("cells", static_cast<long>(cells));
    j.field("seed", static_cast<unsigned long long>(vp.seed));
    j.field("disorder", vp.disorder);
    j.field("cell_size", vp.cell_size);
    j.field("p0", p0);
    j.field("integrator", sp.integrator);
    j.field("time_step", dt);
    j.field("normal_stiffness", sp.contact.normal_stiffness);
    j.field("tangential_stiffness", sp.contact.tangential_stiffness);
    j.field("friction", sp.contact.friction);
    j.field("normal_damping", sp.contact.normal_damping);
    j.field("tangential_damping", sp.contact.tangential_damping);
    j.field("wall_damping", sp.wall_damping);
    j.field("density", sp.density);
    j.field("iso_ramp", iso_ramp);
    j.field("iso_max", iso_max);
    j.field("ke_tol", ke_tol);
    j.field("axial_strain", axial_strain);
    j.field("axial_strain_rate", rate);
    j.field("top_wall_velocity", velocity);
    j.field("steps_per_frame", static_cast<long>(spf));
    j.end_object();
    j.field("n_grains", a.n_grains());
    j.field("steps", a.step_count());
    j.field("isotropic_steps", iso_step_count);
    j.field("axial_steps", a.step_count() - iso_step_count);
    j.field("wall_time", wall_time);
    j.field("steps_per_second", a.step_count() / wall_time);
    j.field("isotropic_converged", iso_converged);
    write_stresses(j, "isotropic", iso);
    write_stresses(j, "final", fin);
    j.field("axial_strain_from_isotropic", fin.eps1 - iso.eps1);
    j.field("volumetric_strain_from_isotropic", fin.epsv - iso.epsv);
    j.field("peak_deviator", peak_q > -1e300 ? peak_q : 0.0);
    j.field("peak_deviator_axial_strain_from_isotropic", peak_eps1);
    j.field("peak_q_over_p",
            peak.sigma1 + peak.sigma2 > 0
                ? (peak.sigma1 - peak.sigma2) / (peak.sigma1 + peak.sigma2)
                : 0.0);
    j.key("quasi_static_check");
    j.begin_object();
    j.field("max_kinetic_over_elastic_energy", max_ke_ratio);
    j.field("max_top_bottom_stress_difference_over_sigma1", max_top_bottom);
    j.field("inertial_number", rate * vp.cell_size * std::sqrt(sp.density / p0));
    j.end_object();
    j.field("status", status);
    j.end_object();
    f << '\n';
  }

  if (!p.get_flag("no-plot"))
    rve::run_plot_script("dem_demo", "plot_demo.py", dir, p.get_string("python"));
  return result.ok() ? 0 : 1;
}
} // namespace

int main(int argc, char **argv)
{
  try
    {
      return run(std::vector<std::string>(argv + 1, argv + argc));
    }
  catch (const rve::UsageError &e)
    {
      std::cerr << "dem_demo: " << e.what() << " (see 'dem_demo --help')\n";
      return rve::exit_usage;
    }
  catch (const dem::ParameterError &e)
    {
      std::cerr << "dem_demo: " << e.what() << '\n';
      return rve::exit_usage;
    }
  catch (const std::exception &e)
    {
      std::cerr << "dem_demo: error: " << e.what() << '\n';
      return 1;
    }
}
