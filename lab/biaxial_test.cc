#include "biaxial_test.h"

#include "dem/homogenization.h"
#include "dem/membrane_sample.h"
#include "dem/packing.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace rve
{
void BiaxialTestParameters::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  dem::check_range("cells", cells, 3, 1000);
  dem::check_range("confining_pressure", confining_pressure, 0, 1e10, false, true);
  dem::check_range("strain_rate", strain_rate, 0, 1e3, false, true);
  dem::check_range("max_strain", max_strain, 0, 0.5, false, true);
  dem::check_range("record_interval", static_cast<double>(record_interval), 1, inf);
  dem::check_range("threshold_angle", threshold_angle, 0, M_PI, false, true);
  dem::check_range("max_compression_steps", static_cast<double>(max_compression_steps), 1, inf);
  dem::check_range(
      "compression_flip_hold_steps", static_cast<double>(compression_flip_hold_steps), 0, inf);
  simulation.validate();
}

namespace
{
/// Slope of the least-squares line y(x) over the index range [lo, hi].
double slope(const std::vector<BiaxialRecord> &c, std::size_t lo, std::size_t hi)
{
  const double n  = static_cast<double>(hi - lo + 1);
  double       sx = 0, sy = 0;
  for (std::size_t k = lo; k <= hi; ++k)
    {
      sx += c[k].eps1;
      sy += c[k].eps_v;
    }
  const double mx = sx / n, my = sy / n;
  double       sxx = 0, sxy = 0;
  for (std::size_t k = lo; k <= hi; ++k)
    {
      sxx += (c[k].eps1 - mx) * (c[k].eps1 - mx);
      sxy += (c[k].eps1 - mx) * (c[k].eps_v - my);
    }
  return sxx > 0 ? sxy / sxx : 0.0;
}
} // namespace

BiaxialPeak analyse_biaxial_curve(const std::vector<BiaxialRecord> &c)
{
  BiaxialPeak p;
  if (c.empty())
    return p;
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c[k].sigma1 - c[k].sigma2 > best)
      {
        best    = c[k].sigma1 - c[k].sigma2;
        p.index = k;
      }
  const BiaxialRecord &r = c[p.index];
  p.eps1_peak            = r.eps1;
  p.sigma1_peak          = r.sigma1;
  p.sigma2_peak          = r.sigma2;
  p.peak_is_last         = p.index + 1 == c.size();
  p.friction_angle       = std::asin(std::clamp(best / (r.sigma1 + r.sigma2), -1.0, 1.0));
  const double q_end     = c.back().sigma1 - c.back().sigma2;
  p.post_peak_drop       = best > 0 ? 1 - q_end / best : 0;
  std::size_t densest    = 0;
  for (std::size_t k = 1; k < c.size(); ++k)
    if (c[k].eps_v > c[densest].eps_v)
      densest = k;
  p.dilatancy_onset = c[densest].eps1;
  std::size_t lo = p.index, hi = p.index;
  while (lo > 0 && c[lo - 1].eps1 >= 0.5 * p.eps1_peak)
    --lo;
  while (hi + 1 < c.size() && c[hi + 1].eps1 <= 1.5 * p.eps1_peak)
    ++hi;
  if (hi > lo)
    {
      const double s    = slope(c, lo, hi);
      p.dilatancy_angle = std::asin(std::clamp(-s / (2 - s), -1.0, 1.0));
    }
  // Initial slope (B5): from the start to ε1_peak/10, at least three records.
  std::size_t end = 0;
  while (end + 1 < c.size() && (c[end + 1].eps1 <= 0.1 * p.eps1_peak || end + 1 < 3))
    ++end;
  if (end > 0)
    {
      p.initial_slope                      = slope(c, 0, end);
      const double r                       = 1 - p.initial_slope;
      p.initial_poisson_ratio              = r;
      p.initial_poisson_ratio_plane_strain = r / (1 + r);
    }
  return p;
}

double FailureLine::tangent_friction_angle(double p) const
{
  const double p_r = 1e6;
  const double t   = coefficient * exponent * std::pow(p / p_r, exponent - 1);
  return std::isfinite(t) && t >= 0 && t <= 1 ? std::asin(t)
                                              : std::numeric_limits<double>::quiet_NaN();
}

