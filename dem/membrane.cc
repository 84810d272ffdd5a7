#include "membrane.h"

#include <cstring>

#include "assembly.h"
#include "polygon_intersection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace dem
{
void MembraneParameters::validate() const
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("axial_stress", axial_stress, 0, inf, false, true);
  check_range("lateral_stress", lateral_stress, 0, inf, false, true);
  check_range("threshold_angle", threshold_angle, 0, M_PI, true, false);
  check_range("detection_interval", detection_interval, 1, 1e9);
  check_range("touch_tolerance", touch_tolerance, 0, 1e-3);
  check_range("merge_distance", merge_distance, 0, 0.1);
  check_range("wall_tolerance", wall_tolerance, 0, 1);
  check_range("flip_window", flip_window, 3, 1e4);
  check_range("flip_fraction", flip_fraction, 0, 1, true, false);
  for (int w : unloaded_walls)
    check_range("unloaded_walls", w, 0, inf, false, true);
}

const char *to_string(MembraneStatus status)
{
  switch (status)
    {
    case MembraneStatus::ok:
      return "ok";
    case MembraneStatus::trace_failed:
      return "trace_failed";
    case MembraneStatus::degenerate:
      return "degenerate";
    case MembraneStatus::detached:
      return "detached";
    case MembraneStatus::flipping:
      return "flipping";
    }
  return "unknown";
}

namespace
{
/// Dilated polygons, their neighbour graph and its connected components.
struct ContactGraph
{
  std::vector<std::vector<Vec2>> dilated;
  std::vector<std::vector<int>>  neighbours;
  std::vector<Vec2>              centre; ///< dilation centre of each grain
  std::vector<int>               component;
  int                            main_component = -1;
  int                            main_size      = 0;
  /// Lower bound of the area of the main cluster's union: Σ A − Σ pairwise overlaps.
  double main_area_bound = 0;

  /// Maps a point of the dilated polygon of grain i back onto the grain.
  Vec2 undilate(int i, const Vec2 &x, double tolerance) const
  {
    return centre[i] + (x - centre[i]) / (1 + tolerance);
  }
};

ContactGraph build_contact_graph(const Assembly &a, double tolerance)
{
  const int    n = a.n_grains();
  ContactGraph g;
  g.dilated.resize(n);
  g.neighbours.resize(n);
  g.centre.resize(n);
  std::vector<Vec2> lo(n), hi(n);
  for (int i = 0; i < n; ++i)
    {
      const Vec2   c     = a.position(i);
      const Mat2   r     = rotation(a.orientation(i));
      const double angle = 2 * M_PI * std::fmod(0.6180339887498949 * i, 1.0);
      g.centre[i]        = c + 0.1 * a.grain(i).radius * Vec2(std::cos(angle), std::sin(angle));
      lo[i]              = Vec2::Constant(std::numeric_limits<double>::infinity());
      hi[i]              = -lo[i];
      for (const Vec2 &s : a.grain(i).shape)
        {
          const Vec2 v = g.centre[i] + (1 + tolerance) * (c + r * s - g.centre[i]);
          g.dilated[i].push_back(v);
          lo[i] = lo[i].cwiseMin(v);
          hi[i] = hi[i].cwiseMax(v);
        }
    }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int p, int q) { return lo[p].x() < lo[q].x(); });
  ConvexOverlap                       ov;
  std::vector<std::pair<int, double>> pair_overlap;
  for (int s = 0; s < n; ++s)
    {
      const int i = order[s];
      for (int t = s + 1; t < n && lo[order[t]].x() <= hi[i].x(); ++t)
        {
          const int j = order[t];
          if (lo[j].y() > hi[i].y() || lo[i].y() > hi[j].y())
            continue;
          if (intersect_convex(g.dilated[i].data(),
                               static_cast<int>(g.dilated[i].size()),
                               g.dilated[j].data(),
                               static_cast<int>(g.dilated[j].size()),
                               ov))
            {
              g.neighbours[i].push_back(j);
              g.neighbours[j].push_back(i);
              pair_overlap.emplace_back(i, ov.area);
            }
        }
    }
  for (auto &nb : g.neighbours)
    std::sort(nb.begin(), nb.end());

  g.component.assign(n, -1);
  int              n_components = 0;
  std::vector<int> stack;
  for (int i = 0; i < n; ++i)
    {
      if (g.component[i] >= 0)
        continue;
      int size = 0;
      stack.push_back(i);
      g.component[i] = n_components;
      while (!stack.empty())
        {
          const int k = stack.back();
          stack.pop_back();
          ++size;
          for (int j : g.neighbours[k])
            if (g.component[j] < 0)
              {
                g.component[j] = n_components;
                stack.push_back(j);
              }
        }
      if (size > g.main_size)
        {
          g.main_size      = size;
          g.main_component = n_components;
        }
      ++n_components;
    }
  for (int i = 0; i < n; ++i)
    if (g.component[i] == g.main_component)
      g.main_area_bound += a.grain(i).area;
  for (const auto &[i, area] : pair_overlap)
    if (g.component[i] == g.main_component)
      g.main_area_bound -= area;
  return g;
}

