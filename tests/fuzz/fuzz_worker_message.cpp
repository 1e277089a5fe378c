// Fuzz target: what a worker reads from talusd, and what a batch task reads from its manifest.
// The input is the worker's stdin: split into lines by the worker's LineReader (fed in chunks
// whose size the first byte picks; its line limit the worker's, or a small one for an input of
// odd length), each line read by read_request (engine/app/request.h). Every line ends in exactly
// one of: blank, an `error` message (valid against its schema, code invalid_message or
// invalid_scene: `internal` would be an exception inside the engine's scene parser), run (a job
// and its parsed scene), cancel (a job), shutdown. Each line is also read as a Slurm task's
// manifest line (common/task_files.h): refused with a reason, or a task whose line reads back the
// same, its scene then parsed as the task would (InvalidScene is the refusal).
#include <algorithm>
#include <vector>

#include "common/protocol.h"
#include "common/schemas.h"
#include "common/task_files.h"
#include "request.h"
#include "target.h"
#include "worker_channel.h"

using namespace talus;
using nlohmann::json;

namespace {

// The LineReader's limit: the worker's (16 MiB, beyond any input here), or a small one that
// mutated inputs reach.
constexpr std::size_t kLongLine = 16u << 20, kShortLine = 4096;

void check_error(const app::Request& r) {
  const auto v = common::message_schema(protocol::kError)->validate(r.error);
  if (!v.empty()) fuzz::fail("an error message outside its schema: " + common::violations_text(v) + ": " + r.error.dump());
  const std::string code = r.error["code"].get<std::string>();
  if (code == protocol::name(protocol::ErrorCode::invalid_scene)) {
    if (r.job.empty() || r.error["job"] != r.job) fuzz::fail("an invalid_scene error without its run's job: " + r.error.dump());
  } else if (code != protocol::name(protocol::ErrorCode::invalid_message) || !r.job.empty()) {
    fuzz::fail("a line answered with " + r.error.dump());
  }
  fuzz::count("error " + code);
}

// The kind of request the line is.
app::Request::Kind check_request(const std::string& line) {
  const app::Request r = fuzz::checked("read_request", [&] { return app::read_request(line); });
  switch (r.kind) {
    case app::Request::Kind::blank:
      if (line.find_first_not_of(" \t\r") != std::string::npos) fuzz::fail("a line with text read as blank");
      fuzz::count("blank");
      break;
    case app::Request::Kind::error: check_error(r); break;
    case app::Request::Kind::run:
    case app::Request::Kind::cancel:
      if (r.job.empty()) fuzz::fail("a run or cancel without a job");
      fuzz::count(r.kind == app::Request::Kind::run ? "run" : "cancel");
      break;
    case app::Request::Kind::shutdown: fuzz::count("shutdown"); break;
  }
  return r.kind;
}

void check_task_line(const std::string& line) {
  std::string why;
  const auto task = fuzz::checked("parse_task_line", [&] { return common::parse_task_line(line, &why); });
  if (!task) {
    if (why.empty()) fuzz::fail("a task line refused without a reason");
    fuzz::count("task line refused");
    return;
  }
  const std::string written = fuzz::checked("task_line_json", [&] { return common::task_line_json(*task).dump(); });
  const auto again = common::parse_task_line(written, nullptr);
  if (!again || again->job != task->job || again->attempt != task->attempt || again->scene != task->scene)
    fuzz::fail("a task line does not read back the same: " + written);
  try {
    app::parse_scene(task->scene);
    fuzz::count("task line");
  } catch (const app::InvalidScene&) {
    fuzz::count("task line, invalid scene");
  } catch (const std::exception& e) {
    fuzz::fail(std::string("parse_scene of a task line threw ") + e.what());
  }
}

// The lines split at newlines, the last one unterminated.
std::vector<std::string> split(const std::string& bytes) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t nl; (nl = bytes.find('\n', start)) != std::string::npos; start = nl + 1)
    out.push_back(bytes.substr(start, nl - start));
  if (start < bytes.size()) out.push_back(bytes.substr(start));
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = fuzz::as_text(data, size);
  const std::size_t chunk = size > 0 ? 1 + data[0] * 64u : 1;
  const std::size_t max_line = size % 2 ? kShortLine : kLongLine;
  app::LineReader reader(max_line);
  std::vector<std::string> lines;
  bool served = true;  // false after a shutdown: the worker serves nothing more
  auto serve = [&](std::string line) {
    served = check_request(line) != app::Request::Kind::shutdown;
    check_task_line(line);
    lines.push_back(std::move(line));
    return served;
  };
  for (std::size_t at = 0; at < input.size() && served; at += chunk)
    reader.feed(std::string_view(input).substr(at, chunk), serve, [] { fuzz::count("line too long"); });
  if (served)
    if (auto last = reader.finish()) serve(std::move(*last));
  // The lines served are the input's, in order, none left out that fits the limit.
  std::size_t k = 0;
  for (const std::string& expected : split(input)) {
    if (k == lines.size()) break;
    if (lines[k] == expected) ++k;
    else if (expected.size() <= max_line) fuzz::fail("the line reader lost or changed a line of " +
                                                     std::to_string(expected.size()) + " bytes");
  }
  if (k != lines.size()) fuzz::fail("the line reader served a line that is not the input's");
  return 0;
}
