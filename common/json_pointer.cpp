#include "common/json_pointer.h"

namespace talus::common {

std::string escape_token(const std::string& t) {
  std::string s;
  for (char c : t) {
    if (c == '~') s += "~0";
    else if (c == '/') s += "~1";
    else s += c;
  }
  return s;
}

std::vector<std::string> split_pointer(const std::string& p) {
  std::vector<std::string> tokens;
  if (p.empty()) return tokens;
  std::string cur;
  for (std::size_t i = 1; i <= p.size(); ++i) {
    if (i == p.size() || p[i] == '/') {
      std::string t;
      for (std::size_t k = 0; k < cur.size(); ++k) {
        if (cur[k] == '~' && k + 1 < cur.size()) {
          t += cur[k + 1] == '1' ? '/' : '~';
          ++k;
        } else {
          t += cur[k];
        }
      }
      tokens.push_back(t);
      cur.clear();
    } else {
      cur += p[i];
    }
  }
  return tokens;
}

const nlohmann::json* lookup(const nlohmann::json& doc, const std::string& pointer) {
  const nlohmann::json* node = &doc;
  for (const std::string& t : split_pointer(pointer)) {
    if (node->is_object()) {
      auto it = node->find(t);
      if (it == node->end()) return nullptr;
      node = &*it;
    } else if (node->is_array()) {
      if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
        return nullptr;
      const std::size_t i = std::stoul(t);
      if (i >= node->size()) return nullptr;
      node = &(*node)[i];
    } else {
      return nullptr;
    }
  }
  return node;
}

bool within(const std::string& pointer, const std::string& prefix) {
  return pointer == prefix || pointer.compare(0, prefix.size() + 1, prefix + "/") == 0;
}

}  // namespace talus::common