std::uint64_t vertex_key(int grain, int vertex)
{
  return (static_cast<std::uint64_t>(grain) << 8) ^ static_cast<std::uint64_t>(vertex);
}

std::uint64_t crossing_key(int p, int e, int q, int f)
{
  const std::uint64_t k = (static_cast<std::uint64_t>(p) * 0x9E3779B97F4A7C15ULL) ^
                          (static_cast<std::uint64_t>(q) << 20) ^
                          (static_cast<std::uint64_t>(e) << 12) ^ static_cast<std::uint64_t>(f);
  return k | (std::uint64_t(1) << 63);
}

struct Trace
{
  std::vector<ContourPoint> contour;
  ContactGraph              graph;
  bool                      closed = false;
  std::string               message;
};

Trace trace(const Assembly &a, double tolerance, double merge_fraction)
{
  Trace tr;
  tr.graph              = build_contact_graph(a, tolerance);
  const ContactGraph &g = tr.graph;
  if (g.main_size == 0)
    {
      tr.message = "the assembly has no grains";
      return tr;
    }
  int p0 = -1, k0 = -1, total_vertices = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    {
      if (g.component[i] != g.main_component)
        continue;
      total_vertices += static_cast<int>(g.dilated[i].size());
      for (int k = 0; k < static_cast<int>(g.dilated[i].size()); ++k)
        {
          const Vec2 &v = g.dilated[i][k];
          if (p0 < 0 || v.y() < g.dilated[p0][k0].y() ||
              (v.y() == g.dilated[p0][k0].y() && v.x() < g.dilated[p0][k0].x()))
            {
              p0 = i;
              k0 = k;
            }
        }
    }

  double mean_radius = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    mean_radius += a.grain(i).radius;
  const double merge = merge_fraction * mean_radius / a.n_grains();
  // A crossing within `merge` of its neighbour on the contour is dropped (the piece between
  // them is negligible): the grains of a perfect packing touch along whole edges, and their
  // crossings on the dilated polygons sit next to the vertices.
  auto near_last = [&](const Vec2 &x) {
    return !tr.contour.empty() && (tr.contour.back().position - x).norm() < merge;
  };
  auto push_vertex = [&](int p, int k) {
    ContourPoint c;
    c.position   = a.position(p) + rotation(a.orientation(p)) * a.grain(p).shape[k];
    c.grain      = p;
    c.edge_grain = p;
    c.crossing   = false;
    c.key        = vertex_key(p, k);
    if (near_last(c.position) && tr.contour.back().crossing && tr.contour.size() > 1)
      tr.contour.pop_back();
    tr.contour.push_back(c);
  };
  auto push_crossing = [&](const ContourPoint &c) {
    if (near_last(c.position))
      {
        if (tr.contour.back().crossing && tr.contour.size() > 1)
          tr.contour.back() = c;
        else
          tr.contour.back().edge_grain = c.edge_grain;
        return;
      }
    tr.contour.push_back(c);
  };

  push_vertex(p0, k0);
  int          p = p0, e = k0;
  double       t0        = 0;
  const long   max_moves = 4L * total_vertices + 64;
  const double eps       = 1e-12;
  for (long move = 0; move < max_moves; ++move)
    {
      const std::vector<Vec2> &dp = g.dilated[p];
      const int                np = static_cast<int>(dp.size());
      const Vec2               va = dp[e], dir = dp[(e + 1) % np] - dp[e];
      double                   best_t = std::numeric_limits<double>::infinity(), best_u = 0;
      int                      best_q = -1, best_f = -1;
      for (int q : g.neighbours[p])
        {
          const std::vector<Vec2> &dq = g.dilated[q];
          const int                nq = static_cast<int>(dq.size());
          for (int f = 0; f < nq; ++f)
            {
              const Vec2   c = dq[f], dq_dir = dq[(f + 1) % nq] - dq[f];
              const double den = cross(dir, dq_dir);
              if (!(den < 0))
                continue; // parallel, or P's boundary leaves Q here
              const Vec2   ac = c - va;
              const double t  = cross(ac, dq_dir) / den;
              const double u  = cross(ac, dir) / den;
              if (t <= t0 + eps || t > 1 || u < 0 || u >= 1)
                continue;
              if (t < best_t)
                {
                  best_t = t;
                  best_u = u;
                  best_q = q;
                  best_f = f;
                }
            }
        }
      if (best_q >= 0)
        {
          ContourPoint c;
          c.position   = g.undilate(best_q, va + best_t * dir, tolerance);
          c.grain      = best_q;
          c.edge_grain = best_q;
          c.crossing   = true;
          c.key        = crossing_key(p, e, best_q, best_f);
          push_crossing(c);
          p  = best_q;
          e  = best_f;
          t0 = best_u;
          continue;
        }
      e  = (e + 1) % np;
      t0 = 0;
      if (p == p0 && e == k0)
        {
          if (tr.contour.size() > 1 && tr.contour.back().crossing &&
              (tr.contour.back().position - tr.contour.front().position).norm() < merge)
            tr.contour.pop_back();
          double area = 0;
          for (std::size_t k = 0; k < tr.contour.size(); ++k)
            area += 0.5 *
                    cross(tr.contour[k].position, tr.contour[(k + 1) % tr.contour.size()].position);
          if (area < (1 - 1e-4) * g.main_area_bound)
            {
              std::ostringstream msg;
              msg << "the contour encloses " << area << " m², less than the " << g.main_area_bound
                  << " m² covered by its cluster of " << g.main_size
                  << " grains (degenerate crossings)";
              tr.message = msg.str();
              return tr;
            }
          tr.closed = true;
          return tr;
        }
      push_vertex(p, e);
    }
  std::ostringstream msg;
  msg << "the contour walk from vertex " << k0 << " of grain " << p0 << " did not close within "
      << max_moves << " moves (" << tr.contour.size() << " contour points)";
  tr.message = msg.str();
  return tr;
}

