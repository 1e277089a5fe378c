// A worker's input line read into a request (request.h).
#include "request.h"

#include "common/json_text.h"
#include "common/protocol.h"
#include "common/schemas.h"
#include "worker_channel.h"

namespace talus::app {

namespace {

using nlohmann::json;

Request refused(const json& job, protocol::ErrorCode code, const std::string& message,
                const std::vector<Violation>& violations = {}) {
  Request r;
  r.kind = Request::Kind::error;
  r.error = error_message(job, code, message, violations);
  return r;
}

Request refused(const json& job, const Violation& v) {
  return refused(job, protocol::ErrorCode::invalid_message, common::violations_text({v}), {v});
}

// A valid run message: its scene read, or the error that refuses it.
Request run(const json& msg) {
  Request r;
  r.job = msg["job"].get<std::string>();
  try {
    r.scene = parse_scene(msg["scene"]);
    r.kind = Request::Kind::run;
  } catch (const InvalidScene& e) {
    r.kind = Request::Kind::error;
    r.error = error_message(r.job, protocol::ErrorCode::invalid_scene, common::violations_text(e.violations()),
                            e.violations());
  } catch (const std::exception& e) {
    r.kind = Request::Kind::error;
    r.error = error_message(r.job, protocol::ErrorCode::internal, std::string("reading the scene: ") + e.what());
  }
  return r;
}

}  // namespace

Request read_request(const std::string& line) {
  if (line.find_first_not_of(" \t\r") == std::string::npos) return {};  // blank lines are no messages
  json msg;
  try {
    msg = common::parse_json_text(line);
  } catch (const common::JsonTextError& e) {
    return refused(nullptr, protocol::ErrorCode::invalid_message, std::string("not JSON: ") + e.what());
  }
  if (!msg.is_object())
    return refused(nullptr, protocol::ErrorCode::invalid_message, "a message must be a JSON object",
                   {{"", "must be an object"}});
  const json job = msg.contains("job") && msg["job"].is_string() ? msg["job"] : json(nullptr);
  if (!msg.contains("type") || !msg["type"].is_string())
    return refused(job, {"/type", msg.contains("type") ? "must be a string" : "is required"});
  const std::string type = msg["type"].get<std::string>();
  if (type != protocol::kRun && type != protocol::kCancel && type != protocol::kShutdown)
    return refused(job, {"/type", "unknown message type '" + type + "' (a worker accepts run, cancel and shutdown)"});
  if (const std::vector<Violation> v = common::message_schema(type)->validate(msg); !v.empty())
    return refused(job, protocol::ErrorCode::invalid_message, type + " message: " + common::violations_text(v), v);
  if (type == protocol::kRun) return run(msg);
  Request r;
  r.kind = type == protocol::kShutdown ? Request::Kind::shutdown : Request::Kind::cancel;
  if (r.kind == Request::Kind::cancel) r.job = msg["job"].get<std::string>();
  return r;
}

}  // namespace talus::app
