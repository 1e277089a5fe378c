// A line talusd sends a worker (worker.h, schemas/messages/), read into what the worker does
// with it: nothing (a blank line), an `error` to send back, or a request (run a job's scene,
// cancel a job, shut down). The strict JSON reader, the message's schema, then a run's scene
// through the engine's scene checks; no I/O, so that the worker and its fuzz target
// (tests/fuzz/fuzz_worker_message.cpp) run the same code.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "scene.h"

namespace talus::app {

struct Request {
  enum class Kind { blank, error, run, cancel, shutdown };
  Kind kind = Kind::blank;
  // run, cancel: the job. error: the job of the run whose scene could not be read (invalid_scene,
  // or internal for an exception of the scene parser), "" for any other error; such a run reached
  // the worker, so its `received` progress goes out first, as a run's.
  std::string job;
  Scene scene;           // run
  nlohmann::json error;  // error: the `error` message (invalid_message, invalid_scene or internal)
};

Request read_request(const std::string& line);

}  // namespace talus::app