/// Strict convex hull (Andrew's monotone chain) of the points; indices, counter-clockwise.
std::vector<int> convex_hull_indices(const std::vector<ContourPoint> &c)
{
  const int        n = static_cast<int>(c.size());
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int i, int j) {
    const Vec2 &a = c[i].position, &b = c[j].position;
    return a.x() < b.x() || (a.x() == b.x() && (a.y() < b.y() || (a.y() == b.y() && i < j)));
  });
  if (n < 3)
    return idx;
  std::vector<int> h(2 * n);
  int              k    = 0;
  auto             turn = [&](int o, int a, int b) {
    return cross(c[a].position - c[o].position, c[b].position - c[o].position);
  };
  for (int i = 0; i < n; ++i)
    {
      while (k >= 2 && turn(h[k - 2], h[k - 1], idx[i]) <= 0)
        --k;
      h[k++] = idx[i];
    }
  for (int i = n - 2, lower = k + 1; i >= 0; --i)
    {
      while (k >= lower && turn(h[k - 2], h[k - 1], idx[i]) <= 0)
        --k;
      h[k++] = idx[i];
    }
  h.resize(k - 1);
  return h;
}
} // namespace

std::vector<ContourPoint>
trace_contour(const Assembly &assembly, double touch_tolerance, double merge_distance)
{
  Trace tr = trace(assembly, touch_tolerance, merge_distance);
  if (!tr.closed)
    return {};
  return tr.contour;
}

