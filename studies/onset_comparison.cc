#include "onset_comparison.h"

#include "fem/localization.h"
#include "fem/run_summary.h"
#include "util/resources.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace studies
{
namespace
{
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

PointState state_of(const std::size_t  k,
                    const unsigned int index,
                    const double       x,
                    const double       y,
                    const fem::Voigt  &stress)
{
  PointState s;
  s.step      = static_cast<unsigned int>(k + 1);
  s.index     = index;
  s.x         = x;
  s.y         = y;
  s.p         = fem::biaxial_p(stress);
  s.q         = fem::biaxial_q(stress);
  s.theta_deg = nan;
  return s;
}
} // namespace

const PointState *RunOnset::first() const
{
  if (loss_of_ellipticity &&
      (!negative_second_order || loss_of_ellipticity->step <= negative_second_order->step))
    return &*loss_of_ellipticity;
  return negative_second_order ? &*negative_second_order : nullptr;
}

RunOnset run_onset(const fem::RunSummary &summary)
{
  RunOnset o;
  for (std::size_t k = 0; k < summary.steps.size(); ++k)
    {
      const fem::StepRecord &r = summary.steps[k];
      if (!o.loss_of_ellipticity && r.min_normalized_det_acoustic <= 0.)
        o.loss_of_ellipticity =
            state_of(k, r.min_det_point, r.min_det_x, r.min_det_y, r.min_det_stress);
      if (!o.negative_second_order && r.negative_second_order_work_qps > 0)
        {
          PointState s = state_of(k, r.min_d2w_point, r.min_d2w_x, r.min_d2w_y, r.min_d2w_stress);
          s.theta_deg  = fem::stress_increment_direction_deg(r.min_d2w_stress_increment);
          o.negative_second_order = s;
        }
    }
  if (const fem::StepRecord *peak = fem::peak_record(summary))
    o.peak = state_of(static_cast<std::size_t>(peak - summary.steps.data()),
                      peak->min_det_point,
                      peak->min_det_x,
                      peak->min_det_y,
                      peak->min_det_stress);
  return o;
}

StandaloneSettings standalone_settings(const double pressure, const bool quick)
{
  StandaloneSettings s;
  s.pressure        = pressure;
  s.search.boundary = rve::EnvelopeBoundary::periodic;
  s.threads         = 2;
  if (quick)
    {
      s.map_fractions     = {0.5, 1.0};
      s.directions        = 8;
      s.search.rest_time  = 0.25;
      s.search.bisections = 1;
    }
  return s;
}

StandaloneResult standalone_onset(const coupling::RvePreparationParameters &preparation,
                                  StandaloneSettings                        settings)
{
  StandaloneResult out;
  if (preparation.seed_policy != coupling::SeedPolicy::shared_template)
    {
      out.settings = settings;
      out.status   = std::string("not run: the standalone RVE is the run's one template, and "
                                 "'DEM RVE/Seed policy' is '") +
                   coupling::to_string(preparation.seed_policy) + "', not 'shared template'";
      return out;
    }
  if (!(settings.pressure > 0.) || !std::isfinite(settings.pressure))
    {
      out.settings = settings;
      out.status   = "not run: no pressure (the run has no onset and no peak state)";
      return out;
    }
  const double cpu0               = util::process_cpu_seconds();
  settings.search.boundary        = rve::EnvelopeBoundary::periodic;
  settings.search.cells           = preparation.cells;
  settings.search.seed            = preparation.seed;
  settings.search.periodic_sample = [preparation](const double pressure) {
    coupling::RvePreparationParameters p = preparation;
    p.pressure                           = pressure;
    return coupling::prepare_rve_template(p);
  };
  out.settings = settings;
  out.search   = rve::stability_search(settings.search, settings.pressure);
  std::vector<double> ratios;
  for (const double f : settings.map_fractions)
    ratios.push_back(f * out.search.stable_ratio);
  for (const double r : settings.onset_ratios)
    if (r > 0. && r <= out.search.stable_ratio)
      ratios.push_back(r);
  std::sort(ratios.begin(), ratios.end());
  ratios.erase(std::unique(ratios.begin(),
                           ratios.end(),
                           [](const double a, const double b) { return std::abs(a - b) < 1e-9; }),
               ratios.end());
  std::vector<std::pair<double, double>> states;
  for (const double r : ratios)
    if (r > 0.)
      states.emplace_back(settings.pressure, r);
  out.map = rve::stability_map(
      settings.search, states, settings.directions, {preparation.seed}, settings.threads);
  out.ran         = true;
  out.status      = "ok";
  out.cpu_seconds = util::process_cpu_seconds() - cpu0;
  return out;
}

bool inside_unstable_cone(const rve::StabilityMapState &state,
                          const double                  theta_deg,
                          const int                     directions)
{
  const double half = 180. / std::max(1, directions);
  for (const double u : state.keys.unstable_directions_deg)
    {
      const double d = std::remainder(theta_deg - u, 360.);
      if (std::abs(d) <= half + 1e-9)
        return true;
    }
  return false;
}
} // namespace studies
