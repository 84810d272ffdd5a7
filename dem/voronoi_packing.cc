#include "voronoi_packing.h"

#include "polygon.h"
#include "polygon_intersection.h"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace dem
{
namespace
{
using Kernel     = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::size_t, Kernel>;
using Tds        = CGAL::Triangulation_data_structure_2<VertexBase>;
using Delaunay   = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using Point      = Kernel::Point_2;

/// Uniform double in [0, 1) from the top 53 bits of one generator output.
double unit_double(std::mt19937_64 &generator)
{
  return static_cast<double>(generator() >> 11) * 0x1.0p-53;
}

double wrap(double x, double period)
{
  double r = x - std::floor(x / period) * period;
  if (r >= period)
    r -= period;
  return r < 0 ? 0.0 : r;
}

/// Integer lattice shift of a periodic image, in units of (W, H).
struct Shift
{
  int x = 0, y = 0;

  Shift operator+(const Shift &o) const { return {x + o.x, y + o.y}; }
  Shift operator-(const Shift &o) const { return {x - o.x, y - o.y}; }
  bool  operator==(const Shift &o) const { return x == o.x && y == o.y; }
  bool  operator!=(const Shift &o) const { return !(*this == o); }
};

/// One replicated point: seed index and shift.
struct Image
{
  std::size_t seed = 0;
  Shift       shift;
};

bool operator<(const Image &a, const Image &b)
{
  if (a.seed != b.seed)
    return a.seed < b.seed;
  if (a.shift.x != b.shift.x)
    return a.shift.x < b.shift.x;
  return a.shift.y < b.shift.y;
}

/// A Delaunay triangle modulo the periodic translations: its three images, translated
/// so that the translation-invariant canonical form is the lexicographically smallest.
using FaceKey = std::array<Image, 3>;

bool key_less(const FaceKey &a, const FaceKey &b)
{
  return std::lexicographical_compare(a.begin(), a.end(), b.begin(), b.end());
}

/// Canonical key of the triangle with images t, and the shift that carries the canonical
/// triangle onto t.
std::pair<FaceKey, Shift> canonical_face(const std::array<Image, 3> &t)
{
  FaceKey best{};
  Shift   best_anchor;
  for (int anchor = 0; anchor < 3; ++anchor)
    {
      FaceKey k = t;
      for (Image &im : k)
        im.shift = im.shift - t[anchor].shift;
      std::sort(k.begin(), k.end());
      if (anchor == 0 || key_less(k, best))
        {
          best        = k;
          best_anchor = t[anchor].shift;
        }
    }
  return {best, best_anchor};
}

/// Circumcentre of p0, p1, p2, evaluated relative to p0.
Vec2 circumcentre(const Vec2 &p0, const Vec2 &p1, const Vec2 &p2)
{
  const Vec2   b = p1 - p0, c = p2 - p0;
  const double d  = 2.0 * cross(b, c);
  const double bb = b.squaredNorm(), cc = c.squaredNorm();
  return p0 + Vec2((c.y() * bb - b.y() * cc) / d, (b.x() * cc - c.x() * bb) / d);
}

/// Union–find over the periodic Voronoi vertices; rel[i] is the shift with
/// vertex i ≈ vertex parent[i] + rel[i]·(W, H).
class PeriodicUnionFind
{
public:
  explicit PeriodicUnionFind(std::size_t n) : parent(n), rel(n)
  {
    for (std::size_t i = 0; i < n; ++i)
      parent[i] = i;
  }

  /// Root of i and the shift s with vertex i ≈ root + s·(W, H).
  std::pair<std::size_t, Shift> find(std::size_t i)
  {
    if (parent[i] == i)
      return {i, Shift{}};
    const auto [root, s] = find(parent[i]);
    rel[i]               = rel[i] + s;
    parent[i]            = root;
    return {root, rel[i]};
  }

  /// Records that vertex a shifted by sa coincides with vertex b shifted by sb.
  void unite(std::size_t a, Shift sa, std::size_t b, Shift sb)
  {
    auto [ra, oa] = find(a);
    auto [rb, ob] = find(b);
    if (ra == rb)
      {
        if (oa + sa != ob + sb)
          throw std::runtime_error("periodic_voronoi: merged Voronoi vertices wrap around the "
                                   "periodic domain (merge_tolerance too large)");
        return;
      }
    // vertex ra ≈ vertex rb + (ob + sb − oa − sa); the smaller index stays the root.
    Shift s = ob + sb - oa - sa;
    if (ra < rb)
      {
        std::swap(ra, rb);
        s = Shift{} - s;
      }
    parent[ra] = rb;
    rel[ra]    = s;
  }

private:
  std::vector<std::size_t> parent;
  std::vector<Shift>       rel;
};

/// One incident Delaunay triangle of a cell: canonical face (index into the face list)
/// and the shift carrying the canonical face onto this occurrence.
struct Occurrence
{
  std::size_t face = 0;
  Shift       shift;
};

/// Area of a polygon evaluated relative to its first vertex [m²].
double local_area(const std::vector<Vec2> &v)
{
  double a2 = 0;
  for (std::size_t i = 1; i + 1 < v.size(); ++i)
    a2 += cross(v[i] - v[0], v[i + 1] - v[0]);
  return 0.5 * a2;
}

struct BandResult
{
  bool                                  complete = false;
  std::vector<FaceKey>                  keys; ///< one per occurrence, cell by cell
  std::vector<std::vector<std::size_t>> cell_occurrence;
  std::vector<Shift>                    occurrence_shift;
};

/// Delaunay triangulation of the seeds replicated in the band [−δ, W + δ) × [−δ, H + δ);
/// incomplete when a triangle incident to a central seed is infinite or its circumcircle
/// leaves the band (then it might not be a periodic Delaunay triangle).
BandResult triangulate_band(double W, double H, const std::vector<Vec2> &seeds, double delta)
{
  const int kx_max = static_cast<int>(std::ceil(delta / W));
  const int ky_max = static_cast<int>(std::ceil(delta / H));

  std::vector<Image>                         images;
  std::vector<std::pair<Point, std::size_t>> points;
  for (std::size_t s = 0; s < seeds.size(); ++s)
    for (int ky = -ky_max; ky <= ky_max; ++ky)
      for (int kx = -kx_max; kx <= kx_max; ++kx)
        {
          const double x = seeds[s].x() + kx * W, y = seeds[s].y() + ky * H;
          if ((kx != 0 || ky != 0) &&
              (x < -delta || x >= W + delta || y < -delta || y >= H + delta))
            continue;
          points.emplace_back(Point(x, y), images.size());
          images.push_back({s, {kx, ky}});
        }

  Delaunay dt;
  dt.insert(points.begin(), points.end());
  if (dt.number_of_vertices() != points.size())
    throw std::runtime_error("periodic_voronoi: two seeds coincide on the periodic domain");

  std::vector<Delaunay::Vertex_handle> central(seeds.size());
  for (auto v : dt.finite_vertex_handles())
    {
      const Image &im = images[v->info()];
      if (im.shift.x == 0 && im.shift.y == 0)
        central[im.seed] = v;
    }

  BandResult result;
  result.cell_occurrence.resize(seeds.size());
  const double safety = 1e-9 * delta;
  for (std::size_t s = 0; s < seeds.size(); ++s)
    {
      auto       fc   = dt.incident_faces(central[s]);
      const auto done = fc;
      do
        {
          if (dt.is_infinite(fc))
            return result;
          std::array<Image, 3> tri;
          std::array<Vec2, 3>  p;
          for (int k = 0; k < 3; ++k)
            {
              const auto v = fc->vertex(k);
              tri[k]       = images[v->info()];
              p[k]         = Vec2(v->point().x(), v->point().y());
            }
          const Vec2   c = circumcentre(p[0], p[1], p[2]);
          const double r = (c - p[0]).norm() + safety;
          if (!(c.x() - r >= -delta && c.x() + r < W + delta && c.y() - r >= -delta &&
                c.y() + r < H + delta))
            return result;
          const auto [key, shift] = canonical_face(tri);
          result.cell_occurrence[s].push_back(result.keys.size());
          result.keys.push_back(key);
          result.occurrence_shift.push_back(shift);
        }
      while (++fc != done);
    }
  result.complete = true;
  return result;
}
} // namespace

void VoronoiParameters::validate() const
{
  check_range("cells_x", cells_x, 1, 1e5);
  check_range("cells_y", cells_y, 1, 1e5);
  check_range("cell_size", cell_size, 0, std::numeric_limits<double>::infinity(), true, true);
  check_range("disorder", disorder, 0, std::numeric_limits<double>::infinity(), false, true);
  check_range("merge_tolerance", merge_tolerance, 0, 1e-3);
}

std::vector<Vec2> voronoi_seeds(const VoronoiParameters &parameters)
{
  parameters.validate();
  const double    l = parameters.cell_size, a = parameters.disorder * l;
  const double    W = parameters.cells_x * l, H = parameters.cells_y * l;
  std::mt19937_64 generator(parameters.seed);

  std::vector<Vec2> seeds;
  seeds.reserve(static_cast<std::size_t>(parameters.cells_x) * parameters.cells_y);
  for (int j = 0; j < parameters.cells_y; ++j)
    for (int i = 0; i < parameters.cells_x; ++i)
      {
        const double u = unit_double(generator);
        const double v = unit_double(generator);
        seeds.emplace_back(wrap((i + 0.5) * l + (u - 0.5) * a, W),
                           wrap((j + 0.5) * l + (v - 0.5) * a, H));
      }
  return seeds;
}

VoronoiTessellation generate_voronoi_tessellation(const VoronoiParameters &parameters)
{
  const double l = parameters.cell_size;
  return periodic_voronoi(parameters.cells_x * l,
                          parameters.cells_y * l,
                          voronoi_seeds(parameters),
                          l,
                          parameters.merge_tolerance);
}

VoronoiTessellation periodic_voronoi(double                   width,
                                     double                   height,
                                     const std::vector<Vec2> &input_seeds,
                                     double                   length_unit,
                                     double                   merge_tolerance)
{
  const double inf = std::numeric_limits<double>::infinity();
  check_range("width", width, 0, inf, true, true);
  check_range("height", height, 0, inf, true, true);
  check_range("length_unit", length_unit, 0, inf, true, true);
  check_range("merge_tolerance", merge_tolerance, 0, 1e-3);
  if (input_seeds.empty())
    throw ParameterError("periodic_voronoi: no seeds");

  const double        W = width, H = height;
  VoronoiTessellation t;
  t.width     = W;
  t.height    = H;
  t.cell_size = length_unit;
  t.seeds.reserve(input_seeds.size());
  for (const Vec2 &s : input_seeds)
    {
      if (!std::isfinite(s.x()) || !std::isfinite(s.y()))
        throw ParameterError("periodic_voronoi: a seed is not finite");
      t.seeds.emplace_back(wrap(s.x(), W), wrap(s.y(), H));
    }

  // Band half-width: three mean seed spacings, doubled until the central cells are exact.
  const double spacing = std::sqrt(W * H / static_cast<double>(t.seeds.size()));
  BandResult   band;
  for (double delta = 3 * spacing;; delta *= 2)
    {
      band = triangulate_band(W, H, t.seeds, delta);
      if (band.complete)
        break;
      if (delta > 8 * std::max(W, H))
        throw std::runtime_error("periodic_voronoi: periodic Delaunay triangulation not found");
    }

  // Canonical faces in key order (independent of CGAL's traversal order).
  std::vector<std::size_t> order(band.keys.size());
  for (std::size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return key_less(band.keys[a], band.keys[b]);
  });
  std::vector<std::size_t> face_of(band.keys.size());
  std::vector<Vec2>        centre;
  for (std::size_t n = 0; n < order.size(); ++n)
    {
      const FaceKey &k = band.keys[order[n]];
      if (n == 0 || key_less(band.keys[order[n - 1]], k))
        {
          std::array<Vec2, 3> p;
          for (int i = 0; i < 3; ++i)
            p[i] = t.seeds[k[i].seed] + Vec2(k[i].shift.x * W, k[i].shift.y * H);
          centre.push_back(circumcentre(p[0], p[1], p[2]));
        }
      face_of[order[n]] = centre.size() - 1;
    }
  const std::size_t n_faces = centre.size();
  auto shifted = [&](const Vec2 &x, const Shift &s) -> Vec2 { return x + Vec2(s.x * W, s.y * H); };

  // Merge periodic Voronoi vertices joined by an edge shorter than the tolerance.
  const double      tol = merge_tolerance * length_unit;
  PeriodicUnionFind clusters(n_faces);
  for (const auto &occ : band.cell_occurrence)
    for (std::size_t i = 0; i < occ.size(); ++i)
      {
        const std::size_t a = occ[i], b = occ[(i + 1) % occ.size()];
        const Vec2        pa = shifted(centre[face_of[a]], band.occurrence_shift[a]);
        const Vec2        pb = shifted(centre[face_of[b]], band.occurrence_shift[b]);
        if ((pa - pb).norm() <= tol)
          clusters.unite(
              face_of[a], band.occurrence_shift[a], face_of[b], band.occurrence_shift[b]);
      }
  std::vector<Vec2>        representative(n_faces, Vec2::Zero());
  std::vector<std::size_t> members(n_faces, 0);
  for (std::size_t f = 0; f < n_faces; ++f)
    {
      const auto [root, s] = clusters.find(f);
      representative[root] += shifted(centre[f], Shift{} - s);
      ++members[root];
    }
  for (std::size_t f = 0; f < n_faces; ++f)
    if (members[f] > 0)
      {
        representative[f] /= static_cast<double>(members[f]);
        ++t.n_vertices;
      }
  t.n_merged_vertices = n_faces - t.n_vertices;

  // Cells: representatives of the incident faces, counter-clockwise, without repeats,
  // starting at the vertex of smallest (cluster, shift).
  using VertexId = std::pair<std::size_t, std::pair<int, int>>;
  t.cells.resize(t.seeds.size());
  for (std::size_t c = 0; c < t.seeds.size(); ++c)
    {
      std::vector<VertexId> ids;
      for (std::size_t o : band.cell_occurrence[c])
        {
          const auto [root, s] = clusters.find(face_of[o]);
          const Shift    total = s + band.occurrence_shift[o];
          const VertexId id{root, {total.x, total.y}};
          if (ids.empty() || ids.back() != id)
            ids.push_back(id);
        }
      while (ids.size() > 1 && ids.front() == ids.back())
        ids.pop_back();
      std::rotate(ids.begin(), std::min_element(ids.begin(), ids.end()), ids.end());

      std::vector<Vec2> &cell = t.cells[c];
      for (const VertexId &id : ids)
        cell.push_back(shifted(representative[id.first], Shift{id.second.first, id.second.second}));

      const int n = static_cast<int>(cell.size());
      if (n > max_polygon_vertices || !is_convex_ccw(cell.data(), n))
        {
          std::ostringstream msg;
          msg.precision(17);
          msg << "periodic_voronoi: cell " << c << " of the seed (" << t.seeds[c].x() << ", "
              << t.seeds[c].y() << ") has " << n << " vertices and is "
              << (n > max_polygon_vertices
                      ? "larger than max_polygon_vertices = " + std::to_string(max_polygon_vertices)
                      : std::string("not strictly convex counter-clockwise"));
          throw std::runtime_error(msg.str());
        }
    }
  return t;
}

