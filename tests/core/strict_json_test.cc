// ParseStrictJson: JSON as nlohmann reads it, but a repeated key or a NUL byte is an error.
#include "core/strict_json.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace assistopt::core {
namespace {

std::string ErrorOf(std::string_view text) {
  try {
    ParseStrictJson(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ParseStrictJson, ReadsWhatNlohmannReads) {
  const nlohmann::json j = ParseStrictJson(R"({"a": 1, "b": {"a": 2, "c": [{"a": 3}, {"a": 4}]}})");
  EXPECT_EQ(j["a"], 1);
  EXPECT_EQ(j["b"]["a"], 2);  // the same key in different objects is not a repeat
  EXPECT_EQ(j["b"]["c"][1]["a"], 4);
  EXPECT_EQ(ParseStrictJson("[1, 2]").size(), 2u);
  EXPECT_EQ(ParseStrictJson("\"x\\u0041\""), "xA");  // an escaped character is not a NUL
}

TEST(ParseStrictJson, ARepeatedKeyNamesTheKeyAndItsObject) {
  EXPECT_EQ(ErrorOf(R"({"hidden": 39, "hidden": 40})"),
            "key 'hidden' appears twice in (top level) (the first would be lost)");
  EXPECT_NE(ErrorOf(R"({"normalizer": {"scale": [1], "scale": [2]}})")
                .find("key 'scale' appears twice in normalizer"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"a": {"b": {"c": 1, "c": 2}}})").find("appears twice in a.b"),
            std::string::npos)
      << ErrorOf(R"({"a": {"b": {"c": 1, "c": 2}}})");
}

TEST(ParseStrictJson, ANulByteOrBrokenTextIsAnError) {
  EXPECT_EQ(ErrorOf(std::string_view("{\"a\": 1}\0", 9)), "a NUL byte at offset 8");
  EXPECT_NE(ErrorOf("{\"a\": ").find("not valid JSON"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("not valid JSON"), std::string::npos);
}

}  // namespace
}  // namespace assistopt::core