std::vector<int> membrane_indices(const std::vector<ContourPoint> &contour, double threshold_angle)
{
  const int        n    = static_cast<int>(contour.size());
  std::vector<int> hull = convex_hull_indices(contour);
  if (hull.size() < 3)
    return hull;
  std::sort(hull.begin(), hull.end());
  std::vector<int>                 out(hull);
  std::vector<std::pair<int, int>> stack;
  for (std::size_t m = 0; m < hull.size(); ++m)
    stack.emplace_back(hull[m], m + 1 < hull.size() ? hull[m + 1] : hull[0] + n);
  while (!stack.empty())
    {
      const auto [i, j] = stack.back();
      stack.pop_back();
      const Vec2 &bi = contour[i % n].position, &bj = contour[j % n].position;
      double      best_angle = -1;
      int         best_k     = -1;
      for (int k = i + 1; k < j; ++k)
        {
          const Vec2  &bk = contour[k % n].position;
          const Vec2   u = bi - bk, v = bj - bk;
          const double angle = std::atan2(std::abs(cross(u, v)), u.dot(v));
          if (angle > best_angle)
            {
              best_angle = angle;
              best_k     = k;
            }
        }
      if (best_k >= 0 && best_angle >= threshold_angle)
        {
          out.push_back(best_k % n);
          stack.emplace_back(i, best_k);
          stack.emplace_back(best_k, j);
        }
    }
  std::sort(out.begin(), out.end());
  return out;
}

Membrane::Membrane(const MembraneParameters &parameters) : param_(parameters)
{
  param_.validate();
}

std::unique_ptr<ForceField> Membrane::clone() const
{
  return std::make_unique<Membrane>(*this);
}

void Membrane::set_stresses(double axial_stress, double lateral_stress)
{
  MembraneParameters p = param_;
  p.axial_stress       = axial_stress;
  p.lateral_stress     = lateral_stress;
  set_parameters(p);
}

void Membrane::set_parameters(const MembraneParameters &parameters)
{
  parameters.validate();
  param_ = parameters;
}

void Membrane::clear_status()
{
  status_ = MembraneStatus::ok;
  message_.clear();
}

void Membrane::raise(MembraneStatus status, const std::string &message)
{
  if (status_ != MembraneStatus::ok)
    return;
  status_  = status;
  message_ = message;
}

