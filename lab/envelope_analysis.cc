#include "lab/envelope_analysis.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace rve
{
namespace
{
constexpr double two_pi = 2.0 * M_PI;

/// Golden-section minimisation of f on [a, b] down to a bracket of `tolerance`.
double golden_section(const std::function<double(double)> &f, double a, double b, double tolerance)
{
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double       x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
  double       f1 = f(x1), f2 = f(x2);
  while (b - a > tolerance)
    {
      if (f1 <= f2)
        {
          b  = x2;
          x2 = x1;
          f2 = f1;
          x1 = b - ratio * (b - a);
          f1 = f(x1);
        }
      else
        {
          a  = x1;
          x1 = x2;
          f1 = f2;
          x2 = a + ratio * (b - a);
          f2 = f(x2);
        }
    }
  return f1 <= f2 ? x1 : x2;
}

/// Global minimum of a 2π-periodic f: scan on `scan` uniform directions, then golden section
/// in the bracket of ± one scan step around the best.
double minimise_periodic(const std::function<double(double)> &f, int scan = 1440)
{
  const double step  = two_pi / scan;
  int          best  = 0;
  double       fbest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < scan; ++i)
    {
      const double value = f(i * step);
      if (value < fbest)
        {
          fbest = value;
          best  = i;
        }
    }
  const double centre = best * step;
  const double x      = golden_section(f, centre - step, centre + step, 1e-14);
  return f(x) <= fbest ? wrap_angle(x) : centre;
}

double sum_squares(const std::vector<Vec2> &v)
{
  double s = 0.0;
  for (const Vec2 &x : v)
    s += x.squaredNorm();
  return s;
}

double normalised_residual(double residual_squares, double data_squares)
{
  return data_squares > 0.0 ? std::sqrt(residual_squares / data_squares) : 0.0;
}

FlowRule flow_rule_from(double phi, const Vec2 &g)
{
  FlowRule rule;
  rule.yield_direction = wrap_angle(phi);
  const double norm    = g.norm();
  rule.flow_direction  = norm > 0.0 ? wrap_angle(std::atan2(g.y(), g.x())) : 0.0;
  rule.plastic_modulus = norm > 0.0 ? 1.0 / norm : std::numeric_limits<double>::infinity();
  return rule;
}

/// Least-squares g of dεᵖ_k = ⟨n̂(φ)·dσ_k⟩ g and its residual Σ |dεᵖ_k − w_k g|².
double flow_projection(const std::vector<EnvelopePoint> &points, double phi, Vec2 &g)
{
  const Vec2 n(std::cos(phi), std::sin(phi));
  double     w2 = 0.0;
  Vec2       wd = Vec2::Zero();
  for (const EnvelopePoint &p : points)
    {
      const double w = std::max(n.dot(p.dsigma), 0.0);
      w2 += w * w;
      wd += w * p.deps_plastic;
    }
  g        = w2 > 0.0 ? Vec2(wd / w2) : Vec2(Vec2::Zero());
  double s = 0.0;
  for (const EnvelopePoint &p : points)
    s += (p.deps_plastic - std::max(n.dot(p.dsigma), 0.0) * g).squaredNorm();
  return s;
}

/// Least squares of the elasto-plastic law at fixed φ: x = (C11, C12, C22, g_e, g_γ); returns
/// Σ |dε_fit − dε|².
double elastoplastic_projection(const std::vector<EnvelopePoint> &points,
                                double                            phi,
                                Eigen::Matrix<double, 5, 1>      &x)
{
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  const Vec2         normal(std::cos(phi), std::sin(phi));
  Eigen::MatrixXd    a = Eigen::MatrixXd::Zero(2 * n, 5);
  Eigen::VectorXd    b(2 * n);
  for (Eigen::Index k = 0; k < n; ++k)
    {
      const EnvelopePoint &p = points[static_cast<std::size_t>(k)];
      const double         w = std::max(normal.dot(p.dsigma), 0.0);
      a(2 * k, 0)            = p.dsigma.x();
      a(2 * k, 1)            = p.dsigma.y();
      a(2 * k, 3)            = w;
      a(2 * k + 1, 1)        = p.dsigma.x();
      a(2 * k + 1, 2)        = p.dsigma.y();
      a(2 * k + 1, 4)        = w;
      b(2 * k)               = p.deps.x();
      b(2 * k + 1)           = p.deps.y();
    }
  x = a.colPivHouseholderQr().solve(b);
  return (a * x - b).squaredNorm();
}

void require_points(const std::vector<EnvelopePoint> &points, const char *what)
{
  if (points.size() < 3)
    throw std::invalid_argument(std::string(what) + ": needs at least 3 envelope points, got " +
                                std::to_string(points.size()));
}

struct Sample
{
  double theta;
  double value;
};

/// Pairs the zero crossings of sorted periodic samples into negative intervals; `root`
/// locates the crossing between two neighbouring samples (t1 may exceed 2π).
std::vector<AngleInterval>
negative_intervals_of(const std::vector<Sample>                                   &s,
                      const std::function<double(const Sample &, const Sample &)> &root)
{
  struct Crossing
  {
    double theta;
    bool   enters; ///< true: the function becomes negative
  };
  std::vector<Crossing> crossings;
  const std::size_t     n = s.size();
  for (std::size_t k = 0; k < n; ++k)
    {
      Sample a = s[k], b = s[(k + 1) % n];
      if (k + 1 == n)
        b.theta += two_pi;
      const bool na = a.value < 0.0, nb = b.value < 0.0;
      if (na != nb)
        crossings.push_back({wrap_angle(root(a, b)), nb});
    }
  std::vector<AngleInterval> intervals;
  if (crossings.empty())
    {
      if (n > 0 && s.front().value < 0.0)
        intervals.push_back({0.0, two_pi});
      return intervals;
    }
  std::size_t first = 0;
  while (!crossings[first].enters)
    ++first;
  for (std::size_t i = 0; i < crossings.size(); i += 2)
    {
      const Crossing &in  = crossings[(first + i) % crossings.size()];
      const Crossing &out = crossings[(first + i + 1) % crossings.size()];
      intervals.push_back({in.theta, out.theta < in.theta ? out.theta + two_pi : out.theta});
    }
  std::sort(intervals.begin(), intervals.end(), [](const AngleInterval &a, const AngleInterval &b) {
    return a.from < b.from;
  });
  return intervals;
}
} // namespace

