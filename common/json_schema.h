// JSON Schema (draft-07) validation through valijson, with every violation reported by the JSON
// pointer of the offending field and a reason a person reads; and the schema's defaults filled
// into a document. Used by both sides of the worker protocol (scenes, messages) and by talusd
// (campaign specs).
#pragma once
#include <nlohmann/json.hpp>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::common {

// One reason a document is refused: where (a JSON pointer into the document, "" for the whole
// document) and why.
struct Violation {
  std::string pointer;
  std::string message;
};

// "pointer: message; pointer: message ..."
std::string violations_text(const std::vector<Violation>& violations);
// [{"pointer": ..., "message": ...}, ...]
nlohmann::json violations_json(const std::vector<Violation>& violations);

// A document refused with every violation found ("what: pointer: message; ...").
class Invalid : public std::invalid_argument {
 public:
  Invalid(const std::string& what, std::vector<Violation> violations);
  const std::vector<Violation>& violations() const { return violations_; }

 private:
  std::vector<Violation> violations_;
};

// A schema compiled once; validate() reports every violation, with the pointer of the offending
// field (unknown properties each by their own pointer) and a readable reason.
class JsonSchema {
 public:
  explicit JsonSchema(const std::string& text);
  ~JsonSchema();
  JsonSchema(const JsonSchema&) = delete;
  JsonSchema& operator=(const JsonSchema&) = delete;

  std::vector<Violation> validate(const nlohmann::json& document) const;
  const nlohmann::json& document() const { return schema_json_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  nlohmann::json schema_json_;
};

// The document with every default of the schema filled in (objects missing or partial).
nlohmann::json with_defaults(const nlohmann::json& document, const nlohmann::json& schema);

// "%g" of a number, the form of every number quoted in a violation's reason.
std::string short_number(double v);

}  // namespace talus::common
