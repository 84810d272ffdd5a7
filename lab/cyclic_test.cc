#include "cyclic_test.h"

#include "dem/contour_strain.h"
#include "dem/homogenization.h"
#include "dem/packing.h"
#include "dem/rve_selection.h"
#include "dem/sample_preparation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rve
{
void CyclicTestParameters::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  dem::check_range("cells", cells, 3, 1000);
  dem::check_range("p0", p0, 0, 1e10, true, false);
  dem::check_range("amplitude", amplitude, 0, 1, true, false);
  dem::check_range("t0", t0, 0, 100, true, false);
  dem::check_range("cycles", cycles, 1, 1e7);
  dem::check_range("friction", friction, 0, inf);
  dem::check_range("rve_radius", rve_radius, 0, 1e3, true, false);
  dem::check_range("records_per_cycle", records_per_cycle, 2, 1e4);
  dem::check_range("prep_cycle_time", prep_cycle_time, 0, 100, true, false);
  dem::check_range("prep_cycles", prep_cycles, 0, 1e6);
  dem::check_range("ramp_time", ramp_time, 0, 100);
  dem::check_range("settle_time", settle_time, 0, 100);
  dem::check_range("time_step", time_step, 0, 1e-4, true, false);
  if (integrator != "gear" && integrator != "gear-3/20" && integrator != "verlet")
    throw dem::ParameterError("integrator = '" + integrator +
                              "' is not one of: gear, gear-3/20, verlet");
  if (clip != "sutherland-hodgman" && clip != "walk")
    throw dem::ParameterError("clip = '" + clip + "' is not one of: sutherland-hodgman, walk");
}

double cyclic_lateral_stress(double p0, double delta_sigma, double t0, double t)
{
  return p0 + 0.5 * delta_sigma * (1 - std::cos(M_PI * t / t0));
}

namespace
{
double seconds_since(std::chrono::steady_clock::time_point t)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void set_wall_stresses(dem::Assembly &a, double axial, double lateral)
{
  a.wall(dem::box_bottom).target_stress = a.wall(dem::box_top).target_stress = axial;
  a.wall(dem::box_left).target_stress = a.wall(dem::box_right).target_stress = lateral;
}

/// Sorted keys of the grain–grain contacts.
std::vector<dem::CandidatePair> contact_keys(const dem::Assembly &a)
{
  std::vector<dem::CandidatePair> k;
  k.reserve(a.contacts().size());
  for (const dem::Contact &c : a.contacts())
    k.push_back(c.key);
  std::sort(k.begin(), k.end());
  return k;
}

/// Number of keys of the sorted list x that are not in the sorted list y.
int count_missing(const std::vector<dem::CandidatePair> &x,
                  const std::vector<dem::CandidatePair> &y)
{
  int         n = 0;
  std::size_t j = 0;
  for (const dem::CandidatePair &k : x)
    {
      while (j < y.size() && y[j] < k)
        ++j;
      n += !(j < y.size() && y[j] == k);
    }
  return n;
}

dem::Vec2 frame_centre(const dem::Assembly &a)
{
  return dem::Vec2(0.5 * (a.wall_position(dem::box_right) - a.wall_position(dem::box_left)),
                   0.5 * (a.wall_position(dem::box_top) - a.wall_position(dem::box_bottom)));
}
} // namespace