std::vector<double> uniform_directions(int n)
{
  if (n < 1)
    throw std::invalid_argument("uniform_directions: n = " + std::to_string(n) + " must be >= 1");
  std::vector<double> theta(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    theta[static_cast<std::size_t>(k)] = two_pi * k / n;
  return theta;
}

double wrap_angle(double angle)
{
  double a = std::fmod(angle, two_pi);
  if (a < 0.0)
    a += two_pi;
  return a >= two_pi ? 0.0 : a;
}

Mat2 ElasticConstants::compliance() const
{
  Mat2 c;
  c << 1.0 - poisson_ratio, -coupling, -coupling, 1.0 + poisson_ratio;
  return (2.0 / youngs_modulus) * c;
}

double ElasticConstants::response(double theta) const
{
  return 2.0 / youngs_modulus *
         (1.0 - poisson_ratio * std::cos(2.0 * theta) - coupling * std::sin(2.0 * theta));
}

ElasticConstants ElasticConstants::from_compliance(const Mat2 &c)
{
  const double     trace = c(0, 0) + c(1, 1);
  const double     c12   = 0.5 * (c(0, 1) + c(1, 0));
  ElasticConstants e;
  e.youngs_modulus = 4.0 / trace;
  e.poisson_ratio  = (c(1, 1) - c(0, 0)) / trace;
  e.coupling       = -2.0 * c12 / trace;
  return e;
}

Vec2 FlowRule::plastic_strain(const Vec2 &dsigma) const
{
  const Vec2 n(std::cos(yield_direction), std::sin(yield_direction));
  const Vec2 psi(std::cos(flow_direction), std::sin(flow_direction));
  return std::max(n.dot(dsigma), 0.0) / plastic_modulus * psi;
}

Vec2 ElastoPlasticLaw::strain(const Vec2 &dsigma) const
{
  return elastic.compliance() * dsigma + flow.plastic_strain(dsigma);
}

Vec2 HypoplasticLaw::strain(const Vec2 &dsigma) const
{
  return linear * dsigma + dsigma.norm() * shift;
}

std::vector<double> elastic_response(const std::vector<EnvelopePoint> &points)
{
  std::vector<double> r;
  r.reserve(points.size());
  for (const EnvelopePoint &p : points)
    r.push_back(p.dsigma.dot(p.deps_elastic()) / p.dsigma.squaredNorm());
  return r;
}

double
interpolate_periodic(const std::vector<double> &theta, const std::vector<double> &values, double at)
{
  if (theta.size() != values.size() || theta.size() < 3)
    throw std::invalid_argument("interpolate_periodic: needs at least 3 samples, got " +
                                std::to_string(theta.size()) + " directions and " +
                                std::to_string(values.size()) + " values");
  std::vector<std::size_t> order(theta.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return wrap_angle(theta[a]) < wrap_angle(theta[b]);
  });
  const std::size_t n       = order.size();
  std::size_t       nearest = 0;
  double            dmin    = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i)
    {
      const double d = std::abs(std::remainder(theta[order[i]] - at, two_pi));
      if (d < dmin)
        {
          dmin    = d;
          nearest = i;
        }
    }
  const std::size_t prev = (nearest + n - 1) % n, next = (nearest + 1) % n;
  const double      t1 = at + std::remainder(theta[order[nearest]] - at, two_pi);
  const double      t0 = t1 - wrap_angle(theta[order[nearest]] - theta[order[prev]]);
  const double      t2 = t1 + wrap_angle(theta[order[next]] - theta[order[nearest]]);
  const double      v0 = values[order[prev]], v1 = values[order[nearest]], v2 = values[order[next]];
  return v0 * (at - t1) * (at - t2) / ((t0 - t1) * (t0 - t2)) +
         v1 * (at - t0) * (at - t2) / ((t1 - t0) * (t1 - t2)) +
         v2 * (at - t0) * (at - t1) / ((t2 - t0) * (t2 - t1));
}

