// JSON text read as Talus reads every document it is given (a campaign or study spec, a scene
// file, a worker or task message): nlohmann's parser, stricter in two ways. A key given twice in
// one object is refused, naming it and where (JSON leaves it undefined; nlohmann keeps the
// last, so a spec could say one thing to a reader and another to talusd). A number outside the
// doubles (1e400) is refused as text that is not a document, never an internal error.
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace talus::common {

// What is wrong with the text: the parser's words, or "duplicate key \"k\" in /a/0"; `byte`
// the offset the parser stopped at (0 when not known).
class JsonTextError : public std::runtime_error {
 public:
  JsonTextError(const std::string& what, std::size_t byte) : std::runtime_error(what), byte_(byte) {}
  std::size_t byte() const { return byte_; }

 private:
  std::size_t byte_;
};

// Deepest nesting of objects and arrays read: far beyond any spec, scene or message (a scene nests
// 4 levels), and shallow enough that the recursive copies and dumps of a document (nlohmann's are
// recursive) stay within a thread's stack; 100 000 levels overflowed it (found by the fuzzers).
inline constexpr int kMaxJsonDepth = 256;

// The document, or throws JsonTextError.
nlohmann::json parse_json_text(std::string_view text);

}  // namespace talus::common