FailureLine fit_failure_line(const std::vector<double> &sigma1_peak,
                             const std::vector<double> &sigma2_peak)
{
  const double        p_r = 1e6;
  std::vector<double> p, q;
  for (std::size_t k = 0; k < std::min(sigma1_peak.size(), sigma2_peak.size()); ++k)
    {
      const double pk = (sigma1_peak[k] + sigma2_peak[k]) / 2 / p_r;
      const double qk = (sigma1_peak[k] - sigma2_peak[k]) / 2 / p_r;
      if (std::isfinite(pk) && std::isfinite(qk) && pk > 0 && qk > 0)
        {
          p.push_back(pk);
          q.push_back(qk);
        }
    }
  FailureLine line;
  if (p.size() < 2)
    return line;
  const PowerLaw law = fit_power_law(p, q);
  line.exponent      = law.exponent;
  line.coefficient   = law.prefactor;
  return line;
}

ShearBand estimate_shear_band(const std::vector<dem::Vec2> &x_all,
                              const std::vector<double>    &slip_all,
                              double                        strip_width,
                              double                        high_fraction)
{
  ShearBand              b;
  std::vector<dem::Vec2> x;
  std::vector<double>    slip;
  for (std::size_t i = 0; i < std::min(x_all.size(), slip_all.size()); ++i)
    if (std::isfinite(slip_all[i]))
      {
        x.push_back(x_all[i]);
        slip.push_back(slip_all[i]);
      }
  const std::size_t n = x.size();
  if (n < 3 || !(strip_width > 0) || !(high_fraction > 0 && high_fraction < 1))
    return b;
  std::vector<double> sorted = slip;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t cut = std::min(
      n - 1, static_cast<std::size_t>(std::floor((1 - high_fraction) * static_cast<double>(n))));
  const double threshold = sorted[cut];
  if (!(threshold > sorted.front()))
    return b; // no contrast: no band
  std::vector<double> w(n);
  double              fraction = 0;
  for (std::size_t i = 0; i < n; ++i)
    {
      w[i] = slip[i] >= threshold ? 1.0 : 0.0;
      fraction += w[i];
    }
  fraction /= static_cast<double>(n);
  if (fraction * static_cast<double>(n) < 3)
    return b;

  std::vector<std::pair<double, double>> proj(n);
  double    best_score = -std::numeric_limits<double>::infinity(), best_theta = 0, best_lo = 0;
  const int n_angles = 720;
  for (int a = 0; a < n_angles; ++a)
    {
      const double    theta = M_PI * a / n_angles;
      const dem::Vec2 normal(-std::sin(theta), std::cos(theta));
      for (std::size_t i = 0; i < n; ++i)
        proj[i] = {x[i].dot(normal), w[i] - fraction};
      std::sort(proj.begin(), proj.end());
      double      sum = 0;
      std::size_t j   = 0;
      for (std::size_t i = 0; i < n; ++i)
        {
          sum += proj[i].second;
          while (proj[i].first - proj[j].first > strip_width)
            sum -= proj[j++].second;
          if (sum > best_score + 1e-9)
            {
              best_score = sum;
              best_theta = theta;
              best_lo    = proj[j].first;
            }
        }
    }
  const dem::Vec2 normal(-std::sin(best_theta), std::cos(best_theta));
  double          wsum   = 0;
  dem::Vec2       mean   = dem::Vec2::Zero();
  auto            inside = [&](std::size_t i) {
    const double s = x[i].dot(normal);
    return w[i] > 0 && s >= best_lo && s <= best_lo + strip_width;
  };
  for (std::size_t i = 0; i < n; ++i)
    if (inside(i))
      {
        wsum += w[i];
        mean += w[i] * x[i];
      }
  if (wsum < 3)
    return b;
  mean /= wsum;
  dem::Mat2 m = dem::Mat2::Zero();
  for (std::size_t i = 0; i < n; ++i)
    if (inside(i))
      {
        const dem::Vec2 d = x[i] - mean;
        m += w[i] * d * d.transpose();
      }
  m /= wsum;
  Eigen::SelfAdjointEigenSolver<dem::Mat2> eig(m);
  const dem::Vec2                          major = eig.eigenvectors().col(1);
  double                                   theta = std::atan2(major.y(), major.x());
  if (theta < 0)
    theta += M_PI;
  if (theta >= M_PI)
    theta -= M_PI;
  b.found     = true;
  b.raw_angle = theta;
  b.angle     = theta <= M_PI / 2 ? theta : M_PI - theta;
  b.width     = std::sqrt(12 * std::max(0.0, eig.eigenvalues()(0)));
  b.length    = std::sqrt(12 * std::max(0.0, eig.eigenvalues()(1)));
  b.error     = b.length > 0 ? std::atan(b.width / b.length) : M_PI / 2;
  b.centre    = mean;
  return b;
}

