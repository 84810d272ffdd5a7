/// dem_bench: speed figures of the polygon DEM core (PERFORMANCE.md), printed as one JSON
/// document on stdout (and to --out FILE). Never a test: it reports numbers only.
///
/// (a) step cost: 30×30 Voronoi perfect packing in four force-controlled walls at 160 kPa,
///     ramped and settled first so that contacts exist; ns per contact-step and steps/s
///     of Gear and Verlet, median of the repetitions, ratio Verlet/Gear.
/// (b) narrow phase: ns per overlapping pair of intersect_convex on the contact pairs of
///     that packing and on random 5–7-gon pairs, against a naive Sutherland–Hodgman
///     (area and centroid only) written here as the anchor of PERFORMANCE.md.
/// (c) critical time step of gear, gear-3/20 and verlet in units of ts = √(ρℓ²/kn):
///     bisection on dt/ts over runs of a compressed 10×10 packing between fixed walls,
///     with random grain velocities added (kinetic energy = 20 % of the elastic energy);
///     "bounded" = no failed step and the total (kinetic + elastic) energy never above
///     twice its initial value over 400 ts. Done with the default damping and undamped.
///
/// usage: dem_bench [--quick] [--skip-critical-step] [--reps N] [--out FILE]

#include "dem/homogenization.h"
#include "dem/packing.h"
#include "dem/polygon.h"
#include "dem/polygon_intersection.h"
#include "dem/time_step_limit.h"
#include "dem/voronoi_packing.h"
#include "util/json_writer.h"
#include "util/resources.h"

#include "bench_common.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace
{
using dem::Assembly;
using dem::Vec2;
using util::thread_cpu_seconds;
using namespace bench;

/// Perfect packing of an n×n box tessellation (a = ℓ, seed 1; whole cells, no slivers).
Assembly box_packing(int n, const dem::SimulationParameters &sp)
{
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = n;
  dem::BoxOptions bo;
  bo.axial_stress = bo.lateral_stress = 0;
  return dem::make_box_packing(dem::box_voronoi_tessellation(vp), sp, bo);
}

/// Ramps the wall stresses to p0 over `ramp` steps, then holds them for `hold` steps.
void compress(Assembly &a, double p0, long ramp, long hold)
{
  const dem::StepResult r = dem::ramp_wall_stresses(a, p0, ramp, hold);
  if (!r.ok())
    throw std::runtime_error("compression failed: " + r.message);
}

// ---------------------------------------------------------------------------------------
// (a) step cost

struct StepTiming
{
  double seconds       = 0; ///< CPU time of the stepping thread
  double wall_seconds  = 0;
  double mean_contacts = 0;
};

StepTiming time_steps(const Assembly    &base,
                      const std::string &integrator,
                      long               steps,
                      int                threads = 1,
                      const std::string &clip    = "sutherland-hodgman")
{
  Assembly                  a  = base;
  dem::SimulationParameters sp = a.parameters();
  sp.integrator                = integrator;
  sp.clip                      = clip;
  a.set_parameters(sp);
  a.set_threads(threads);
  double       contacts = 0;
  const auto   t0       = Clock::now();
  const double c0       = thread_cpu_seconds();
  for (long s = 0; s < steps; ++s)
    {
      const dem::StepResult r = a.step();
      if (!r.ok())
        throw std::runtime_error(integrator + " step failed: " + r.message);
      contacts += a.contacts().size();
    }
  return {thread_cpu_seconds() - c0, seconds_since(t0), contacts / steps};
}

// ---------------------------------------------------------------------------------------
// (b) narrow phase

struct PolygonPair
{
  std::vector<Vec2> a, b;
};

/// Naive Sutherland–Hodgman clipping of A by the half-planes of B: area and centroid of
/// the overlap only (no edge labels, no crossings). Returns the area [m²].
double naive_overlap(const Vec2 *a, int na, const Vec2 *b, int nb, Vec2 &centroid)
{
  Vec2 buf[2][dem::max_overlap_vertices];
  int  n = na, cur = 0;
  for (int i = 0; i < na; ++i)
    buf[0][i] = a[i];
  for (int k = 0; k < nb && n > 0; ++k)
    {
      const Vec2  e0 = b[k], edge = b[(k + 1) % nb] - e0;
      const Vec2 *in  = buf[cur];
      Vec2       *out = buf[1 - cur];
      int         m   = 0;
      Vec2        s   = in[n - 1];
      double      ds  = dem::cross(edge, s - e0);
      for (int i = 0; i < n; ++i)
        {
          const Vec2   p  = in[i];
          const double dp = dem::cross(edge, p - e0);
          if (dp >= 0)
            {
              if (ds < 0)
                out[m++] = s + (p - s) * (ds / (ds - dp));
              out[m++] = p;
            }
          else if (ds >= 0)
            out[m++] = s + (p - s) * (ds / (ds - dp));
          s  = p;
          ds = dp;
        }
      n   = m;
      cur = 1 - cur;
    }
  if (n < 3)
    return 0;
  const Vec2 *p  = buf[cur];
  double      a2 = 0, cx = 0, cy = 0;
  for (int i = 1; i + 1 < n; ++i)
    {
      const Vec2   u = p[i] - p[0], w = p[i + 1] - p[0];
      const double c = dem::cross(u, w);
      a2 += c;
      cx += (u.x() + w.x()) * c;
      cy += (u.y() + w.y()) * c;
    }
  if (!(a2 > 0))
    return 0;
  centroid = p[0] + Vec2(cx, cy) / (3 * a2);
  return 0.5 * a2;
}

/// Random convex n-gon, 5 ≤ n ≤ 7, with vertices on a circle of radius 0.8–1.2 around c.
std::vector<Vec2> random_polygon(std::mt19937_64 &rng, const Vec2 &c)
{
  std::uniform_real_distribution<double> u(0, 1);
  const int                              n = 5 + static_cast<int>(u(rng) * 3);
  const double                           r = 0.8 + 0.4 * u(rng);
  std::vector<double>                    ang(n);
  for (;;)
    {
      for (double &x : ang)
        x = 2 * M_PI * u(rng);
      std::sort(ang.begin(), ang.end());
      double gap = 2 * M_PI - ang.back() + ang.front();
      for (int i = 1; i < n; ++i)
        gap = std::max(gap, ang[i] - ang[i - 1]);
      if (gap < 0.75 * M_PI)
        break;
    }
  std::vector<Vec2> p(n);
  for (int i = 0; i < n; ++i)
    p[i] = c + r * Vec2(std::cos(ang[i]), std::sin(ang[i]));
  return p;
}

std::vector<PolygonPair> random_pairs(int count)
{
  std::mt19937_64                        rng(12345);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<PolygonPair>               pairs;
  while (static_cast<int>(pairs.size()) < count)
    {
      PolygonPair p{random_polygon(rng, Vec2::Zero()),
                    random_polygon(rng, Vec2(1.5 * u(rng), 1.5 * u(rng)))};
      Vec2        c;
      if (dem::is_convex_ccw(p.a.data(), static_cast<int>(p.a.size())) &&
          dem::is_convex_ccw(p.b.data(), static_cast<int>(p.b.size())) &&
          naive_overlap(p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), c) > 0)
        pairs.push_back(std::move(p));
    }
  return pairs;
}

