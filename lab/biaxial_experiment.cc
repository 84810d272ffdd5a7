#include "lab/biaxial_experiment.h"

#include "lab/experiment.h"

#include "dem/snapshot.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

namespace rve
{
namespace
{
constexpr double deg = 180.0 / M_PI;

double nan()
{
  return std::numeric_limits<double>::quiet_NaN();
}

/// The run of the highest pressure of the first sample.
const BiaxialRun &snapshot_run(const BiaxialExperiment &e)
{
  const std::vector<double> &pressures = e.settings.pressures;
  std::size_t                top       = 0;
  for (std::size_t k = 1; k < pressures.size(); ++k)
    if (pressures[k] > pressures[top])
      top = k;
  return e.runs[top * e.settings.seeds.size()];
}
} // namespace

BiaxialExperiment run_biaxial_experiment(const BiaxialExperimentSettings &settings)
{
  settings.base.validate();
  BiaxialExperiment e;
  e.settings                                  = settings;
  const BiaxialTestParameters      &base      = settings.base;
  const std::vector<double>        &pressures = settings.pressures;
  const std::vector<std::uint64_t> &seeds     = settings.seeds;
  // Jobs: every pressure × sample, then the quasi-static check (half the rate) at 160 kPa
  // (or the first pressure) on the first sample.
  const std::size_t n_runs = e.n_runs();
  for (std::size_t k = 0; k < pressures.size(); ++k)
    if (std::abs(pressures[k] - 160e3) < 1e-6)
      e.check_p = k;
  auto job = [&](std::size_t i) {
    BiaxialTestParameters q = base;
    if (i < n_runs)
      {
        q.confining_pressure = pressures[i / seeds.size()];
        q.seed               = seeds[i % seeds.size()];
      }
    else
      {
        q.confining_pressure = pressures[e.check_p];
        q.seed               = seeds[0];
        q.strain_rate        = 0.5 * base.strain_rate;
        q.record_interval    = 2 * base.record_interval;
      }
    return run_biaxial_test(q);
  };
  Progress progress("rve biaxial", n_runs + 1, "runs");
  e.runs = parallel_map<BiaxialRun>(n_runs + 1, settings.threads, job, &progress);
  progress.finish();
  e.run_time_s = progress.elapsed_s();
  return e;
}

void write_biaxial_tables(const BiaxialExperiment &e, const std::filesystem::path &dir)
{
  const std::vector<std::uint64_t> &seeds  = e.settings.seeds;
  const std::vector<BiaxialRun>    &runs   = e.runs;
  const std::size_t                 n_runs = e.n_runs();
  const BiaxialTestParameters      &base   = e.settings.base;
  {
    CsvWriter curves(dir / "curves.csv",
                     {"p0_Pa",
                      "seed",
                      "eps1",
                      "eps_v",
                      "eps_v_membrane",
                      "sigma1_Pa",
                      "sigma2_Pa",
                      "q_Pa",
                      "sliding_fraction",
                      "coordination"},
                     "biaxial curves; compression positive; eps_v from the contour strain of the "
                     "whole sample, eps_v_membrane from the membrane area, eps1 from the walls; "
                     "q = sigma1 - sigma2");
    CsvWriter peaks(dir / "peaks.csv",
                    {"p0_Pa",
                     "seed",
                     "status",
                     "eps1_peak",
                     "sigma1_Pa",
                     "sigma2_Pa",
                     "friction_deg",
                     "dilatancy_deg",
                     "post_peak_drop",
                     "dilatancy_onset",
                     "band_deg",
                     "band_error_deg",
                     "initial_poisson_ratio",
                     "initial_poisson_ratio_plane_strain",
                     "steps",
                     "wall_time_s"},
                    "peak of each run (MODEL.md §3, TARGETS.md B1-B3); angles in degrees; the "
                    "messages of failed runs are in summary.json");
    for (std::size_t i = 0; i < n_runs; ++i)
      {
        const BiaxialRun &r = runs[i];
        for (const BiaxialRecord &c : r.curve)
          {
            curves.add(r.p0).add(static_cast<long long>(seeds[i % seeds.size()]));
            curves.add(c.eps1)
                .add(c.eps_v)
                .add(c.eps_v_membrane)
                .add(c.sigma1)
                .add(c.sigma2)
                .add(c.sigma1 - c.sigma2);
            curves.add(c.sliding_fraction).add(c.coordination);
            curves.end_row();
          }
        peaks.add(r.p0).add(static_cast<long long>(seeds[i % seeds.size()]));
        peaks.add(r.ok ? "ok" : "failed").add(r.peak.eps1_peak).add(r.peak.sigma1_peak);
        peaks.add(r.peak.sigma2_peak).add(r.peak.friction_angle * deg);
        peaks.add(r.peak.dilatancy_angle * deg).add(r.peak.post_peak_drop);
        peaks.add(r.peak.dilatancy_onset).add(r.band.found ? r.band.angle * deg : nan());
        peaks.add(r.band.found ? r.band.error * deg : nan());
        peaks.add(r.peak.initial_poisson_ratio).add(r.peak.initial_poisson_ratio_plane_strain);
        peaks.add(static_cast<long long>(r.steps));
        peaks.add(r.wall_time).end_row();
      }
  }
  // Snapshot of the highest-pressure run of the first sample (localisation, B3).
  const BiaxialRun &snap = snapshot_run(e);
  {
    dem::write_snapshot_csv(snap.final_state, (dir / "snapshot").string());
    CsvWriter g(dir / "grain_stress.csv",
                {"grain",
                 "cx",
                 "cy",
                 "slip_after_peak",
                 "slip_total",
                 "sigma_major_Pa",
                 "sigma_minor_Pa",
                 "major_angle_rad"},
                "final state of the snapshot run: per-grain slip xi [m] and principal "
                "stresses of the per-grain stress (compression positive), major direction "
                "from x");
    for (std::size_t i = 0; i < snap.centroids.size(); ++i)
      {
        g.add(static_cast<long long>(i)).add(snap.centroids[i].x()).add(snap.centroids[i].y());
        g.add(snap.slip_after_peak[i]).add(snap.slip_total[i]).add(snap.stress_major[i]);
        g.add(snap.stress_minor[i]).add(snap.stress_angle[i]).end_row();
      }
    dem::SvgOptions svg;
    svg.field = dem::SnapshotField::slip;
    svg.title = "slip at eps1 = " + std::to_string(base.max_strain) +
                ", p0 = " + std::to_string(static_cast<int>(snap.p0 / 1e3)) + " kPa";
    dem::write_snapshot_svg(snap.final_state, (dir / "snapshot_slip.svg").string(), svg);
    svg.field = dem::SnapshotField::pressure;
    svg.title =
        "per-grain pressure, p0 = " + std::to_string(static_cast<int>(snap.p0 / 1e3)) + " kPa";
    dem::write_snapshot_svg(snap.final_state, (dir / "snapshot_stress.svg").string(), svg);
  }
}

std::string biaxial_summary_json(const BiaxialExperiment &e,
                                 std::uint64_t            seed,
                                 int                      samples,
                                 BiaxialHeadline         *headline)
{
  const std::vector<double>        &pressures = e.settings.pressures;
  const std::vector<std::uint64_t> &seeds     = e.settings.seeds;
  const std::vector<BiaxialRun>    &runs      = e.runs;
  const BiaxialTestParameters      &base      = e.settings.base;
  const std::size_t                 n_runs    = e.n_runs();
  const std::size_t                 check_p   = e.check_p;
  const BiaxialRun                 &slow      = runs.back();
  const BiaxialRun                 &fast      = runs[check_p * seeds.size()];
  const BiaxialRun                 &snap      = snapshot_run(e);
  // Statistics. A failed run (ok = false) contributes NaN.
  std::vector<double> phi_all, psi_all, band_all, band_err_all, phi_band, psi_band;
  std::vector<double> any_band, any_err, any_phi, any_psi; // all pressures (fallback)
  std::vector<MeanSe> s1(pressures.size()), e1(pressures.size()), drop(pressures.size());
  std::vector<double> q_peak_mean(pressures.size());
  std::vector<int>    onset_before(pressures.size(), 0), n_ok(pressures.size(), 0);
  for (std::size_t k = 0; k < pressures.size(); ++k)
    {
      std::vector<double> a, b, c;
      for (std::size_t s = 0; s < seeds.size(); ++s)
        {
          const BiaxialRun &r = runs[k * seeds.size() + s];
          a.push_back(r.ok ? r.peak.sigma1_peak : nan());
          b.push_back(r.ok ? r.peak.eps1_peak : nan());
          c.push_back(r.ok ? r.peak.post_peak_drop : nan());
          phi_all.push_back(r.ok ? r.peak.friction_angle * deg : nan());
          psi_all.push_back(r.ok ? r.peak.dilatancy_angle * deg : nan());
          if (r.ok)
            {
              ++n_ok[k];
              onset_before[k] += r.peak.dilatancy_onset < r.peak.eps1_peak;
            }
          if (r.ok && r.band.found)
            {
              any_band.push_back(r.band.angle * deg);
              any_err.push_back(r.band.error * deg);
              any_phi.push_back(r.peak.friction_angle * deg);
              any_psi.push_back(r.peak.dilatancy_angle * deg);
            }
          if (r.ok && r.band.found && pressures[k] > 160e3)
            {
              band_all.push_back(r.band.angle * deg);
              band_err_all.push_back(r.band.error * deg);
              phi_band.push_back(r.peak.friction_angle * deg);
              psi_band.push_back(r.peak.dilatancy_angle * deg);
            }
        }
      s1[k]          = mean_se(a);
      e1[k]          = mean_se(b);
      drop[k]        = mean_se(c);
      q_peak_mean[k] = s1[k].mean - pressures[k];
    }
  // **choice:** without any p0 > 160 kPa the band is taken over all pressures (and said so).
  const bool band_fallback = band_all.empty();
  if (band_fallback)
    {
      band_all     = any_band;
      band_err_all = any_err;
      phi_band     = any_phi;
      psi_band     = any_psi;
    }
  // Exponent per sample (over the pressures) for its standard error, and of the means.
  std::vector<double> beta_samples;
  for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      std::vector<double> x, y;
      for (std::size_t k = 0; k < pressures.size(); ++k)
        {
          const BiaxialRun &r = runs[k * seeds.size() + s];
          if (r.ok)
            {
              x.push_back(pressures[k]);
              y.push_back(r.peak.sigma1_peak - r.peak.sigma2_peak);
            }
        }
      beta_samples.push_back(x.size() >= 2 ? fit_power_law(x, y).exponent : nan());
    }
  // The failure line in p, q (B2) per sample, with its tangent angles at 160 and 1280 kPa.
  std::vector<double> line_beta, line_c, line_t160, line_t1280;
  for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      std::vector<double> a, b;
      for (std::size_t k = 0; k < pressures.size(); ++k)
        {
          const BiaxialRun &r = runs[k * seeds.size() + s];
          if (r.ok)
            {
              a.push_back(r.peak.sigma1_peak);
              b.push_back(r.peak.sigma2_peak);
            }
        }
      const FailureLine line = fit_failure_line(a, b);
      line_beta.push_back(line.exponent);
      line_c.push_back(line.coefficient);
      line_t160.push_back(line.tangent_friction_angle(160e3) * deg);
      line_t1280.push_back(line.tangent_friction_angle(1280e3) * deg);
    }
  // Initial Poisson ratio (B5) at 160 kPa (check_p is the pressure closest to it).
  std::vector<double> nu0, nu0_ps;
  for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      const BiaxialRun &r = runs[check_p * seeds.size() + s];
      nu0.push_back(r.ok ? r.peak.initial_poisson_ratio : nan());
      nu0_ps.push_back(r.ok ? r.peak.initial_poisson_ratio_plane_strain : nan());
    }
  const PowerLaw         law     = fit_power_law(pressures, q_peak_mean);
  const MeanSe           phi     = mean_se(phi_all);
  const MeanSe           psi     = mean_se(psi_all);
  const MeanSe           beta    = mean_se(beta_samples);
  const MeanSe           band    = mean_se(band_all);
  const MeanSe           berr    = mean_se(band_err_all);
  const double           phi_b   = phi_band.empty() ? phi.mean : mean_se(phi_band).mean;
  const double           psi_b   = psi_band.empty() ? psi.mean : mean_se(psi_band).mean;
  const double           coulomb = 45 + phi_b / 2, roscoe = 45 + psi_b / 2;
  const QuasiStaticCheck qs = quasi_static_check(fast.peak.sigma1_peak - fast.peak.sigma2_peak,
                                                 slow.peak.sigma1_peak - slow.peak.sigma2_peak);

  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", "rve biaxial");
  j.field("sign_convention",
          "compression positive; axis 1 = y (axial, walls), axis 2 = x (lateral, membrane)");
  j.field("cells", base.cells);
  j.field("outline", dem::to_string(base.outline));
  j.field("compression_flip_hold_steps", base.compression_flip_hold_steps);
  j.field("n_grains", runs.front().n_grains);
  j.field("samples", samples);
  j.field("seed", static_cast<unsigned long long>(seed));
  j.field("strain_rate_per_s", base.strain_rate);
  j.field("max_strain", base.max_strain);
  j.field("membrane_threshold_rad", base.threshold_angle);
  j.field("definitions",
          "eps1 = (h0-h)/h0 from the walls; eps_v = sum over the records of -tr d eps of the "
          "contour strain of the whole sample (MODEL.md 6); sin phi "
          "= (s1-s2)/(s1+s2) at the peak of s1-s2; sin psi = -d eps_v/d gamma, gamma = 2 eps1 - "
          "eps_v, slope over |eps1 - eps1_peak| <= eps1_peak/2; band from the slip after the "
          "peak (Radon strip of two grain diameters, then its principal axis), angle from "
          "axis 2; error = atan(width/length); beta from a log-log fit of the mean (s1-s2)_peak");
  j.key("failure_points");
  j.begin_array();
  for (std::size_t k = 0; k < pressures.size(); ++k)
    {
      j.begin_object();
      j.field("p0_Pa", pressures[k]);
      j.field("sigma1_Pa", s1[k].mean);
      j.field("sigma2_Pa", pressures[k]);
      j.field("eps1_peak", e1[k].mean);
      j.field("sigma1_se_Pa", s1[k].se);
      j.field("eps1_peak_se", e1[k].se);
      j.field("post_peak_drop", drop[k].mean);
      j.field("dilatancy_onset_before_peak", onset_before[k]);
      j.field("runs_ok", n_ok[k]);
      j.end_object();
    }
  j.end_array();
  j.field("friction_angle_deg", phi.mean);
  j.field("dilatancy_angle_deg", psi.mean);
  j.field("peak_exponent", law.exponent);
  j.field("shear_band_deg", band.mean);
  j.field("shear_band_error_deg", berr.mean);
  j.field("coulomb_deg", coulomb);
  j.field("roscoe_deg", roscoe);
  j.field("quasi_static_change", qs.relative_change);
  write_quasi_static(j, "quasi_static", qs);
  j.field("quasi_static_p0_Pa", pressures[check_p]);
  j.field("quasi_static_eps1_peak_change",
          std::abs(fast.peak.eps1_peak - slow.peak.eps1_peak) /
              std::max(1e-300, std::abs(slow.peak.eps1_peak)));
  write_mean_se(j, "friction_angle", phi);
  write_mean_se(j, "dilatancy_angle", psi);
  write_mean_se(j, "peak_exponent_per_sample", beta);
  j.key("failure_line");
  j.begin_object();
  j.field("definition",
          "q/p_r = c (p/p_r)^beta at the peaks of one sample, p = (s1+s2)/2, q = (s1-s2)/2, "
          "p_r = 1 MPa (TARGETS.md B2); tangent angle sin phi_t = dq/dp of the line");
  write_mean_se(j, "exponent", mean_se(line_beta));
  write_mean_se(j, "coefficient", mean_se(line_c));
  write_mean_se(j, "tangent_friction_angle_160kPa_deg", mean_se(line_t160));
  write_mean_se(j, "tangent_friction_angle_1280kPa_deg", mean_se(line_t1280));
  j.end_object();
  j.key("initial_poisson_ratio");
  j.begin_object();
  j.field("p0_Pa", pressures[check_p]);
  j.field("definition",
          "s0 = d eps_v/d eps1 over eps1 <= eps1_peak/10 (at least 3 records); nu0 = 1 - s0 "
          "(2D), plane strain r/(1+r) with r = 1 - s0 (TARGETS.md B5)");
  write_mean_se(j, "nu0", mean_se(nu0));
  write_mean_se(j, "nu0_plane_strain", mean_se(nu0_ps));
  j.end_object();
  write_mean_se(j, "shear_band", band);
  j.key("snapshot_band");
  j.begin_object();
  j.field("p0_Pa", snap.p0);
  j.field("found", snap.band.found);
  j.field("angle_deg", snap.band.found ? snap.band.angle * deg : nan());
  j.field("raw_angle_deg", snap.band.found ? snap.band.raw_angle * deg : nan());
  j.field("centre_x_m", snap.band.centre.x());
  j.field("centre_y_m", snap.band.centre.y());
  j.field("length_m", snap.band.length);
  j.field("width_m", snap.band.width);
  j.end_object();
  j.key("runs");
  j.begin_array();
  for (std::size_t i = 0; i < n_runs; ++i)
    {
      const BiaxialRun &r = runs[i];
      j.begin_object();
      j.field("p0_Pa", r.p0);
      j.field("seed", static_cast<unsigned long long>(seeds[i % seeds.size()]));
      j.field("status", r.ok ? "ok" : r.message);
      j.field("ended_early", r.ended_early);
      j.field("compression_steps", r.compression_steps);
      if (r.ended_early)
        j.field("end_message", r.message);
      j.field("eps1_peak", r.ok ? r.peak.eps1_peak : nan());
      j.field("sigma1_peak_Pa", r.ok ? r.peak.sigma1_peak : nan());
      j.field("sigma2_peak_Pa", r.ok ? r.peak.sigma2_peak : nan());
      j.field("friction_angle_deg", r.ok ? r.peak.friction_angle * deg : nan());
      j.field("dilatancy_angle_deg", r.ok ? r.peak.dilatancy_angle * deg : nan());
      j.field("post_peak_drop", r.ok ? r.peak.post_peak_drop : nan());
      j.field("dilatancy_onset", r.ok ? r.peak.dilatancy_onset : nan());
      j.field("initial_poisson_ratio", r.ok ? r.peak.initial_poisson_ratio : nan());
      j.field("initial_poisson_ratio_plane_strain",
              r.ok ? r.peak.initial_poisson_ratio_plane_strain : nan());
      j.field("peak_is_last", r.ok && r.peak.peak_is_last);
      j.field("band_found", r.ok && r.band.found);
      j.field("shear_band_deg", r.ok && r.band.found ? r.band.angle * deg : nan());
      j.field("shear_band_error_deg", r.ok && r.band.found ? r.band.error * deg : nan());
      j.field("wall_time_s", r.wall_time);
      j.end_object();
    }
  j.end_array();
  j.field("shear_band_pressures",
          band_fallback ? "all (no p0 > 160 kPa given)" : "p0 > 160 kPa (TARGETS.md B3)");
  // TARGETS.md verdicts (pass rule: mean in band, inconclusive when se > half the band).
  j.key("targets");
  j.begin_object();
  {
    std::size_t         k160 = check_p;
    std::vector<double> drops, onset;
    for (std::size_t i = 0; i < n_runs; ++i)
      if (runs[i].ok)
        {
          drops.push_back(runs[i].peak.post_peak_drop);
          onset.push_back(runs[i].peak.dilatancy_onset < runs[i].peak.eps1_peak ? 1.0 : 0.0);
        }
    j.field("B1_peak_strain_160kPa", to_string(judge(e1[k160], {0.01, 0.05})));
    j.field("B1_post_peak_drop_min",
            drops.empty() ? nan() : *std::min_element(drops.begin(), drops.end()));
    j.field("B1_post_peak_drop", to_string(judge(mean_se(drops), {0.05, 1e300})));
    j.field("B1_dilatancy_onset_before_peak_fraction", mean_se(onset).mean);
    j.field("B2_exponent", to_string(judge(mean_se(line_beta), {0.85, 1.0})));
    j.field("B2_coefficient", to_string(judge(mean_se(line_c), {0.50, 0.75})));
    j.field("B2_tangent_friction_angle_160kPa", to_string(judge(mean_se(line_t160), {27, 43})));
    j.field("B2_tangent_friction_angle_1280kPa", to_string(judge(mean_se(line_t1280), {27, 43})));
    j.field("B5_initial_poisson_ratio", to_string(judge(mean_se(nu0), {0.03, 0.15})));
    const Band b3{std::min(roscoe, coulomb) - berr.mean, std::max(roscoe, coulomb) + berr.mean};
    j.field("B3_band_lo_deg", b3.lo);
    j.field("B3_band_hi_deg", b3.hi);
    j.field("B3_shear_band", band.n ? to_string(judge(band, b3)) : "INCONCLUSIVE");
  }
  j.end_object();
  double cpu = 0;
  for (const BiaxialRun &r : runs)
    cpu += r.wall_time;
  j.field("run_time_s", e.run_time_s);
  j.field("cpu_time_s", cpu);
  int failed = 0;
  for (const BiaxialRun &r : runs)
    failed += !r.ok;
  j.field("failed_runs", failed);
  j.key("failures");
  j.begin_array();
  for (const BiaxialRun &r : runs)
    if (!r.ok)
      j.value("p0 " + std::to_string(r.p0) + " Pa: " + r.message);
  j.end_array();
  j.end_object();
  if (headline)
    *headline = {phi.mean, psi.mean, law.exponent, band.mean, qs.relative_change, failed};
  return json.str();
}
} // namespace rve
