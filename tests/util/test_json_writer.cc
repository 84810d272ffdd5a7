#include "util/json_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <vector>

namespace
{
std::string compact(void (*write)(util::JsonWriter &))
{
  std::ostringstream s;
  util::JsonWriter   j(s, false);
  write(j);
  return s.str();
}
} // namespace

TEST(JsonWriter, NestedCompact)
{
  const std::string s = compact([](util::JsonWriter &j) {
    j.begin_object();
    j.field("a", 1);
    j.key("b");
    j.begin_array();
    j.value(true);
    j.null();
    j.value("x");
    j.begin_object();
    j.end_object();
    j.begin_array();
    j.end_array();
    j.end_array();
    j.field("c", std::string("d"));
    j.end_object();
  });
  EXPECT_EQ(s, R"({"a":1,"b":[true,null,"x",{},[]],"c":"d"})");
}

TEST(JsonWriter, PrettyIndentsTwoSpaces)
{
  std::ostringstream s;
  util::JsonWriter   j(s);
  j.begin_object();
  j.field("n", 3);
  j.key("v");
  j.begin_array();
  j.value(1.5);
  j.value(2);
  j.end_array();
  j.key("e");
  j.begin_object();
  j.end_object();
  j.end_object();
  EXPECT_EQ(s.str(), "{\n  \"n\": 3,\n  \"v\": [\n    1.5,\n    2\n  ],\n  \"e\": {}\n}");
  EXPECT_TRUE(j.complete());
}

TEST(JsonWriter, DoublesRoundTrip)
{
  const double xs[] = {0.1,
                       1.0 / 3.0,
                       -2.5e-300,
                       6.02214076e23,
                       std::numeric_limits<double>::denorm_min(),
                       std::numeric_limits<double>::max(),
                       std::nextafter(1.0, 2.0),
                       -0.0,
                       123456789012345678.0};
  for (const double x : xs)
    {
      const std::string t = util::JsonWriter::format_number(x);
      EXPECT_EQ(std::strtod(t.c_str(), nullptr), x) << t;
      EXPECT_LE(t.size(), 24u) << t;
      EXPECT_EQ(t.find(','), std::string::npos) << "locale-independent: " << t;
    }
  EXPECT_EQ(util::JsonWriter::format_number(0.1), "0.1");
  EXPECT_EQ(util::JsonWriter::format_number(2.0), "2");
}

TEST(JsonWriter, NonFiniteIsNull)
{
  const std::string s = compact([](util::JsonWriter &j) {
    j.begin_array();
    j.value(std::nan(""));
    j.value(std::numeric_limits<double>::infinity());
    j.value(-std::numeric_limits<double>::infinity());
    j.end_array();
  });
  EXPECT_EQ(s, "[null,null,null]");
}

TEST(JsonWriter, IntegerTypes)
{
  const std::string s = compact([](util::JsonWriter &j) {
    j.begin_array();
    j.value(-7);
    j.value(-8L);
    j.value(std::numeric_limits<long long>::min());
    j.value(9u);
    j.value(std::size_t(10));
    j.value(std::numeric_limits<std::uint64_t>::max());
    j.value(false);
    j.end_array();
  });
  EXPECT_EQ(s, "[-7,-8,-9223372036854775808,9,10,18446744073709551615,false]");
}

TEST(JsonWriter, EscapesStrings)
{
  EXPECT_EQ(util::JsonWriter::escape("a\"b\\c"), R"("a\"b\\c")");
  EXPECT_EQ(util::JsonWriter::escape("line\nnext\ttab\r\b\f"), R"("line\nnext\ttab\r\b\f")");
  EXPECT_EQ(util::JsonWriter::escape(std::string("\x01\x1f", 2)), R"("\u0001\u001f")");
  EXPECT_EQ(util::JsonWriter::escape("σ₁ ℓ²"), "\"σ₁ ℓ²\"") << "UTF-8 passes through";
  const std::string s = compact([](util::JsonWriter &j) {
    j.begin_object();
    j.field("k\"", "v\n");
    j.end_object();
  });
  EXPECT_EQ(s, R"({"k\"":"v\n"})");
}

TEST(JsonWriter, TopLevelScalar)
{
  EXPECT_EQ(compact([](util::JsonWriter &j) { j.value(42); }), "42");
}

TEST(JsonWriter, MisuseThrowsLogicError)
{
  std::ostringstream s;
  {
    util::JsonWriter j(s);
    j.begin_object();
    EXPECT_THROW(j.value(1), std::logic_error) << "value without key";
    EXPECT_THROW(j.end_array(), std::logic_error) << "end_array in an object";
    j.key("a");
    EXPECT_THROW(j.key("b"), std::logic_error) << "two keys in a row";
    EXPECT_THROW(j.end_object(), std::logic_error) << "key without value";
    j.value(1);
    j.end_object();
    EXPECT_TRUE(j.complete());
    EXPECT_THROW(j.value(2), std::logic_error) << "second top-level value";
    EXPECT_THROW(j.begin_array(), std::logic_error) << "second top-level value";
    EXPECT_THROW(j.end_object(), std::logic_error) << "unbalanced end";
  }
  {
    util::JsonWriter j(s);
    EXPECT_THROW(j.key("a"), std::logic_error) << "key at top level";
    j.begin_array();
    EXPECT_THROW(j.key("a"), std::logic_error) << "key in an array";
    EXPECT_THROW(j.end_object(), std::logic_error) << "end_object in an array";
    EXPECT_FALSE(j.complete());
    j.end_array();
    EXPECT_TRUE(j.complete());
  }
}

TEST(JsonWriter, VectorAndMatrixAsArrays)
{
  struct Rows
  {
    long   rows() const { return 2; }
    long   cols() const { return 2; }
    double operator()(long r, long c) const { return 10 * r + c; }
  };
  const std::string s = compact([](util::JsonWriter &j) {
    j.begin_object();
    j.key("v");
    j.vector(std::vector<double>{1.5, -2, std::nan("")});
    j.key("m");
    j.matrix(Rows());
    j.end_object();
  });
  EXPECT_EQ(s, R"({"v":[1.5,-2,null],"m":[[0,1],[10,11]]})");
}