void Membrane::detect(const Assembly &a)
{
  for (int w : param_.unloaded_walls)
    if (w >= a.n_walls())
      throw ParameterError("parameter 'unloaded_walls' contains wall " + std::to_string(w) +
                           ", but the assembly has " + std::to_string(a.n_walls()) + " walls");
  ++n_detections_;
  steps_since_detection_ = 0;
  detection_requested_   = false;
  Trace              tr  = trace(a, param_.touch_tolerance, param_.merge_distance);
  std::ostringstream at;
  at << " (detection " << n_detections_ << ", step " << a.step_count() << ")";
  if (!tr.closed)
    {
      raise(MembraneStatus::trace_failed, tr.message + at.str());
      return;
    }
  const std::vector<int> idx = membrane_indices(tr.contour, param_.threshold_angle);
  if (idx.size() < 3)
    {
      raise(MembraneStatus::degenerate,
            "the membrane has " + std::to_string(idx.size()) + " points" + at.str());
      return;
    }

  std::vector<int> lost;
  for (int g : previous_grains_)
    if (g < a.n_grains() && tr.graph.component[g] != tr.graph.main_component)
      lost.push_back(g);
  if (!lost.empty())
    {
      std::ostringstream msg;
      msg << lost.size() << " grain(s) on the membrane lost contact with the sample (main cluster "
          << tr.graph.main_size << " of " << a.n_grains() << " grains): grain";
      for (std::size_t k = 0; k < lost.size() && k < 8; ++k)
        msg << ' ' << lost[k];
      msg << (lost.size() > 8 ? " …" : "") << " (threshold_angle = " << param_.threshold_angle
          << "; a small one lets the membrane into the fjords)" << at.str();
      raise(MembraneStatus::detached, msg.str());
    }

  contour_ = std::move(tr.contour);
  points_.clear();
  std::vector<std::uint64_t> keys;
  for (int k : idx)
    {
      const ContourPoint &c = contour_[k];
      MembranePoint       m;
      m.grain    = c.grain;
      m.position = c.position;
      m.body = rotation(a.orientation(c.grain)).transpose() * (c.position - a.position(c.grain));
      m.contour_index = k;
      points_.push_back(m);
    }
  build_segments(a);
  // The points the membrane holds (on a loaded segment); with unload_between_wall_contacts
  // those only on free stretches between wall contacts are not held: their leaving the
  // sample (a grain in a notch under a wall, left behind by the compression) is not a
  // detachment, and their coming and going is not flipping.
  std::vector<char> held(points_.size(), param_.unload_between_wall_contacts ? 0 : 1);
  for (const MembraneSegment &seg : segments_)
    if (seg.loaded)
      held[seg.first] = held[seg.second] = 1;
  double mean_radius = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    mean_radius += a.grain(i).radius;
  const double same = 0.01 * mean_radius / a.n_grains();
  for (std::size_t k = 0; k < points_.size(); ++k)
    {
      const MembranePoint &m = points_[k];
      const ContourPoint  &c = contour_[m.contour_index];
      if (c.crossing || m.wall >= 0 || !held[k])
        continue;
      // Vertices of touching grains that meet at one point (a perfect packing's boundary)
      // take turns on the contour with sub-micron motions: they count as one point.
      std::uint64_t key = c.key;
      for (int q : tr.graph.neighbours[c.grain])
        for (std::size_t k = 0; k < tr.graph.dilated[q].size(); ++k)
          if ((tr.graph.dilated[q][k] - c.position).norm() < same)
            key = std::min(key, vertex_key(q, static_cast<int>(k)));
      keys.push_back(key);
    }
  if (!(enclosed_area() > 0))
    raise(MembraneStatus::degenerate,
          "the membrane encloses a non-positive area " + std::to_string(enclosed_area()) + " m²" +
              at.str());

  previous_grains_.clear();
  for (std::size_t k = 0; k < points_.size(); ++k)
    if (held[k])
      previous_grains_.push_back(points_[k].grain);
  std::sort(previous_grains_.begin(), previous_grains_.end());
  previous_grains_.erase(std::unique(previous_grains_.begin(), previous_grains_.end()),
                         previous_grains_.end());

  std::sort(keys.begin(), keys.end());
  std::uint64_t sig = 1469598103934665603ULL;
  for (std::uint64_t k : keys)
    sig = (sig ^ k) * 1099511628211ULL;
  if (!signatures_.empty() && signatures_.back() != sig)
    ++n_changes_;
  signatures_.push_back(sig);
  while (static_cast<int>(signatures_.size()) > param_.flip_window)
    signatures_.pop_front();
  if (static_cast<int>(signatures_.size()) == param_.flip_window)
    {
      int  changes = 0;
      bool revisit = false;
      for (std::size_t s = 1; s < signatures_.size(); ++s)
        {
          if (signatures_[s] == signatures_[s - 1])
            continue;
          ++changes;
          for (std::size_t r = 0; r + 1 < s; ++r)
            revisit = revisit || signatures_[r] == signatures_[s];
        }
      if (revisit && changes >= param_.flip_fraction * (param_.flip_window - 1))
        {
          std::ostringstream msg;
          msg << "the membrane point set changed at " << changes << " of the last "
              << param_.flip_window - 1 << " re-detections and returned to an earlier"
              << " configuration (flipping); threshold_angle = " << param_.threshold_angle
              << " may be too close to π" << at.str();
          raise(MembraneStatus::flipping, msg.str());
        }
    }
}

