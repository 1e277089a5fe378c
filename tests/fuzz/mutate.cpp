// The driver's mutations (mutate.h).
#include "mutate.h"

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace talus::fuzz {

namespace {

// Depth of the deeply nested tokens: far beyond any document's, within talusd's 1 MiB body.
constexpr int kDeep = 100000;
// Items of the huge array token.
constexpr int kHugeItems = 10000;
// The first tokens are numbers: "a number replaced" draws from them.
constexpr std::size_t kNumberTokens = 8;

std::vector<std::string> json_tokens() {
  std::string deep_arrays = std::string(kDeep, '[') + std::string(kDeep, ']');
  std::string deep_objects;
  for (int i = 0; i < kDeep; ++i) deep_objects += "{\"a\":";
  deep_objects += "1" + std::string(kDeep, '}');
  std::string huge = "[1";
  for (int i = 1; i < kHugeItems; ++i) huge += ",1";
  huge += "]";
  return {"1e400", "-1e400", "-0", "1e-320", "0", "-1", "9007199254740993", std::string(10000, '9'),
          "\"\"", "null", "true", "[]", "{}", "\"x\"", "[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]",
          "{\"a\":1,\"a\":2}", "\"\\u0000\"", "\"\\ud800\"", "\"\\udc00\\ud800\"", "\"\xc3\x28\"",
          std::move(deep_arrays), std::move(deep_objects), std::move(huge)};
}

using nlohmann::json;

// A document nested deeper than this is edited as text: its edit would recurse as deep.
constexpr int kEditDepth = 64;

// Every value of the document, the document itself first.
void collect(json& j, std::vector<json*>& out) {
  out.push_back(&j);
  if (j.is_structured())
    for (json& child : j) collect(child, out);
}

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

Mutator::Mutator(std::uint64_t seed, std::vector<std::string> dictionary) : rng_(seed), tokens_(json_tokens()) {
  tokens_.insert(tokens_.end(), dictionary.begin(), dictionary.end());
}

const std::string& Mutator::token() { return tokens_[rng_() % tokens_.size()]; }

std::string Mutator::edit(std::string s) {
  const int edits = 1 + int(rng_() % 4);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = rng_() % s.size();
    switch (rng_() % 6) {
      case 0: s[at] = char(rng_() % 256); break;                   // a byte flipped
      case 1: s.erase(at, 1 + rng_() % 16); break;                 // a cut
      case 2: s.insert(at, s.substr(at, 1 + rng_() % 64)); break;  // a repeat
      case 3: s.insert(at, token()); break;                        // a token spliced in
      case 4: {                                                    // a number replaced
        const std::size_t d = s.find_first_of("0123456789", at);
        if (d != std::string::npos) s.replace(d, 1, tokens_[rng_() % kNumberTokens]);
        break;
      }
      default: {  // a value replaced
        const std::size_t colon = s.find(':', at);
        const std::size_t end = colon == std::string::npos ? colon : s.find_first_of(",}", colon);
        if (end != std::string::npos) s.replace(colon + 1, end - colon - 1, token());
      }
    }
  }
  return s;
}

std::string Mutator::edit_document(const std::string& s) {
  // An HTTP request's body: the document after the header block.
  if (const std::size_t body = s.find("\r\n\r\n"); body != std::string::npos && body + 4 < s.size())
    return s.substr(0, body + 4) + edit_document(s.substr(body + 4));
  bool deep = false;
  json doc = json::parse(
      s, [&deep](int depth, json::parse_event_t, json&) { return !(deep = deep || depth > kEditDepth); }, false);
  if (doc.is_discarded() || deep) return edit(s);
  std::vector<json*> values;
  collect(doc, values);
  json& v = *values[rng_() % values.size()];
  const char* const kToken = "@@talus-fuzz-token@@";  // replaced by the token in the text
  bool spliced = false;
  switch (rng_() % 5) {
    case 0:  // a token in its place (in the text: a token need not be JSON, nor shallow enough to dump)
      v = kToken;
      spliced = true;
      break;
    case 1: {  // a number scaled, a string or a flag changed
      static const double kFactors[] = {-1, 0, 0.5, 2, 10, 1e-9, 1e9, 1e300};
      if (v.is_number()) v = v.get<double>() * kFactors[rng_() % std::size(kFactors)];
      else if (v.is_string()) v = rng_() % 2 ? std::string() : v.get<std::string>() + "x";
      else if (v.is_boolean()) v = !v.get<bool>();
      else v = nullptr;
      break;
    }
    case 2:  // a member or an item removed
      if (v.is_object() && !v.empty()) v.erase(std::next(v.begin(), long(rng_() % v.size())).key());
      else if (v.is_array() && !v.empty()) v.erase(v.begin() + long(rng_() % v.size()));
      break;
    case 3:  // items repeated, or an unknown key
      if (v.is_array() && !v.empty())
        for (std::size_t n = 1 + rng_() % 64, i = rng_() % v.size(); n > 0; --n) v.push_back(v[i]);
      else if (v.is_object()) v["unknown"] = 1;
      break;
    default:  // another type
      v = v.is_number() ? json(v.dump()) : v.is_string() ? json(1) : v.is_array() ? json::object() : json::array();
  }
  std::string text = doc.dump(rng_() % 2 ? -1 : 1, ' ', false, json::error_handler_t::replace);
  if (spliced) {
    const std::string quoted = "\"" + std::string(kToken) + "\"";
    text.replace(text.find(quoted), quoted.size(), token());
  }
  return text;
}

std::string Mutator::next(const std::vector<std::string>& corpus, std::size_t pick, std::size_t max_len) {
  std::string s = corpus[pick];
  if (rng_() % 8 == 0) {  // a join: the start of this input, the end of another
    const std::string& other = corpus[rng_() % corpus.size()];
    s = s.substr(0, s.empty() ? 0 : rng_() % s.size()) + other.substr(other.empty() ? 0 : rng_() % other.size());
  }
  s = rng_() % 2 ? edit_document(s) : edit(std::move(s));
  if (s.size() > max_len) s.resize(max_len);
  return s;
}

std::vector<std::string> read_dictionary(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the dictionary " + path);
  std::vector<std::string> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::size_t first = line.find('"'), last = line.rfind('"');
    const std::size_t text = line.find_first_not_of(" \t");
    if (text == std::string::npos || line[text] == '#') continue;
    if (first == std::string::npos || last == first)
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected a quoted token");
    std::string token;
    for (std::size_t i = first + 1; i < last; ++i) {
      if (line[i] != '\\' || i + 1 >= last) {
        token += line[i];
      } else if (line[i + 1] == 'x' && i + 3 < last && hex(line[i + 2]) >= 0 && hex(line[i + 3]) >= 0) {
        token += char(hex(line[i + 2]) * 16 + hex(line[i + 3]));
        i += 3;
      } else {
        token += line[++i];
      }
    }
    out.push_back(std::move(token));
  }
  return out;
}

}  // namespace talus::fuzz
