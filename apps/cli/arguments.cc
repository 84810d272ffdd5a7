// The option parser and the strict conversions of apps/cli/cli.h.
#include "apps/cli/cli.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace rve
{
namespace
{
std::string to_text(double x)
{
  char       buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

} // namespace

long long parse_int(const std::string &what, const std::string &text)
{
  long long  v   = 0;
  const auto end = text.data() + text.size();
  const auto r   = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end)
    throw UsageError("option '--" + what + "' expects an integer, got '" + text + "'");
  return v;
}

std::uint64_t parse_uint64(const std::string &what, const std::string &text)
{
  std::uint64_t v   = 0;
  const auto    end = text.data() + text.size();
  const auto    r   = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end)
    throw UsageError("option '--" + what + "' expects a non-negative integer, got '" + text + "'");
  return v;
}

double parse_double(const std::string &what, const std::string &text)
{
  const char *begin = text.c_str();
  char       *end   = nullptr;
  errno             = 0;
  const double v    = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || errno == ERANGE || !std::isfinite(v))
    throw UsageError("option '--" + what + "' expects a finite number, got '" + text + "'");
  return v;
}

ArgumentParser::ArgumentParser(std::string program, std::string description)
    : program(std::move(program)), description(std::move(description))
{
}

void ArgumentParser::declare(const std::string         &name,
                             Type                       type,
                             const std::string         &help,
                             bool                       required,
                             std::optional<std::string> def)
{
  if (name == "help" || options.count(name))
    throw std::logic_error("ArgumentParser: option '--" + name + "' declared twice");
  order.push_back(name);
  options[name] = Option{type, help, required, std::move(def), false};
}

void ArgumentParser::add_int(const std::string       &name,
                             const std::string       &help,
                             std::optional<long long> def)
{
  declare(
      name, Type::integer, help, !def, def ? std::optional(std::to_string(*def)) : std::nullopt);
}

void ArgumentParser::add_uint64(const std::string           &name,
                                const std::string           &help,
                                std::optional<std::uint64_t> def)
{
  declare(name, Type::uint64, help, !def, def ? std::optional(std::to_string(*def)) : std::nullopt);
}

void ArgumentParser::add_double(const std::string    &name,
                                const std::string    &help,
                                std::optional<double> def)
{
  declare(name, Type::real, help, !def, def ? std::optional(to_text(*def)) : std::nullopt);
}

void ArgumentParser::add_string(const std::string         &name,
                                const std::string         &help,
                                std::optional<std::string> def)
{
  declare(name, Type::string, help, !def, std::move(def));
}

void ArgumentParser::add_optional_int(const std::string &name, const std::string &help)
{
  declare(name, Type::integer, help, false, std::nullopt);
}

void ArgumentParser::add_optional_double(const std::string &name, const std::string &help)
{
  declare(name, Type::real, help, false, std::nullopt);
}

void ArgumentParser::add_flag(const std::string &name, const std::string &help)
{
  declare(name, Type::flag, help, false, std::nullopt);
}

void ArgumentParser::check_value(const std::string &name,
                                 const Option      &o,
                                 const std::string &text) const
{
  switch (o.type)
    {
    case Type::integer:
      parse_int(name, text);
      break;
    case Type::uint64:
      parse_uint64(name, text);
      break;
    case Type::real:
      parse_double(name, text);
      break;
    case Type::string:
    case Type::flag:
      break;
    }
}

