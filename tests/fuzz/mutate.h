// The driver's mutations (driver.cpp; libFuzzer has its own): a corpus input with a few edits of
// its text, bytes flipped, cut or repeated, tokens spliced in (numbers beyond the doubles, -0,
// deep nesting, duplicate keys, a 10 000-item array, and a target's dictionary), numbers and
// values replaced, or the start of one input joined to the end of another; or, for an input that
// is a JSON document (or an HTTP request with one as its body), an edit of the document that
// keeps it JSON (a value replaced by a token or
// another type, a number scaled, a member or item removed, items repeated, an unknown key added),
// so that most inputs get past the JSON reader to the checks behind it. Seeded: the same seed
// gives the same inputs.
#pragma once
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace talus::fuzz {

class Mutator {
 public:
  // `dictionary`: the target's own tokens (e.g. HTTP header lines), spliced in besides the JSON ones.
  Mutator(std::uint64_t seed, std::vector<std::string> dictionary);

  // A new input from corpus[pick] (and, for a join, another corpus input), at most max_len bytes.
  std::string next(const std::vector<std::string>& corpus, std::size_t pick, std::size_t max_len);
  // An index into a corpus of n inputs.
  std::size_t pick(std::size_t n) { return rng_() % n; }

 private:
  std::string edit(std::string s);
  std::string edit_document(const std::string& s);
  const std::string& token();

  std::mt19937_64 rng_;
  std::vector<std::string> tokens_;
};

// The tokens of a libFuzzer dictionary file (lines `"text"` or `name="text"`, with \\, \" and
// \xNN escapes; # comments). Throws std::runtime_error naming a line it cannot read.
std::vector<std::string> read_dictionary(const std::string& path);

}  // namespace talus::fuzz