VoronoiStatistics voronoi_statistics(const VoronoiTessellation &t)
{
  VoronoiStatistics st;
  st.n_polygons  = t.cells.size();
  st.n_vertices  = t.n_vertices;
  st.domain_area = t.width * t.height;
  if (st.n_polygons == 0)
    return st;

  const double        unit = t.cell_size * t.cell_size;
  std::vector<double> areas;
  areas.reserve(st.n_polygons);
  for (const auto &cell : t.cells)
    {
      ++st.edge_count[static_cast<int>(cell.size())];
      st.sum_edges += static_cast<long long>(cell.size());
      const double a = local_area(cell);
      st.sum_areas += a;
      areas.push_back(a / unit);
    }
  const double n = static_cast<double>(st.n_polygons);
  for (const double a : areas)
    st.area_mean += a;
  st.area_mean /= n;
  for (const double a : areas)
    st.area_variance += (a - st.area_mean) * (a - st.area_mean);
  st.area_variance /= n;
  st.mean_edges = static_cast<double>(st.sum_edges) / n;
  for (const auto &[k, count] : st.edge_count)
    st.edge_frequency[k] = static_cast<double>(count) / n;
  return st;
}

VoronoiStatistics pool_statistics(const std::vector<VoronoiStatistics> &samples)
{
  VoronoiStatistics p;
  double            m2 = 0;
  for (const VoronoiStatistics &s : samples)
    {
      if (s.n_polygons == 0)
        continue;
      const double na = static_cast<double>(p.n_polygons), nb = static_cast<double>(s.n_polygons);
      const double d = s.area_mean - p.area_mean;
      p.area_mean += d * nb / (na + nb);
      m2 += s.area_variance * nb + d * d * na * nb / (na + nb);
      p.n_polygons += s.n_polygons;
      p.n_vertices += s.n_vertices;
      p.sum_edges += s.sum_edges;
      p.sum_areas += s.sum_areas;
      p.domain_area += s.domain_area;
      for (const auto &[k, count] : s.edge_count)
        p.edge_count[k] += count;
    }
  if (p.n_polygons == 0)
    return p;
  const double n  = static_cast<double>(p.n_polygons);
  p.area_variance = m2 / n;
  p.mean_edges    = static_cast<double>(p.sum_edges) / n;
  for (const auto &[k, count] : p.edge_count)
    p.edge_frequency[k] = static_cast<double>(count) / n;
  return p;
}

} // namespace dem
