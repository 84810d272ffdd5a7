#include "json_writer.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace util
{
JsonWriter::JsonWriter(std::ostream &out, bool pretty) : out(out), pretty(pretty) {}

void JsonWriter::newline_indent()
{
  if (!pretty)
    return;
  out << '\n';
  for (std::size_t i = 0; i < stack.size(); ++i)
    out << "  ";
}

void JsonWriter::before_value(const char *what)
{
  if (stack.empty())
    {
      if (done)
        throw std::logic_error(std::string("JsonWriter: ") + what +
                               " after the complete top-level value");
      return;
    }
  Frame &f = stack.back();
  if (f.scope == Scope::object)
    {
      if (!key_pending)
        throw std::logic_error(std::string("JsonWriter: ") + what +
                               " inside an object without a key");
      key_pending = false;
      return;
    }
  if (f.count++ > 0)
    out << ',';
  newline_indent();
}

void JsonWriter::write_scalar(const std::string &text, const char *what)
{
  before_value(what);
  out << text;
  if (stack.empty())
    done = true;
}

void JsonWriter::begin_object()
{
  before_value("begin_object");
  out << '{';
  stack.push_back({Scope::object});
}

void JsonWriter::begin_array()
{
  before_value("begin_array");
  out << '[';
  stack.push_back({Scope::array});
}

void JsonWriter::end_object()
{
  if (stack.empty() || stack.back().scope != Scope::object)
    throw std::logic_error("JsonWriter: end_object without a matching begin_object");
  if (key_pending)
    throw std::logic_error("JsonWriter: end_object after a key without a value");
  const bool empty = stack.back().count == 0;
  stack.pop_back();
  if (!empty)
    newline_indent();
  out << '}';
  if (stack.empty())
    done = true;
}

void JsonWriter::end_array()
{
  if (stack.empty() || stack.back().scope != Scope::array)
    throw std::logic_error("JsonWriter: end_array without a matching begin_array");
  const bool empty = stack.back().count == 0;
  stack.pop_back();
  if (!empty)
    newline_indent();
  out << ']';
  if (stack.empty())
    done = true;
}

void JsonWriter::key(const std::string &name)
{
  if (stack.empty() || stack.back().scope != Scope::object)
    throw std::logic_error("JsonWriter: key \"" + name + "\" outside an object");
  if (key_pending)
    throw std::logic_error("JsonWriter: key \"" + name + "\" right after another key");
  Frame &f = stack.back();
  if (f.count++ > 0)
    out << ',';
  newline_indent();
  out << escape(name) << (pretty ? ": " : ":");
  key_pending = true;
}

void JsonWriter::value(double x)
{
  write_scalar(format_number(x), "value");
}
void JsonWriter::value(int x)
{
  write_scalar(std::to_string(x), "value");
}
void JsonWriter::value(long x)
{
  write_scalar(std::to_string(x), "value");
}
void JsonWriter::value(long long x)
{
  write_scalar(std::to_string(x), "value");
}
void JsonWriter::value(unsigned x)
{
  write_scalar(std::to_string(x), "value");
}
void JsonWriter::value(unsigned long x)
{
  write_scalar(std::to_string(x), "value");
}
void JsonWriter::value(unsigned long long x)
{
  write_scalar(std::to_string(x), "value");
}
void JsonWriter::value(bool x)
{
  write_scalar(x ? "true" : "false", "value");
}
void JsonWriter::value(const std::string &s)
{
  write_scalar(escape(s), "value");
}
void JsonWriter::value(const char *s)
{
  write_scalar(escape(s), "value");
}
void JsonWriter::null()
{
  write_scalar("null", "null");
}

std::string JsonWriter::escape(const std::string &s)
{
  static const char hex[] = "0123456789abcdef";
  std::string       r;
  r.reserve(s.size() + 2);
  r += '"';
  for (const char ch : s)
    {
      const auto c = static_cast<unsigned char>(ch);
      switch (c)
        {
        case '"':
          r += "\\\"";
          break;
        case '\\':
          r += "\\\\";
          break;
        case '\n':
          r += "\\n";
          break;
        case '\t':
          r += "\\t";
          break;
        case '\r':
          r += "\\r";
          break;
        case '\b':
          r += "\\b";
          break;
        case '\f':
          r += "\\f";
          break;
        default:
          if (c < 0x20)
            {
              r += "\\u00";
              r += hex[c >> 4];
              r += hex[c & 0xf];
            }
          else
            r += ch;
        }
    }
  r += '"';
  return r;
}

std::string JsonWriter::format_number(double x)
{
  if (!std::isfinite(x))
    return "null";
  char       buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}
} // namespace util
