#include "lab/voronoi_experiment.h"

#include "dem/polygon.h"
#include "util/json_writer.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <set>
#include <stdexcept>
#include <string>

namespace rve
{
namespace
{
std::ofstream open_output(const std::filesystem::path &path)
{
  std::ofstream f(path);
  if (!f)
    throw std::runtime_error("cannot open '" + path.string() + "' for writing");
  return f;
}

void close_output(std::ofstream &f, const std::filesystem::path &path)
{
  f.close();
  if (!f)
    throw std::runtime_error("error while writing '" + path.string() + "'");
}

/// Mean and standard error (sample standard deviation / √K; NaN for K < 2) of xs.
std::pair<double, double> mean_and_standard_error(const std::vector<double> &xs)
{
  const double k    = static_cast<double>(xs.size());
  double       mean = 0;
  for (const double x : xs)
    mean += x;
  mean /= k;
  if (xs.size() < 2)
    return {mean, std::nan("")};
  double ss = 0;
  for (const double x : xs)
    ss += (x - mean) * (x - mean);
  return {mean, std::sqrt(ss / (k - 1) / k)};
}

const char *edge_colour(std::size_t n_edges)
{
  static const char *colours[] = {
      "#542788", "#8073ac", "#b2abd2", "#f7f7f7", "#fdb863", "#e08214", "#b35806", "#7f3b08"};
  const std::size_t i = n_edges < 3 ? 0 : std::min<std::size_t>(n_edges - 3, 7);
  return colours[i];
}

} // namespace

void write_voronoi_cells_csv(const dem::VoronoiTessellation &t, const std::filesystem::path &path)
{
  std::ofstream f = open_output(path);
  f << "cell,vertex,x,y\n";
  for (std::size_t c = 0; c < t.cells.size(); ++c)
    for (std::size_t v = 0; v < t.cells[c].size(); ++v)
      f << c << ',' << v << ',' << util::JsonWriter::format_number(t.cells[c][v].x()) << ','
        << util::JsonWriter::format_number(t.cells[c][v].y()) << '\n';
  close_output(f, path);
}

void write_voronoi_svg(const dem::VoronoiTessellation &t, const std::filesystem::path &path)
{
  const double margin = 10, legend = 30;
  const double scale = 800.0 / std::max(t.width, t.height);
  const double w = t.width * scale + 2 * margin, h = t.height * scale + 2 * margin + legend;
  auto         sx = [&](double x) { return margin + x * scale; };
  auto         sy = [&](double y) { return margin + (t.height - y) * scale; };

  std::ofstream f = open_output(path);
  f.setf(std::ios::fixed);
  f.precision(3);
  f << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
    << "\" viewBox=\"0 0 " << w << ' ' << h << "\">\n"
    << "<defs><clipPath id=\"domain\"><rect x=\"" << margin << "\" y=\"" << margin << "\" width=\""
    << t.width * scale << "\" height=\"" << t.height * scale << "\"/></clipPath></defs>\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<g clip-path=\"url(#domain)\" stroke=\"black\" stroke-width=\"0.6\" "
       "stroke-linejoin=\"round\">\n";
  for (const auto &cell : t.cells)
    {
      double x0 = cell[0].x(), x1 = x0, y0 = cell[0].y(), y1 = y0;
      for (const auto &v : cell)
        {
          x0 = std::min(x0, v.x());
          x1 = std::max(x1, v.x());
          y0 = std::min(y0, v.y());
          y1 = std::max(y1, v.y());
        }
      for (int ky = -1; ky <= 1; ++ky)
        for (int kx = -1; kx <= 1; ++kx)
          {
            const double dx = kx * t.width, dy = ky * t.height;
            if (x1 + dx < 0 || x0 + dx > t.width || y1 + dy < 0 || y0 + dy > t.height)
              continue;
            f << "<polygon fill=\"" << edge_colour(cell.size()) << "\" points=\"";
            for (const auto &v : cell)
              f << sx(v.x() + dx) << ',' << sy(v.y() + dy) << ' ';
            f << "\"/>\n";
          }
    }
  f << "</g>\n<g fill=\"black\">\n";
  const double r = std::max(0.8, 0.04 * t.cell_size * scale);
  for (const auto &s : t.seeds)
    f << "<circle cx=\"" << sx(s.x()) << "\" cy=\"" << sy(s.y()) << "\" r=\"" << r << "\"/>\n";
  f << "</g>\n<rect x=\"" << margin << "\" y=\"" << margin << "\" width=\"" << t.width * scale
    << "\" height=\"" << t.height * scale << "\" fill=\"none\" stroke=\"black\"/>\n";
  const double ly = h - legend + 8;
  for (std::size_t n = 3; n <= 10; ++n)
    {
      const double lx = margin + static_cast<double>(n - 3) * 70;
      f << "<rect x=\"" << lx << "\" y=\"" << ly << "\" width=\"14\" height=\"14\" fill=\""
        << edge_colour(n) << "\" stroke=\"black\" stroke-width=\"0.6\"/>"
        << "<text x=\"" << lx + 18 << "\" y=\"" << ly + 12
        << "\" font-family=\"sans-serif\" font-size=\"12\">" << n << (n == 10 ? "+" : "")
        << " edges</text>\n";
    }
  f << "</svg>\n";
  close_output(f, path);
}

VoronoiExperiment run_voronoi_experiment(const dem::VoronoiParameters &prm,
                                         long long                     samples,
                                         const std::filesystem::path  &dir)
{
  VoronoiExperiment e;
  e.parameters                                    = prm;
  e.samples                                       = samples;
  std::vector<dem::VoronoiStatistics> &per_sample = e.per_sample;
  std::vector<std::uint64_t>          &seeds      = e.seeds;
  std::size_t                         &n_merged   = e.n_merged;
  for (long long k = 0; k < samples; ++k)
    {
      dem::VoronoiParameters q = prm;
      q.seed                   = prm.seed + static_cast<std::uint64_t>(k);
      const auto t             = dem::generate_voronoi_tessellation(q);
      per_sample.push_back(dem::voronoi_statistics(t));
      seeds.push_back(q.seed);
      n_merged += t.n_merged_vertices;
      if (k == 0)
        {
          write_voronoi_cells_csv(t, dir / "cells.csv");
          write_voronoi_svg(t, dir / "voronoi.svg");
        }
      if (samples > 1)
        std::cerr << "rve voronoi: sample " << k + 1 << '/' << samples << " (seed " << q.seed
                  << "): " << t.cells.size() << " polygons, mean edges "
                  << per_sample.back().mean_edges << '\n';
    }
  e.pooled = dem::pool_statistics(per_sample);
  return e;
}

void write_voronoi_summary(const VoronoiExperiment &e, const std::filesystem::path &dir)
{
  const dem::VoronoiParameters              &prm        = e.parameters;
  const long long                            samples    = e.samples;
  const std::vector<dem::VoronoiStatistics> &per_sample = e.per_sample;
  const dem::VoronoiStatistics              &st         = e.pooled;
  const std::filesystem::path                summary    = dir / "summary.json";
  std::ofstream                              f          = open_output(summary);
  util::JsonWriter                           j(f);
  j.begin_object();
  j.field("command", "voronoi");
  j.key("parameters");
  j.begin_object();
  j.field("cells_x", prm.cells_x);
  j.field("cells_y", prm.cells_y);
  j.field("cell_size", prm.cell_size);
  j.field("disorder", prm.disorder);
  j.field("merge_tolerance", prm.merge_tolerance);
  j.field("seed", prm.seed);
  j.field("samples", samples);
  j.end_object();
  j.key("seeds");
  j.begin_array();
  for (const std::uint64_t s : e.seeds)
    j.value(s);
  j.end_array();
  j.field("width", prm.cells_x * prm.cell_size);
  j.field("height", prm.cells_y * prm.cell_size);
  j.field("n_tessellations", per_sample.size());
  j.field("n_polygons", st.n_polygons);
  j.field("n_vertices", st.n_vertices);
  j.field("n_merged_vertices", e.n_merged);
  j.field("mean_edges", st.mean_edges);
  j.key("edge_count");
  j.begin_object();
  for (const auto &[n, count] : st.edge_count)
    j.field(std::to_string(n), count);
  j.end_object();
  j.key("edge_frequency");
  j.begin_object();
  for (const auto &[n, freq] : st.edge_frequency)
    j.field(std::to_string(n), freq);
  j.end_object();
  j.field("area_unit", "cell_size^2 (area_variance: cell_size^4)");
  j.field("area_mean", st.area_mean);
  j.field("area_variance", st.area_variance);
  j.field("sum_edges", st.sum_edges);
  j.field("expected_sum_edges", st.expected_sum_edges());
  j.field("six_n_polygons", 6 * static_cast<long long>(st.n_polygons));
  j.field("sum_areas", st.sum_areas);
  j.field("domain_area", st.domain_area);
  j.field("sum_areas_relative_error", (st.sum_areas - st.domain_area) / st.domain_area);
  if (samples > 1)
    {
      std::set<int> classes;
      for (const auto &s : per_sample)
        for (const auto &e : s.edge_frequency)
          classes.insert(e.first);
      auto write_mean_se = [&](const std::vector<double> &xs) {
        const auto [mean, se] = mean_and_standard_error(xs);
        j.begin_object();
        j.field("mean", mean);
        j.field("standard_error", se);
        j.end_object();
      };
      j.key("per_sample");
      j.begin_object();
      j.key("edge_frequency");
      j.begin_object();
      for (const int n : classes)
        {
          std::vector<double> xs;
          for (const auto &s : per_sample)
            xs.push_back(s.edge_frequency.count(n) ? s.edge_frequency.at(n) : 0.0);
          j.key(std::to_string(n));
          write_mean_se(xs);
        }
      j.end_object();
      std::vector<double> am, av, me;
      for (const auto &s : per_sample)
        {
          am.push_back(s.area_mean);
          av.push_back(s.area_variance);
          me.push_back(s.mean_edges);
        }
      j.key("mean_edges");
      write_mean_se(me);
      j.key("area_mean");
      write_mean_se(am);
      j.key("area_variance");
      write_mean_se(av);
      j.end_object();
    }
  j.key("files");
  j.begin_object();
  j.field("cells", "cells.csv");
  j.field("drawing", "voronoi.svg");
  j.field("drawn_seed", prm.seed);
  j.end_object();
  j.end_object();
  f << '\n';
  close_output(f, summary);
}
} // namespace rve