CyclicSample prepare_cyclic_sample(const CyclicTestParameters &prm)
{
  prm.validate();
  const auto             start = std::chrono::steady_clock::now();
  CyclicSample           out;
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = prm.cells;
  vp.seed                 = prm.seed;
  dem::BoxPreparationParameters prep;
  prep.seed              = prm.seed;
  prep.cycle_time        = prm.prep_cycle_time;
  prep.max_cycles        = prm.prep_cycles;
  prep.target_void_ratio = 0;
  dem::SimulationParameters sim;
  dem::PreparedBoxSample    box =
      dem::prepare_dense_box_sample(dem::box_voronoi_tessellation(vp), sim, prep);
  out.assembly     = std::move(box.assembly);
  dem::Assembly &a = out.assembly;
  out.steps        = a.step_count();
  if (!box.step.ok())
    {
      out.message   = "box preparation: " + box.step.message;
      out.wall_time = seconds_since(start);
      return out;
    }
  const double dt   = sim.time_step;
  const long   ramp = std::lround(prm.ramp_time / dt), hold = std::lround(prm.settle_time / dt);
  for (long k = 1; k <= ramp + hold; ++k)
    {
      const double s = k >= ramp ? prm.p0 : prep.pressure + (prm.p0 - prep.pressure) * k / ramp;
      set_wall_stresses(a, s, s);
      const dem::StepResult r = a.step();
      if (!r.ok())
        {
          out.message   = "compression to p0: " + r.message;
          out.wall_time = seconds_since(start);
          return out;
        }
    }
  out.steps           = a.step_count();
  out.void_ratio      = dem::box_void_ratio(a);
  out.volume_fraction = 1 / (1 + out.void_ratio);
  std::ostringstream protocol;
  protocol << box.protocol << "; wall stresses ramped to " << prm.p0 << " Pa over " << prm.ramp_time
           << " s and held " << prm.settle_time << " s: e = " << out.void_ratio
           << ", Phi = " << out.volume_fraction;
  out.protocol  = protocol.str();
  out.ok        = true;
  out.message   = "ok";
  out.wall_time = seconds_since(start);
  return out;
}

