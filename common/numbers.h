// How numbers leave Talus as text. One convention for every output: a non-finite value is
// "no value" -- null in JSON, an empty field in CSV -- never "nan" or "inf".
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace talus::common {

// The number, or null when it is not finite.
nlohmann::json json_number(double v);
// "%.10g", or "" when not finite.
std::string csv_number(double v);
// The fields joined by commas, then a newline (fields are numbers and plain names: no quoting).
std::string csv_line(const std::vector<std::string>& fields);

}  // namespace talus::common