PowerLaw fit_power_law(const std::vector<double> &x, const std::vector<double> &y)
{
  PowerLaw            f;
  std::vector<double> lx, ly;
  for (std::size_t k = 0; k < std::min(x.size(), y.size()); ++k)
    if (x[k] > 0 && y[k] > 0)
      {
        lx.push_back(std::log(x[k]));
        ly.push_back(std::log(y[k]));
      }
  if (lx.size() < 2)
    return f;
  const double n  = static_cast<double>(lx.size());
  double       mx = 0, my = 0;
  for (std::size_t k = 0; k < lx.size(); ++k)
    {
      mx += lx[k];
      my += ly[k];
    }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < lx.size(); ++k)
    {
      sxx += (lx[k] - mx) * (lx[k] - mx);
      sxy += (lx[k] - mx) * (ly[k] - my);
    }
  if (!(sxx > 0))
    return f;
  f.exponent  = sxy / sxx;
  f.prefactor = std::exp(my - f.exponent * mx);
  return f;
}

BiaxialRun run_biaxial_test(const BiaxialTestParameters &prm)
{
  prm.validate();
  const auto t_start = std::chrono::steady_clock::now();
  BiaxialRun run;
  run.p0 = prm.confining_pressure;
  dem::VoronoiParameters vp;
  vp.cells_x = vp.cells_y = prm.cells;
  vp.seed                 = prm.seed;
  dem::BiaxialOptions opt;
  opt.confining_pressure       = prm.confining_pressure;
  opt.membrane.threshold_angle = prm.threshold_angle;
  dem::BiaxialSample s         = dem::make_biaxial_sample(prm.outline, vp, prm.simulation, opt);
  dem::Assembly     &a         = s.assembly;
  run.n_grains                 = a.n_grains();

  dem::CompressionOptions co;
  co.max_steps                   = prm.max_compression_steps;
  co.flip_hold_steps             = prm.compression_flip_hold_steps;
  const dem::CompressionResult c = dem::compress_isotropically(s, co);
  run.compression_steps          = c.steps;
  std::vector<std::vector<double>>    slip_history;     // ξ at every record
  std::vector<std::vector<dem::Vec2>> position_history; // centroids at every record
  auto                                finish = [&](bool ok, const std::string &message) {
    run.ok               = ok;
    run.message          = message;
    run.peak             = analyse_biaxial_curve(run.curve);
    run.membrane_changes = s.membrane().n_changes();
    run.centroids.resize(a.n_grains());
    for (int i = 0; i < a.n_grains(); ++i)
      run.centroids[i] = a.position(i);
    run.slip_total = a.accumulated_slip();
    // Slip after the peak, over the window [ε1_peak, ε1_peak + max(ε1_peak, 0.01)] (the
    // band forms at the peak; later the sample breaks up into blocks).
    std::size_t last = slip_history.empty() ? 0 : slip_history.size() - 1;
    if (!run.curve.empty())
      {
        const double until = run.peak.eps1_peak + std::max(run.peak.eps1_peak, 0.01);
        while (last > run.peak.index && run.curve[last].eps1 > until)
          --last;
      }
    run.band_eps1_end = run.curve.empty() ? 0 : run.curve[last].eps1;
    run.slip_after_peak.assign(a.n_grains(), 0.0);
    if (!slip_history.empty())
      for (int i = 0; i < a.n_grains(); ++i)
        run.slip_after_peak[i] = slip_history[last][i] - slip_history[run.peak.index][i];
    double mean_radius = 0;
    for (int i = 0; i < a.n_grains(); ++i)
      mean_radius += a.grain(i).radius;
    mean_radius /= std::max(1, a.n_grains());
    // Grains without a contact at the end (escaped) and the grains loaded by the membrane
    // (they roll along the floppy boundary) are left out.
    const std::vector<int> contacts  = dem::contact_counts(a);
    std::vector<double>    band_slip = run.slip_after_peak;
    for (int i = 0; i < a.n_grains(); ++i)
      if (contacts[i] == 0)
        band_slip[i] = std::numeric_limits<double>::quiet_NaN();
    for (int g : s.membrane().loaded_grains())
      band_slip[g] = std::numeric_limits<double>::quiet_NaN();
    // **choice:** strip width of two grain diameters, the thesis's band width.
    // The band is located in the configuration at the peak.
    run.band = estimate_shear_band(position_history.empty() ? run.centroids
                                                            : position_history[run.peak.index],
                                   band_slip,
                                   4 * mean_radius);
    const std::vector<dem::Mat2> gs = dem::grain_stresses(a);
    for (const dem::Mat2 &g : gs)
      {
        Eigen::SelfAdjointEigenSolver<dem::Mat2> e(-dem::symmetric_part(g));
        run.stress_major.push_back(e.eigenvalues()(1));
        run.stress_minor.push_back(e.eigenvalues()(0));
        run.stress_angle.push_back(std::atan2(e.eigenvectors()(1, 1), e.eigenvectors()(0, 1)));
      }
    run.final_state = a;
    run.wall_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return run;
  };
  if (!c.converged)
    return finish(false, "isotropic compression: " + c.message);

  s.membrane().clear_status();
  run.h0 = s.height();
  run.v0 = s.membrane().enclosed_area();
  a.reset_accumulated_slip();
  run.wall_speed = prm.strain_rate * run.h0;
  dem::start_axial_loading(s, run.wall_speed);
  const long n_steps = std::lround(prm.max_strain / (prm.strain_rate * prm.simulation.time_step));
  // εv by the contour strain of the whole sample, from one record to the next (header).
  dem::ContourGauge gauge;
  double            eps_v = 0;
  // Returns the reason when the contour of the grains cannot be traced (empty: recorded).
  auto record = [&]() -> std::string {
    try
      {
        if (!run.curve.empty())
          eps_v += dem::gauge_strain(gauge, a).x();
        gauge = dem::whole_sample_gauge(a);
      }
    catch (const std::exception &e)
      {
        return std::string("the contour of the sample (strain gauge): ") + e.what();
      }
    BiaxialRecord r;
    r.eps1             = (run.h0 - s.height()) / run.h0;
    r.eps_v            = eps_v;
    r.eps_v_membrane   = (run.v0 - s.membrane().enclosed_area()) / run.v0;
    r.sigma1           = s.axial_stress();
    r.sigma2           = prm.confining_pressure;
    r.sliding_fraction = dem::sliding_fraction(a);
    r.coordination     = dem::coordination_number(a);
    run.curve.push_back(r);
    slip_history.push_back(a.accumulated_slip());
    std::vector<dem::Vec2> x(a.n_grains());
    for (int i = 0; i < a.n_grains(); ++i)
      x[i] = a.position(i);
    position_history.push_back(std::move(x));
    return std::string();
  };
  // **choice:** a failure after the peak ends the test there (as a membrane that tears ends
  // a laboratory test): the run keeps its peak and its curve up to that strain, marked
  // ended_early; before the peak it is a failure.
  auto end_at = [&](const std::string &why) {
    const BiaxialPeak peak = analyse_biaxial_curve(run.curve);
    if (!peak.peak_is_last && peak.post_peak_drop > 0)
      {
        run.ended_early = true;
        return finish(true,
                      "ended at eps1 = " + std::to_string(run.curve.back().eps1) +
                          " after the peak: " + why);
      }
    return finish(false, "axial loading: " + why);
  };
  if (const std::string why = record(); !why.empty())
    return finish(false, "axial loading: " + why);
  for (long k = 1; k <= n_steps; ++k)
    {
      const dem::StepResult r = a.step();
      run.steps               = k;
      if (!r.ok())
        return finish(false, "axial loading: " + r.message);
      const dem::MembraneStatus ms = s.membrane().status();
      if (ms != dem::MembraneStatus::ok && ms != dem::MembraneStatus::flipping)
        // The curve as recorded before the failing step (the detachment itself can make
        // the wall load jump).
        return end_at("membrane " + std::string(dem::to_string(ms)) + ": " +
                      s.membrane().message());
      if (k % prm.record_interval == 0 || k == n_steps)
        if (const std::string why = record(); !why.empty())
          return end_at(why);
    }
  return finish(true, "ok");
}
} // namespace rve