ElasticFit fit_elastic(const std::vector<EnvelopePoint> &points)
{
  require_points(points, "fit_elastic");
  const std::vector<double> r = elastic_response(points);
  const Eigen::Index        n = static_cast<Eigen::Index>(points.size());
  std::vector<double>       theta;
  theta.reserve(points.size());

  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index k = 0; k < n; ++k)
    {
      const double t = points[static_cast<std::size_t>(k)].direction();
      theta.push_back(t);
      a(k, 0) = 1.0;
      a(k, 1) = std::cos(2.0 * t);
      a(k, 2) = std::sin(2.0 * t);
      b(k)    = r[static_cast<std::size_t>(k)];
    }
  const auto qr = a.colPivHouseholderQr();
  if (qr.rank() < 3)
    throw std::invalid_argument(
        "fit_elastic: the directions must include three distinct modulo 180°");
  const Eigen::Vector3d c = qr.solve(b);

  ElasticFit fit;
  fit.fourier.youngs_modulus = 2.0 / c(0);
  fit.fourier.poisson_ratio  = -c(1) / c(0);
  fit.fourier.coupling       = -c(2) / c(0);
  fit.fourier_residual       = normalised_residual((a * c - b).squaredNorm(), b.squaredNorm());

  fit.r0                    = interpolate_periodic(theta, r, 0.0);
  fit.r90                   = interpolate_periodic(theta, r, 0.5 * M_PI);
  fit.direct.youngs_modulus = 4.0 / (fit.r0 + fit.r90);
  fit.direct.poisson_ratio  = (fit.r90 - fit.r0) / (fit.r0 + fit.r90);
  fit.direct.coupling       = 0.0;

  Eigen::MatrixXd ac = Eigen::MatrixXd::Zero(2 * n, 3);
  Eigen::VectorXd bc(2 * n);
  for (Eigen::Index k = 0; k < n; ++k)
    {
      const EnvelopePoint &p = points[static_cast<std::size_t>(k)];
      const Vec2           e = p.deps_elastic();
      ac(2 * k, 0)           = p.dsigma.x();
      ac(2 * k, 1)           = p.dsigma.y();
      ac(2 * k + 1, 1)       = p.dsigma.x();
      ac(2 * k + 1, 2)       = p.dsigma.y();
      bc(2 * k)              = e.x();
      bc(2 * k + 1)          = e.y();
    }
  const Eigen::Vector3d s = ac.colPivHouseholderQr().solve(bc);
  Mat2                  compliance;
  compliance << s(0), s(1), s(1), s(2);
  fit.compliance          = ElasticConstants::from_compliance(compliance);
  fit.compliance_residual = normalised_residual((ac * s - bc).squaredNorm(), bc.squaredNorm());
  return fit;
}

FlowRuleFit fit_flow_rule(const std::vector<EnvelopePoint> &points)
{
  require_points(points, "fit_flow_rule");
  std::vector<Vec2> plastic;
  for (const EnvelopePoint &p : points)
    plastic.push_back(p.deps_plastic);
  const double data = sum_squares(plastic);
  if (!(data > 0.0))
    throw std::invalid_argument("fit_flow_rule: the plastic envelope is zero");

  Vec2         g;
  const double phi = minimise_periodic([&](double f) { return flow_projection(points, f, g); });
  FlowRuleFit  fit;
  fit.residual = normalised_residual(flow_projection(points, phi, g), data);
  fit.rule     = flow_rule_from(phi, g);
  return fit;
}

ElastoPlasticFit fit_elastoplastic(const std::vector<EnvelopePoint> &points)
{
  require_points(points, "fit_elastoplastic");
  std::vector<Vec2> total;
  for (const EnvelopePoint &p : points)
    total.push_back(p.deps);

  Eigen::Matrix<double, 5, 1> x;
  const double                phi =
      minimise_periodic([&](double f) { return elastoplastic_projection(points, f, x); });
  ElastoPlasticFit fit;
  fit.residual = normalised_residual(elastoplastic_projection(points, phi, x), sum_squares(total));
  Mat2 c;
  c << x(0), x(1), x(1), x(2);
  fit.law.elastic = ElasticConstants::from_compliance(c);
  fit.law.flow    = flow_rule_from(phi, Vec2(x(3), x(4)));
  return fit;
}

