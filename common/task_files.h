// The files of a batch task (a Slurm job array's task runs `talus-engine task`, engine/app/task.h;
// talusd's Slurm backend writes the manifest and reads the answers, orchestrator/slurm_backend.h):
// their names and the manifest line, in one place for both sides.
//
//   <array>/manifest.jsonl     line i: {"job": ID, "attempt": N, "scene": {...}} for task i
//   <answers>/<job>.<N>.json   the worker protocol's `result` or `error` message for "<job>#<N>"
//                              (written atomically, once)
//   <answers>/<job>.<N>.progress  the latest `progress` message (rewritten while it runs)
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace talus::common {

// How often a running task rewrites its progress file [s]. talusd's hang rule for a task (no new
// progress within its progress timeout) needs a timeout well above it: it takes at least
// kTaskProgressTimeoutFloor.
inline constexpr double kTaskProgressEvery = 5;
inline constexpr double kTaskProgressTimeoutFloor = 3 * kTaskProgressEvery;

struct TaskLine {
  std::string job;
  int attempt = 0;
  nlohmann::json scene;
};

nlohmann::json task_line_json(const TaskLine& line);
// nullopt when the line is not a task line (the reason in `why`).
std::optional<TaskLine> parse_task_line(const std::string& text, std::string* why);

// "<job>#<attempt>": the job field of the messages about one attempt (as over a worker's pipe).
std::string attempt_wire_id(const std::string& job, int attempt);
std::string task_answer_name(const std::string& job, int attempt);    // "<job>.<attempt>.json"
std::string task_progress_name(const std::string& job, int attempt);  // "<job>.<attempt>.progress"

}  // namespace talus::common