struct NarrowPhaseTiming
{
  double ns_intersect = 0, ns_full = 0, ns_naive = 0, ns_walk = 0;
  /// largest |walk − full| of area, centroid and contact line, relative as below
  double max_walk_full_difference = 0;
  /// largest |fast − full| of area, centroid and contact line over the pairs, relative
  /// to the area, √area and |contact line| (0: bit-identical)
  double max_fast_full_difference     = 0;
  double max_relative_area_difference = 0;
  double max_centroid_difference      = 0; ///< relative to √(overlap area)
};

NarrowPhaseTiming time_narrow_phase(const std::vector<PolygonPair> &pairs, long calls, int reps)
{
  NarrowPhaseTiming  t;
  dem::ConvexOverlap ov;
  for (const PolygonPair &p : pairs)
    {
      Vec2         c;
      const double an = naive_overlap(p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), c);
      dem::ConvexOverlap full;
      dem::intersect_convex_full(p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), full);
      dem::intersect_convex(p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), ov);
      const double       sa = std::sqrt(full.area), lc = full.contact_line.norm();
      dem::ConvexOverlap walk;
      dem::intersect_convex_walk(p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), walk);
      t.max_walk_full_difference =
          std::max({t.max_walk_full_difference,
                    std::abs(walk.area - full.area) / full.area,
                    (walk.centroid - full.centroid).norm() / sa,
                    lc > 0 ? (walk.contact_line - full.contact_line).norm() / lc : 0.0});
      t.max_fast_full_difference =
          std::max({t.max_fast_full_difference,
                    std::abs(ov.area - full.area) / full.area,
                    (ov.centroid - full.centroid).norm() / sa,
                    lc > 0 ? (ov.contact_line - full.contact_line).norm() / lc : 0.0});
      t.max_relative_area_difference =
          std::max(t.max_relative_area_difference, std::abs(ov.area - an) / an);
      t.max_centroid_difference =
          std::max(t.max_centroid_difference, (ov.centroid - c).norm() / std::sqrt(an));
    }
  const long          sweeps = std::max<long>(1, calls / static_cast<long>(pairs.size()));
  const double        n      = double(sweeps) * pairs.size();
  std::vector<double> ti, tf, tn, tw;
  volatile double     sink = 0;
  for (int r = 0; r < reps; ++r)
    {
      double t0 = thread_cpu_seconds();
      double s  = 0;
      for (long k = 0; k < sweeps; ++k)
        for (const PolygonPair &p : pairs)
          {
            dem::intersect_convex(p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), ov);
            s += ov.area;
          }
      ti.push_back(1e9 * (thread_cpu_seconds() - t0) / n);
      t0 = thread_cpu_seconds();
      for (long k = 0; k < sweeps; ++k)
        for (const PolygonPair &p : pairs)
          {
            dem::intersect_convex_full(
                p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), ov);
            s += ov.area;
          }
      tf.push_back(1e9 * (thread_cpu_seconds() - t0) / n);
      t0 = thread_cpu_seconds();
      for (long k = 0; k < sweeps; ++k)
        for (const PolygonPair &p : pairs)
          {
            Vec2 c;
            s += naive_overlap(p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), c);
          }
      tn.push_back(1e9 * (thread_cpu_seconds() - t0) / n);
      t0 = thread_cpu_seconds();
      for (long k = 0; k < sweeps; ++k)
        for (const PolygonPair &p : pairs)
          {
            dem::intersect_convex_walk(
                p.a.data(), int(p.a.size()), p.b.data(), int(p.b.size()), ov);
            s += ov.area;
          }
      tw.push_back(1e9 * (thread_cpu_seconds() - t0) / n);
      sink = sink + s;
    }
  t.ns_intersect = median(ti);
  t.ns_full      = median(tf);
  t.ns_naive     = median(tn);
  t.ns_walk      = median(tw);
  return t;
}

