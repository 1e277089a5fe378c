// JSON text read strictly (common/json_text.h): what nlohmann reads, the same; a key twice in
// one object refused by its name and the object's pointer (RFC 6901), at any depth; a number
// beyond the doubles refused as text, never thrown as another kind of error.
#include <gtest/gtest.h>

#include "common/json_text.h"

using talus::common::JsonTextError;
using talus::common::parse_json_text;

namespace {

std::string refusal(const std::string& text) {
  try {
    parse_json_text(text);
  } catch (const JsonTextError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(JsonText, ValidDocumentsReadAsNlohmannReadsThem) {
  for (const char* text : {R"({"a": [1, {"b": 2, "c": [3, 4]}], "d": {"e": null}})", "[1, 2.5e3, \"x\"]", "17",
                           R"({"a": {"k": 1}, "b": {"k": 2}})", R"([{"k": 1}, {"k": 2}])"})
    EXPECT_EQ(parse_json_text(text), nlohmann::json::parse(text)) << text;
}

TEST(JsonText, ADuplicateKeyIsRefusedByItsNameAndWhere) {
  EXPECT_EQ(refusal(R"({"a": 1, "a": 2})"), "duplicate key \"a\" in /");
  EXPECT_EQ(refusal(R"({"run": {"duration": 1, "x": 0, "duration": 2}})"), "duplicate key \"duration\" in /run");
  EXPECT_EQ(refusal(R"({"g": [0, [1], {"k": 1}, {"k": 1, "k": 2}]})"), "duplicate key \"k\" in /g/3");
  EXPECT_EQ(refusal(R"({"a/b": {"m~": {"z": 1, "z": 1}}})"), "duplicate key \"z\" in /a~1b/m~0");
}

TEST(JsonText, NumbersBeyondTheDoublesAndBrokenTextAreRefused) {
  EXPECT_NE(refusal(R"({"speed": 1e400})").find("number overflow"), std::string::npos);
  EXPECT_NE(refusal(R"({"speed": -1e400})").find("number overflow"), std::string::npos);
  try {
    parse_json_text(R"({"a": [1, 2)");
    ADD_FAILURE() << "unterminated text parsed";
  } catch (const JsonTextError& e) {
    EXPECT_EQ(e.byte(), 12u) << e.what();  // where the text ended
  }
}

// Nesting is bounded (kMaxJsonDepth): 256 levels read, one more is refused as text, and the
// fuzzers' 100 000 levels (which overflowed the stack of the recursive copy and dump of a
// document: a crashed talusd) are refused before any of it is built.
TEST(JsonText, NestingDeeperThanTheLimitIsRefused) {
  auto nested = [](int levels) { return std::string(std::size_t(levels), '[') + std::string(std::size_t(levels), ']'); };
  EXPECT_TRUE(parse_json_text(nested(talus::common::kMaxJsonDepth)).is_array());
  EXPECT_EQ(refusal(nested(talus::common::kMaxJsonDepth + 1)), "nested deeper than 256 levels");
  EXPECT_EQ(refusal("{\"deposition\": {\"x\": " + nested(100000) + "}}"), "nested deeper than 256 levels");
}
