// What every fuzz target (fuzz_<name>.cpp) shares: the outcome of each input counted by name
// (the driver's summary line prints the counts), a failure (why on stderr, then a trap: libFuzzer
// and the driver both report the crash with the input that made it), a step whose exceptions are
// failures, and the input read as Talus reads a document (common/json_text.h).
#pragma once
#include <cstddef>
#include <cstdint>
#include <exception>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace talus::fuzz {

// One more input ended this way ("refused as text", "planned", ...).
void count(const std::string& outcome);
const std::map<std::string, long>& counts();

// The input is a failure: prints why, then traps.
[[noreturn]] void fail(const std::string& why);

// f(), with any exception escaping it a failure that names the step.
template <class F>
auto checked(const char* step, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::exception& e) {
    fail(std::string(step) + " threw " + e.what());
  } catch (...) {
    fail(std::string(step) + " threw a non-standard exception");
  }
}

// The bytes as text.
std::string as_text(const std::uint8_t* data, std::size_t size);

// The document, or nullopt (counted "refused as text") when the strict reader refuses the text
// (JsonTextError, the answer talusd and the worker give); any other exception is a failure.
std::optional<nlohmann::json> json_input(const std::string& text);

}  // namespace talus::fuzz