void Membrane::build_segments(const Assembly &a)
{
  const int m  = static_cast<int>(points_.size());
  const int nc = static_cast<int>(contour_.size());
  segments_.assign(m, MembraneSegment());
  double mean_radius = 0;
  for (int i = 0; i < a.n_grains(); ++i)
    mean_radius += a.grain(i).radius;
  mean_radius /= std::max(1, a.n_grains());
  const double tol     = param_.wall_tolerance * mean_radius;
  auto         on_wall = [&](const Vec2 &x, int w) {
    return x.dot(a.wall(w).normal) >= a.wall_position(w) - tol;
  };
  for (MembranePoint &p : points_)
    {
      p.wall = -1;
      for (int w : param_.unloaded_walls)
        if (on_wall(p.position, w))
          p.wall = w;
    }
  // With unload_between_wall_contacts: segments between two points on the same unloaded
  // wall, except on the stretch that reaches farthest from the wall plane (the sides and
  // the other walls), are not loaded.
  std::vector<char> between_contacts(m, 0);
  if (param_.unload_between_wall_contacts)
    for (int w : param_.unloaded_walls)
      {
        std::vector<int> on;
        for (int k = 0; k < m; ++k)
          if (points_[k].wall == w)
            on.push_back(k);
        if (on.size() < 2)
          continue;
        const Vec2   n       = a.wall(w).normal;
        const double plane   = a.wall_position(w);
        std::size_t  outer   = 0; // the stretch from on[outer] to the next wall point stays loaded
        double       deepest = -1;
        for (std::size_t j = 0; j < on.size(); ++j)
          {
            const int end   = on[(j + 1) % on.size()];
            double    depth = 0;
            for (int k = (on[j] + 1) % m; k != end; k = (k + 1) % m)
              depth = std::max(depth, plane - points_[k].position.dot(n));
            if (depth > deepest)
              {
                deepest = depth;
                outer   = j;
              }
          }
        for (std::size_t j = 0; j < on.size(); ++j)
          if (j != outer)
            for (int k = on[j]; k != on[(j + 1) % on.size()]; k = (k + 1) % m)
              between_contacts[k] = 1;
      }
  for (int s = 0; s < m; ++s)
    {
      MembraneSegment &seg = segments_[s];
      seg.first            = s;
      seg.second           = (s + 1) % m;
      const int ci = points_[seg.first].contour_index, cj = points_[seg.second].contour_index;
      seg.edge_grain = (ci + 1) % nc == cj ? contour_[ci].edge_grain : -1;
      const int wa = points_[seg.first].wall, wb = points_[seg.second].wall;
      if ((wa >= 0 && wa == wb) || between_contacts[s])
        seg.loaded = false;
      else
        {
          seg.first_wall  = wa;
          seg.second_wall = wb;
        }
    }
}

void Membrane::update_positions(const Assembly &a)
{
  for (MembranePoint &m : points_)
    m.position = a.position(m.grain) + rotation(a.orientation(m.grain)) * m.body;
}

void Membrane::add_forces(const Assembly &a, std::vector<double> &force)
{
  const bool due =
      points_.empty() ||
      (!frozen_ && (detection_requested_ || steps_since_detection_ >= param_.detection_interval));
  if (due)
    detect(a);
  ++steps_since_detection_;
  forces_.clear();
  if (points_.size() < 3)
    return;
  update_positions(a);

  std::vector<char> loaded(a.n_grains(), 0);
  auto              apply = [&](int g, const Vec2 &x, const Vec2 &f) {
    force[3 * g] += f.x();
    force[3 * g + 1] += f.y();
    force[3 * g + 2] += cross(x - a.position(g), f);
    loaded[g] = 1;
    forces_.push_back({g, x, f});
  };
  const double s1 = param_.axial_stress, s2 = param_.lateral_stress;
  for (const MembraneSegment &seg : segments_)
    {
      if (!seg.loaded)
        continue;
      const MembranePoint &p = points_[seg.first], &q = points_[seg.second];
      auto                 on_plane = [&](const Vec2 &x, int w) {
        if (w < 0)
          return x;
        const Vec2 n = a.wall(w).normal;
        return Vec2(x - (x.dot(n) - a.wall_position(w)) * n);
      };
      const Vec2 d = on_plane(q.position, seg.second_wall) - on_plane(p.position, seg.first_wall);
      const Vec2 normal(d.y(), -d.x());
      const Vec2 f(-s2 * normal.x(), -s1 * normal.y());
      if (seg.edge_grain >= 0)
        apply(seg.edge_grain, 0.5 * (p.position + q.position), f);
      else
        {
          apply(p.grain, p.position, 0.5 * f);
          apply(q.grain, q.position, 0.5 * f);
        }
    }
  const double gamma = a.parameters().wall_damping;
  for (int g = 0; g < a.n_grains(); ++g)
    if (loaded[g])
      {
        const Vec2 f = -gamma * a.grain(g).mass * a.velocity(g);
        force[3 * g] += f.x();
        force[3 * g + 1] += f.y();
      }
}

