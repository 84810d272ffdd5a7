#include "snapshot.h"

#include "homogenization.h"
#include "util/json_writer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace dem
{
namespace
{
std::ofstream open_output(const std::string &path)
{
  std::ofstream f(path);
  if (!f)
    throw std::runtime_error("cannot open '" + path + "' for writing");
  return f;
}

void close_output(std::ofstream &f, const std::string &path)
{
  f.close();
  if (!f)
    throw std::runtime_error("error while writing '" + path + "'");
}

/// Shortest round-trip form, without negative zeros.
std::string num(double x)
{
  return util::JsonWriter::format_number(x == 0 ? 0.0 : x);
}

std::string xml_escape(const std::string &s)
{
  std::string out;
  for (const char c : s)
    switch (c)
      {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      default:
        out += c;
      }
  return out;
}

/// Fixed-point pixel coordinate (two decimals, C locale).
std::string px(double x)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", x == 0 ? 0.0 : x);
  return buf;
}

/// Short label of a scale value (three significant digits).
std::string label(double x)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x == 0 ? 0.0 : x);
  return buf;
}

/// Viridis colour map sampled at 9 points, linearly interpolated; s in [0, 1].
std::string colour(double s)
{
  static const std::array<std::array<int, 3>, 9> map = {{{68, 1, 84},
                                                         {71, 44, 122},
                                                         {59, 81, 139},
                                                         {44, 113, 142},
                                                         {33, 144, 141},
                                                         {39, 173, 129},
                                                         {92, 200, 99},
                                                         {170, 220, 50},
                                                         {253, 231, 37}}};
  if (!(s >= 0))
    s = 0;
  s              = std::min(s, 1.0);
  const double t = s * (map.size() - 1);
  const int    k = std::min(static_cast<int>(t), static_cast<int>(map.size()) - 2);
  const double w = t - k;
  char         buf[8];
  int          rgb[3];
  for (int c = 0; c < 3; ++c)
    rgb[c] = static_cast<int>(std::lround((1 - w) * map[k][c] + w * map[k + 1][c]));
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buf;
}

/// Clips the infinite line {x : x·n = s} to the box [x0, x1] × [y0, y1]; false when it misses.
bool clip_line(const Vec2 &n, double s, const std::array<double, 4> &box, Vec2 &p, Vec2 &q)
{
  const Vec2   o = s * n, d = perp(n);
  double       t0 = -1e300, t1 = 1e300;
  const double lo[2] = {box[0], box[1]}, hi[2] = {box[2], box[3]};
  for (int a = 0; a < 2; ++a)
    {
      if (std::abs(d[a]) < 1e-15)
        {
          if (o[a] < lo[a] || o[a] > hi[a])
            return false;
          continue;
        }
      double u = (lo[a] - o[a]) / d[a], v = (hi[a] - o[a]) / d[a];
      if (u > v)
        std::swap(u, v);
      t0 = std::max(t0, u);
      t1 = std::min(t1, v);
    }
  if (t0 > t1)
    return false;
  p = o + t0 * d;
  q = o + t1 * d;
  return true;
}
} // namespace

std::vector<double> grain_pressures(const Assembly &a)
{
  const std::vector<Mat2> s = grain_stresses(a);
  std::vector<double>     p(s.size());
  for (std::size_t g = 0; g < s.size(); ++g)
    p[g] = -0.5 * s[g].trace();
  return p;
}