bool ArgumentParser::parse(const std::vector<std::string> &args)
{
  for (const std::string &a : args)
    if (a == "--help" || a == "-h")
      {
        std::cout << help();
        return false;
      }
  for (std::size_t i = 0; i < args.size(); ++i)
    {
      const std::string &a = args[i];
      if (a.size() < 3 || a.compare(0, 2, "--") != 0)
        throw UsageError("unexpected argument '" + a + "'");
      std::string                name = a.substr(2);
      std::optional<std::string> inline_value;
      if (const auto eq = name.find('='); eq != std::string::npos)
        {
          inline_value = name.substr(eq + 1);
          name         = name.substr(0, eq);
        }
      const auto it = options.find(name);
      if (it == options.end())
        throw UsageError("unknown option '--" + name + "'");
      Option &o = it->second;
      if (o.given)
        throw UsageError("option '--" + name + "' given twice");
      o.given = true;
      if (o.type == Type::flag)
        {
          if (inline_value)
            throw UsageError("option '--" + name + "' takes no value");
          o.value = "1";
          continue;
        }
      std::string text;
      if (inline_value)
        text = *inline_value;
      else if (i + 1 < args.size() && args[i + 1].compare(0, 2, "--") != 0)
        text = args[++i];
      else
        throw UsageError("option '--" + name + "' needs a value");
      check_value(name, o, text);
      o.value = text;
    }
  for (const std::string &name : order)
    {
      const Option &o = options.at(name);
      if (o.required && !o.given)
        throw UsageError("missing required option '--" + name + "'");
    }
  return true;
}

const ArgumentParser::Option &ArgumentParser::lookup(const std::string &name, Type type) const
{
  const auto it = options.find(name);
  if (it == options.end() || it->second.type != type)
    throw std::logic_error("ArgumentParser: option '--" + name + "' not declared with this type");
  return it->second;
}

bool ArgumentParser::has(const std::string &name) const
{
  const auto it = options.find(name);
  return it != options.end() && it->second.value.has_value() &&
         (it->second.type != Type::flag || it->second.given);
}

long long ArgumentParser::get_int(const std::string &name) const
{
  const Option &o = lookup(name, Type::integer);
  if (!o.value)
    throw UsageError("missing option '--" + name + "'");
  return parse_int(name, *o.value);
}

std::uint64_t ArgumentParser::get_uint64(const std::string &name) const
{
  const Option &o = lookup(name, Type::uint64);
  if (!o.value)
    throw UsageError("missing option '--" + name + "'");
  return parse_uint64(name, *o.value);
}

double ArgumentParser::get_double(const std::string &name) const
{
  const Option &o = lookup(name, Type::real);
  if (!o.value)
    throw UsageError("missing option '--" + name + "'");
  return parse_double(name, *o.value);
}

std::string ArgumentParser::get_string(const std::string &name) const
{
  const Option &o = lookup(name, Type::string);
  if (!o.value)
    throw UsageError("missing option '--" + name + "'");
  return *o.value;
}

bool ArgumentParser::get_flag(const std::string &name) const
{
  return lookup(name, Type::flag).given;
}

std::string ArgumentParser::help() const
{
  static const char *metavar[] = {"INT", "UINT", "REAL", "TEXT", ""};
  std::ostringstream s;
  s << "usage: " << program;
  for (const std::string &name : order)
    {
      const Option &o = options.at(name);
      const char   *m = metavar[static_cast<int>(o.type)];
      s << ' ' << (o.required ? "" : "[") << "--" << name << (*m ? " " : "") << m
        << (o.required ? "" : "]");
    }
  s << "\n\n" << description << "\n\noptions:\n";
  for (const std::string &name : order)
    {
      const Option &o = options.at(name);
      s << "  --" << name << ' ' << metavar[static_cast<int>(o.type)] << "\n      " << o.help;
      if (o.required)
        s << " (required)";
      else if (o.value)
        s << " (default: " << *o.value << ")";
      s << '\n';
    }
  s << "  --help\n      print this help and exit\n";
  return s.str();
}

std::vector<double> parse_double_list(const std::string &what, const std::string &text)
{
  std::vector<double> v;
  std::stringstream   ss(text);
  std::string         item;
  while (std::getline(ss, item, ','))
    v.push_back(parse_double(what, item));
  if (v.empty())
    throw UsageError("argument " + what + ": empty list");
  return v;
}
} // namespace rve