// ---------------------------------------------------------------------------------------
// (c) critical time step

struct CriticalStep
{
  double dt_over_ts = 0; ///< largest bounded dt found (lower end of the bracket)
  double upper      = 0; ///< smallest unbounded dt found
};

/// Bisection of dem/time_step_limit.h on dt/ts in [0.02, 4].
CriticalStep critical_step(const Assembly    &base,
                           const std::string &integrator,
                           bool               damped,
                           double             ts,
                           double             duration,
                           int                iterations)
{
  dem::TimeStepRunSettings settings;
  settings.integrator = integrator;
  settings.damped     = damped;
  settings.duration   = duration;
  const dem::CriticalTimeStep c =
      dem::bisect_critical_time_step(base, settings, 0.02 * ts, 4.0 * ts, iterations);
  return {c.lower / ts, c.upper / ts};
}

int usage_error(const std::string &msg)
{
  std::cerr << "dem_bench: " << msg
            << "\nusage: dem_bench [--quick] [--skip-critical-step] [--reps N] [--out FILE]\n";
  return 2;
}

int run(int argc, char **argv)
{
  bool        quick = false, skip_critical = false;
  int         reps = 5;
  std::string out_file;
  for (int i = 1; i < argc; ++i)
    {
      const std::string arg = argv[i];
      if (arg == "--quick")
        quick = true;
      else if (arg == "--skip-critical-step")
        skip_critical = true;
      else if (arg == "--reps" || arg == "--out")
        {
          if (i + 1 >= argc)
            return usage_error("option '" + arg + "' needs a value");
          const std::string v = argv[++i];
          if (arg == "--out")
            out_file = v;
          else
            {
              std::size_t pos = 0;
              try
                {
                  reps = std::stoi(v, &pos);
                }
              catch (const std::exception &)
                {
                  pos = 0;
                }
              if (pos != v.size() || reps < 1 || reps > 1000)
                return usage_error("option '--reps' expects an integer in [1, 1000], got '" + v +
                                   "'");
            }
        }
      else if (arg == "--help" || arg == "-h")
        {
          std::cout << "usage: dem_bench [--quick] [--skip-critical-step] [--reps N] [--out FILE]\n"
                       "Prints the DEM core speed figures of PERFORMANCE.md as JSON.\n";
          return 0;
        }
      else
        return usage_error("unknown argument '" + arg + "'");
    }
  if (quick && reps == 5)
    reps = 3;

  const std::string         load_start = load_average();
  const auto                t_start    = Clock::now();
  dem::SimulationParameters sp;
  const double              p0 = 160e3;

  // (a) step cost.
  Assembly a30 = box_packing(30, sp);
  compress(a30, p0, quick ? 500 : 2000, quick ? 500 : 2000);
  const long          steps = quick ? 100 : 1000;
  std::vector<double> gear_s, verlet_s, gear_c, verlet_c, gear_w, verlet_w;
  for (int r = 0; r < reps; ++r)
    for (int k = 0; k < 2; ++k)
      {
        const bool       gear_first = r % 2 == 0;
        const bool       is_gear    = (k == 0) == gear_first;
        const StepTiming t          = time_steps(a30, is_gear ? "gear" : "verlet", steps);
        (is_gear ? gear_s : verlet_s).push_back(t.seconds);
        (is_gear ? gear_w : verlet_w).push_back(t.wall_seconds);
        (is_gear ? gear_c : verlet_c).push_back(t.mean_contacts);
      }
  const double gear_time = median(gear_s), verlet_time = median(verlet_s);
  const double contacts = median(gear_c);

  // The walk clip (SimulationParameters::clip = walk) in the same steps, interleaved with
  // the default clip: Gear and Verlet.
  std::vector<double> gear_walk_s, verlet_walk_s, gear_sh_s, verlet_sh_s;
  for (int r = 0; r < reps; ++r)
    for (const char *integrator : {"gear", "verlet"})
      for (int k = 0; k < 2; ++k)
        {
          const bool       walk = (k == 0) == (r % 2 == 0);
          const StepTiming t =
              time_steps(a30, integrator, steps, 1, walk ? "walk" : "sutherland-hodgman");
          const bool gear = std::string(integrator) == "gear";
          (walk ? (gear ? gear_walk_s : verlet_walk_s) : (gear ? gear_sh_s : verlet_sh_s))
              .push_back(t.seconds);
        }

  // Threads of the contact loop: wall time of Gear steps with 1 and 2 threads, interleaved.
  const int           max_threads = 2;
  std::vector<double> wall_1, wall_n;
  for (int r = 0; r < reps; ++r)
    for (int k = 0; k < 2; ++k)
      {
        const bool       one = (k == 0) == (r % 2 == 0);
        const StepTiming t   = time_steps(a30, "gear", steps, one ? 1 : max_threads);
        (one ? wall_1 : wall_n).push_back(t.wall_seconds);
      }

  // (b) narrow phase.
  std::vector<PolygonPair> packing_pairs;
  for (const dem::Contact &c : a30.contacts())
    packing_pairs.push_back({a30.vertices(c.key.i), a30.vertices(c.key.j)});
  const long              calls   = quick ? 200000 : 3000000;
  const NarrowPhaseTiming np_pack = time_narrow_phase(packing_pairs, calls, reps);
  const NarrowPhaseTiming np_rand = time_narrow_phase(random_pairs(1000), calls, reps);

  // (c) critical time step.
  Assembly a10 = box_packing(10, sp);
  if (!skip_critical)
    compress(a10, p0, 2000, 4000);
  dem::fix_walls(a10);
  const double ts            = std::sqrt(sp.density * 1e-4 / sp.contact.normal_stiffness);
  const double duration      = (quick ? 100 : 400) * ts;
  const int    iterations    = quick ? 5 : 12;
  const char  *integrators[] = {"gear", "gear-3/20", "verlet"};

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", "dem_bench");
  j.field("quick", quick);
  j.key("machine");
  j.begin_object();
  j.field("nproc", static_cast<unsigned>(std::thread::hardware_concurrency()));
  j.field("cpu_model", cpu_model());
  j.field("load_average_start", load_start);
  j.end_object();
  j.field("date", utc_now());
  j.field("build_type", build_type());
  j.field("repetitions", reps);

  j.key("step_cost");
  j.begin_object();
  j.field("packing", "30x30 Voronoi perfect packing tiling the box, a = l, seed 1");
  j.field("loading", "4 force-controlled walls at 160 kPa (ramp + hold before timing)");
  j.field("n_grains", a30.n_grains());
  j.field("time_step", sp.time_step);
  j.field("steps_per_repetition", steps);
  j.field("mean_contacts", contacts);
  j.field("wall_contacts", static_cast<unsigned long>(a30.wall_contacts().size()));
  j.field("candidate_pairs", static_cast<unsigned long>(a30.state().neighbor_candidates.size()));
  for (int k = 0; k < 2; ++k)
    {
      const double t = k == 0 ? gear_time : verlet_time;
      const double c = median(k == 0 ? gear_c : verlet_c);
      j.key(k == 0 ? "gear" : "verlet");
      j.begin_object();
      j.field("ns_per_contact_step", 1e9 * t / (steps * c));
      j.field("us_per_step", 1e6 * t / steps);
      j.field("steps_per_second", steps / t);
      j.field("wall_us_per_step", 1e6 * median(k == 0 ? gear_w : verlet_w) / steps);
      j.end_object();
    }
  j.field("ratio_verlet_over_gear_time", verlet_time / gear_time);
  j.key("walk_clip");
  j.begin_object();
  j.field("gear_ns_per_contact_step", 1e9 * median(gear_walk_s) / (steps * contacts));
  j.field("verlet_ns_per_contact_step", 1e9 * median(verlet_walk_s) / (steps * contacts));
  j.field("ratio_gear_walk_over_sutherland_hodgman", median(gear_walk_s) / median(gear_sh_s));
  j.field("ratio_verlet_walk_over_sutherland_hodgman", median(verlet_walk_s) / median(verlet_sh_s));
  j.end_object();
  j.key("threads");
  j.begin_object();
  j.field("threads", max_threads);
  j.field("gear_wall_us_per_step_1_thread", 1e6 * median(wall_1) / steps);
  j.field("gear_wall_us_per_step_n_threads", 1e6 * median(wall_n) / steps);
  j.field("speedup_wall", median(wall_1) / median(wall_n));
  j.end_object();
  j.end_object();

  j.key("narrow_phase");
  j.begin_object();
  for (int k = 0; k < 2; ++k)
    {
      const NarrowPhaseTiming &t = k == 0 ? np_pack : np_rand;
      j.key(k == 0 ? "packing_pairs" : "random_5_7_gons");
      j.begin_object();
      j.field("n_pairs", static_cast<unsigned long>(k == 0 ? packing_pairs.size() : 1000));
      j.field("ns_per_pair_intersect_convex", t.ns_intersect);
      j.field("ns_per_pair_intersect_convex_full", t.ns_full);
      j.field("ns_per_pair_naive_sutherland_hodgman", t.ns_naive);
      j.field("ratio_intersect_over_naive", t.ns_intersect / t.ns_naive);
      j.field("ratio_intersect_over_full", t.ns_intersect / t.ns_full);
      j.field("ns_per_pair_intersect_convex_walk", t.ns_walk);
      j.field("ratio_walk_over_intersect", t.ns_walk / t.ns_intersect);
      j.field("ratio_walk_over_naive", t.ns_walk / t.ns_naive);
      j.field("max_relative_walk_full_difference", t.max_walk_full_difference);
      j.field("max_relative_fast_full_difference", t.max_fast_full_difference);
      j.field("max_relative_area_difference", t.max_relative_area_difference);
      j.field("max_centroid_difference_over_sqrt_area", t.max_centroid_difference);
      j.end_object();
    }
  j.field("packing_pairs_share_of_gear_step",
          1e-9 * np_pack.ns_intersect * contacts / (gear_time / steps));
  j.end_object();

  j.key("critical_time_step");
  j.begin_object();
  j.field("skipped", skip_critical);
  j.field("ts", ts);
  j.field("packing",
          "10x10 box packing compressed to 160 kPa, then walls fixed; random grain velocities "
          "with kinetic energy 0.2 x elastic energy");
  j.field("criterion", "no failed step and kinetic + elastic energy <= 2 x initial over the run");
  j.field("run_time_over_ts", duration / ts);
  j.field("bisection_iterations", iterations);
  j.field("n_grains", a10.n_grains());
  for (int d = 0; d < 2 && !skip_critical; ++d)
    {
      j.key(d == 0 ? "default_damping" : "undamped");
      j.begin_object();
      for (const char *name : integrators)
        {
          const CriticalStep c = critical_step(a10, name, d == 0, ts, duration, iterations);
          j.key(name);
          j.begin_object();
          j.field("dt_over_ts_bounded", c.dt_over_ts);
          j.field("dt_over_ts_unbounded", c.upper);
          j.end_object();
        }
      j.end_object();
    }
  j.end_object();
  j.field("load_average_end", load_average());
  j.field("bench_wall_time", seconds_since(t_start));
  j.end_object();
  json << '\n';

  std::cout << json.str();
  if (!out_file.empty())
    {
      std::ofstream f(out_file);
      f << json.str();
      if (!f)
        {
          std::cerr << "dem_bench: cannot write '" << out_file << "'\n";
          return 1;
        }
    }
  return 0;
}
} // namespace

int main(int argc, char **argv)
{
  try
    {
      return run(argc, argv);
    }
  catch (const std::exception &e)
    {
      std::cerr << "dem_bench: error: " << e.what() << '\n';
      return 1;
    }
}