HypoplasticFit fit_hypoplastic(const std::vector<EnvelopePoint> &points)
{
  require_points(points, "fit_hypoplastic");
  const Eigen::Index n = static_cast<Eigen::Index>(points.size());
  Eigen::MatrixXd    a(n, 3);
  Eigen::VectorXd    be(n), bg(n);
  for (Eigen::Index k = 0; k < n; ++k)
    {
      const EnvelopePoint &p = points[static_cast<std::size_t>(k)];
      a(k, 0)                = p.dsigma.x();
      a(k, 1)                = p.dsigma.y();
      a(k, 2)                = p.dsigma.norm();
      be(k)                  = p.deps.x();
      bg(k)                  = p.deps.y();
    }
  const auto            qr = a.colPivHouseholderQr();
  const Eigen::Vector3d xe = qr.solve(be), xg = qr.solve(bg);
  HypoplasticFit        fit;
  fit.law.linear << xe(0), xe(1), xg(0), xg(1);
  fit.law.shift << xe(2), xg(2);
  fit.residual = normalised_residual((a * xe - be).squaredNorm() + (a * xg - bg).squaredNorm(),
                                     be.squaredNorm() + bg.squaredNorm());
  return fit;
}

std::vector<AngleInterval> negative_intervals(const std::vector<double> &theta,
                                              const std::vector<double> &values)
{
  if (theta.size() != values.size())
    throw std::invalid_argument("negative_intervals: " + std::to_string(theta.size()) +
                                " directions but " + std::to_string(values.size()) + " values");
  std::vector<Sample> s;
  for (std::size_t k = 0; k < theta.size(); ++k)
    s.push_back({wrap_angle(theta[k]), values[k]});
  std::sort(s.begin(), s.end(), [](const Sample &a, const Sample &b) { return a.theta < b.theta; });
  return negative_intervals_of(s, [](const Sample &a, const Sample &b) {
    return a.theta + (b.theta - a.theta) * a.value / (a.value - b.value);
  });
}

std::vector<AngleInterval> negative_intervals(const std::function<double(double)> &f, int samples)
{
  if (samples < 3)
    throw std::invalid_argument("negative_intervals: samples = " + std::to_string(samples) +
                                " must be >= 3");
  std::vector<Sample> s;
  for (double t : uniform_directions(samples))
    s.push_back({t, f(t)});
  return negative_intervals_of(s, [&f](const Sample &a, const Sample &b) {
    double     lo = a.theta, hi = b.theta;
    const bool lo_negative = a.value < 0.0;
    while (hi - lo > 1e-13)
      {
        const double mid = 0.5 * (lo + hi);
        if ((f(mid) < 0.0) == lo_negative)
          lo = mid;
        else
          hi = mid;
      }
    return 0.5 * (lo + hi);
  });
}

double second_order_work_model(double theta, const ElasticConstants &elastic, const FlowRule &flow)
{
  return elastic.response(theta) + std::max(std::cos(theta - flow.yield_direction), 0.0) *
                                       std::cos(theta - flow.flow_direction) / flow.plastic_modulus;
}

SecondOrderWork second_order_work(const std::vector<EnvelopePoint> &points,
                                  const ElasticConstants           &elastic,
                                  const FlowRule                   &flow)
{
  SecondOrderWork w;
  w.min_measured = std::numeric_limits<double>::infinity();
  for (const EnvelopePoint &p : points)
    {
      const double t = p.direction();
      const double d = p.dsigma.dot(p.deps) / p.dsigma.squaredNorm();
      w.theta.push_back(t);
      w.measured.push_back(d);
      w.model.push_back(second_order_work_model(t, elastic, flow));
      w.min_measured = std::min(w.min_measured, d);
      if (d < 0.0)
        w.unstable_directions.push_back(t);
    }
  const auto model    = [&](double t) { return second_order_work_model(t, elastic, flow); };
  w.min_model         = model(minimise_periodic(model, 3600));
  w.unstable_measured = negative_intervals(w.theta, w.measured);
  w.unstable_model    = negative_intervals(model);
  return w;
}

EnvelopeAnalysis analyse_envelope(const std::vector<EnvelopePoint> &points)
{
  EnvelopeAnalysis a;
  a.elastic       = fit_elastic(points);
  a.flow          = fit_flow_rule(points);
  a.elastoplastic = fit_elastoplastic(points);
  a.hypoplastic   = fit_hypoplastic(points);
  a.d2w           = second_order_work(points, a.elastic.fourier, a.flow.rule);
  return a;
}

} // namespace rve