CyclicRun run_cycles(const CyclicSample                             &sample,
                     const CyclicTestParameters                     &prm,
                     const std::function<void(const CycleRecord &)> &on_cycle,
                     const CyclicCheckpoints                        &checkpoints)
{
  prm.validate();
  dem::check_range("checkpoint interval", checkpoints.every, 0, 1e9);
  const CyclicRunState *resume = checkpoints.resume;
  if (resume && resume->cycles_done() >= prm.cycles)
    throw std::invalid_argument("run_cycles: the state to resume has " +
                                std::to_string(resume->cycles_done()) + " cycles of " +
                                std::to_string(prm.cycles));
  CyclicRun run;
  if (!sample.ok)
    {
      run.message = "no prepared sample: " + sample.message;
      return run;
    }
  CyclicRunState state;
  if (resume)
    state = *resume;
  else
    {
      state.assembly                = sample.assembly;
      dem::Assembly            &a   = state.assembly;
      dem::SimulationParameters sim = a.parameters();
      sim.contact.friction          = prm.friction;
      sim.integrator                = prm.integrator;
      sim.time_step                 = prm.time_step;
      sim.clip                      = prm.clip;
      a.set_parameters(sim);
      double area = 0;
      for (int i = 0; i < a.n_grains(); ++i)
        area += a.grain(i).area;
      state.run.grain_size   = std::sqrt(area / a.n_grains());
      state.run.rve_diameter = 2 * prm.rve_radius * state.run.grain_size;
      state.centre           = frame_centre(a);
      const double half_extent =
          0.5 * std::min(a.wall_position(dem::box_left) + a.wall_position(dem::box_right),
                         a.wall_position(dem::box_bottom) + a.wall_position(dem::box_top));
      if (0.5 * state.run.rve_diameter > half_extent - state.run.grain_size)
        {
          std::ostringstream m;
          m << "the RVE of radius " << prm.rve_radius << " grain sizes ("
            << 0.5 * state.run.rve_diameter << " m) does not fit in the frame of half extent "
            << half_extent << " m with one grain of margin: use more cells";
          run.message = m.str();
          return run;
        }
      state.grains         = dem::grains_within(a, state.centre, state.run.rve_diameter);
      state.run.rve_grains = static_cast<int>(state.grains.size());
    }
  run                            = state.run;
  dem::Assembly          &a      = state.assembly;
  const std::vector<int> &grains = state.grains;
  const dem::Vec2         centre = state.centre;
  const double            dt     = a.parameters().time_step;
  const double            wall0  = run.wall_time;

  const long   steps_per_cycle = std::max(2L, std::lround(2 * prm.t0 / dt));
  const long   record_every    = std::max(1L, steps_per_cycle / prm.records_per_cycle);
  const double delta_sigma     = prm.amplitude * prm.p0;
  const auto   start           = std::chrono::steady_clock::now();
  double       eps1_total = state.eps1_total, eps2_total = state.eps2_total;
  long         step    = state.step;
  const auto   elapsed = [&] { return wall0 + seconds_since(start); };
  try
    {
      for (int n = state.cycles_done() + 1; n <= prm.cycles; ++n)
        {
          const dem::RveContour           contour   = dem::rve_contour(a, grains, centre);
          const dem::GrainConfiguration   reference = dem::grain_configuration(a);
          double                          ns_sum    = 0;
          int                             ns_count  = 0;
          double                          e1 = 0, e2 = 0;
          int                             made = 0, lost = 0;
          std::vector<dem::CandidatePair> keys = contact_keys(a);
          for (long k = 1; k <= steps_per_cycle; ++k)
            {
              ++step;
              const double t = dt * static_cast<double>(step);
              set_wall_stresses(a, prm.p0, cyclic_lateral_stress(prm.p0, delta_sigma, prm.t0, t));
              const dem::StepResult r = a.step();
              if (!r.ok())
                {
                  run.message   = "cycle " + std::to_string(n) + ": " + r.message;
                  run.steps     = step;
                  run.wall_time = elapsed();
                  return run;
                }
              if (k % record_every == 0 || k == steps_per_cycle)
                {
                  const dem::Mat2 de = dem::contour_strain(contour, reference, a);
                  e1                 = -de(1, 1);
                  e2                 = -de(0, 0);
                  ns_sum += dem::sliding_fraction(a);
                  ++ns_count;
                  std::vector<dem::CandidatePair> now = contact_keys(a);
                  made += count_missing(now, keys);
                  lost += count_missing(keys, now);
                  keys = std::move(now);
                  LoopPoint lp;
                  lp.n      = n;
                  lp.time   = t;
                  lp.sigma2 = a.wall(dem::box_left).target_stress;
                  lp.q      = prm.p0 - lp.sigma2;
                  lp.eps1   = eps1_total + e1;
                  lp.eps2   = eps2_total + e2;
                  lp.gamma  = lp.eps1 - lp.eps2;
                  run.loops.push_back(lp);
                }
            }
          eps1_total += e1;
          eps2_total += e2;
          CycleRecord c;
          c.n                = n;
          c.eps1             = eps1_total;
          c.eps2             = eps2_total;
          c.gamma            = eps1_total - eps2_total;
          c.volume_fraction  = 1 / (1 + dem::box_void_ratio(a));
          c.sliding_fraction = ns_count ? ns_sum / ns_count : 0;
          c.coordination     = dem::coordination_number(a);
          c.contacts_made    = made;
          c.contacts_lost    = lost;
          run.cycles.push_back(c);
          if (on_cycle)
            on_cycle(c);
          if (checkpoints.every > 0 && checkpoints.save && n % checkpoints.every == 0 &&
              n < prm.cycles)
            {
              run.steps        = step;
              run.wall_time    = elapsed();
              state.run        = run;
              state.step       = step;
              state.eps1_total = eps1_total;
              state.eps2_total = eps2_total;
              checkpoints.save(state);
            }
        }
    }
  catch (const std::exception &e)
    {
      run.message   = std::string("RVE contour: ") + e.what();
      run.steps     = step;
      run.wall_time = elapsed();
      return run;
    }
  run.steps           = step;
  run.wall_time       = elapsed();
  run.cycles_per_hour = run.wall_time > 0 ? 3600.0 * prm.cycles / run.wall_time : 0;
  run.ok              = true;
  run.message         = "ok";
  return run;
}
} // namespace rve
