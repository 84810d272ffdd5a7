#pragma once
/// Services shared by the experiments (envelope, response, stability, biaxial, cyclic, …):
/// a deterministic parallel map over independent tasks, a progress line, statistics over
/// samples with the pass rule of TARGETS.md, the quasi-static check and CSV output.

#include "util/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace util
{
class JsonWriter;
}

namespace rve
{
/// Thread-safe progress line on stderr, "[name] 12/36 probes, 3.1 s, ETA 8 s", at most
/// about once a second and once at the end.
class Progress
{
public:
  Progress(std::string name, std::size_t total, std::string unit);

  /// Marks `n` more tasks done (any thread).
  void advance(std::size_t n = 1);
  /// Prints the final line (elapsed time) if not yet printed.
  void finish();
  /// Seconds since construction.
  double elapsed_s() const;

private:
  void print(std::size_t done, bool final);

  std::string                           name;
  std::size_t                           total;
  std::string                           unit;
  std::chrono::steady_clock::time_point start;
  std::chrono::steady_clock::time_point last_print;
  std::atomic<std::size_t>              done{0};
  std::mutex                            mutex;
  bool                                  finished = false;
};

/// Calls `f(i)` for i = 0 … n − 1 on `threads` threads (util::parallel_for) and returns the
/// results by index, so the output is bit-identical for any thread count as long as each
/// task depends on its index only. If tasks throw, the exception of the lowest index is
/// rethrown after all threads have stopped.
template <class Result>
std::vector<Result> parallel_map(std::size_t                               n,
                                 int                                       threads,
                                 const std::function<Result(std::size_t)> &f,
                                 Progress                                 *progress = nullptr)
{
  std::vector<Result> results(n);
  util::parallel_for(
      static_cast<unsigned int>(std::max(threads, 1)), n, [&](std::size_t i, unsigned int) {
        results[i] = f(i);
        if (progress)
          progress->advance();
      });
  return results;
}

/// Least-squares line y = a + b x over the pairs with finite x and y: {a, b}, NaN when fewer
/// than two or all x equal.
std::pair<double, double> fit_line(const std::vector<double> &x, const std::vector<double> &y);

/// Mean and standard error of the mean over independent samples.
struct MeanSe
{
  double      mean = 0; ///< sample mean (NaN when n = 0)
  double      se   = 0; ///< standard deviation / √n (NaN when n < 2)
  std::size_t n    = 0; ///< number of finite values used
};

/// Mean ± standard error of the finite entries of `values` (NaN entries are skipped, so
/// a failed sample does not poison the mean; n says how many were used).
MeanSe mean_se(const std::vector<double> &values);

/// Writes {"mean": …, "se": …, "n": …} under `key`.
void write_mean_se(util::JsonWriter &j, const std::string &key, const MeanSe &m);

/// Outcome of a TARGETS.md row.
enum class Verdict
{
  pass,
  miss,
  inconclusive
};

/// "PASS", "MISS" or "INCONCLUSIVE".
std::string to_string(Verdict v);

/// Accepted band [lo, hi] of a TARGETS.md row; one-sided bands use ±∞.
struct Band
{
  double lo;
  double hi;
};

/// The pass rule of TARGETS.md: INCONCLUSIVE when fewer than `min_samples` samples, or
/// the standard error is not finite or exceeds half the band's width; otherwise PASS
/// when the mean lies in the band, MISS when it does not.
Verdict judge(const MeanSe &m, const Band &band, std::size_t min_samples = 5);

/// The quasi-static check (issue: every experiment halves its loading rate once): the
/// relative change of a result between rate r and r/2.
struct QuasiStaticCheck
{
  double relative_change = 0;    ///< |x(r/2) − x(r)| / |x(r/2)| (norms for vectors)
  double tolerance       = 0.05; ///< accepted relative change
  bool   ok() const { return relative_change < tolerance; }
};

/// Relative change of a scalar result between rate r and r/2.
QuasiStaticCheck quasi_static_check(double at_rate, double at_half_rate, double tolerance = 0.05);
/// Relative change ‖a − b‖₂ / ‖b‖₂ of a vector result (a at rate r, b at r/2).
QuasiStaticCheck quasi_static_check(const std::vector<double> &at_rate,
                                    const std::vector<double> &at_half_rate,
                                    double                     tolerance = 0.05);

/// Writes {"relative_change": …, "tolerance": …, "ok": …} under `key`.
void write_quasi_static(util::JsonWriter &j, const std::string &key, const QuasiStaticCheck &c);

/// The members every summary.json of a one-sample experiment starts with.
struct SampleHeader
{
  std::string   program;
  std::string   sign_convention;
  int           cells         = 0;
  double        shrink_factor = 1;
  std::uint64_t seed          = 0;
};

/// A summary.json document of a one-sample experiment: one object with the members of
/// `header` (program, sign_convention, cells, shrink_factor, seed), then those `body` writes.
std::string sample_summary_json(const SampleHeader                            &header,
                                const std::function<void(util::JsonWriter &)> &body);

/// "quasi_static" (write_quasi_static) and "quasi_static_change" = its relative change.
void write_quasi_static_with_change(util::JsonWriter &j, const QuasiStaticCheck &c);

/// CSV file written cell by cell: numbers in the shortest round-trip form, NaN as an
/// empty cell; optional leading comment lines start with '#'.
class CsvWriter
{
public:
  /// Opens `path` (throws std::runtime_error if it cannot) and writes the header.
  CsvWriter(const std::filesystem::path    &path,
            const std::vector<std::string> &header,
            const std::string              &comment = "");

  CsvWriter &add(double x);
  CsvWriter &add(int x);
  CsvWriter &add(long long x);
  CsvWriter &add(std::size_t x);
  CsvWriter &add(const std::string &s);
  CsvWriter &add(const char *s);
  CsvWriter &add_empty();
  /// Ends the row; throws std::logic_error when the cell count differs from the header.
  void end_row();

private:
  void next_cell();

  std::ofstream out;
  std::size_t   columns;
  std::size_t   cells = 0;
};

/// Writes `json` (a complete document) to DIR/summary.json with a final newline.
void write_summary(const std::filesystem::path &dir, const std::string &json);

} // namespace rve
