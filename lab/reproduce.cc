#include "reproduce.h"

#include "biaxial_test.h"

#include "util/atomic_file.h"
#include "util/json_writer.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace rve
{
namespace
{
using nlohmann::json;

constexpr double inf = std::numeric_limits<double>::infinity();
const double     nan = std::numeric_limits<double>::quiet_NaN();

/// A number of `j` under `key`, NaN when absent or not a number (JsonWriter writes NaN as
/// null).
double num(const json &j, const std::string &key)
{
  if (!j.is_object())
    return nan;
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : nan;
}

std::string str(const json &j, const std::string &key)
{
  if (!j.is_object())
    return "";
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : "";
}

const json &arr(const json &j, const std::string &key)
{
  static const json empty = json::array();
  if (!j.is_object())
    return empty;
  const auto it = j.find(key);
  return it != j.end() && it->is_array() ? *it : empty;
}

std::string fmt(double x, int digits = 3)
{
  if (!std::isfinite(x))
    return std::isnan(x) ? "n/a" : (x > 0 ? "∞" : "−∞");
  std::ostringstream o;
  o << std::setprecision(digits) << x;
  return o.str();
}

/// A judged condition; `min_samples` seeds at least (the pass rule's 5 unless the row's
/// TARGETS.md entry says otherwise).
ReproduceItem item(std::string   name,
                   std::string   band_text,
                   const MeanSe &m,
                   Band          band,
                   std::string   note        = "",
                   std::size_t   min_samples = 5)
{
  ReproduceItem i;
  i.name      = std::move(name);
  i.band_text = std::move(band_text);
  i.value     = m;
  i.band      = band;
  i.verdict   = judge(m, band, min_samples);
  i.note      = std::move(note);
  return i;
}

ReproduceRow make_row(std::string id, std::string experiment, std::string thesis)
{
  ReproduceRow r;
  r.id         = std::move(id);
  r.experiment = std::move(experiment);
  r.thesis     = std::move(thesis);
  return r;
}

bool usable(const std::map<std::string, ReproduceStage> &stages,
            const std::string                           &name,
            ReproduceRow                                &row)
{
  row.stage     = name;
  const auto it = stages.find(name);
  if (it == stages.end() || it->second.exit_code < 0)
    {
      row.notes.push_back(it != stages.end() && !it->second.progress.empty()
                              ? "stage `" + name + "` has not finished: " + it->second.progress
                              : "stage `" + name + "` was not run");
      return false;
    }
  if (!it->second.summary.is_object())
    {
      row.notes.push_back("stage `" + name + "` wrote no summary.json (exit code " +
                          std::to_string(it->second.exit_code) + ")");
      return false;
    }
  if (it->second.exit_code != 0)
    row.notes.push_back("stage `" + name + "` exited with code " +
                        std::to_string(it->second.exit_code) +
                        " (failed runs are listed in its summary)");
  return true;
}

/// Text for a Markdown table cell: a literal '|' (as in |α| or |Δe|) would end the cell.
std::string cell(const std::string &text)
{
  std::string out;
  for (char c : text)
    {
      if (c == '|')
        out += '\\';
      out += c;
    }
  return out;
}

std::string qs_text(double change, const std::string &what)
{
  if (!std::isfinite(change))
    return "not available";
  std::ostringstream o;
  o << fmt(100 * change, 2) << " % (" << what
    << "; accepted below 5 %: " << (change < 0.05 ? "yes" : "no") << ")";
  return o.str();
}

// ---------------------------------------------------------------------------------------
// V1 — Voronoi statistics (MODEL.md §1).
ReproduceRow row_v1(const std::map<std::string, ReproduceStage> &stages)
{
  ReproduceRow r =
      make_row("V1", "Voronoi, a = ℓ, 5 × 60×60 cells", "edge-count frequencies of MODEL.md §1");
  r.quasi_static = "no loading (not applicable)";
  if (!usable(stages, "voronoi", r))
    return r;
  const json                 &s      = stages.at("voronoi").summary;
  const double                n      = num(s, "n_tessellations");
  const std::map<int, double> thesis = {
      {3, 0.19}, {4, 5.44}, {5, 26.9}, {6, 37.9}, {7, 22.0}, {8, 6.52}, {9, 0.97}, {10, 0.09}};
  const json &freq = s.contains("per_sample") ? s["per_sample"]["edge_frequency"] : json();
  for (const auto &[k, t] : thesis)
    {
      const double      w = (k >= 4 && k <= 8) ? 1.0 : 0.3;
      MeanSe            m;
      const std::string key = std::to_string(k);
      if (freq.is_object() && freq.contains(key))
        {
          m.mean = 100 * num(freq[key], "mean");
          m.se   = 100 * num(freq[key], "standard_error");
          m.n    = static_cast<std::size_t>(std::isfinite(n) ? n : 0);
        }
      else
        m = {0.0, 0.0, static_cast<std::size_t>(std::isfinite(n) ? n : 0)};
      r.items.push_back(item(
          key + " edges [%] (thesis " + fmt(t) + ")", fmt(t) + " ± " + fmt(w), m, {t - w, t + w}));
    }
  // Identities: pooled over the tessellations; exact integers and rounding.
  const double      sum_edges = num(s, "sum_edges"), six_n = num(s, "six_n_polygons");
  const double      area_err = std::abs(num(s, "sum_areas_relative_error"));
  const std::size_t ns       = static_cast<std::size_t>(std::isfinite(n) ? n : 0);
  r.items.push_back(item("Σ edges − 6N (pooled)", "0", {sum_edges - six_n, 0.0, ns}, {0, 0}));
  r.items.push_back(
      item("|Σ areas − domain| / domain (pooled)", "≤ 1e-12", {area_err, 0.0, ns}, {0, 1e-12}));
  return r;
}

// ---------------------------------------------------------------------------------------
// B1–B3 — biaxial tests (MODEL.md §3). Per-seed values from the `runs` of the summary.
struct BiaxialRuns
{
  std::vector<std::uint64_t>                       seeds;
  std::vector<double>                              pressures;
  std::map<std::pair<std::uint64_t, double>, json> run; ///< (seed, p0) → run

  /// The run of (seed, p0), null when there is none.
  const json &at(std::uint64_t seed, double p0) const
  {
    static const json none;
    const auto        it = run.find({seed, p0});
    return it == run.end() ? none : it->second;
  }
};

BiaxialRuns biaxial_runs(const json &s)
{
  BiaxialRuns             b;
  std::set<std::uint64_t> seeds;
  std::set<double>        ps;
  for (const json &r : arr(s, "runs"))
    {
      const auto   seed = r.value("seed", std::uint64_t(0));
      const double p0   = num(r, "p0_Pa");
      seeds.insert(seed);
      ps.insert(p0);
      b.run[{seed, p0}] = r;
    }
  b.seeds.assign(seeds.begin(), seeds.end());
  b.pressures.assign(ps.begin(), ps.end());
  return b;
}

/// A pressure in kPa, e.g. "160 kPa".
std::string kpa(double p)
{
  return fmt(p / 1e3, 4) + " kPa";
}

/// The element of xs nearest to x (NaN for an empty list).
double closest(const std::vector<double> &xs, double x)
{
  double best = nan;
  for (const double y : xs)
    if (!(std::abs(y - x) >= std::abs(best - x)))
      best = y;
  return best;
}

bool run_ok(const json &r)
{
  return str(r, "status") == "ok";
}

/// Common start of the rows of the biaxial stage: its runs and the quasi-static check of `r`;
/// false when the stage is missing.
bool start_biaxial_row(const std::map<std::string, ReproduceStage> &stages,
                       ReproduceRow                                &r,
                       BiaxialRuns                                 &b)
{
  if (!usable(stages, "biaxial", r))
    return false;
  const json &s = stages.at("biaxial").summary;
  b             = biaxial_runs(s);
  r.quasi_static = qs_text(num(s, "quasi_static_change"), "peak σ1 − σ2 at half the strain rate");
  return true;
}

ReproduceRow row_b1(const std::map<std::string, ReproduceStage> &stages)
{
  ReproduceRow r =
      make_row("B1",
               "biaxial, membrane sides + frictionless walls, perfect packing",
               "peak near ε1 ≈ 0.027 at 160 kPa; εv compaction then dilatancy; softening");
  BiaxialRuns b;
  if (!start_biaxial_row(stages, r, b))
    return r;
  std::vector<double> peak160, drop, onset;
  for (const std::uint64_t seed : b.seeds)
    {
      double d = 0, o = 0;
      int    n = 0;
      for (const double p : b.pressures)
        {
          const json &x = b.at(seed, p);
          if (!run_ok(x))
            continue;
          d += num(x, "post_peak_drop");
          o += num(x, "dilatancy_onset") < num(x, "eps1_peak") ? 1.0 : 0.0;
          ++n;
          if (std::abs(p - 160e3) < 1)
            peak160.push_back(num(x, "eps1_peak"));
        }
      drop.push_back(n ? d / n : nan);
      onset.push_back(n ? o / n : nan);
    }
  r.items.push_back(item("peak strain ε1 at 160 kPa", "0.01–0.05", mean_se(peak160), {0.01, 0.05}));
  r.items.push_back(item("fraction of runs with the dilatancy onset before the peak",
                         "≥ 0.9 (choice: 'before the peak' in ≥ 90 % of the runs)",
                         mean_se(onset),
                         {0.9, 1.0}));
  r.items.push_back(item(
      "post-peak drop of σ1 − σ2 (mean over the pressures)", "≥ 0.05", mean_se(drop), {0.05, inf}));
  r.notes.push_back("'stiffness falls continuously from the start' is not judged by a number; "
                    "see biaxial/stress_strain.png");
  int failed = 0, early = 0;
  for (const auto &[key, x] : b.run)
    {
      failed += !run_ok(x);
      early += x.value("ended_early", false);
    }
  if (early)
    r.notes.push_back(std::to_string(early) +
                      " runs ended after their peak when the membrane "
                      "failed (kept, drop measured to that strain; biaxial/summary.json `runs`)");
  if (failed)
    r.notes.push_back(std::to_string(failed) + " runs failed and are left out (messages in "
                                               "biaxial/summary.json `failures`)");
  return r;
}

ReproduceRow row_b2(const std::map<std::string, ReproduceStage> &stages)
{
  ReproduceRow r = make_row("B2",
                            "failure points of B1",
                            "q/p_r = 0.625 (p/p_r)^0.93 at failure (Eq. 4.5, p and q in the order "
                            "that keeps σ2 compressive); friction 30–40° (§3.6)");
  BiaxialRuns  b;
  if (!start_biaxial_row(stages, r, b))
    return r;
  // Per sample: the failure line in p, q at the peaks (lab/biaxial_test.h fit_failure_line).
  std::vector<double> beta, coefficient, t160, t1280, secant, psi;
  for (const std::uint64_t seed : b.seeds)
    {
      std::vector<double> s1, s2;
      double              f = 0, g = 0;
      int                 n = 0;
      for (const double p : b.pressures)
        {
          const json &x = b.at(seed, p);
          if (!run_ok(x))
            continue;
          s1.push_back(num(x, "sigma1_peak_Pa"));
          s2.push_back(num(x, "sigma2_peak_Pa"));
          f += num(x, "friction_angle_deg");
          g += num(x, "dilatancy_angle_deg");
          ++n;
        }
      const FailureLine line = fit_failure_line(s1, s2);
      beta.push_back(line.exponent);
      coefficient.push_back(line.coefficient);
      t160.push_back(line.tangent_friction_angle(160e3) * 180 / M_PI);
      t1280.push_back(line.tangent_friction_angle(1280e3) * 180 / M_PI);
      secant.push_back(n ? f / n : nan);
      psi.push_back(n ? g / n : nan);
    }
  r.items.push_back(item(
      "exponent β of q/p_r = c (p/p_r)^β at the peaks", "0.85–1.0", mean_se(beta), {0.85, 1.0}));
  r.items.push_back(
      item("coefficient c of that line", "0.50–0.75", mean_se(coefficient), {0.50, 0.75}));
  r.items.push_back(item("tangent friction angle sin φ_t = dq/dp of the line at p = 160 kPa [°]",
                         "27–43",
                         mean_se(t160),
                         {27, 43}));
  r.items.push_back(
      item("tangent friction angle at p = 1280 kPa [°]", "27–43", mean_se(t1280), {27, 43}));
  const MeanSe sec = mean_se(secant), d = mean_se(psi);
  r.notes.push_back("p and q are those of the failure state (the peak), not the confining p0");
  r.notes.push_back("secant friction angle sin φ = q/p at the peak (reported, no band; mean over "
                    "the pressures): " +
                    fmt(sec.mean) + " ± " + fmt(sec.se, 2) + "°");
  r.notes.push_back("dilatancy angle ψ (not a band of TARGETS.md; thesis 20–30°): " + fmt(d.mean) +
                    " ± " + fmt(d.se, 2) + "°");
  return r;
}

ReproduceRow row_b3(const std::map<std::string, ReproduceStage> &stages)
{
  ReproduceRow r =
      make_row("B3",
               "shear band angle of B1, p0 > 160 kPa",
               "between Coulomb 45° + φ/2 and Roscoe 45° + ψ/2, nearer Coulomb, 56°–66°");
  BiaxialRuns b;
  if (!start_biaxial_row(stages, r, b))
    return r;
  std::vector<double> band, err, phi, psi;
  for (const std::uint64_t seed : b.seeds)
    {
      double a = 0, e = 0, f = 0, g = 0;
      int    n = 0;
      for (const double p : b.pressures)
        {
          const json &x = b.at(seed, p);
          if (p <= 160e3 + 1 || !run_ok(x) || !x.value("band_found", false))
            continue;
          a += num(x, "shear_band_deg");
          e += num(x, "shear_band_error_deg");
          f += num(x, "friction_angle_deg");
          g += num(x, "dilatancy_angle_deg");
          ++n;
        }
      band.push_back(n ? a / n : nan);
      err.push_back(n ? e / n : nan);
      phi.push_back(n ? f / n : nan);
      psi.push_back(n ? g / n : nan);
    }
  const double coulomb = 45 + mean_se(phi).mean / 2, roscoe = 45 + mean_se(psi).mean / 2;
  const double e = mean_se(err).mean;
  const Band   bb{std::min(coulomb, roscoe) - e, std::max(coulomb, roscoe) + e};
  r.items.push_back(item("shear band angle from axis 2 [°]",
                         "Roscoe " + fmt(roscoe) + "° … Coulomb " + fmt(coulomb) + "° ± error " +
                             fmt(e, 2) + "° = [" + fmt(bb.lo) + ", " + fmt(bb.hi) + "]",
                         mean_se(band),
                         bb));
  return r;
}

// ---------------------------------------------------------------------------------------
// B4 — dense vs loose (rve critical-state).
ReproduceRow row_b4(const std::map<std::string, ReproduceStage> &stages)
{
  ReproduceRow r = make_row(
      "B4", "dense vs loose sample", "same void ratio and residual stress at large strain");
  if (!usable(stages, "critical", r))
    return r;
  const json  &s     = stages.at("critical").summary;
  const double noise = num(s, "quasi_static_noise");
  std::string  what  = "residual e and q at half the strain rate";
  if (std::isfinite(noise))
    what += ", largest for " + str(s, "quasi_static_quantity") +
            "; statistical error of that "
            "change (batch means of the two window means) " +
            fmt(100 * noise, 2) + " %";
  r.quasi_static = qs_text(num(s, "quasi_static_change"), what);
  std::vector<double> de, dq;
  for (const json &x : arr(s, "samples"))
    {
      de.push_back(num(x, "void_ratio_difference"));
      dq.push_back(num(x, "q_difference"));
    }
  r.items.push_back(item("|e_dense − e_loose| / mean, residual", "≤ 0.10", mean_se(de), {0, 0.10}));
  r.items.push_back(item("|q_dense − q_loose| / mean, residual", "≤ 0.15", mean_se(dq), {0, 0.15}));
  // The samples TARGETS.md B4 asks for: two extreme void ratios of at least 400 grains.
  std::vector<double> e0_dense, e0_loose;
  for (const json &x : arr(s, "samples"))
    {
      e0_dense.push_back(x.contains("dense") ? num(x["dense"], "initial_void_ratio") : nan);
      e0_loose.push_back(x.contains("loose") ? num(x["loose"], "initial_void_ratio") : nan);
    }
  r.items.push_back(item("e0 of the dense sample", "≤ 0.16", mean_se(e0_dense), {0, 0.16}));
  r.items.push_back(item("e0 of the loose sample", "≥ 0.24", mean_se(e0_loose), {0.24, inf}));
  const double cells = num(s, "cells");
  r.items.push_back(item("grains per sample",
                         "≥ 400",
                         {cells * cells, 0.0, e0_loose.size()},
                         {400, inf},
                         "the same tessellation for both samples of a seed"));
  r.notes.push_back("choice: periodic cell, axial strain ramped with σ2 = p0 held (see "
                    "lab/README.md, rve critical-state)");
  // Diagnostic, not judged: the signed differences separate a systematic dense–loose gap
  // from the scatter of one seed's window means (the mean of |Δ| contains both).
  std::vector<double> signed_e, signed_q;
  for (const json &x : arr(s, "samples"))
    {
      const json  &d  = x.contains("dense") ? x["dense"] : json();
      const json  &l  = x.contains("loose") ? x["loose"] : json();
      const double ed = num(d, "residual_void_ratio"), el = num(l, "residual_void_ratio");
      const double qd = num(d, "residual_q_Pa"), ql = num(l, "residual_q_Pa");
      signed_e.push_back((ed - el) / (0.5 * (ed + el)));
      signed_q.push_back((qd - ql) / (0.5 * (qd + ql)));
    }
  const MeanSe me = mean_se(signed_e), mq = mean_se(signed_q);
  r.notes.push_back("signed (dense − loose) / mean, not judged: e " + fmt(me.mean, 3) + " ± " +
                    fmt(me.se, 2) + ", q " + fmt(mq.mean, 3) + " ± " + fmt(mq.se, 2) + " over " +
                    std::to_string(me.n) + " seeds");
  return r;
}

// ---------------------------------------------------------------------------------------
// E1 — envelope at σ1 = 200 kPa, σ2 = 120 kPa.
ReproduceRow row_b5(const std::map<std::string, ReproduceStage> &stages)
{
  ReproduceRow r = make_row(
      "B5", "initial Poisson ratio of B1 at 160 kPa", "ν0 = 0.07 (§3.6: kt chosen to give it)");
  BiaxialRuns b;
  if (!start_biaxial_row(stages, r, b))
    return r;
  const double        p160 = closest(b.pressures, 160e3);
  std::vector<double> nu, nu_ps;
  for (const std::uint64_t seed : b.seeds)
    {
      const json &x = b.at(seed, p160);
      nu.push_back(run_ok(x) ? num(x, "initial_poisson_ratio") : nan);
      nu_ps.push_back(run_ok(x) ? num(x, "initial_poisson_ratio_plane_strain") : nan);
    }
  r.items.push_back(item("ν0 = 1 − dεv/dε1 at the start (2D reading), " + kpa(p160),
                         "0.03–0.15",
                         mean_se(nu),
                         {0.03, 0.15}));
  const MeanSe ps = mean_se(nu_ps);
  r.notes.push_back("plane-strain reading r/(1 + r), r = 1 − dεv/dε1 (reported, no band): " +
                    fmt(ps.mean, 3) + " ± " + fmt(ps.se, 2));
  r.notes.push_back("initial slope: least squares over ε1 ≤ ε1_peak/10, at least three records "
                    "(choice, lab/biaxial_test.h)");
  r.notes.push_back("εv: the contour strain of the whole sample, summed from record to record "
                    "(MODEL.md §6; not the area enclosed by the membrane, which jumps when its "
                    "point set changes; choice, lab/biaxial_test.h)");
  return r;
}

/// The sample, boundary and |dσ| of an envelope stage, as a note: from its summary, or from
/// its `--boundary` argument for a summary written before the key existed.
std::string boundary_note(const ReproduceStage &st)
{
  const json &s = st.summary;
  std::string b = str(s, "boundary");
  for (std::size_t i = 0; b.empty() && i + 1 < st.args.size(); ++i)
    if (st.args[i] == "--boundary")
      b = st.args[i + 1];
  std::string text =
      b == "periodic" ? "our periodic cell under full stress control, cell strain (the coupling's "
                        "material point, not the thesis's sample)"
      : b == "membrane"
          ? "the thesis's sample: jagged perfect packing in the floppy membrane, applied "
            "pressures, contour strain of all grains (MODEL.md §7)"
          : "boundary not recorded";
  const double dsigma = num(s, "dsigma_Pa"), p = num(s, "p_Pa");
  if (std::isfinite(dsigma) && std::isfinite(p) && p > 0)
    text += "; |dσ| = " + fmt(dsigma / p, 2) + " p";
  return text;
}

/// "k of n" samples of an envelope summary whose plastic envelope is resolved.
std::string resolved_count(const json &s)
{
  int k = 0, n = 0;
  for (const json &x : arr(s, "per_sample"))
    {
      ++n;
      k += x.value("plastic_envelope_resolved", false);
    }
  return std::to_string(k) + " of " + std::to_string(n);
}

ReproduceRow row_e1(const std::map<std::string, ReproduceStage> &stages,
                    const std::string                           &stage = "envelope")
{
  ReproduceRow r = make_row("E1",
                            "envelope at σ1 = 200 kPa, σ2 = 120 kPa, 10×10 perfect packing",
                            "φ ≈ 87.2°, ψ ≈ 76.7° (one sample); 93.7°, 68.1° by the E4 lines");
  if (!usable(stages, stage, r))
    return r;
  const json         &s = stages.at(stage).summary;
  std::vector<double> phi, psi, diff, qs;
  for (const json &x : arr(s, "per_sample"))
    {
      const bool ok = str(x, "status") == "ok";
      phi.push_back(ok ? num(x, "yield_direction_deg") : nan);
      psi.push_back(ok ? num(x, "flow_direction_deg") : nan);
      diff.push_back(phi.back() - psi.back());
      qs.push_back(ok ? num(x, "quasi_static_change") : nan);
    }
  r.quasi_static = qs_text(qs.empty() ? nan : *std::max_element(qs.begin(), qs.end()),
                           "largest over the samples, probes at half the ramp rate");
  const double path = num(s, "path_quasi_static_change");
  if (std::isfinite(path))
    r.quasi_static +=
        "; path to (p, q) at half the rate: " + qs_text(path, "first sample, whole envelope");
  r.items.push_back(item("yield direction φ [°]", "84.5–96.5", mean_se(phi), {84.5, 96.5}));
  r.items.push_back(item("flow direction ψ [°]", "66.4–78.4", mean_se(psi), {66.4, 78.4}));
  r.items.push_back(item("φ − ψ [°] (non-associated)", "5–30", mean_se(diff), {5, 30}));
  r.notes.push_back(boundary_note(stages.at(stage)));
  r.notes.push_back("resolved plastic envelopes (h < 10 E): " + resolved_count(s) +
                    "; sliding fraction " + fmt(num(s, "sliding_fraction"), 3) +
                    ", contacts at the friction limit " + fmt(num(s, "coulomb_limit_fraction"), 3) +
                    ", plastic modulus h " + fmt(num(s, "plastic_modulus_Pa") / 1e6, 4) +
                    " MPa (means over the samples)");
  return r;
}

// ---------------------------------------------------------------------------------------
// E2–E5 — the response sweep. Per (p, q/p) state the per-sample envelope keys.
struct ResponseGrid
{
  std::vector<double>                       pressures, ratios;
  std::map<std::pair<double, double>, json> state; ///< (p, q/p) → state
  std::size_t                               samples  = 0;
  double                                    worst_qs = nan;
};

ResponseGrid response_grid(const json &s)
{
  ResponseGrid     g;
  std::set<double> ps, rs;
  for (const json &x : arr(s, "states"))
    {
      const double p = num(x, "p_Pa"), q = num(x, "q_over_p");
      ps.insert(p);
      rs.insert(q);
      g.state[{p, q}] = x;
      g.samples       = std::max(g.samples, arr(x, "per_sample").size());
      for (const json &k : arr(x, "per_sample"))
        {
          const double c = num(k, "quasi_static_change");
          if (std::isfinite(c) && !(c <= g.worst_qs))
            g.worst_qs = c;
        }
    }
  g.pressures.assign(ps.begin(), ps.end());
  g.ratios.assign(rs.begin(), rs.end());
  return g;
}

/// Per-sample values of `key` at (p, q/p), read from the sub-object `object` of each sample
/// when given (e.g. "direct_check"); NaN for a missing state, sample or key.
std::vector<double> per_sample(const ResponseGrid &g,
                               double              p,
                               double              ratio,
                               const std::string  &key,
                               const std::string  &object = "")
{
  static const json   none;
  std::vector<double> v(g.samples, nan);
  const auto          it = g.state.find({p, ratio});
  if (it == g.state.end())
    return v;
  const json &list = arr(it->second, "per_sample");
  for (std::size_t i = 0; i < list.size() && i < v.size(); ++i)
    {
      const json &x =
          object.empty() ? list[i] : (list[i].contains(object) ? list[i][object] : none);
      v[i] = num(x, key);
    }
  return v;
}

bool has_ratio(const ResponseGrid &g, double r)
{
  return std::any_of(
      g.ratios.begin(), g.ratios.end(), [&](double x) { return std::abs(x - r) < 1e-9; });
}

/// The (state, seed) pairs of the sweep whose sample failed, with the reason when recorded
/// ("" when none failed). Worst-over-states items use the states each seed reached.
std::string failed_samples_note(const ResponseGrid &g)
{
  std::string s;
  for (const auto &[key, st] : g.state)
    {
      const json &list = arr(st, "per_sample");
      for (const json &x : list)
        if (!std::isfinite(num(x, "E_Pa")))
          {
            const std::string why = str(x, "status");
            s += (s.empty() ? "" : "; ") + std::string("p = ") + fmt(key.first / 1e3, 4) +
                 " kPa, q/p = " + fmt(key.second, 2) + ", seed " +
                 std::to_string(x.value("seed", 0ULL)) + (why.empty() ? "" : ": " + why);
          }
    }
  return s.empty() ? s
                   : "samples that did not reach or relax at their state (left out of that "
                     "state's statistics; worst-over-states items use the states each seed "
                     "reached): " +
                         s;
}

/// "measured at 160, 1280 kPa (…)" for rows whose experiment names four pressures.
std::string pressures_note(const ResponseGrid &g)
{
  std::string s = "measured at p =";
  for (std::size_t i = 0; i < g.pressures.size(); ++i)
    s += (i ? ", " : " ") + fmt(g.pressures[i] / 1e3, 4);
  s += " kPa";
  if (g.pressures.size() < 4)
    s += " (choice: the end pressures only; the perfect packing is scale-free, see "
         "lab/README.md, rve reproduce)";
  return s;
}

/// Common start of the rows of the response sweep: the grid, the quasi-static check and the
/// failed samples of `r`; false when the stage is missing.
bool start_response_row(const std::map<std::string, ReproduceStage> &stages,
                        ReproduceRow                                &r,
                        ResponseGrid                                &g,
                        const std::string                           &stage)
{
  if (!usable(stages, stage, r))
    return false;
  g = response_grid(stages.at(stage).summary);
  r.notes.push_back(boundary_note(stages.at(stage)));
  r.quasi_static =
      qs_text(g.worst_qs, "largest over states and samples, probes at half the ramp rate");
  if (const std::string f = failed_samples_note(g); !f.empty())
    r.notes.push_back(f);
  return true;
}

ReproduceRow row_e2(const std::map<std::string, ReproduceStage> &stages,
                    const std::string                           &stage = "response")
{
  ReproduceRow r =
      make_row("E2",
               "elastic envelopes at p = 160 kPa, q/p = 0 … 0.7",
               "centred ellipses; α ≈ 0 for q/p ≤ 0.4; compression–shear coupling above");
  ResponseGrid g;
  if (!start_response_row(stages, r, g, stage))
    return r;
  const double p = closest(g.pressures, 160e3);
  for (const double q : g.ratios)
    if (q <= 0.4 + 1e-9)
      r.items.push_back(item("α at q/p = " + fmt(q, 2) + ", " + kpa(p),
                             "|α| < 0.03",
                             mean_se(per_sample(g, p, q, "alpha")),
                             {-0.03, 0.03}));
  if (has_ratio(g, 0.7))
    {
      std::vector<double> a = per_sample(g, p, 0.7, "alpha");
      for (double &x : a)
        x = std::abs(x);
      r.items.push_back(item("|α| at q/p = 0.7, " + kpa(p), "> 0.1", mean_se(a), {0.1, inf}));
    }
  else
    r.notes.push_back("q/p = 0.7 was not in the sweep");
  return r;
}

ReproduceRow row_e3(const std::map<std::string, ReproduceStage> &stages,
                    const std::string                           &stage = "response")
{
  ReproduceRow r = make_row("E3",
                            "E, ν, α vs q/p at p = 0.16, 0.32, 0.64, 1.28 MPa",
                            "E in 100–260 MPa, E ≈ E(0)(1 − 22.5 a) for all four pressures, "
                            "falling above q/p = 0.4; ν ≈ 0.06–0.2 rising with q/p");
  ResponseGrid g;
  if (!start_response_row(stages, r, g, stage))
    return r;
  const double        plo = closest(g.pressures, 160e3), phi = closest(g.pressures, 1280e3);
  std::vector<double> e0 = per_sample(g, plo, 0.0, "E_Pa");
  for (double &x : e0)
    x /= 1e6;
  r.items.push_back(item("E(" + kpa(plo) + ", q = 0) [MPa]", "100–260", mean_se(e0), {100, 260}));
  {
    const std::vector<double> a = per_sample(g, phi, 0.0, "E_Pa"),
                              b = per_sample(g, plo, 0.0, "E_Pa");
    std::vector<double> ratio;
    for (std::size_t i = 0; i < a.size(); ++i)
      ratio.push_back(a[i] / b[i]);
    const MeanSe m = mean_se(ratio);
    r.notes.push_back("E(" + kpa(phi) + ") / E(" + kpa(plo) +
                      ") at q = 0 (reported, no band: the "
                      "thesis states no rise with p): " +
                      fmt(m.mean, 3) + " ± " + fmt(m.se, 2));
  }
  if (has_ratio(g, 0.7) && has_ratio(g, 0.4))
    for (const double p : g.pressures)
      {
        const std::vector<double> a = per_sample(g, p, 0.7, "E_Pa"),
                                  b = per_sample(g, p, 0.4, "E_Pa");
        std::vector<double> ratio;
        for (std::size_t i = 0; i < a.size(); ++i)
          ratio.push_back(a[i] / b[i]);
        r.items.push_back(
            item("E(q/p = 0.7) / E(q/p = 0.4), " + kpa(p), "≤ 0.9", mean_se(ratio), {-inf, 0.9}));
      }
  for (const double p : g.pressures)
    r.items.push_back(item(
        "ν(q = 0), " + kpa(p), "0.03–0.15", mean_se(per_sample(g, p, 0.0, "nu")), {0.03, 0.15}));
  if (has_ratio(g, 0.7))
    for (const double p : g.pressures)
      {
        const std::vector<double> a = per_sample(g, p, 0.7, "nu"), b = per_sample(g, p, 0.0, "nu");
        std::vector<double>       rise;
        for (std::size_t i = 0; i < a.size(); ++i)
          rise.push_back(a[i] - b[i]);
        r.items.push_back(
            item("ν(q/p = 0.7) − ν(q = 0), " + kpa(p), "> 0", mean_se(rise), {0, inf}));
      }
  // Fourier vs direct R(0°), R(90°): the largest relative difference over the states.
  std::vector<double> worst_e(g.samples, 0.0), worst_nu(g.samples, 0.0);
  std::vector<double> worst_e_below(g.samples, 0.0), worst_nu_below(g.samples, 0.0);
  double              top_ratio = -inf;
  for (const auto &[key, x] : g.state)
    top_ratio = std::max(top_ratio, key.second);
  for (const auto &[key, x] : g.state)
    {
      const std::vector<double> de =
          per_sample(g, key.first, key.second, "E_relative_difference", "direct_check");
      const std::vector<double> dn =
          per_sample(g, key.first, key.second, "nu_relative_difference", "direct_check");
      const bool below = key.second < top_ratio - 1e-9;
      for (std::size_t i = 0; i < g.samples; ++i)
        {
          if (std::isfinite(de[i]))
            {
              worst_e[i] = std::max(worst_e[i], de[i]);
              if (below)
                worst_e_below[i] = std::max(worst_e_below[i], de[i]);
            }
          if (std::isfinite(dn[i]))
            {
              worst_nu[i] = std::max(worst_nu[i], dn[i]);
              if (below)
                worst_nu_below[i] = std::max(worst_nu_below[i], dn[i]);
            }
        }
    }
  r.items.push_back(item("Fourier vs direct E, largest relative difference over the states",
                         "≤ 0.05",
                         mean_se(worst_e),
                         {0, 0.05}));
  r.items.push_back(item("Fourier vs direct ν, largest relative difference over the states",
                         "≤ 0.05",
                         mean_se(worst_nu),
                         {0, 0.05}));
  {
    const MeanSe be = mean_se(worst_e_below), bn = mean_se(worst_nu_below);
    r.notes.push_back("Fourier vs direct without the highest ratio q/p = " + fmt(top_ratio, 2) +
                      " (not judged): largest E difference " + fmt(be.mean, 3) + " ± " +
                      fmt(be.se, 2) + ", ν " + fmt(bn.mean, 3) + " ± " + fmt(bn.se, 2));
  }
  r.notes.push_back("the initial biaxial ν0 ≈ 0.07 of the thesis is row B5");
  r.notes.push_back(pressures_note(g));
  return r;
}

ReproduceRow row_e4(const std::map<std::string, ReproduceStage> &stages,
                    const std::string                           &stage = "response")
{
  ReproduceRow r =
      make_row("E4",
               "flow rule vs q/p (4 pressures)",
               "φ = 78.9° + 59.1° q/p, ψ = 46° + 88.3° q/p; ψ < φ; ψ crosses 90° near q/p = 0.5");
  ResponseGrid g;
  if (!start_response_row(stages, r, g, stage))
    return r;
  // Per sample: least squares over the states whose plastic envelope is resolved (h < 10 E,
  // the rule of `rve response`), all pressures together.
  std::vector<double> phi0, phi1, psi0, psi1, cross, gap;
  for (std::size_t i = 0; i < g.samples; ++i)
    {
      std::vector<double> x, f, s;
      for (const auto &[key, st] : g.state)
        {
          const json &list = arr(st, "per_sample");
          if (i >= list.size() || !list[i].value("plastic_envelope_resolved", false))
            continue;
          x.push_back(key.second);
          f.push_back(num(list[i], "yield_direction_deg"));
          s.push_back(num(list[i], "flow_direction_deg"));
        }
      const auto a = fit_line(x, f), b = fit_line(x, s);
      phi0.push_back(a.first);
      phi1.push_back(a.second);
      psi0.push_back(b.first);
      psi1.push_back(b.second);
      cross.push_back(b.second > 0 ? (90 - b.first) / b.second : nan);
      double d = 0;
      for (std::size_t k = 0; k < f.size(); ++k)
        d += (f[k] - s[k]) / f.size();
      gap.push_back(f.empty() ? nan : d);
    }
  r.items.push_back(item("φ0 [°]", "78.9 ± 10", mean_se(phi0), {68.9, 88.9}));
  r.items.push_back(item("φ0′ [°]", "59.1 ± 25", mean_se(phi1), {34.1, 84.1}));
  r.items.push_back(item("ψ0 [°]", "46 ± 10", mean_se(psi0), {36, 56}));
  r.items.push_back(item("ψ0′ [°]", "88.3 ± 25", mean_se(psi1), {63.3, 113.3}));
  r.items.push_back(
      item("q/p where the ψ line crosses 90°", "0.35–0.65", mean_se(cross), {0.35, 0.65}));
  r.items.push_back(
      item("mean φ − ψ over the resolved states [°] (ψ < φ)", "> 0", mean_se(gap), {0, inf}));
  r.notes.push_back("fits over the states with a resolved plastic envelope (h < 10 E), per "
                    "sample, all pressures together");
  r.notes.push_back(pressures_note(g));
  return r;
}

ReproduceRow row_e5(const std::map<std::string, ReproduceStage> &stages,
                    const std::string                           &stage = "response")
{
  ReproduceRow r =
      make_row("E5",
               "envelope fits (MODEL.md §7)",
               "the elasto-plastic law (two half-ellipses) fits better than the hypoplastic one");
  ResponseGrid g;
  if (!start_response_row(stages, r, g, stage))
    return r;
  std::vector<double> worst(g.samples, 0.0);
  int                 n_states = 0;
  for (const auto &[key, st] : g.state)
    {
      if (key.second < 0.2 - 1e-9)
        continue;
      ++n_states;
      const std::vector<double> a =
          per_sample(g, key.first, key.second, "fit_residual_elastoplastic");
      const std::vector<double> b =
          per_sample(g, key.first, key.second, "fit_residual_hypoplastic");
      for (std::size_t i = 0; i < g.samples; ++i)
        if (std::isfinite(a[i] / b[i]))
          worst[i] = std::max(worst[i], a[i] / b[i]);
    }
  r.items.push_back(item("largest residual ratio elasto-plastic / hypoplastic over the " +
                             std::to_string(n_states) + " states with q/p ≥ 0.2",
                         "< 1",
                         mean_se(worst),
                         {0, 1}));
  return r;
}

// ---------------------------------------------------------------------------------------
// C1 — cyclic loading (MODEL.md §8).
ReproduceRow row_c1(const std::map<std::string, ReproduceStage> &stages)
{
  ReproduceRow r = make_row(
      "C1",
      "cyclic loading, Δσ = 0.6 p0, p0 = 160 kPa",
      "ratcheting regimes of constant Δγ per cycle separated by bursts; Φ ≈ 0.848, rising");
  if (!usable(stages, "cyclic", r))
    return r;
  const json &s  = stages.at("cyclic").summary;
  r.quasi_static = qs_text(num(s, "quasi_static_change"),
                           "γ amplitude of cycle 1 and ratchet γ3 − γ1 at 2 t0, first sample");
  // Per sample (cyclic/summary.json `per_sample`): a failed run counts as no value.
  std::vector<double> longest, phi_last, phi_rise, control;
  double              max_r2 = nan;
  std::size_t         bursts = 0, cycles_run = 0;
  for (const json &p : arr(s, "per_sample"))
    {
      const bool  ok = p.value("ok", false);
      const json &g  = p.contains("longest_regime") ? p["longest_regime"] : json();
      longest.push_back(!ok ? nan : g.is_object() ? num(g, "cycles") : 0.0);
      if (ok && g.is_object())
        max_r2 = std::isfinite(max_r2) ? std::max(max_r2, num(g, "r2")) : num(g, "r2");
      phi_last.push_back(ok ? num(p, "volume_fraction_last") : nan);
      phi_rise.push_back(ok ? num(p, "volume_fraction_last") - num(p, "volume_fraction_first")
                            : nan);
      const json &c = p.contains("mu_infinite_control") ? p["mu_infinite_control"] : json();
      control.push_back(num(c, "mean_abs_accumulation_second_half"));
      bursts += arr(p, "bursts").size();
      cycles_run = std::max(cycles_run, static_cast<std::size_t>(num(p, "cycles_run")));
    }
  // TARGETS.md C1: 3 samples suffice for this row (each is hours of CPU).
  const std::size_t c1_samples = 3;
  r.items.push_back(item("longest ratcheting regime [cycles] (R² ≥ 0.95, lab/ratcheting.h)",
                         "≥ 200",
                         mean_se(longest),
                         {200, inf},
                         "of " + std::to_string(cycles_run) + " cycles",
                         c1_samples));
  r.items.push_back(
      item("Φ after the last cycle", "0.83–0.87", mean_se(phi_last), {0.83, 0.87}, "", c1_samples));
  r.items.push_back(
      item("Φ_last − Φ_first (rising)", "> 0", mean_se(phi_rise), {0, inf}, "", c1_samples));
  // The length and rate TARGETS.md asks for: ≥ 1 000 cycles at t0/ts = 10⁴, at least 600
  // where the budget forces it (the band here), ts = √(ρℓ²/kn) = 25 µs (MODEL.md §4).
  std::vector<double> cycles_per_sample;
  for (const json &p : arr(s, "per_sample"))
    cycles_per_sample.push_back(p.value("ok", false) ? num(p, "cycles_run") : nan);
  r.items.push_back(item("cycles per sample",
                         "≥ 600 (TARGETS.md: 1 000, at least 600 where the budget forces it)",
                         mean_se(cycles_per_sample),
                         {600, inf},
                         "",
                         c1_samples));
  constexpr double ts = 2.5e-5; // [s]
  const double     t0 = num(s, "t0_s");
  r.items.push_back(item("t0/ts",
                         "≥ 10⁴",
                         {t0 / ts, 0.0, arr(s, "per_sample").size()},
                         {1e4 * (1 - 1e-12), inf},
                         "",
                         c1_samples));
  // The μ = ∞ run is a diagnostic (TARGETS.md: the thesis has no band for it).
  const json  &ctrl = s.contains("mu_infinite_control") ? s["mu_infinite_control"] : json();
  const MeanSe cm   = mean_se(control);
  r.notes.push_back("μ = ∞ control (diagnostic, not judged): mean |γ_N − γ_{N−1}| over the "
                    "second half of its " +
                    fmt(num(ctrl, "cycles"), 3) + " cycles " + fmt(cm.mean, 4) + " ± " +
                    fmt(cm.se, 2) + " over " + std::to_string(cm.n) + " samples");
  r.notes.push_back("integration of the cycles: " + str(s, "integrator") +
                    " at dt = " + fmt(num(s, "time_step_s"), 3) + " s, " + str(s, "clip") +
                    " clip; preparation: " + fmt(num(s, "preparation_cycles"), 4) +
                    " wall-load cycles, Φ = " + fmt(num(s, "initial_volume_fraction"), 4) +
                    " at the start of the cycles (first sample)");
  r.notes.push_back("regime: R² ≥ 0.95 of the line of γ_N (TARGETS.md), halves' slopes within "
                    "a factor 1.5, no burst increment; the largest R² of the longest regimes: " +
                    fmt(max_r2, 4));
  r.notes.push_back("bursts between regimes over the samples: " + std::to_string(bursts) +
                    " (cyclic/summary.json `per_sample` `bursts`)");
  r.notes.push_back("cycles per hour of this run: " + fmt(num(s, "cycles_per_hour"), 4) +
                    " (thesis 20 at t0 = 0.25 s)");
  return r;
}
} // namespace

Verdict combine_verdicts(const std::vector<ReproduceItem> &items)
{
  if (items.empty())
    return Verdict::inconclusive;
  bool inconclusive = false;
  for (const ReproduceItem &i : items)
    {
      if (i.verdict == Verdict::miss)
        return Verdict::miss;
      inconclusive |= i.verdict == Verdict::inconclusive;
    }
  return inconclusive ? Verdict::inconclusive : Verdict::pass;
}

std::vector<ReproduceRow> evaluate_rows(const std::map<std::string, ReproduceStage> &stages)
{
  std::vector<ReproduceRow> rows = {row_v1(stages),
                                    row_b1(stages),
                                    row_b2(stages),
                                    row_b3(stages),
                                    row_b4(stages),
                                    row_b5(stages),
                                    row_e1(stages),
                                    row_e2(stages),
                                    row_e3(stages),
                                    row_e4(stages),
                                    row_e5(stages),
                                    row_c1(stages)};
  // Our periodic cell beside the envelope rows (never in their place).
  for (ReproduceRow r : {row_e1(stages, "envelope_periodic"),
                         row_e2(stages, "response_periodic"),
                         row_e3(stages, "response_periodic"),
                         row_e4(stages, "response_periodic"),
                         row_e5(stages, "response_periodic")})
    {
      r.variant = true;
      r.id += "-periodic";
      rows.push_back(std::move(r));
    }
  for (ReproduceRow &r : rows)
    {
      r.verdict = combine_verdicts(r.items);
      r.seeds   = r.items.empty() ? 0 : std::numeric_limits<std::size_t>::max();
      for (const ReproduceItem &i : r.items)
        r.seeds = std::min(r.seeds, i.value.n);
      for (ReproduceItem &i : r.items)
        if (i.verdict == Verdict::inconclusive && i.note.empty())
          i.note =
              i.value.n < 5 ? "fewer than 5 seeds" : "standard error above half the band width";
    }
  return rows;
}

namespace
{
std::string value_text(const MeanSe &m)
{
  if (!std::isfinite(m.se))
    return fmt(m.mean, 4);
  return fmt(m.mean, 4) + " ± " + fmt(m.se, 2);
}

std::string hms(double s)
{
  if (!std::isfinite(s))
    return "n/a";
  std::ostringstream o;
  const long         t = std::lround(s);
  if (t >= 3600)
    o << t / 3600 << " h " << std::setw(2) << std::setfill('0') << (t % 3600) / 60 << " min";
  else if (t >= 60)
    o << t / 60 << " min " << std::setw(2) << std::setfill('0') << t % 60 << " s";
  else
    o << fmt(s, 3) << " s";
  return o.str();
}

std::string joined(const std::vector<std::string> &v)
{
  std::string s;
  for (const std::string &x : v)
    s += (s.empty() ? "" : " ") + x;
  return s;
}
} // namespace

void write_reproduce_report(const std::filesystem::path                 &dir,
                            const std::map<std::string, ReproduceStage> &stages,
                            const std::vector<ReproduceRow>             &rows,
                            const std::string                           &header_note)
{
  double total_cpu = 0, total_wall = 0;
  for (const auto &[name, st] : stages)
    if (st.exit_code >= 0)
      {
        total_cpu += st.cpu_s;
        total_wall += st.wall_s;
      }
  std::ostringstream md;
  md << "# Reproduction of the thesis targets (TARGETS.md)\n\n"
     << "Generated by `rve reproduce`; do not edit by hand (rerun the command). " << header_note
     << "\n\nPass rule (TARGETS.md): a condition passes when the mean over the seeds lies in "
        "its band; it is INCONCLUSIVE with fewer than 5 seeds or when the standard error "
        "exceeds half the band's width. A row is MISS when one of its conditions misses, "
        "otherwise INCONCLUSIVE when one is, otherwise PASS. Values are mean ± standard error "
        "over the seeds.\n\n";
  auto table = [&](bool variants) {
    md << "| row | experiment | verdict | seeds | quasi-static check | CPU of its stage |\n"
          "|---|---|---|---|---|---|\n";
    for (const ReproduceRow &r : rows)
      {
        if (r.variant != variants)
          continue;
        const auto it = stages.find(r.stage);
        md << "| " << r.id << " | " << r.experiment << " | **" << to_string(r.verdict) << "** | "
           << r.seeds << " | " << r.quasi_static << " | "
           << (it != stages.end() && it->second.exit_code >= 0
                   ? hms(it->second.cpu_s) + " (`" + r.stage + "`)"
                   : "not run")
           << " |\n";
      }
  };
  table(false);
  md << "\nOurs, beside the envelope rows and never in their place: the same bands on the "
        "periodic cell of the coupling (its material point), not the thesis's sample.\n\n";
  table(true);
  md << "\nTotal: " << hms(total_cpu) << " of CPU, " << hms(total_wall)
     << " of wall-clock time (sum over the stages as they ran).\n";
  for (const ReproduceRow &r : rows)
    {
      md << "\n## " << r.id << " — " << r.experiment << ": " << to_string(r.verdict) << "\n\n"
         << "Thesis: " << r.thesis << ".\n\n";
      if (!r.items.empty())
        {
          md << "| condition | measured | band | verdict | n | note |\n|---|---|---|---|---|---|\n";
          for (const ReproduceItem &i : r.items)
            md << "| " << cell(i.name) << " | " << value_text(i.value) << " | " << cell(i.band_text)
               << " | " << to_string(i.verdict) << " | " << i.value.n << " | " << cell(i.note)
               << " |\n";
        }
      for (const std::string &n : r.notes)
        md << "\n- " << n;
      md << "\n\nQuasi-static check: " << r.quasi_static << ".\n";
    }
  // Stages in the order of the rows they measure.
  std::vector<std::string> order;
  for (const ReproduceRow &r : rows)
    if (stages.count(r.stage) && std::find(order.begin(), order.end(), r.stage) == order.end())
      order.push_back(r.stage);
  for (const auto &[name, st] : stages)
    if (std::find(order.begin(), order.end(), name) == order.end())
      order.push_back(name);
  md << "\n## Stages\n\n| stage | rows | command | CPU | wall | exit "
        "|\n|---|---|---|---|---|---|\n";
  for (const std::string &name : order)
    {
      const ReproduceStage &st = stages.at(name);
      md << "| `" << name << "` | " << st.rows << " | `rve " << st.command << ' ' << joined(st.args)
         << "` | " << (st.exit_code >= 0 ? hms(st.cpu_s) : "not run") << " | "
         << (st.exit_code >= 0 ? hms(st.wall_s) : "") << " | "
         << (st.exit_code >= 0 ? std::to_string(st.exit_code) : "") << " |\n";
    }
  md << "\n## Plots\n\n";
  for (const std::string &name : order)
    {
      std::vector<std::string> pngs;
      std::error_code          ec;
      if (std::filesystem::is_directory(dir / name, ec))
        for (const auto &e : std::filesystem::directory_iterator(dir / name))
          if (e.path().extension() == ".png")
            pngs.push_back(e.path().filename().string());
      std::sort(pngs.begin(), pngs.end());
      for (const std::string &p : pngs)
        md << "![" << name << ": " << p << "](" << name << '/' << p << ")\n";
    }

  std::ostringstream json_text;
  util::JsonWriter   j(json_text);
  j.begin_object();
  j.field("program", "rve reproduce");
  for (const bool variants : {false, true})
    {
      // "rows": the TARGETS.md rows on the thesis's samples; "variant_rows": ours beside them
      j.key(variants ? "variant_rows" : "rows");
      j.begin_array();
      for (const ReproduceRow &r : rows)
        {
          if (r.variant != variants)
            continue;
          j.begin_object();
          j.field("id", r.id);
          j.field("verdict", to_string(r.verdict));
          j.field("seeds", static_cast<long long>(r.seeds));
          j.field("stage", r.stage);
          j.field("quasi_static", r.quasi_static);
          const auto it = stages.find(r.stage);
          j.field("cpu_s", it != stages.end() ? it->second.cpu_s : nan);
          j.key("items");
          j.begin_array();
          for (const ReproduceItem &i : r.items)
            {
              j.begin_object();
              j.field("name", i.name);
              j.field("mean", i.value.mean);
              j.field("se", i.value.se);
              j.field("n", static_cast<long long>(i.value.n));
              j.field("band_lo", i.band.lo);
              j.field("band_hi", i.band.hi);
              j.field("verdict", to_string(i.verdict));
              j.end_object();
            }
          j.end_array();
          j.key("notes");
          j.begin_array();
          for (const std::string &n : r.notes)
            j.value(n);
          j.end_array();
          j.end_object();
        }
      j.end_array();
    }
  j.key("stages");
  j.begin_array();
  for (const auto &[name, st] : stages)
    {
      j.begin_object();
      j.field("name", name);
      j.field("command", st.command);
      j.key("args");
      j.begin_array();
      for (const std::string &a : st.args)
        j.value(a);
      j.end_array();
      j.field("rows", st.rows);
      j.field("cpu_s", st.cpu_s);
      j.field("wall_s", st.wall_s);
      j.field("exit_code", st.exit_code);
      j.end_object();
    }
  j.end_array();
  j.field("total_cpu_s", total_cpu);
  j.field("total_wall_s", total_wall);
  j.end_object();
  // report.md, then summary.json, each complete or absent (util/atomic_file.h)
  util::write_file_atomically((dir / "report.md").string(), md.str());
  write_summary(dir, json_text.str());
}
namespace
{
/// CPU time of this process and of its finished children (plot scripts) [s].
double cpu_seconds()
{
  auto seconds = [](const rusage &u) {
    return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
           1e-6 * u.ru_stime.tv_usec;
  };
  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  return seconds(self) + seconds(children);
}

ReproduceStage
stage(std::string name, std::string command, std::vector<std::string> args, std::string rows)
{
  ReproduceStage s;
  s.name    = std::move(name);
  s.command = std::move(command);
  s.args    = std::move(args);
  s.rows    = std::move(rows);
  return s;
}

} // namespace

std::vector<ReproduceStage> make_reproduce_stages(const ReproducePlan &o)
{
  const int                cyclic_cycles         = o.cyclic_cycles;
  const double             cyclic_t0             = o.cyclic_t0;
  const int                cyclic_samples        = o.cyclic_samples;
  const int                cyclic_control_cycles = o.cyclic_control_cycles;
  const int                cyclic_prep_cycles    = o.cyclic_prep_cycles;
  const int                biaxial_samples       = o.biaxial_samples;
  const std::string        seed = std::to_string(o.seed), samples = std::to_string(o.samples);
  const std::string        threads = std::to_string(o.threads);
  std::vector<std::string> common  = {"--seed", seed, "--samples", samples, "--threads", threads};
  if (!o.plot)
    common.push_back("--no-plot");
  auto with = [&](std::vector<std::string> a, const std::vector<std::string> &base) {
    a.insert(a.end(), base.begin(), base.end());
    return a;
  };
  std::vector<ReproduceStage> s;
  // The envelope stages: the thesis's sample (membrane) judges E1–E5, our periodic cell is
  // reported beside it. **choice:** |dσ| = 10⁻³ p on the membrane sample (the axes of the
  // thesis's Fig. 6.2; at 10⁻⁴ p its plastic envelope is below the resolution, lab/README.md).
  auto envelope_stages = [&](const std::vector<std::string> &e1,
                             const std::vector<std::string> &grid) {
    const std::vector<std::string> membrane = {"--boundary", "membrane", "--dsigma", "1e-3"},
                                   periodic = {"--boundary", "periodic"};
    s.push_back(stage("envelope", "envelope", with(with(membrane, e1), common), "E1"));
    s.push_back(
        stage("envelope_periodic", "envelope", with(with(periodic, e1), common), "E1 (ours)"));
    s.push_back(stage("response", "response", with(with(membrane, grid), common), "E2 E3 E4 E5"));
    s.push_back(stage(
        "response_periodic", "response", with(with(periodic, grid), common), "E2 E3 E4 E5 (ours)"));
  };
  const std::vector<std::string> voronoi_common = {
      "--a", "1", "--seed", seed, "--samples", samples};
  if (!o.quick)
    {
      s.push_back(stage("voronoi", "voronoi", with({"--cells", "60"}, voronoi_common), "V1"));
      const std::vector<std::string> e1 = {
          "--sigma1", "200e3", "--sigma2", "120e3", "--path-check"};
      const std::vector<std::string> grid = {"--pressures",
                                             "160e3,1280e3",
                                             "--ratios",
                                             "0,0.1,0.2,0.3,0.4,0.5,0.6,0.7",
                                             "--directions",
                                             "18"};
      envelope_stages(e1, grid);
      // One sample more than the others: a membrane that fails before the peak leaves a run
      // out (B1), and the pass rule needs five seeds.
      std::vector<std::string> b = {"--pressures",
                                    "40,80,160,320,640,1280",
                                    "--cells",
                                    "20",
                                    "--strain",
                                    "0.08",
                                    "--seed",
                                    seed,
                                    "--samples",
                                    std::to_string(biaxial_samples),
                                    "--threads",
                                    threads,
                                    // The thesis's sample (§3.3's fjords): the jagged outline,
                                    // whose compression settles with the flip hold
                                    // (lab/README.md, `rve biaxial`).
                                    "--outline",
                                    "jagged",
                                    "--flip-hold",
                                    "100000"};
      if (!o.plot)
        b.push_back("--no-plot");
      s.push_back(stage("biaxial", "biaxial", b, "B1 B2 B3 B5"));
      // TARGETS.md B4 asks for at least 400 grains per sample: 20 × 20.
      s.push_back(stage(
          "critical", "critical-state", with({"--cells", "20", "--strain", "0.5"}, common), "B4"));
      // One thread per sample when more than one is allowed: the samples' runs are equally
      // long, so on 2 cores five threads finish in 2.5 run lengths instead of 3 (the results
      // do not depend on the thread count).
      const int cyclic_threads = o.threads > 1 ? std::max(o.threads, cyclic_samples) : 1;
      // C1 at the thesis's rate (t0/ts = 10⁴) is hours per sample: **choice** (lab/README.md)
      // velocity Verlet at ts/5 with the walk clip for the cycles (cyclic_bench: closer to
      // Gear at ts/20 than the thesis's Gear at ts/10 is), after a long preparation.
      std::vector<std::string> c = {"--cycles",
                                    std::to_string(cyclic_cycles),
                                    "--t0",
                                    util::JsonWriter::format_number(cyclic_t0),
                                    "--seed",
                                    seed,
                                    "--samples",
                                    std::to_string(cyclic_samples),
                                    "--control-cycles",
                                    std::to_string(cyclic_control_cycles),
                                    "--prep-cycles",
                                    std::to_string(cyclic_prep_cycles),
                                    "--integrator",
                                    "verlet",
                                    "--time-step",
                                    "5e-6",
                                    "--clip",
                                    "walk",
                                    "--threads",
                                    std::to_string(cyclic_threads)};
      if (!o.plot)
        c.push_back("--no-plot");
      s.push_back(stage("cyclic", "cyclic", c, "C1"));
    }
  else
    {
      s.push_back(stage("voronoi", "voronoi", with({"--cells", "20"}, voronoi_common), "V1"));
      const std::vector<std::string> e1 = {
          "--cells", "6", "--directions", "8", "--qs-directions", "1", "--no-elastic-check"};
      const std::vector<std::string> grid = {"--cells",
                                             "6",
                                             "--pressures",
                                             "160e3,1280e3",
                                             "--ratios",
                                             "0,0.4,0.7",
                                             "--directions",
                                             "8",
                                             "--qs-directions",
                                             "1"};
      envelope_stages(e1, grid);
      s.push_back(stage("biaxial",
                        "biaxial",
                        with({"--quick", "--pressures", "160,640"}, common),
                        "B1 B2 B3 B5"));
      s.push_back(stage("critical", "critical-state", with({"--quick"}, common), "B4"));
      std::vector<std::string> c = {
          "--quick", "--control-cycles", "2", "--seed", seed, "--threads", threads};
      if (!o.plot)
        c.push_back("--no-plot");
      s.push_back(stage("cyclic", "cyclic", c, "C1"));
    }
  return s;
}

namespace
{
nlohmann::json read_json(const std::filesystem::path &path)
{
  std::ifstream in(path);
  if (!in)
    return nullptr;
  try
    {
      return nlohmann::json::parse(in);
    }
  catch (const nlohmann::json::exception &e)
    {
      std::cerr << "rve reproduce: '" << path.string() << "' is not valid JSON (" << e.what()
                << "); the stage counts as not run\n";
      return nullptr;
    }
}

/// The arguments that decide a stage's results: all but `--threads N` (the commands give
/// bit-identical results for any thread count).
std::vector<std::string> result_args(const std::vector<std::string> &args)
{
  std::vector<std::string> r;
  for (std::size_t i = 0; i < args.size(); ++i)
    if (args[i] == "--threads" && i + 1 < args.size())
      ++i;
    else
      r.push_back(args[i]);
  return r;
}

} // namespace

/// What DIR/checkpoints holds of a stage in progress (ReproduceStage::progress): the runs
/// finished (run_*.json) and the cycles done by the running ones (state_*.json of rve
/// cyclic); empty without checkpoints.
std::string stage_progress(const std::filesystem::path &dir)
{
  const std::filesystem::path cp = dir / "checkpoints";
  if (!std::filesystem::is_directory(cp))
    return "";
  std::size_t                        finished = 0;
  std::vector<int>                   running;
  std::vector<std::filesystem::path> files;
  for (const auto &f : std::filesystem::directory_iterator(cp))
    files.push_back(f.path());
  std::sort(files.begin(), files.end());
  for (const std::filesystem::path &f : files)
    {
      const std::string n = f.filename().string();
      if (f.extension() != ".json")
        continue;
      if (n.rfind("run_", 0) == 0)
        ++finished;
      else if (n.rfind("state_", 0) == 0)
        {
          const nlohmann::json j = read_json(f);
          running.push_back(j.is_object() && j.contains("run") && j["run"].contains("cycles")
                                ? static_cast<int>(j["run"]["cycles"].size())
                                : -1);
        }
    }
  if (finished == 0 && running.empty())
    return "";
  std::ostringstream o;
  o << finished << " of its runs finished, " << running.size() << " running";
  if (!running.empty())
    {
      o << " (cycles done:";
      for (std::size_t k = 0; k < running.size(); ++k)
        o << (k ? ", " : " ")
          << (running[k] < 0 ? std::string("unreadable") : std::to_string(running[k]));
      o << ")";
    }
  o << "; `rve reproduce` with the same arguments continues it";
  return o.str();
}

bool load_finished_stage(const std::filesystem::path &dir, ReproduceStage &st)
{
  const nlohmann::json meta = read_json(dir / "stage.json");
  if (!meta.is_object() || meta.value("command", "") != st.command ||
      result_args(meta.value("args", std::vector<std::string>{})) != result_args(st.args))
    {
      st.progress = stage_progress(dir);
      return false;
    }
  st.args      = meta.value("args", st.args); // as run
  st.cpu_s     = meta.value("cpu_s", 0.0);
  st.wall_s    = meta.value("wall_s", 0.0);
  st.exit_code = meta.value("exit_code", -1);
  st.summary   = read_json(dir / "summary.json");
  return st.exit_code >= 0;
}

void run_reproduce_stage(const std::filesystem::path &dir,
                         ReproduceStage              &st,
                         const StageRunner           &run)
{
  // stage.json marks a finished stage: the one of an earlier run goes first, so that a run
  // killed in the stage leaves it unfinished (run again, never half reused)
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / "stage.json");
  std::filesystem::remove(dir / "summary.json");
  std::vector<std::string> args = st.args;
  args.push_back("--out");
  args.push_back(dir.string());
  std::cerr << "[rve reproduce] stage " << st.name << " (" << st.rows << "): rve " << st.command;
  for (const std::string &a : st.args)
    std::cerr << ' ' << a;
  std::cerr << '\n';
  const double cpu0  = cpu_seconds();
  const auto   wall0 = std::chrono::steady_clock::now();
  try
    {
      st.exit_code = run(st, args);
    }
  catch (const std::exception &e)
    {
      std::cerr << "rve reproduce: stage " << st.name << " failed: " << e.what() << '\n';
      st.exit_code = 1;
    }
  st.cpu_s   = cpu_seconds() - cpu0;
  st.wall_s  = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  st.summary = read_json(dir / "summary.json");
  nlohmann::json meta = {{"command", st.command},
                         {"args", st.args},
                         {"rows", st.rows},
                         {"cpu_s", st.cpu_s},
                         {"wall_s", st.wall_s},
                         {"exit_code", st.exit_code}};
  util::write_file_atomically((dir / "stage.json").string(), meta.dump(2) + '\n');
  std::cerr << "[rve reproduce] stage " << st.name << ": exit " << st.exit_code << ", " << st.cpu_s
            << " s CPU, " << st.wall_s << " s wall\n";
}
} // namespace rve
