// JSON Pointers (RFC 6901) over nlohmann::json: escaping one token, splitting a pointer into its
// tokens, and looking a value up without exceptions.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace talus::common {

// "a/b~c" -> "a~1b~0c"
std::string escape_token(const std::string& token);
// "/a/b~1c" -> {"a", "b/c"}; "" -> {}
std::vector<std::string> split_pointer(const std::string& pointer);
// The value at a pointer, or nullptr (missing key, index out of range, wrong type on the way).
const nlohmann::json* lookup(const nlohmann::json& document, const std::string& pointer);
// `pointer` names `prefix` itself or something inside it.
bool within(const std::string& pointer, const std::string& prefix);

}  // namespace talus::common
