// JSON text read strictly (json_text.h).
#include "json_text.h"

#include <set>
#include <vector>

#include "json_pointer.h"

namespace talus::common {

namespace {

// Where the parser is: one frame per open object (its keys so far, the key being read) or
// array (the index of the element being read).
struct Frame {
  bool object = true;
  std::set<std::string> keys;
  std::string key;
  long index = -1;
};

std::string pointer_of(const std::vector<Frame>& path) {
  std::string out;
  for (std::size_t i = 0; i + 1 < path.size(); ++i)  // the innermost frame is the object itself
    out += "/" + (path[i].object ? escape_token(path[i].key) : std::to_string(path[i].index));
  return out.empty() ? "/" : out;
}

}  // namespace

nlohmann::json parse_json_text(std::string_view text) {
  using nlohmann::json;
  std::vector<Frame> path;
  std::string duplicate;
  // An element begins in the innermost array: its index moves on.
  auto element = [&path] {
    if (!path.empty() && !path.back().object) ++path.back().index;
  };
  const json::parser_callback_t check = [&](int depth, json::parse_event_t event, json& parsed) {
    // depth: the containers around this one (0 for the outermost).
    const bool opens = event == json::parse_event_t::object_start || event == json::parse_event_t::array_start;
    if (opens && depth >= kMaxJsonDepth)
      throw JsonTextError("nested deeper than " + std::to_string(kMaxJsonDepth) + " levels", 0);
    switch (event) {
      case json::parse_event_t::object_start:
        element();
        path.push_back({});
        break;
      case json::parse_event_t::array_start:
        element();
        path.push_back({false, {}, {}, -1});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!path.empty()) path.pop_back();
        break;
      case json::parse_event_t::key: {
        Frame& f = path.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second && duplicate.empty())
          duplicate = "duplicate key \"" + f.key + "\" in " + pointer_of(path);
        break;
      }
      case json::parse_event_t::value:
        if (!path.empty() && !path.back().object) ++path.back().index;
        break;
    }
    return true;
  };
  json doc;
  try {
    doc = json::parse(text.begin(), text.end(), check);
  } catch (const json::parse_error& e) {
    throw JsonTextError(e.what(), e.byte);
  } catch (const json::exception& e) {  // out_of_range: a number beyond the doubles
    throw JsonTextError(e.what(), 0);
  }
  if (!duplicate.empty()) throw JsonTextError(duplicate, 0);
  return doc;
}

}  // namespace talus::common
