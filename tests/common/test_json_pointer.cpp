// JSON Pointers against the examples of RFC 6901 section 5.
#include <gtest/gtest.h>

#include "common/json_pointer.h"

using namespace talus::common;
using nlohmann::json;

TEST(JsonPointer, Rfc6901Examples) {
  const json doc = json::parse(R"({"foo": ["bar", "baz"], "": 0, "a/b": 1, "c%d": 2, "e^f": 3,
                                   "g|h": 4, "i\\j": 5, "k\"l": 6, " ": 7, "m~n": 8})");
  EXPECT_EQ(*lookup(doc, ""), doc);
  EXPECT_EQ(*lookup(doc, "/foo"), json({"bar", "baz"}));
  EXPECT_EQ(*lookup(doc, "/foo/0"), "bar");
  EXPECT_EQ(*lookup(doc, "/"), 0);
  EXPECT_EQ(*lookup(doc, "/a~1b"), 1);
  EXPECT_EQ(*lookup(doc, "/c%d"), 2);
  EXPECT_EQ(*lookup(doc, "/i\\j"), 5);
  EXPECT_EQ(*lookup(doc, "/ "), 7);
  EXPECT_EQ(*lookup(doc, "/m~0n"), 8);
}

TEST(JsonPointer, MissingPathsAreNullNotExceptions) {
  const json doc = {{"a", {1, 2}}};
  EXPECT_EQ(lookup(doc, "/b"), nullptr);
  EXPECT_EQ(lookup(doc, "/a/2"), nullptr);
  EXPECT_EQ(lookup(doc, "/a/x"), nullptr);
  EXPECT_EQ(lookup(doc, "/a/0/c"), nullptr);
  EXPECT_EQ(lookup(doc, "/a/99999999999999999999"), nullptr);
}

TEST(JsonPointer, EscapeAndSplitAreInverse) {
  for (const std::string t : {"a/b", "m~n", "~/~1", "", "plain"})
    EXPECT_EQ(split_pointer("/" + escape_token(t)), std::vector<std::string>{t}) << t;
  EXPECT_TRUE(within("/medium/length", "/medium"));
  EXPECT_TRUE(within("/medium", "/medium"));
  EXPECT_FALSE(within("/medium_x", "/medium"));
}
