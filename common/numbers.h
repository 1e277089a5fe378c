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
// The fields joined by commas, then a newline (fields come already formatted: csv_field quotes).
std::string csv_line(const std::vector<std::string>& fields);
// A text field as RFC 4180 wants it: quoted (quotes doubled) when it holds a comma, a quote or a
// line break, else as it is.
std::string csv_field(const std::string& s);
// A JSON scalar as a field: numbers by csv_number, booleans as true/false, strings by csv_field,
// anything else (null) empty.
std::string csv_json(const nlohmann::json& v);

}  // namespace talus::common