double Membrane::enclosed_area() const
{
  double    s = 0;
  const int m = static_cast<int>(points_.size());
  for (int k = 0; k < m; ++k)
    s += cross(points_[k].position, points_[(k + 1) % m].position);
  return 0.5 * s;
}

Mat2 Membrane::boundary_stress() const
{
  Mat2 s = Mat2::Zero();
  for (const BoundaryForce &b : forces_)
    s += b.point * b.force.transpose();
  return s / enclosed_area();
}

Mat2 Membrane::branch_vector_sum(const Assembly &a) const
{
  Mat2 s = Mat2::Zero();
  for (const BoundaryForce &b : forces_)
    s += (b.point - a.position(b.grain)) * b.force.transpose();
  return s;
}

std::vector<int> Membrane::loaded_grains() const
{
  std::vector<int> g;
  for (const BoundaryForce &b : forces_)
    g.push_back(b.grain);
  std::sort(g.begin(), g.end());
  g.erase(std::unique(g.begin(), g.end()), g.end());
  return g;
}

namespace
{
std::int64_t to_int(std::uint64_t u)
{
  std::int64_t i;
  std::memcpy(&i, &u, sizeof i);
  return i;
}

std::uint64_t to_uint(std::int64_t i)
{
  std::uint64_t u;
  std::memcpy(&u, &i, sizeof u);
  return u;
}

void put(std::vector<double> &v, const Vec2 &x)
{
  v.push_back(x.x());
  v.push_back(x.y());
}

Vec2 vec(const std::vector<double> &v, std::size_t k)
{
  return Vec2(v.at(2 * k), v.at(2 * k + 1));
}
} // namespace

ForceFieldState Membrane::state() const
{
  ForceFieldState s;
  s.type          = name();
  auto &r         = s.reals;
  auto &n         = s.integers;
  r["parameters"] = {param_.axial_stress,
                     param_.lateral_stress,
                     param_.threshold_angle,
                     param_.touch_tolerance,
                     param_.merge_distance,
                     param_.wall_tolerance,
                     param_.flip_fraction};
  n["parameters"] = {param_.detection_interval, param_.flip_window};
  n["unloaded_walls"].assign(param_.unloaded_walls.begin(), param_.unloaded_walls.end());
  if (param_.unload_between_wall_contacts) // absent when false, as in earlier states
    n["unload_between_wall_contacts"] = {1};
  // Every array present even when empty, so that restore() finds it.
  for (const char *key :
       {"contour_position", "point_body", "point_position", "force_point", "force_force"})
    r[key];
  for (const char *key : {"contour_grain",
                          "contour_edge_grain",
                          "contour_crossing",
                          "contour_key",
                          "point_grain",
                          "point_contour_index",
                          "point_wall",
                          "segment",
                          "force_grain",
                          "previous_grains",
                          "signatures"})
    n[key];
  for (const ContourPoint &c : contour_)
    {
      put(r["contour_position"], c.position);
      n["contour_grain"].push_back(c.grain);
      n["contour_edge_grain"].push_back(c.edge_grain);
      n["contour_crossing"].push_back(c.crossing ? 1 : 0);
      n["contour_key"].push_back(to_int(c.key));
    }
  for (const MembranePoint &p : points_)
    {
      put(r["point_body"], p.body);
      put(r["point_position"], p.position);
      n["point_grain"].push_back(p.grain);
      n["point_contour_index"].push_back(p.contour_index);
      n["point_wall"].push_back(p.wall);
    }
  for (const MembraneSegment &g : segments_)
    n["segment"].insert(
        n["segment"].end(),
        {g.first, g.second, g.edge_grain, g.loaded ? 1 : 0, g.first_wall, g.second_wall});
  for (const BoundaryForce &f : forces_)
    {
      put(r["force_point"], f.point);
      put(r["force_force"], f.force);
      n["force_grain"].push_back(f.grain);
    }
  n["previous_grains"].assign(previous_grains_.begin(), previous_grains_.end());
  for (std::uint64_t sig : signatures_)
    n["signatures"].push_back(to_int(sig));
  n["flags"]         = {static_cast<std::int64_t>(status_),
                frozen_ ? 1 : 0,
                detection_requested_ ? 1 : 0,
                        steps_since_detection_,
                        n_detections_,
                        n_changes_};
  s.texts["message"] = message_;
  return s;
}

