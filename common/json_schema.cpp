// GCC 12 reports false -Wrestrict positives in std::string code inlined from valijson's headers
// (GCC bug 105329): silenced for the whole project in CMakeLists.txt.
#include "common/json_schema.h"

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include <cstdio>
#include <set>

#include "common/json_pointer.h"

namespace talus::common {

using nlohmann::json;

std::string short_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string violations_text(const std::vector<Violation>& violations) {
  std::string s;
  for (const Violation& v : violations) {
    if (!s.empty()) s += "; ";
    s += (v.pointer.empty() ? std::string("(document)") : v.pointer) + ": " + v.message;
  }
  return s;
}

json violations_json(const std::vector<Violation>& violations) {
  json a = json::array();
  for (const Violation& v : violations) a.push_back({{"pointer", v.pointer}, {"message", v.message}});
  return a;
}

Invalid::Invalid(const std::string& what, std::vector<Violation> violations)
    : std::invalid_argument(what + ": " + violations_text(violations)), violations_(std::move(violations)) {}

json with_defaults(const json& document, const json& schema) {
  json out = document;
  if (!out.is_object() || !schema.is_object()) return out;
  auto props = schema.find("properties");
  if (props == schema.end() || !props->is_object()) return out;
  for (auto it = props->begin(); it != props->end(); ++it) {
    const json& sub = it.value();
    if (!out.contains(it.key())) {
      if (sub.contains("default")) out[it.key()] = sub["default"];
      else continue;
    }
    if (out[it.key()].is_object() && sub.contains("properties"))
      out[it.key()] = with_defaults(out[it.key()], sub);
  }
  return out;
}

namespace {

// Follows a local "$ref": "#/..." of the schema.
const json* resolve(const json& root, const json* node) {
  for (int depth = 0; node && depth < 8; ++depth) {
    if (!node->is_object()) return node;
    auto it = node->find("$ref");
    if (it == node->end() || !it->is_string()) return node;
    const std::string ref = it->get<std::string>();
    if (ref.rfind("#", 0) != 0) return node;
    node = lookup(root, ref.substr(1));
  }
  return node;
}

// The subschema that applies at a document pointer, following properties / items /
// additionalProperties only (enough for readable messages).
const json* schema_at(const json& root, const std::string& pointer) {
  const json* node = resolve(root, &root);
  for (const std::string& t : split_pointer(pointer)) {
    if (!node || !node->is_object()) return nullptr;
    const json* next = nullptr;
    if (auto p = node->find("properties"); p != node->end() && p->is_object()) {
      if (auto q = p->find(t); q != p->end()) next = &*q;
    }
    if (!next) {
      if (auto i = node->find("items"); i != node->end() && i->is_object()) next = &*i;
    }
    if (!next) {
      if (auto a = node->find("additionalProperties"); a != node->end() && a->is_object())
        next = &*a;
    }
    node = resolve(root, next);
  }
  return node;
}

std::string type_phrase(const json& type) {
  auto one = [](const std::string& t) {
    if (t == "integer") return std::string("an integer");
    if (t == "object" || t == "array") return "an " + t;
    if (t == "null") return std::string("null");
    return "a " + t;
  };
  if (type.is_string()) return one(type.get<std::string>());
  std::string s;
  if (type.is_array())
    for (const json& t : type) {
      if (!t.is_string()) continue;
      if (!s.empty()) s += " or ";
      s += one(t.get<std::string>());
    }
  return s.empty() ? "of another type" : s;
}

std::string value_text(const json& v) {
  if (v.is_number()) return short_number(v.get<double>());
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// Unknown properties of objects whose schema says additionalProperties: false, every one of
// them (valijson reports only the first per object).
void unknown_properties(const json& root, const json* schema, const json& doc,
                        const std::string& pointer, std::vector<Violation>& out,
                        std::set<std::string>& objects) {
  schema = resolve(root, schema);
  if (!schema || !schema->is_object()) return;
  if (doc.is_object()) {
    const json* props = nullptr;
    if (auto p = schema->find("properties"); p != schema->end() && p->is_object()) props = &*p;
    auto a = schema->find("additionalProperties");
    const bool closed = a != schema->end() && a->is_boolean() && !a->get<bool>();
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      const std::string child = pointer + "/" + escape_token(it.key());
      if (props && props->contains(it.key())) {
        unknown_properties(root, &(*props)[it.key()], it.value(), child, out, objects);
      } else if (closed) {
        std::string allowed;
        if (props)
          for (auto k = props->begin(); k != props->end(); ++k)
            allowed += (allowed.empty() ? "" : ", ") + k.key();
        out.push_back({child, "unknown property" + (allowed.empty() ? std::string()
                                                                    : " (allowed: " + allowed + ")")});
        objects.insert(pointer);
      }
    }
  } else if (doc.is_array()) {
    auto i = schema->find("items");
    if (i == schema->end() || !i->is_object()) return;
    for (std::size_t k = 0; k < doc.size(); ++k)
      unknown_properties(root, &*i, doc[k], pointer + "/" + std::to_string(k), out, objects);
  }
}

// Arrays longer than their schema's maxItems, found walking the document with its schema
// (properties, items, local $refs), each reported by its pointer. Linear in the document: run
// before valijson, whose uniqueItems compares every pair of items (60 000 grid values took 26 s
// of CPU before their maxItems was reported).
void oversized_arrays(const json& root, const json* schema, const json& doc, const std::string& pointer,
                      std::vector<Violation>& out) {
  schema = resolve(root, schema);
  if (!schema || !schema->is_object()) return;
  if (doc.is_object()) {
    auto props = schema->find("properties");
    if (props == schema->end() || !props->is_object()) return;
    for (auto it = doc.begin(); it != doc.end(); ++it)
      if (auto p = props->find(it.key()); p != props->end())
        oversized_arrays(root, &*p, it.value(), pointer + "/" + escape_token(it.key()), out);
  } else if (doc.is_array()) {
    if (auto m = schema->find("maxItems"); m != schema->end() && m->is_number_unsigned() &&
                                           doc.size() > m->get<std::size_t>()) {
      out.push_back({pointer, std::to_string(doc.size()) + " items, more than the limit of " +
                                  std::to_string(m->get<std::size_t>())});
      return;
    }
    auto i = schema->find("items");
    if (i == schema->end() || !i->is_object()) return;
    for (std::size_t k = 0; k < doc.size(); ++k)
      oversized_arrays(root, &*i, doc[k], pointer + "/" + std::to_string(k), out);
  }
}

// valijson's description -> a reason a person reads; "" drops the error (it only repeats that a
// child failed, and the child's own error is reported).
std::string readable(const std::string& d, const json* schema) {
  static const char* const propagation[] = {
      "Failed to validate against schema associated with property name",
      "Failed to validate item #",
      "Failed to validate against additional properties schema",
      "Failed to validate against a conditional schema",
      "Failed to validate against child schema",
      "Failed to validate against any schemas allowed by anyOf",
      "Failed to validate against any child schemas allowed by oneOf",
      "Failed to validate against schema associated with pattern",
      "Failed to validate against dependent schema",
  };
  for (const char* p : propagation)
    if (starts_with(d, p)) return "";
  const json empty = json::object();
  const json& s = schema && schema->is_object() ? *schema : empty;
  auto num = [&](const char* key) {
    auto it = s.find(key);
    return it != s.end() && it->is_number() ? short_number(it->get<double>()) : std::string("?");
  };
  if (starts_with(d, "Value type not permitted"))
    return "must be " + type_phrase(s.value("type", json()));
  if (starts_with(d, "Failed to match against any enum values")) {
    std::string vals;
    if (auto e = s.find("enum"); e != s.end() && e->is_array())
      for (const json& v : *e) vals += (vals.empty() ? "" : ", ") + value_text(v);
    return "must be one of " + vals;
  }
  if (starts_with(d, "Failed to match expected value set by 'const'"))
    return "must be " + (s.contains("const") ? value_text(s["const"]) : std::string("a fixed value"));
  if (starts_with(d, "Expected number greater than or equal to")) return "must be >= " + num("minimum");
  if (starts_with(d, "Expected number greater than")) return "must be > " + num("exclusiveMinimum");
  if (starts_with(d, "Expected number less than or equal to")) return "must be <= " + num("maximum");
  if (starts_with(d, "Expected number less than")) return "must be < " + num("exclusiveMaximum");
  if (starts_with(d, "Target should not validate against schema specified in 'not'")) {
    auto n = s.find("not");
    if (n != s.end() && n->is_object() && n->contains("required") && (*n)["required"].is_array()) {
      std::string keys;
      for (const json& k : (*n)["required"]) keys += (keys.empty() ? "" : " and ") + value_text(k);
      return keys + " exclude each other: give one of them";
    }
    return "matches a forbidden combination";
  }
  if (starts_with(d, "Array should contain no fewer than") ||
      starts_with(d, "Array should contain no more than")) {
    if (s.contains("minItems") && s.contains("maxItems") && s["minItems"] == s["maxItems"])
      return "must have exactly " + s["minItems"].dump() + " items";
  }
  return d;
}

}  // namespace

// --- JsonSchema --------------------------------------------------------------------------------

struct JsonSchema::Impl {
  valijson::Schema schema;
};

JsonSchema::JsonSchema(const std::string& text)
    : impl_(std::make_unique<Impl>()), schema_json_(json::parse(text)) {
  valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
  valijson::adapters::NlohmannJsonAdapter adapter(schema_json_);
  parser.populateSchema(adapter, impl_->schema);
}

JsonSchema::~JsonSchema() = default;

std::vector<Violation> JsonSchema::validate(const json& document) const {
  // Sizes first: an oversized array is the whole answer (the rest would cost its square).
  std::vector<Violation> oversized;
  oversized_arrays(schema_json_, &schema_json_, document, "", oversized);
  if (!oversized.empty()) return oversized;
  valijson::Validator validator(valijson::Validator::kStrongTypes);
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(document);
  if (validator.validate(impl_->schema, target, &results)) return {};

  std::vector<Violation> unknown;
  std::set<std::string> objects_with_unknown;
  unknown_properties(schema_json_, &schema_json_, document, "", unknown, objects_with_unknown);

  std::vector<Violation> out;
  std::set<std::pair<std::string, std::string>> seen;
  auto add = [&](Violation v) {
    if (seen.insert({v.pointer, v.message}).second) out.push_back(std::move(v));
  };
  valijson::ValidationResults::Error e;
  while (results.popError(e)) {
    std::string pointer;
    for (std::size_t i = 1; i < e.context.size(); ++i) {
      std::string t = e.context[i];
      if (t.size() >= 2 && t.front() == '[' && t.back() == ']') t = t.substr(1, t.size() - 2);
      pointer += '/';
      pointer += escape_token(t);
    }
    const std::string& d = e.description;
    if (starts_with(d, "Object contains a property that could not be validated")) {
      if (objects_with_unknown.count(pointer)) continue;  // listed in full below
      const auto q1 = d.find('\''), q2 = d.rfind('\'');
      if (q1 != std::string::npos && q2 > q1)
        add({pointer + "/" + escape_token(d.substr(q1 + 1, q2 - q1 - 1)), "unknown property"});
      else
        add({pointer, d});
      continue;
    }
    if (starts_with(d, "Missing required property '")) {
      const auto q1 = d.find('\''), q2 = d.rfind('\'');
      add({pointer + "/" + escape_token(d.substr(q1 + 1, q2 - q1 - 1)), "is required"});
      continue;
    }
    std::string reason = readable(d, schema_at(schema_json_, pointer));
    if (reason.empty()) continue;
    if (const json* v = lookup(document, pointer); v && !v->is_object() && !v->is_array())
      reason += " (got " + value_text(*v) + ")";
    add({pointer, reason});
  }
  for (Violation& v : unknown) add(std::move(v));
  if (out.empty()) out.push_back({"", "does not match the schema"});
  return out;
}

}  // namespace talus::common
