// A seeded generator of hostile inputs (a stand-in until the libFuzzer targets exist): the bundled
// scene, campaign and study examples, mutated at random (bytes flipped, cut, repeated; tokens
// such as 1e400, -0, deep nesting, duplicate keys, huge arrays spliced in), go through the strict
// JSON reader and the validators the API runs. Each input must end in one of the answers the
// API gives (text refused, or violations listed, or a plan): never another exception, never a
// crash. TALUS_MUTATION_RUNS sets the number of inputs (default 3000; the seed is fixed, so a
// failure names an input that fails again).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "campaign.h"
#include "common/json_text.h"
#include "common/scene_rules.h"
#include "common/study.h"

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

enum class Kind { scene, campaign, study };

std::vector<std::pair<Kind, std::string>> corpus() {
  const fs::path ex = fs::path(TALUS_SOURCE_DIR) / "schemas" / "examples";
  std::vector<std::pair<Kind, std::string>> out;
  for (const char* f : {"impact.json", "impact-reference.json", "deposition.json", "collision.json"})
    out.push_back({Kind::scene, read(ex / f)});
  for (const auto& e : fs::directory_iterator(ex / "campaigns")) out.push_back({Kind::campaign, read(e.path())});
  for (const auto& e : fs::directory_iterator(ex / "studies")) out.push_back({Kind::study, read(e.path())});
  return out;
}

std::string mutate(std::string s, std::mt19937_64& rng) {
  static const std::vector<std::string> tokens = {
      "1e400", "-1e400", "-0", "1e-320", "0", "-1", "9007199254740993", "\"\"", "null", "true", "[]", "{}",
      "\"x\"", "[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]", "{\"a\":1,\"a\":2}", "\"\\u0000\"", "\"\\ud800\"",
      "[" + std::string(20000, '1').replace(1, 19998, std::string(9999, '1') + "," + std::string(9998, '1')) + "]"};
  const int edits = 1 + int(rng() % 4);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = rng() % s.size();
    switch (rng() % 6) {
      case 0: s[at] = char(rng() % 256); break;                                  // a byte flipped
      case 1: s.erase(at, 1 + rng() % 16); break;                                // a cut
      case 2: s.insert(at, s.substr(at, 1 + rng() % 64)); break;                 // a repeat
      case 3: s.insert(at, tokens[rng() % tokens.size()]); break;                // a token spliced in
      case 4: {                                                                  // a number replaced
        const std::size_t d = s.find_first_of("0123456789", at);
        if (d != std::string::npos) s.replace(d, 1, tokens[rng() % 7]);
        break;
      }
      default: {                                                                 // a value replaced
        const std::size_t colon = s.find(':', at);
        const std::size_t end = colon == std::string::npos ? colon : s.find_first_of(",}", colon);
        if (end != std::string::npos) s.replace(colon + 1, end - colon - 1, tokens[rng() % tokens.size()]);
      }
    }
  }
  return s;
}

}  // namespace

TEST(MutatedInputs, EndInATextRefusalViolationsOrAPlan) {
  const auto docs = corpus();
  ASSERT_GE(docs.size(), 10u);
  const char* env = std::getenv("TALUS_MUTATION_RUNS");
  const long runs = env ? std::atol(env) : 3000;
  std::mt19937_64 rng(20261217);
  long refused = 0, invalid = 0, planned = 0;
  for (long i = 0; i < runs; ++i) {
    const auto& [kind, text] = docs[rng() % docs.size()];
    const std::string input = mutate(text, rng);
    SCOPED_TRACE("input " + std::to_string(i) + ": " + input.substr(0, 300));
    json doc;
    try {
      doc = talus::common::parse_json_text(input);
    } catch (const talus::common::JsonTextError&) {
      ++refused;
      continue;
    } catch (const std::exception& e) {
      FAIL() << "parse threw " << e.what();
    }
    try {
      switch (kind) {
        case Kind::scene:
          talus::common::scene_violations(doc).empty() ? ++planned : ++invalid;
          break;
        case Kind::campaign:
          if (talus::orch::campaign_violations(doc, {}).empty()) {
            talus::orch::plan_campaign(doc, {});
            ++planned;
          } else {
            ++invalid;
          }
          break;
        case Kind::study:
          if (talus::common::study_violations(doc).empty()) {
            talus::common::plan_study(doc);
            ++planned;
          } else {
            ++invalid;
          }
          break;
      }
    } catch (const std::exception& e) {
      FAIL() << "validating threw " << e.what();
    }
  }
  EXPECT_EQ(refused + invalid + planned, runs);
  EXPECT_GT(refused, 0);
  EXPECT_GT(invalid, 0);
  std::printf("%ld inputs: %ld refused as text, %ld with violations, %ld planned\n", runs, refused, invalid, planned);
}
