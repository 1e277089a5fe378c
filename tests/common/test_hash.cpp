// FNV-1a 64 against the published test vectors of its authors (Fowler, Noll, Vo).
#include <gtest/gtest.h>

#include "common/hash.h"

using namespace talus::common;

TEST(Hash, Fnv1a64MatchesThePublishedVectors) {
  EXPECT_EQ(hash_text(""), "cbf29ce484222325");  // the offset basis itself
  EXPECT_EQ(hash_text("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(hash_text("foobar"), "85944171f73967e8");
}

TEST(Hash, ContinuingOverPiecesEqualsHashingTheWhole) {
  const std::string a = "talus-", b = "sample";
  const std::uint64_t whole = fnv1a((a + b).data(), a.size() + b.size());
  EXPECT_EQ(fnv1a(b.data(), b.size(), fnv1a(a.data(), a.size())), whole);
  EXPECT_EQ(hex16(whole).size(), 16u);
}