void Membrane::restore(const ForceFieldState &s)
{
  const auto &rp    = state_reals(s, "parameters");
  const auto &np    = state_integers(s, "parameters");
  const auto &flags = state_integers(s, "flags");
  if (rp.size() != 7 || np.size() != 2 || flags.size() != 6)
    throw std::runtime_error("malformed state of force field 'membrane'");
  MembraneParameters p = param_;
  p.axial_stress       = rp[0];
  p.lateral_stress     = rp[1];
  p.threshold_angle    = rp[2];
  p.touch_tolerance    = rp[3];
  p.merge_distance     = rp[4];
  p.wall_tolerance     = rp[5];
  p.flip_fraction      = rp[6];
  p.detection_interval = static_cast<int>(np[0]);
  p.flip_window        = static_cast<int>(np[1]);
  const auto &walls    = state_integers(s, "unloaded_walls");
  p.unloaded_walls.assign(walls.begin(), walls.end());
  // Absent when false (and from states written before the option existed).
  const auto between = s.integers.find("unload_between_wall_contacts");
  p.unload_between_wall_contacts =
      between != s.integers.end() && !between->second.empty() && between->second.front() != 0;
  p.validate();
  param_ = p;

  const auto &cpos = state_reals(s, "contour_position");
  const auto &cg   = state_integers(s, "contour_grain");
  const auto &ce   = state_integers(s, "contour_edge_grain");
  const auto &cc   = state_integers(s, "contour_crossing");
  const auto &ck   = state_integers(s, "contour_key");
  contour_.resize(cg.size());
  for (std::size_t k = 0; k < cg.size(); ++k)
    contour_[k] = {vec(cpos, k),
                   static_cast<int>(cg[k]),
                   static_cast<int>(ce.at(k)),
                   cc.at(k) != 0,
                   to_uint(ck.at(k))};
  const auto &pb = state_reals(s, "point_body");
  const auto &pp = state_reals(s, "point_position");
  const auto &pg = state_integers(s, "point_grain");
  const auto &pc = state_integers(s, "point_contour_index");
  const auto &pw = state_integers(s, "point_wall");
  points_.resize(pg.size());
  for (std::size_t k = 0; k < pg.size(); ++k)
    points_[k] = {static_cast<int>(pg[k]),
                  vec(pb, k),
                  vec(pp, k),
                  static_cast<int>(pc.at(k)),
                  static_cast<int>(pw.at(k))};
  const auto &sg = state_integers(s, "segment");
  if (sg.size() % 6 != 0)
    throw std::runtime_error("malformed state of force field 'membrane': segment");
  segments_.resize(sg.size() / 6);
  for (std::size_t k = 0; k < segments_.size(); ++k)
    {
      const std::int64_t *g = &sg[6 * k];
      segments_[k]          = {static_cast<int>(g[0]),
                               static_cast<int>(g[1]),
                               static_cast<int>(g[2]),
                               g[3] != 0,
                               static_cast<int>(g[4]),
                               static_cast<int>(g[5])};
    }
  const auto &fp = state_reals(s, "force_point");
  const auto &ff = state_reals(s, "force_force");
  const auto &fg = state_integers(s, "force_grain");
  forces_.resize(fg.size());
  for (std::size_t k = 0; k < fg.size(); ++k)
    forces_[k] = {static_cast<int>(fg[k]), vec(fp, k), vec(ff, k)};
  const auto &prev = state_integers(s, "previous_grains");
  previous_grains_.assign(prev.begin(), prev.end());
  signatures_.clear();
  for (std::int64_t sig : state_integers(s, "signatures"))
    signatures_.push_back(to_uint(sig));
  status_                = static_cast<MembraneStatus>(flags[0]);
  frozen_                = flags[1] != 0;
  detection_requested_   = flags[2] != 0;
  steps_since_detection_ = flags[3];
  n_detections_          = flags[4];
  n_changes_             = flags[5];
  message_               = state_text(s, "message");
}
} // namespace dem
