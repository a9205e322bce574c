// Checking JSON values against a schema (src/io/json_schema_reader.h): each
// check's message names the source and the key path; outputs stay untouched
// on failure.
#include "io/json_schema_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

namespace probecal::internal {
namespace {

using nlohmann::json;

TEST(JsonSchemaReaderTest, DescribeAndPaths) {
  EXPECT_EQ(Describe(json(nullptr)), "null");
  EXPECT_EQ(Describe(json(false)), "false");
  EXPECT_EQ(Describe(json("x")), "the string 'x'");
  EXPECT_EQ(Describe(json::array({1})), "an array of 1 element");
  EXPECT_EQ(Describe(json::array({1, 2})), "an array of 2 elements");
  EXPECT_EQ(Describe(json::object()), "an object");
  EXPECT_EQ(Describe(json(1.5)), "the number 1.5");
  EXPECT_EQ(Quoted(std::string(41, 'a')), "'" + std::string(40, 'a') + "...'");
  EXPECT_EQ(Join("", "b"), "b");
  EXPECT_EQ(Join("a", "b"), "a.b");
  EXPECT_EQ(Index("a", 2), "a[2]");
}

TEST(JsonSchemaReaderTest, ObjectWithExactlyTheKeys) {
  JsonSchemaReader r("f.json");
  EXPECT_TRUE(r.Object(json{{"a", 1}, {"b", 2}}, "o", {"a", "b"}));
  EXPECT_FALSE(r.Object(json{{"a", 1}}, "o", {"a", "b"}));
  EXPECT_EQ(r.status().message(), "f.json: missing key 'o.b'");
  EXPECT_EQ(r.status().code(), StatusCode::kParseError);
  EXPECT_FALSE(r.Object(json{{"a", 1}, {"c", 2}}, "", {"a", "b"}));
  EXPECT_EQ(r.status().message(),
            "f.json: missing key 'b' (found unknown key 'c')");
  EXPECT_FALSE(r.Object(json{{"a", 1}, {"b", 2}, {"c", 3}}, "", {"a", "b"}));
  EXPECT_EQ(r.status().message(),
            "f.json: unknown key 'c'; expected only a, b");
  EXPECT_FALSE(r.Object(json::array(), "o", {"a"}));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'o': expected an object, got an array of 0 elements");
}

TEST(JsonSchemaReaderTest, ObjectWithOptionalKeys) {
  JsonSchemaReader r("f.json");
  EXPECT_TRUE(r.Object(json{{"a", 1}}, "o", {"a"}, {"b", "c"}));
  EXPECT_TRUE(r.Object(json{{"a", 1}, {"c", 2}}, "o", {"a"}, {"b", "c"}));
  EXPECT_FALSE(r.Object(json{{"c", 2}}, "o", {"a"}, {"b", "c"}));
  EXPECT_EQ(r.status().message(), "f.json: missing key 'o.a'");
  EXPECT_FALSE(r.Object(json{{"a", 1}, {"d", 2}}, "o", {"a"}, {"b", "c"}));
  EXPECT_EQ(r.status().message(),
            "f.json: unknown key 'o.d'; expected only a, b, c");
}

TEST(JsonSchemaReaderTest, NumbersAndNull) {
  JsonSchemaReader r("f.json");
  double v = 7.0;
  EXPECT_TRUE(r.Number(json(nullptr), "n", Nullable::kYes, &v));
  EXPECT_TRUE(std::isnan(v));
  v = 7.0;
  EXPECT_FALSE(r.Number(json(nullptr), "n", Nullable::kNo, &v));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'n': expected a finite number, got null");
  EXPECT_FALSE(r.Number(json("1"), "n", Nullable::kYes, &v));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'n': expected a number or null, got the string '1'");
  EXPECT_EQ(v, 7.0);
  EXPECT_FALSE(r.Positive(json(0.0), "p", &v));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'p': must be positive (mm), got 0.0");
  EXPECT_TRUE(r.Positive(json(2), "p", &v));
  EXPECT_EQ(v, 2.0);
}

TEST(JsonSchemaReaderTest, IntegersInRange) {
  JsonSchemaReader r("f.json");
  int i = 5;
  EXPECT_TRUE(
      r.Integer<int>(json(-3), "i", std::numeric_limits<int>::min(), &i));
  EXPECT_EQ(i, -3);
  EXPECT_FALSE(r.Integer<int>(json(-1), "i", 0, &i));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'i': integer -1 is out of range (0 to 2147483647)");
  EXPECT_FALSE(r.Integer<int>(json(1u << 31), "i", 0, &i));
  EXPECT_FALSE(r.Integer<int>(json(1.0), "i", 0, &i));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'i': expected an integer, got the number 1.0");
  EXPECT_EQ(i, -3);
  std::size_t n = 0;
  EXPECT_TRUE(r.Integer<std::size_t>(json(12u), "n", 0, &n));
  EXPECT_EQ(n, 12u);
}

TEST(JsonSchemaReaderTest, VectorsMatricesAxes) {
  JsonSchemaReader r("f.json");
  Eigen::Vector3d v(9, 9, 9);
  EXPECT_TRUE(r.Vector(json::array({1, 2, 3}), "v", Nullable::kNo, &v));
  EXPECT_EQ(v, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(r.Vector(json::array({1, nullptr, 3}), "v", Nullable::kNo, &v));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'v[1]': expected a finite number, got null");
  EXPECT_EQ(v, Eigen::Vector3d(1, 2, 3));
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  const json rows = json::array(
      {json::array({1, 2, 3}), json::array({4, 5, 6}), json::array({7, 8, 9})});
  EXPECT_TRUE(r.Matrix(rows, "m", Nullable::kNo, &m));
  EXPECT_EQ(m(1, 2), 6.0);  // Row-major.
  EXPECT_FALSE(
      r.Matrix(json::array({rows[0], rows[1]}), "m", Nullable::kNo, &m));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'm': expected 3 rows of 3 numbers, got an array of 2 "
            "elements");
  Eigen::Matrix3d axes = Eigen::Matrix3d::Zero();
  EXPECT_TRUE(r.Axes(json{{"x", rows[0]}, {"y", rows[1]}, {"z", rows[2]}}, "a",
                     Nullable::kNo, &axes));
  EXPECT_EQ(axes(2, 1), 6.0);  // The columns.
  std::vector<Eigen::Vector3d> list;
  EXPECT_TRUE(r.Vectors(rows, "l", Nullable::kNo, &list));
  EXPECT_EQ(list.size(), 3u);
  EXPECT_FALSE(r.Vectors(json::array({rows[0], 1}), "l", Nullable::kNo, &list));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'l[1]': expected an array of 3 numbers, got the "
            "number 1");
  EXPECT_EQ(list.size(), 3u);
}

TEST(JsonSchemaReaderTest, BoolsAndStrings) {
  JsonSchemaReader r("f.json");
  bool b = false;
  std::string s = "old";
  EXPECT_TRUE(r.Bool(json(true), "b", &b));
  EXPECT_TRUE(b);
  EXPECT_FALSE(r.Bool(json(1), "b", &b));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'b': expected true or false, got the number 1");
  EXPECT_FALSE(r.String(json(1), "s", &s));
  EXPECT_EQ(s, "old");
  EXPECT_TRUE(r.Array(json::array(), "a"));
  EXPECT_FALSE(r.Array(json::object(), "a"));
  EXPECT_EQ(r.status().message(),
            "f.json: key 'a': expected an array, got an object");
}

}  // namespace
}  // namespace probecal::internal
