#include "polygon_intersection.h"

#include "polygon.h"

#include <algorithm>

namespace dem
{
namespace
{
/// Working polygon of the clipping: vertices and the owner of each outgoing edge.
struct LabelledPolygon
{
  int                                            n = 0;
  std::array<Vec2, max_overlap_vertices>         v;
  std::array<std::uint8_t, max_overlap_vertices> owner;
};

/// Clips `in` against the half-plane left of the directed line e0 → e1; edges created
/// along that line get owner 1 (boundary of B). Returns false, leaving `out` untouched, when
/// every vertex is already inside (the common case for small overlaps).
[[gnu::always_inline]] inline bool
clip_half_plane(const LabelledPolygon &in, const Vec2 &e0, const Vec2 &e1, LabelledPolygon &out)
{
  const Vec2 edge = e1 - e0;
  double     d[max_overlap_vertices];
  bool       all_inside = true;
  for (int k = 0; k < in.n; ++k)
    {
      d[k] = cross(edge, in.v[k] - e0);
      all_inside &= d[k] >= 0;
    }
  if (all_inside)
    return false;
  out.n     = 0;
  int s_idx = in.n - 1;
  for (int k = 0; k < in.n; ++k)
    {
      const Vec2  &s  = in.v[s_idx];
      const Vec2  &p  = in.v[k];
      const double ds = d[s_idx], dp = d[k];
      if (dp >= 0)
        {
          if (ds < 0)
            {
              out.v[out.n]     = s + (p - s) * (ds / (ds - dp));
              out.owner[out.n] = in.owner[s_idx];
              ++out.n;
            }
          out.v[out.n]     = p;
          out.owner[out.n] = in.owner[k];
          ++out.n;
        }
      else if (ds >= 0)
        {
          out.v[out.n]     = s + (p - s) * (ds / (ds - dp));
          out.owner[out.n] = 1;
          ++out.n;
        }
      s_idx = k;
    }
  return true;
}
} // namespace

bool bounding_boxes_overlap(const Vec2 *a, int na, const Vec2 *b, int nb)
{
  double ax0 = a[0].x(), ax1 = ax0, ay0 = a[0].y(), ay1 = ay0;
  for (int i = 1; i < na; ++i)
    {
      ax0 = std::min(ax0, a[i].x());
      ax1 = std::max(ax1, a[i].x());
      ay0 = std::min(ay0, a[i].y());
      ay1 = std::max(ay1, a[i].y());
    }
  double bx0 = b[0].x(), bx1 = bx0, by0 = b[0].y(), by1 = by0;
  for (int i = 1; i < nb; ++i)
    {
      bx0 = std::min(bx0, b[i].x());
      bx1 = std::max(bx1, b[i].x());
      by0 = std::min(by0, b[i].y());
      by1 = std::max(by1, b[i].y());
    }
  return ax0 < bx1 && bx0 < ax1 && ay0 < by1 && by0 < ay1;
}

namespace
{
/// True when every vertex of q[0..nq) lies right of the directed line e0 → e1 by more than
/// the margin of separated_by().
bool outside_edge(const Vec2 &e0, const Vec2 &e1, const Vec2 *q, int nq)
{
  const double tx = e1.x() - e0.x(), ty = e1.y() - e0.y();
  const double t = std::abs(tx) + std::abs(ty);
  for (int k = 0; k < nq; ++k)
    {
      const double d = tx * (q[k].y() - e0.y()) - ty * (q[k].x() - e0.x());
      const double margin =
          1e-12 * t *
          (std::abs(q[k].x()) + std::abs(q[k].y()) + std::abs(e0.x()) + std::abs(e0.y()) + t);
      if (!(d < -margin))
        return false;
    }
  return true;
}
} // namespace

bool separated_by(const Vec2 *a, int na, const Vec2 *b, int nb, const int code)
{
  if (code >= separating_edge_b)
    {
      const int k = code - separating_edge_b;
      return k < nb && outside_edge(b[k], b[k + 1 == nb ? 0 : k + 1], a, na);
    }
  return code >= 0 && code < na && outside_edge(a[code], a[code + 1 == na ? 0 : code + 1], b, nb);
}

int separating_edge(const Vec2 *a, int na, const Vec2 *b, int nb)
{
  for (int k = 0; k < nb; ++k)
    if (outside_edge(b[k], b[k + 1 == nb ? 0 : k + 1], a, na))
      return separating_edge_b + k;
  for (int k = 0; k < na; ++k)
    if (outside_edge(a[k], a[k + 1 == na ? 0 : k + 1], b, nb))
      return k;
  return no_separating_edge;
}

namespace
{
/// The shared start of the clips: the empty overlap.
[[gnu::always_inline]] inline void clear_overlap(ConvexOverlap &out)
{
  out.n_vertices   = 0;
  out.area         = 0;
  out.centroid     = Vec2::Zero();
  out.n_crossings  = 0;
  out.contact_line = Vec2::Zero();
}

/// The shared end of the clips: drops coincident consecutive vertices of the working
/// polygon `p`, then fills the area, centroid, crossings and contact line of `out`.
[[gnu::always_inline]] inline bool finish_overlap(const LabelledPolygon &p, ConvexOverlap &out)
{
  if (p.n < 3)
    return false;

  double size2 = 0;
  for (int i = 1; i < p.n; ++i)
    size2 = std::max(size2, (p.v[i] - p.v[0]).squaredNorm());
  const double tol2 = 1e-28 * size2;
  int          m    = 0;
  for (int i = 0; i < p.n; ++i)
    {
      const int next = i + 1 == p.n ? 0 : i + 1;
      if ((p.v[next] - p.v[i]).squaredNorm() <= tol2)
        continue;
      out.vertices[m] = p.v[i];
      out.owner[m]    = p.owner[i];
      ++m;
    }
  if (m < 3)
    return false;

  const Vec2 o  = out.vertices[0];
  double     a2 = 0, sx = 0, sy = 0;
  for (int i = 1; i + 1 < m; ++i)
    {
      const Vec2   u = out.vertices[i] - o, w = out.vertices[i + 1] - o;
      const double c = cross(u, w);
      a2 += c;
      sx += (u.x() + w.x()) * c;
      sy += (u.y() + w.y()) * c;
    }
  if (!(a2 > 0))
    return false;
  out.n_vertices = m;
  out.area       = 0.5 * a2;
  out.centroid   = o + Vec2(sx, sy) / (3.0 * a2);

  int first = -1;
  for (int i = 0, prev = m - 1; i < m; prev = i++)
    if (out.owner[prev] == 1 && out.owner[i] == 0)
      {
        first = i;
        break;
      }
  if (first < 0)
    return true;
  for (int s = 0, i = first; s < m; ++s)
    {
      const int prev = i == 0 ? m - 1 : i - 1;
      if (out.owner[prev] != out.owner[i])
        {
          const Vec2 &c                    = out.vertices[i];
          out.crossings[out.n_crossings++] = c;
          if (out.owner[i] == 0)
            out.contact_line -= c;
          else
            out.contact_line += c;
        }
      i = i + 1 == m ? 0 : i + 1;
    }
  return true;
}
} // namespace

bool intersect_convex_full(const Vec2 *a, int na, const Vec2 *b, int nb, ConvexOverlap &out)
{
  clear_overlap(out);

  LabelledPolygon buf[2];
  buf[0].n = na;
  for (int i = 0; i < na; ++i)
    {
      buf[0].v[i]     = a[i];
      buf[0].owner[i] = 0;
    }
  int cur = 0;
  for (int k = 0; k < nb && buf[cur].n > 0; ++k)
    if (clip_half_plane(buf[cur], b[k], b[(k + 1) % nb], buf[1 - cur]))
      cur = 1 - cur;
  return finish_overlap(buf[cur], out);
}

bool intersect_convex(const Vec2 *a, int na, const Vec2 *b, int nb, ConvexOverlap &out)
{
  clear_overlap(out);

  LabelledPolygon buf[2];
  buf[0].n  = na;
  double lx = a[0].x(), hx = lx, ly = a[0].y(), hy = ly;
  for (int i = 0; i < na; ++i)
    {
      buf[0].v[i]     = a[i];
      buf[0].owner[i] = 0;
      lx              = std::min(lx, a[i].x());
      hx              = std::max(hx, a[i].x());
      ly              = std::min(ly, a[i].y());
      hy              = std::max(hy, a[i].y());
    }
  // Box of the working polygon: centre c, half extents (ex, ey). A half-plane that contains
  // the box with a margin far above rounding contains the working polygon, and
  // clip_half_plane would return false for it. The box starts as A's and shrinks to the
  // working polygon's after every cut (a small overlap is a small cap of A).
  double cx = 0.5 * (lx + hx), cy = 0.5 * (ly + hy);
  double ex = 0.5 * (hx - lx), ey = 0.5 * (hy - ly);
  double scale = std::abs(cx) + std::abs(cy) + ex + ey;
  int    cur   = 0;
  for (int k = 0; k < nb && buf[cur].n > 0; ++k)
    {
      const Vec2  &e0 = b[k];
      const Vec2  &e1 = k + 1 == nb ? b[0] : b[k + 1];
      const double tx = e1.x() - e0.x(), ty = e1.y() - e0.y();
      const double lower =
          tx * (cy - e0.y()) - ty * (cx - e0.x()) - (std::abs(tx) * ey + std::abs(ty) * ex);
      const double margin =
          1e-12 * (std::abs(tx) + std::abs(ty)) * (scale + std::abs(e0.x()) + std::abs(e0.y()));
      if (lower > margin)
        continue;
      if (clip_half_plane(buf[cur], e0, e1, buf[1 - cur]))
        {
          cur                      = 1 - cur;
          const LabelledPolygon &w = buf[cur];
          if (w.n == 0)
            break;
          lx = hx = w.v[0].x();
          ly = hy = w.v[0].y();
          for (int i = 1; i < w.n; ++i)
            {
              lx = std::min(lx, w.v[i].x());
              hx = std::max(hx, w.v[i].x());
              ly = std::min(ly, w.v[i].y());
              hy = std::max(hy, w.v[i].y());
            }
          cx    = 0.5 * (lx + hx);
          cy    = 0.5 * (ly + hy);
          ex    = 0.5 * (hx - lx);
          ey    = 0.5 * (hy - ly);
          scale = std::abs(cx) + std::abs(cy) + ex + ey;
        }
    }
  return finish_overlap(buf[cur], out);
}

bool intersect_convex_walk(const Vec2 *a, int na, const Vec2 *b, int nb, ConvexOverlap &out)
{
  clear_overlap(out);

  // d[k][i]: vertex i of A against the line of edge k of B, the cross product of
  // intersect_convex (inside: d ≥ 0); outside[i]: bit k set when d[k][i] < 0.
  double        d[max_polygon_vertices][max_polygon_vertices];
  std::uint32_t outside[max_polygon_vertices];
  std::uint32_t all_outside = ~std::uint32_t(0);
  double        lx = a[0].x(), hx = lx, ly = a[0].y(), hy = ly;
  for (int i = 0; i < na; ++i)
    {
      outside[i] = 0;
      lx         = std::min(lx, a[i].x());
      hx         = std::max(hx, a[i].x());
      ly         = std::min(ly, a[i].y());
      hy         = std::max(hy, a[i].y());
    }
  const double cx = 0.5 * (lx + hx), cy = 0.5 * (ly + hy);
  const double ex = 0.5 * (hx - lx), ey = 0.5 * (hy - ly);
  const double scale = std::abs(cx) + std::abs(cy) + ex + ey;
  for (int k = 0; k < nb; ++k)
    {
      const Vec2 &e0   = b[k];
      const Vec2  edge = (k + 1 == nb ? b[0] : b[k + 1]) - e0;
      // A line of B whose half-plane holds A's box (intersect_convex's test and margin)
      // holds every vertex of A: no bit to set, and its d is never read.
      const double tx = edge.x(), ty = edge.y();
      const double lower =
          tx * (cy - e0.y()) - ty * (cx - e0.x()) - (std::abs(tx) * ey + std::abs(ty) * ex);
      if (lower >
          1e-12 * (std::abs(tx) + std::abs(ty)) * (scale + std::abs(e0.x()) + std::abs(e0.y())))
        continue;
      for (int i = 0; i < na; ++i)
        {
          const double dk = cross(edge, a[i] - e0);
          d[k][i]         = dk;
          outside[i] |= std::uint32_t(dk < 0) << k;
        }
    }
  for (int i = 0; i < na; ++i)
    all_outside &= outside[i];
  if (all_outside != 0)
    return false; // A lies outside one line of B

  LabelledPolygon p;
  int             exit_edge = -1, orphan_entry = -1; // edges of B
  bool            overflow = false; // more points than the polygon holds: degenerate signs
  auto            emit     = [&](const Vec2 &v, std::uint8_t owner) {
    if (p.n == max_overlap_vertices)
      {
        overflow = true;
        return;
      }
    p.v[p.n]       = v;
    p.owner[p.n++] = owner;
  };
  auto b_chain = [&](int from, int to) {
    // B's vertices after the exit on edge `from` up to the entry on edge `to`; a chain
    // round the whole of B is impossible for convex polygons, so from == to adds none.
    for (int k = from; k != to;)
      {
        k = k + 1 == nb ? 0 : k + 1;
        emit(b[k], 1);
      }
  };
  for (int i = 0; i < na; ++i)
    {
      const int j = i + 1 == na ? 0 : i + 1;
      if ((outside[i] & outside[j]) != 0)
        continue; // the edge lies outside one line of B
      double t_in = 0, t_out = 1;
      int    k_in = -1, k_out = -1;
      // Cyrus–Beck on the signs: the last line the edge enters and the first it leaves;
      // t = ds / (ds − dp) is the clip's own factor.
      for (std::uint32_t bits = outside[i] | outside[j]; bits != 0; bits &= bits - 1)
        {
          const int    k  = __builtin_ctz(bits);
          const double ds = d[k][i], dp = d[k][j];
          const double t = ds / (ds - dp);
          if (ds < 0)
            {
              if (k_in < 0 || t > t_in)
                {
                  t_in = t;
                  k_in = k;
                }
            }
          else if (k_out < 0 || t < t_out)
            {
              t_out = t;
              k_out = k;
            }
        }
      if (k_in >= 0 && k_out >= 0 && !(t_in < t_out))
        continue; // the edge passes outside a corner of B
      const Vec2 &s = a[i], &q = a[j];
      if (k_in >= 0)
        {
          if (exit_edge >= 0)
            b_chain(exit_edge, k_in);
          else if (orphan_entry < 0)
            orphan_entry = k_in;
          else
            return intersect_convex_full(a, na, b, nb, out); // contradicting signs
          exit_edge = -1;
          emit(s + (q - s) * t_in, 0);
        }
      else if (exit_edge >= 0)
        return intersect_convex_full(a, na, b, nb, out);
      if (k_out >= 0)
        {
          emit(s + (q - s) * t_out, 1);
          exit_edge = k_out;
        }
      else
        emit(q, 0);
    }
  if (overflow || (exit_edge >= 0) != (orphan_entry >= 0))
    return intersect_convex_full(a, na, b, nb, out);
  if (exit_edge >= 0)
    {
      b_chain(exit_edge, orphan_entry);
      if (overflow)
        return intersect_convex_full(a, na, b, nb, out);
    }
  else if (p.n == 0)
    {
      // No edge of A reaches into B: B inside A, or the interiors apart. The mean of B's
      // vertices decides (a touching vertex of B would not).
      Vec2 m = Vec2::Zero();
      for (int k = 0; k < nb; ++k)
        m += b[k];
      m /= nb;
      for (int i = 0; i < na; ++i)
        if (cross(a[i + 1 == na ? 0 : i + 1] - a[i], m - a[i]) < 0)
          return false;
      for (int k = 0; k < nb; ++k)
        emit(b[k], 1);
    }
  return finish_overlap(p, out);
}

} // namespace dem
