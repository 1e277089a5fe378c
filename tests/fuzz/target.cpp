// The fuzz targets' outcomes, failures and JSON input (target.h).
#include "target.h"

#include <cstdio>

#include "common/json_text.h"

namespace talus::fuzz {

namespace {

std::map<std::string, long>& table() {
  static std::map<std::string, long> t;
  return t;
}

}  // namespace

void count(const std::string& outcome) { ++table()[outcome]; }
const std::map<std::string, long>& counts() { return table(); }

void fail(const std::string& why) {
  std::fprintf(stderr, "fuzz failure: %s\n", why.c_str());
  std::fflush(stderr);
  __builtin_trap();
}

std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

std::optional<nlohmann::json> json_input(const std::string& text) {
  try {
    return common::parse_json_text(text);
  } catch (const common::JsonTextError&) {
    count("refused as text");
    return std::nullopt;
  } catch (const std::exception& e) {
    fail(std::string("the strict JSON reader threw ") + e.what());
  }
}

}  // namespace talus::fuzz
