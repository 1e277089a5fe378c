// The files of a batch task (task_files.h).
#include "common/task_files.h"

#include "common/json_text.h"

namespace talus::common {

using nlohmann::json;

json task_line_json(const TaskLine& line) {
  return {{"job", line.job}, {"attempt", line.attempt}, {"scene", line.scene}};
}

std::optional<TaskLine> parse_task_line(const std::string& text, std::string* why) {
  json j;
  try {
    j = parse_json_text(text);
  } catch (const JsonTextError& e) {
    if (why) *why = std::string("not JSON: ") + e.what();
    return std::nullopt;
  }
  if (!j.is_object() || !j.contains("job") || !j["job"].is_string() || !j.contains("attempt") ||
      !j["attempt"].is_number_integer() || j["attempt"].get<int>() < 1 || !j.contains("scene") ||
      !j["scene"].is_object()) {
    if (why) *why = "expected {\"job\": string, \"attempt\": integer >= 1, \"scene\": object}";
    return std::nullopt;
  }
  return TaskLine{j["job"].get<std::string>(), j["attempt"].get<int>(), j["scene"]};
}

std::string attempt_wire_id(const std::string& job, int attempt) { return job + "#" + std::to_string(attempt); }
std::string task_answer_name(const std::string& job, int attempt) { return job + "." + std::to_string(attempt) + ".json"; }
std::string task_progress_name(const std::string& job, int attempt) {
  return job + "." + std::to_string(attempt) + ".progress";
}

}  // namespace talus::common
