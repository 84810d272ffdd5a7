#include "experiment.h"

#include "util/atomic_file.h"
#include "util/json_writer.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rve
{
Progress::Progress(std::string name_, std::size_t total_, std::string unit_)
    : name(std::move(name_)), total(total_), unit(std::move(unit_)),
      start(std::chrono::steady_clock::now()), last_print(start)
{
}

double Progress::elapsed_s() const
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void Progress::advance(std::size_t n)
{
  const std::size_t           d   = (done += n);
  const auto                  now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex);
  if (finished)
    return;
  if (d >= total || std::chrono::duration<double>(now - last_print).count() >= 1.0)
    {
      last_print = now;
      print(d, d >= total);
    }
}

void Progress::finish()
{
  std::lock_guard<std::mutex> lock(mutex);
  if (!finished)
    print(done.load(), true);
}

void Progress::print(std::size_t d, bool final)
{
  const double t = elapsed_s();
  char         buf[256];
  if (final)
    std::snprintf(
        buf, sizeof buf, "[%s] %zu/%zu %s, %.1f s\n", name.c_str(), d, total, unit.c_str(), t);
  else
    {
      const double eta = d > 0 ? t * static_cast<double>(total - d) / static_cast<double>(d) : 0;
      std::snprintf(buf,
                    sizeof buf,
                    "[%s] %zu/%zu %s, %.1f s, ETA %.0f s\n",
                    name.c_str(),
                    d,
                    total,
                    unit.c_str(),
                    t,
                    eta);
    }
  std::cerr << buf << std::flush;
  finished = final;
}

MeanSe mean_se(const std::vector<double> &values)
{
  MeanSe m;
  double sum = 0;
  for (double v : values)
    if (std::isfinite(v))
      {
        sum += v;
        ++m.n;
      }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (m.n == 0)
    return {nan, nan, 0};
  m.mean = sum / static_cast<double>(m.n);
  if (m.n < 2)
    {
      m.se = nan;
      return m;
    }
  double ss = 0;
  for (double v : values)
    if (std::isfinite(v))
      ss += (v - m.mean) * (v - m.mean);
  m.se = std::sqrt(ss / static_cast<double>(m.n - 1) / static_cast<double>(m.n));
  return m;
}

void write_mean_se(util::JsonWriter &j, const std::string &key, const MeanSe &m)
{
  j.key(key);
  j.begin_object();
  j.field("mean", m.mean);
  j.field("se", m.se);
  j.field("n", static_cast<unsigned long long>(m.n));
  j.end_object();
}

std::string to_string(Verdict v)
{
  switch (v)
    {
    case Verdict::pass:
      return "PASS";
    case Verdict::miss:
      return "MISS";
    case Verdict::inconclusive:
      return "INCONCLUSIVE";
    }
  return "INCONCLUSIVE";
}

std::pair<double, double> fit_line(const std::vector<double> &x, const std::vector<double> &y)
{
  double      sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i]))
      {
        sx += x[i];
        sy += y[i];
        sxx += x[i] * x[i];
        sxy += x[i] * y[i];
        ++n;
      }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double d   = n * sxx - sx * sx;
  if (n < 2 || d == 0)
    return {nan, nan};
  const double b = (n * sxy - sx * sy) / d;
  return {(sy - b * sx) / n, b};
}

Verdict judge(const MeanSe &m, const Band &band, std::size_t min_samples)
{
  if (m.n < min_samples || !std::isfinite(m.mean) || !std::isfinite(m.se))
    return Verdict::inconclusive;
  const double half_width = 0.5 * (band.hi - band.lo);
  if (m.se > half_width)
    return Verdict::inconclusive;
  return (m.mean >= band.lo && m.mean <= band.hi) ? Verdict::pass : Verdict::miss;
}

QuasiStaticCheck quasi_static_check(double at_rate, double at_half_rate, double tolerance)
{
  return quasi_static_check(
      std::vector<double>{at_rate}, std::vector<double>{at_half_rate}, tolerance);
}

QuasiStaticCheck
quasi_static_check(const std::vector<double> &a, const std::vector<double> &b, double tolerance)
{
  if (a.size() != b.size())
    throw std::invalid_argument("quasi_static_check: results of different sizes");
  double diff = 0, ref = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    {
      diff += (a[i] - b[i]) * (a[i] - b[i]);
      ref += b[i] * b[i];
    }
  QuasiStaticCheck c;
  c.tolerance = tolerance;
  if (ref > 0)
    c.relative_change = std::sqrt(diff / ref);
  else
    c.relative_change = diff > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  return c;
}

void write_quasi_static(util::JsonWriter &j, const std::string &key, const QuasiStaticCheck &c)
{
  j.key(key);
  j.begin_object();
  j.field("relative_change", c.relative_change);
  j.field("tolerance", c.tolerance);
  j.field("ok", c.ok());
  j.end_object();
}

std::string sample_summary_json(const SampleHeader                            &header,
                                const std::function<void(util::JsonWriter &)> &body)
{
  std::ostringstream json;
  util::JsonWriter   j(json);
  j.begin_object();
  j.field("program", header.program);
  j.field("sign_convention", header.sign_convention);
  j.field("cells", header.cells);
  j.field("shrink_factor", header.shrink_factor);
  j.field("seed", static_cast<unsigned long long>(header.seed));
  body(j);
  j.end_object();
  return json.str();
}

void write_quasi_static_with_change(util::JsonWriter &j, const QuasiStaticCheck &c)
{
  write_quasi_static(j, "quasi_static", c);
  j.field("quasi_static_change", c.relative_change);
}

CsvWriter::CsvWriter(const std::filesystem::path    &path,
                     const std::vector<std::string> &header,
                     const std::string              &comment)
    : out(path), columns(header.size())
{
  if (!out)
    throw std::runtime_error("cannot write " + path.string());
  if (!comment.empty())
    {
      std::istringstream lines(comment);
      std::string        line;
      while (std::getline(lines, line))
        out << "# " << line << '\n';
    }
  for (std::size_t i = 0; i < header.size(); ++i)
    out << (i ? "," : "") << header[i];
  out << '\n';
}

void CsvWriter::next_cell()
{
  if (cells++ > 0)
    out << ',';
}

CsvWriter &CsvWriter::add(double x)
{
  next_cell();
  if (std::isfinite(x))
    out << util::JsonWriter::format_number(x);
  return *this;
}

CsvWriter &CsvWriter::add(int x)
{
  next_cell();
  out << x;
  return *this;
}

CsvWriter &CsvWriter::add(long long x)
{
  next_cell();
  out << x;
  return *this;
}

CsvWriter &CsvWriter::add(std::size_t x)
{
  next_cell();
  out << x;
  return *this;
}

CsvWriter &CsvWriter::add(const std::string &s)
{
  next_cell();
  out << s;
  return *this;
}

CsvWriter &CsvWriter::add(const char *s)
{
  return add(std::string(s));
}

CsvWriter &CsvWriter::add_empty()
{
  next_cell();
  return *this;
}

void CsvWriter::end_row()
{
  if (cells != columns)
    throw std::logic_error("CsvWriter: row with " + std::to_string(cells) + " cells, header has " +
                           std::to_string(columns));
  out << '\n';
  cells = 0;
}

void write_summary(const std::filesystem::path &dir, const std::string &json)
{
  util::write_file_atomically((dir / "summary.json").string(), json + '\n');
}

} // namespace rve
