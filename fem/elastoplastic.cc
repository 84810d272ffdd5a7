#include "elastoplastic.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <vector>

namespace fem
{
namespace
{
/// Forward-mode dual number with the three strain-increment components as seeds.
struct Dual
{
  double                v = 0.;
  std::array<double, 3> d{{0., 0., 0.}};

  Dual() = default;
  Dual(const double value) : v(value) {}
};

inline Dual operator+(const Dual &a, const Dual &b)
{
  Dual r(a.v + b.v);
  for (unsigned int k = 0; k < 3; ++k)
    r.d[k] = a.d[k] + b.d[k];
  return r;
}
inline Dual operator-(const Dual &a, const Dual &b)
{
  Dual r(a.v - b.v);
  for (unsigned int k = 0; k < 3; ++k)
    r.d[k] = a.d[k] - b.d[k];
  return r;
}
inline Dual operator-(const Dual &a)
{
  return Dual(0.) - a;
}
inline Dual operator*(const Dual &a, const Dual &b)
{
  Dual r(a.v * b.v);
  for (unsigned int k = 0; k < 3; ++k)
    r.d[k] = a.d[k] * b.v + a.v * b.d[k];
  return r;
}
inline Dual operator/(const Dual &a, const Dual &b)
{
  Dual r(a.v / b.v);
  for (unsigned int k = 0; k < 3; ++k)
    r.d[k] = (a.d[k] - r.v * b.d[k]) / b.v;
  return r;
}
inline Dual chain(const Dual &a, const double value, const double derivative)
{
  Dual r(value);
  for (unsigned int k = 0; k < 3; ++k)
    r.d[k] = derivative * a.d[k];
  return r;
}
inline Dual cos(const Dual &a)
{
  return chain(a, std::cos(a.v), -std::sin(a.v));
}
inline Dual sin(const Dual &a)
{
  return chain(a, std::sin(a.v), std::cos(a.v));
}
inline Dual atan2(const Dual &y, const Dual &x)
{
  const double r2 = x.v * x.v + y.v * y.v;
  Dual         r(std::atan2(y.v, x.v));
  for (unsigned int k = 0; k < 3; ++k)
    r.d[k] = (x.v * y.d[k] - y.v * x.d[k]) / r2;
  return r;
}
inline Dual atan(const Dual &a)
{
  return chain(a, std::atan(a.v), 1. / (1. + a.v * a.v));
}
inline double atan(const double a)
{
  return std::atan(a);
}
inline double cos(const double a)
{
  return std::cos(a);
}
inline double sin(const double a)
{
  return std::sin(a);
}
inline double atan2(const double y, const double x)
{
  return std::atan2(y, x);
}
inline double value(const Dual &a)
{
  return a.v;
}
inline double value(const double a)
{
  return a;
}

template <typename T> using Vec3 = std::array<T, 3>;

enum class RateOutcome
{
  ok,
  low_pressure,
  not_positive_definite,
  no_unique_response
};

/// One explicit evaluation of the coaxial law (see elastoplastic.h).
template <typename T>
RateOutcome coaxial_rate(const ResponseTable &table,
                         const double         minimum_pressure,
                         const double         isotropy_scale,
                         const double         committed_frame,
                         const Vec3<T>       &s,
                         const Vec3<T>       &e,
                         const bool           prefer_loading,
                         Vec3<T>             &ds,
                         bool                &loading)
{
  const double half_diff = 0.5 * (value(s[0]) - value(s[1]));
  const double radius    = std::sqrt(half_diff * half_diff + value(s[2]) * value(s[2]));
  // principal frame continued from the committed frame, held near isotropy (elastoplastic.h)
  T beta(committed_frame);
  if (radius > 0.)
    {
      T principal(0.);
      if (value(s[0]) != value(s[1]))
        principal = 0.5 * atan(T(2.) * s[2] / (s[0] - s[1]));
      else
        principal = T(value(s[2]) > 0. ? 0.25 * M_PI : -0.25 * M_PI);
      const double quarter = 0.5 * M_PI;
      const T      offset  = principal - T(committed_frame);
      const T      wrapped = offset - T(quarter * std::round(value(offset) / quarter));
      if (isotropy_scale > 0.)
        {
          const T hd   = (s[0] - s[1]) * T(0.5);
          const T pm   = -(s[0] + s[1]) * T(0.5);
          const T rho2 = (hd * hd + s[2] * s[2]) / (pm * pm);
          beta = T(committed_frame) + wrapped * rho2 / (rho2 + T(isotropy_scale * isotropy_scale));
        }
      else
        beta = T(committed_frame) + wrapped;
    }
  const T c = cos(beta), sn = sin(beta);
  const T cc = c * c, ss = sn * sn, sc = sn * c;

  const T s1  = s[0] * ss + s[1] * cc - T(2.) * s[2] * sc;
  const T s2  = s[0] * cc + s[1] * ss + T(2.) * s[2] * sc;
  const T e1  = e[0] * ss + e[1] * cc - e[2] * sc;
  const T e2  = e[0] * cc + e[1] * ss + e[2] * sc;
  const T g12 = T(2.) * sc * (e[1] - e[0]) + e[2] * (cc - ss);

  const T p = -(s1 + s2) * T(0.5);
  const T q = -(s1 - s2) * T(0.5);
  if (value(p) <= minimum_pressure)
    return RateOutcome::low_pressure;
  const T r = q / p;

  ResponseTable::Values v, dp, dr;
  table.interpolate(value(p), value(r), v, dp, dr);
  std::array<T, ResponseTable::n_values> m;
  for (unsigned int k = 0; k < ResponseTable::n_values; ++k)
    {
      if constexpr (std::is_same_v<T, Dual>)
        {
          m[k].v = v[k];
          for (unsigned int j = 0; j < 3; ++j)
            m[k].d[j] = dp[k] * p.d[j] + dr[k] * r.d[j];
        }
      else
        m[k] = v[k];
    }
  const T &E = m[0], &nu = m[1], &alpha = m[2], &phi = m[3], &psi = m[4], &h = m[5];

  const T det = T(1.) - nu * nu - alpha * alpha;
  if (value(det) <= 0.)
    return RateOutcome::not_positive_definite;
  const T f   = E * T(0.5) / det;
  const T d00 = f * (T(1.) + nu), d01 = f * alpha, d11 = f * (T(1.) - nu);

  const T de  = -(e1 + e2);
  const T dg  = -(e1 - e2);
  T       dp_ = d00 * de + d01 * dg;
  T       dq_ = d01 * de + d11 * dg;

  const T cphi = cos(phi), sphi = sin(phi), cpsi = cos(psi), spsi = sin(psi);
  const T crit = cphi * dp_ + sphi * dq_;
  // |crit| at round-off level of the strain increment counts as neutral loading
  const double neutral =
      1e-12 * value(E) * std::max({std::abs(value(e1)), std::abs(value(e2)), std::abs(value(g12))});
  loading = value(crit) > neutral || (std::abs(value(crit)) <= neutral && prefer_loading);
  if (loading)
    {
      const T dpsi0 = d00 * cpsi + d01 * spsi;
      const T dpsi1 = d01 * cpsi + d11 * spsi;
      const T denom = h + cphi * dpsi0 + sphi * dpsi1;
      if (value(denom) <= 0.)
        return RateOutcome::no_unique_response;
      const T lambda = crit / denom;
      dp_            = dp_ - dpsi0 * lambda;
      dq_            = dq_ - dpsi1 * lambda;
    }

  const T G    = E * T(0.5) / (T(1.) + nu);
  const T ds1  = -(dp_ + dq_);
  const T ds2  = -(dp_ - dq_);
  const T ds12 = G * g12;
  ds[0]        = ds1 * ss + ds2 * cc - T(2.) * sc * ds12;
  ds[1]        = ds1 * cc + ds2 * ss + T(2.) * sc * ds12;
  ds[2]        = sc * (ds2 - ds1) + (cc - ss) * ds12;
  return RateOutcome::ok;
}

std::string describe(const RateOutcome outcome, const double p)
{
  std::ostringstream m;
  switch (outcome)
    {
    case RateOutcome::low_pressure:
      m << "mean pressure p = " << p << " Pa at or below the minimum (tensile state)";
      break;
    case RateOutcome::not_positive_definite:
      m << "elastic compliance not positive definite (1 - nu^2 - alpha^2 <= 0)";
      break;
    case RateOutcome::no_unique_response:
      m << "h + phi.D.psi <= 0: no unique strain-driven response (material instability)";
      break;
    case RateOutcome::ok:
      break;
    }
  return m.str();
}

double norm(const Vec3<Dual> &s)
{
  return std::sqrt(s[0].v * s[0].v + s[1].v * s[1].v + 2. * s[2].v * s[2].v);
}
} // namespace

Elastoplastic::Elastoplastic(std::shared_ptr<const ResponseTable> table,
                             const ElastoplasticSettings         &settings)
    : table_(std::move(table)), settings_(settings)
{
}

std::unique_ptr<Material> Elastoplastic::clone() const
{
  return std::make_unique<Elastoplastic>(*this);
}

void Elastoplastic::set_initial_stress(const Voigt &stress, const double)
{
  stress_ = trial_stress_ = stress;
  loading_ = trial_loading_ = false;
  frame_ = trial_frame_ = principal_frame_angle(stress, 0., settings_.isotropy_scale);
  partition_.clear();
}

double Elastoplastic::principal_frame_angle(const Voigt &s,
                                            const double committed_frame,
                                            const double isotropy_scale)
{
  const double half_diff = 0.5 * (s[0] - s[1]);
  const double mean      = -0.5 * (s[0] + s[1]);
  const double radius    = std::sqrt(half_diff * half_diff + s[2] * s[2]);
  if (radius == 0.)
    return committed_frame;
  const double principal = s[0] != s[1] ? 0.5 * std::atan(2. * s[2] / (s[0] - s[1]))
                                        : (s[2] > 0. ? 0.25 * M_PI : -0.25 * M_PI);
  const double quarter   = 0.5 * M_PI;
  double       offset    = principal - committed_frame;
  offset -= quarter * std::round(offset / quarter);
  if (isotropy_scale <= 0.)
    return committed_frame + offset;
  const double rho2 = radius * radius / (mean * mean);
  return committed_frame + offset * rho2 / (rho2 + isotropy_scale * isotropy_scale);
}

double Elastoplastic::frame_angle(const Voigt &s) const
{
  return principal_frame_angle(s, frame_, settings_.isotropy_scale);
}

Voigt Elastoplastic::stress_rate(const Voigt &stress, const Voigt &de, bool &loading) const
{
  const Vec3<double> s{{stress[0], stress[1], stress[2]}};
  const Vec3<double> e{{de[0], de[1], de[2]}};
  Vec3<double>       ds{{0., 0., 0.}};
  const RateOutcome  outcome = coaxial_rate(*table_,
                                           settings_.minimum_pressure,
                                           settings_.isotropy_scale,
                                           frame_,
                                           s,
                                           e,
                                           false,
                                           ds,
                                           loading);
  if (outcome != RateOutcome::ok)
    throw std::runtime_error(describe(outcome, -0.5 * (s[0] + s[1])));
  return Voigt{{ds[0], ds[1], ds[2]}};
}

MaterialResponse Elastoplastic::evaluate(const Voigt &strain_increment, const TangentKind tangent)
{
  MaterialResponse r;
  Vec3<Dual>       s, e;
  for (unsigned int k = 0; k < 3; ++k)
    {
      s[k]      = Dual(stress_[k]);
      e[k]      = Dual(strain_increment[k]);
      e[k].d[k] = 1.;
    }
  const double p_ref = std::max(settings_.minimum_pressure, norm(s));

  // One Euler/Heun substep of fraction dt from stress x.
  auto substep = [&](const Vec3<Dual> &x,
                     const double      dt,
                     Vec3<Dual>       &x_new,
                     double           &err,
                     bool             &loading) {
    Vec3<Dual> de, k1, k2, mid;
    for (unsigned int k = 0; k < 3; ++k)
      de[k] = e[k] * Dual(dt);
    bool        l1 = false, l2 = false;
    RateOutcome o = coaxial_rate(*table_,
                                 settings_.minimum_pressure,
                                 settings_.isotropy_scale,
                                 frame_,
                                 x,
                                 de,
                                 loading_,
                                 k1,
                                 l1);
    if (o != RateOutcome::ok)
      return o;
    for (unsigned int k = 0; k < 3; ++k)
      mid[k] = x[k] + k1[k];
    o = coaxial_rate(
        *table_, settings_.minimum_pressure, settings_.isotropy_scale, frame_, mid, de, l1, k2, l2);
    if (o != RateOutcome::ok)
      return o;
    Vec3<Dual> diff;
    for (unsigned int k = 0; k < 3; ++k)
      {
        diff[k]  = k2[k] - k1[k];
        x_new[k] = x[k] + (k1[k] + k2[k]) * Dual(0.5);
      }
    err     = 0.5 * norm(diff) / std::max(p_ref, norm(x));
    loading = l1 || l2;
    return RateOutcome::ok;
  };

  bool                any_loading = false;
  unsigned int        n           = 0;
  std::vector<double> used;
  bool                replayed = false;
  if (!partition_.empty())
    {
      // Replay the partition of the previous evaluation of this step while its
      // errors stay within 4x the tolerance: σ(Δε) is then smooth during Newton.
      Vec3<Dual> x       = s;
      double     max_err = 0.;
      bool       any = false, ok = true;
      for (const double dt : partition_)
        {
          Vec3<Dual> x_new;
          double     err = 0.;
          bool       l   = false;
          if (substep(x, dt, x_new, err, l) != RateOutcome::ok ||
              (err > 4. * settings_.substep_tolerance && dt > settings_.minimum_substep))
            {
              ok = false;
              break;
            }
          max_err = std::max(max_err, err);
          any     = any || l;
          x       = x_new;
        }
      if (ok)
        {
          replayed    = true;
          s           = x;
          r.residual  = max_err;
          any_loading = any;
          n           = partition_.size();
          used        = partition_;
        }
    }

  double t = 0., dt = 1.;
  while (!replayed && t < 1.)
    {
      if (++n > settings_.maximum_substeps)
        {
          r.status  = MaterialStatus::not_converged;
          r.message = "elastoplastic: more than " + std::to_string(settings_.maximum_substeps) +
                      " substeps";
          break;
        }
      Vec3<Dual>        x_new;
      double            err = 0.;
      bool              l   = false;
      const RateOutcome o   = substep(s, dt, x_new, err, l);
      if (o != RateOutcome::ok)
        {
          if (dt > settings_.minimum_substep)
            {
              dt = std::max(0.25 * dt, settings_.minimum_substep);
              continue;
            }
          r.status  = MaterialStatus::failed;
          r.message = "elastoplastic: " + describe(o, -0.5 * (s[0].v + s[1].v));
          break;
        }
      if (err > settings_.substep_tolerance && dt > settings_.minimum_substep)
        {
          dt = std::max(dt * std::max(0.1, 0.9 * std::sqrt(settings_.substep_tolerance / err)),
                        settings_.minimum_substep);
          continue;
        }
      r.residual  = std::max(r.residual, err);
      s           = x_new;
      any_loading = any_loading || l;
      used.push_back(dt);
      t += dt;
      const double grow =
          err > 0. ? std::min(2., std::max(0.1, 0.9 * std::sqrt(settings_.substep_tolerance / err)))
                   : 2.;
      dt = std::min(dt * grow, 1. - t);
      if (1. - t < 1e-12)
        break;
    }
  if (r.status == MaterialStatus::ok)
    partition_ = used;
  last_substeps_ = n;

  for (unsigned int i = 0; i < 3; ++i)
    {
      r.stress[i] = s[i].v;
      for (unsigned int j = 0; j < 3; ++j)
        r.tangent[i][j] = s[i].d[j];
    }
  r.inelastic = any_loading;

  if (tangent == TangentKind::elastic)
    {
      Vec3<Dual> s0, e0, ds;
      for (unsigned int k = 0; k < 3; ++k)
        {
          s0[k]      = Dual(stress_[k]);
          e0[k]      = Dual(0.);
          e0[k].d[k] = 1.;
        }
      bool l = false;
      if (coaxial_rate(*table_,
                       settings_.minimum_pressure,
                       settings_.isotropy_scale,
                       frame_,
                       s0,
                       e0,
                       false,
                       ds,
                       l) == RateOutcome::ok)
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            r.tangent[i][j] = ds[i].d[j];
    }
  trial_stress_  = r.stress;
  trial_loading_ = any_loading;
  trial_frame_   = principal_frame_angle(r.stress, frame_, settings_.isotropy_scale);
  return r;
}

void Elastoplastic::commit()
{
  stress_  = trial_stress_;
  loading_ = trial_loading_;
  frame_   = trial_frame_;
  partition_.clear();
}

void Elastoplastic::rollback()
{
  trial_stress_  = stress_;
  trial_loading_ = loading_;
  trial_frame_   = frame_;
  partition_.clear();
}

void Elastoplastic::save_committed_state(std::string &out) const
{
  append_voigt(out, stress_);
  append_bytes(out, loading_);
  append_bytes(out, frame_);
}

void Elastoplastic::load_committed_state(const std::string &in)
{
  std::size_t k = 0;
  read_voigt(in, k, stress_);
  read_bytes(in, k, loading_);
  read_bytes(in, k, frame_);
  rollback();
  if (k != in.size())
    throw std::runtime_error("Elastoplastic: state of " + std::to_string(in.size()) +
                             " bytes, expected " + std::to_string(k));
}
} // namespace fem
