// Strict JSON parsing (src/io/strict_json.h): a key given twice is an error
// with its key path, a syntax error has its line and column.
#include "io/strict_json.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

namespace probecal::internal {
namespace {

using nlohmann::json;

TEST(ParseStrictJsonTest, BuildsTheDocument) {
  json doc;
  StrictJsonError error;
  ASSERT_TRUE(ParseStrictJson(
      R"({"a": [1, -2, 2.5, "s", null, true], "b": {"c": {}}})", &doc, &error));
  EXPECT_EQ(
      doc,
      json::parse(R"({"a": [1, -2, 2.5, "s", null, true], "b": {"c": {}}})"));
  EXPECT_TRUE(doc["a"][0].is_number_unsigned());
  EXPECT_TRUE(doc["a"][1].is_number_integer());
  EXPECT_TRUE(doc["a"][2].is_number_float());
  ASSERT_TRUE(ParseStrictJson("3", &doc, &error));
  EXPECT_EQ(doc, json(3));
}

TEST(ParseStrictJsonTest, KeyGivenTwiceNamesItsPath) {
  json doc;
  StrictJsonError error;
  EXPECT_FALSE(ParseStrictJson(R"({"a": 1, "a": 2})", &doc, &error));
  EXPECT_EQ(error.duplicate_key, "a");
  EXPECT_FALSE(ParseStrictJson(
      R"({"s": {"t": [{"u": 1}, {"v": {"w": 0, "w": 0}}]}})", &doc, &error));
  EXPECT_EQ(error.duplicate_key, "s.t[1].v.w");
  EXPECT_TRUE(error.line_column.empty());
  // The same key in different objects is fine.
  EXPECT_TRUE(
      ParseStrictJson(R"({"a": {"a": 1}, "b": {"a": 2}})", &doc, &error));
}

TEST(ParseStrictJsonTest, SyntaxErrorHasLineAndColumn) {
  json doc;
  StrictJsonError error;
  EXPECT_FALSE(ParseStrictJson("{\n  \"format\": probecal\n}\n", &doc, &error));
  EXPECT_EQ(error.line_column, "2:13");
  EXPECT_EQ(error.message.rfind("syntax error while parsing value", 0), 0u)
      << error.message;
  EXPECT_TRUE(error.duplicate_key.empty());
  // Columns count characters, not UTF-8 bytes.
  EXPECT_FALSE(ParseStrictJson("[\"\xC2\xB5\xC2\xB5\", x]", &doc, &error));
  EXPECT_EQ(error.line_column, "1:8");  // 10 bytes in.
  EXPECT_FALSE(ParseStrictJson("", &doc, &error));
  EXPECT_EQ(error.line_column, "1:1");
  EXPECT_FALSE(ParseStrictJson("{} {}", &doc, &error));
  EXPECT_FALSE(error.message.empty());
}

}  // namespace
}  // namespace probecal::internal
