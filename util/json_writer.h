#pragma once
/// Streaming JSON writer for the summary.json files of the programs and experiments.
///
/// Numbers: doubles are written in the shortest form that reads back to the same
/// double (at most 17 significant digits, std::to_chars, locale independent); NaN and
/// ±∞ are written as null. Strings are escaped (", \, control characters); other bytes,
/// UTF-8 included, pass through. Misuse (a value without a key inside an object, a key
/// inside an array, mismatched end, a second top-level value) throws std::logic_error.

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace util
{
class JsonWriter
{
public:
  /// Writes to `out`; `pretty` indents by two spaces, one member or element a line.
  explicit JsonWriter(std::ostream &out, bool pretty = true);

  void begin_object();
  void end_object();
  void begin_array();
  void end_array();
  /// Member name of the next value; only directly inside an object.
  void key(const std::string &name);

  void value(double x);
  void value(int x);
  void value(long x);
  void value(long long x);
  void value(unsigned x);
  void value(unsigned long x);
  void value(unsigned long long x);
  void value(bool x);
  void value(const std::string &s);
  /// A matrix (anything with rows(), cols() and m(r, c), e.g. an Eigen matrix) as an array
  /// of its rows.
  template <class MatrixType> void matrix(const MatrixType &m)
  {
    begin_array();
    for (long r = 0; r < static_cast<long>(m.rows()); ++r)
      {
        begin_array();
        for (long c = 0; c < static_cast<long>(m.cols()); ++c)
          value(static_cast<double>(m(r, c)));
        end_array();
      }
    end_array();
  }
  /// A vector (anything with size() and v[i], e.g. an Eigen vector) as an array.
  template <class VectorType> void vector(const VectorType &v)
  {
    begin_array();
    for (long i = 0; i < static_cast<long>(v.size()); ++i)
      value(static_cast<double>(v[i]));
    end_array();
  }
  void value(const char *s);
  void null();

  template <class T> void field(const std::string &k, const T &v)
  {
    key(k);
    value(v);
  }

  /// True when one complete top-level value has been written.
  bool complete() const { return done && stack.empty(); }

  /// s as a JSON string literal, quotes included.
  static std::string escape(const std::string &s);
  /// x as a JSON number (shortest round-trip form) or null.
  static std::string format_number(double x);

private:
  enum class Scope
  {
    object,
    array
  };
  struct Frame
  {
    Scope       scope;
    std::size_t count = 0;
  };

  /// Checks that a value may start here and writes the separator and indentation.
  void before_value(const char *what);
  void newline_indent();
  void write_scalar(const std::string &text, const char *what);

  std::ostream      &out;
  bool               pretty;
  std::vector<Frame> stack;
  bool               key_pending = false;
  bool               done        = false;
};
} // namespace util