SnapshotFiles write_snapshot_csv(const Assembly &a, const std::string &dir_or_prefix)
{
  namespace fs = std::filesystem;
  SnapshotFiles files;
  const bool    is_dir = (!dir_or_prefix.empty() && dir_or_prefix.back() == '/') ||
                      fs::is_directory(fs::path(dir_or_prefix));
  if (is_dir)
    {
      const fs::path dir(dir_or_prefix);
      files.grains   = (dir / "grains.csv").string();
      files.contacts = (dir / "contacts.csv").string();
    }
  else
    {
      files.grains   = dir_or_prefix + "_grains.csv";
      files.contacts = dir_or_prefix + "_contacts.csv";
    }

  const std::vector<double>  pressure = grain_pressures(a);
  const std::vector<double> &slip     = a.accumulated_slip();
  {
    std::ofstream f = open_output(files.grains);
    f << "# grains at t = " << num(a.time())
      << " s; x, y, cx, cy [m], y up; slip xi [m]; pressure p = -(sxx+syy)/2 of the grain "
         "stress [Pa], compression positive\n"
      << "grain,vertex,x,y,cx,cy,slip,pressure\n";
    for (int g = 0; g < a.n_grains(); ++g)
      {
        const std::vector<Vec2> v = a.vertices(g);
        const Vec2              c = a.position(g);
        for (std::size_t k = 0; k < v.size(); ++k)
          f << g << ',' << k << ',' << num(v[k].x()) << ',' << num(v[k].y()) << ',' << num(c.x())
            << ',' << num(c.y()) << ',' << num(slip[g]) << ',' << num(pressure[g]) << '\n';
      }
    close_output(f, files.grains);
  }
  {
    std::ofstream f = open_output(files.contacts);
    f << "# contacts at t = " << num(a.time())
      << " s; x, y [m]; n from i to j (wall: outward wall normal); f = force on grain i "
         "[N/m]; fn = -f.n (compression positive), ft = f.t, t = (-ny, nx)\n"
      << "kind,i,j,x,y,nx,ny,fx,fy,fn,ft,sliding\n";
    for (const Contact &c : a.contacts())
      {
        const Vec2 t = perp(c.normal);
        f << "grain," << c.key.i << ',' << c.key.j << ',' << num(c.point.x()) << ','
          << num(c.point.y()) << ',' << num(c.normal.x()) << ',' << num(c.normal.y()) << ','
          << num(c.force.x()) << ',' << num(c.force.y()) << ',' << num(-c.force.dot(c.normal))
          << ',' << num(c.force.dot(t)) << ',' << (c.sliding ? 1 : 0) << '\n';
      }
    for (const WallContact &c : a.wall_contacts())
      {
        const Vec2 n = a.wall(c.wall).normal, t = perp(n);
        f << "wall," << c.grain << ',' << c.wall << ',' << num(c.point.x()) << ','
          << num(c.point.y()) << ',' << num(n.x()) << ',' << num(n.y()) << ',' << num(c.force.x())
          << ',' << num(c.force.y()) << ',' << num(-c.force.dot(n)) << ',' << num(c.force.dot(t))
          << ",0\n";
      }
    close_output(f, files.contacts);
  }
  return files;
}

void write_snapshot_svg(const Assembly &a, const std::string &path, const SvgOptions &opt)
{
  check_range("width_px", opt.width_px, 0, 1e5, true, false);
  check_range("force_threshold", opt.force_threshold, 0, 1e6);
  check_range("force_width_px", opt.force_width_px, 0, 1e3, true, false);

  const int                      n = a.n_grains();
  std::vector<std::vector<Vec2>> verts(n);
  std::array<double, 4>          box = {1e300, 1e300, -1e300, -1e300};
  for (int g = 0; g < n; ++g)
    {
      verts[g] = a.vertices(g);
      for (const Vec2 &v : verts[g])
        {
          box[0] = std::min(box[0], v.x());
          box[1] = std::min(box[1], v.y());
          box[2] = std::max(box[2], v.x());
          box[3] = std::max(box[3], v.y());
        }
    }
  if (n == 0)
    box = {0, 0, 1, 1};
  if (opt.draw_walls)
    for (int w = 0; w < a.n_walls(); ++w)
      {
        const Vec2   nw = a.wall(w).normal;
        const double s  = a.wall_position(w);
        for (int k = 0; k < 2; ++k)
          if (std::abs(std::abs(nw[k]) - 1) < 1e-12)
            {
              box[k]     = std::min(box[k], s * nw[k]);
              box[k + 2] = std::max(box[k + 2], s * nw[k]);
            }
      }
  const double size = std::max({box[2] - box[0], box[3] - box[1], 1e-300});
  for (int k = 0; k < 2; ++k)
    {
      box[k] -= 0.02 * size;
      box[k + 2] += 0.02 * size;
    }

  const double scale  = opt.width_px / (box[2] - box[0]);
  const double margin = 10, title_h = opt.title.empty() ? 0 : 24, bar_h = 50;
  const double draw_h = (box[3] - box[1]) * scale;
  const double width = opt.width_px + 2 * margin, height = draw_h + 2 * margin + title_h + bar_h;
  auto         sx = [&](double x) { return px(margin + (x - box[0]) * scale); };
  auto         sy = [&](double y) { return px(margin + title_h + (box[3] - y) * scale); };

  std::vector<double> field =
      opt.field == SnapshotField::pressure ? grain_pressures(a) : a.accumulated_slip();
  double lo = opt.range_min, hi = opt.range_max;
  if (!(lo < hi))
    {
      lo = hi = 0;
      if (n > 0)
        {
          lo = *std::min_element(field.begin(), field.end());
          hi = *std::max_element(field.begin(), field.end());
        }
      if (opt.field == SnapshotField::slip)
        lo = 0;
      if (!(hi > lo))
        hi = lo + 1;
    }

  std::ofstream f = open_output(path);
  f << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << px(width) << "\" height=\""
    << px(height) << "\" viewBox=\"0 0 " << px(width) << ' ' << px(height) << "\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!opt.title.empty())
    f << "<text x=\"" << px(margin) << "\" y=\"" << px(margin + 14)
      << "\" font-family=\"sans-serif\" font-size=\"14\">" << xml_escape(opt.title) << "</text>\n";

  f << "<g stroke=\"#404040\" stroke-width=\"0.4\" stroke-linejoin=\"round\">\n";
  for (int g = 0; g < n; ++g)
    {
      f << "<polygon fill=\"" << colour((field[g] - lo) / (hi - lo)) << "\" points=\"";
      for (std::size_t k = 0; k < verts[g].size(); ++k)
        f << (k ? " " : "") << sx(verts[g][k].x()) << ',' << sy(verts[g][k].y());
      f << "\"/>\n";
    }
  f << "</g>\n";

  if (opt.draw_walls && a.n_walls() > 0)
    {
      f << "<g stroke=\"#303030\" stroke-width=\"3\" stroke-linecap=\"square\">\n";
      for (int w = 0; w < a.n_walls(); ++w)
        {
          Vec2 p, q;
          if (clip_line(a.wall(w).normal, a.wall_position(w), box, p, q))
            f << "<line x1=\"" << sx(p.x()) << "\" y1=\"" << sy(p.y()) << "\" x2=\"" << sx(q.x())
              << "\" y2=\"" << sy(q.y()) << "\"/>\n";
        }
      f << "</g>\n";
    }

  if (opt.draw_force_chains && !a.contacts().empty())
    {
      double mean = 0;
      for (const Contact &c : a.contacts())
        mean += c.force.norm();
      mean /= a.contacts().size();
      if (mean > 0)
        {
          f << "<g fill=\"none\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
          for (const Contact &c : a.contacts())
            {
              const double r = c.force.norm() / mean;
              if (!(r > opt.force_threshold))
                continue;
              const Vec2  xi = a.position(c.key.i), xj = xi + c.branch;
              const char *stroke = c.sliding ? "#d62728" : "black";
              f << "<polyline stroke=\"" << stroke << "\" stroke-width=\""
                << px(opt.force_width_px * r) << "\" points=\"" << sx(xi.x()) << ',' << sy(xi.y())
                << ' ' << sx(c.point.x()) << ',' << sy(c.point.y()) << ' ' << sx(xj.x()) << ','
                << sy(xj.y()) << "\"/>\n";
            }
          f << "</g>\n<g stroke=\"none\" fill=\"#d62728\">\n";
          const double dot = std::max(1.0, 1.5 * opt.force_width_px);
          for (const Contact &c : a.contacts())
            if (c.sliding)
              f << "<circle cx=\"" << sx(c.point.x()) << "\" cy=\"" << sy(c.point.y()) << "\" r=\""
                << px(dot) << "\"/>\n";
          f << "</g>\n";
        }
    }

  // Colour bar with its range, and the legend of the force chains.
  const double bar_y = margin + title_h + draw_h + 12, bar_w = std::min(300.0, opt.width_px);
  f << "<defs><linearGradient id=\"colourbar\" x1=\"0\" x2=\"1\" y1=\"0\" y2=\"0\">";
  for (int k = 0; k <= 8; ++k)
    f << "<stop offset=\"" << px(k / 8.0) << "\" stop-color=\"" << colour(k / 8.0) << "\"/>";
  f << "</linearGradient></defs>\n"
    << "<rect x=\"" << px(margin) << "\" y=\"" << px(bar_y) << "\" width=\"" << px(bar_w)
    << "\" height=\"12\" fill=\"url(#colourbar)\" stroke=\"black\" stroke-width=\"0.5\"/>\n"
    << "<g font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<text x=\"" << px(margin) << "\" y=\"" << px(bar_y + 26) << "\">" << label(lo)
    << "</text>\n"
    << "<text x=\"" << px(margin + bar_w) << "\" y=\"" << px(bar_y + 26)
    << "\" text-anchor=\"end\">" << label(hi) << "</text>\n"
    << "<text x=\"" << px(margin + bar_w / 2) << "\" y=\"" << px(bar_y + 26)
    << "\" text-anchor=\"middle\">"
    << (opt.field == SnapshotField::pressure ? "grain pressure p [Pa] (compression +)"
                                             : "accumulated slip xi [m]")
    << "</text>\n";
  if (opt.draw_force_chains)
    f << "<text x=\"" << px(margin + bar_w + 20) << "\" y=\"" << px(bar_y + 10)
      << "\">chains: |f| &gt; " << label(opt.force_threshold)
      << " mean |f|, width &#8733; |f|; red = sliding</text>\n";
  f << "</g>\n</svg>\n";
  close_output(f, path);
}
} // namespace dem
