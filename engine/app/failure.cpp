// The engine's exceptions as protocol error codes (failure.h).
#include "failure.h"

#include <cstdio>
#include <stdexcept>

#include "common/file_replace.h"
#include "scenes/impact.h"
#include "stability.h"
#include "validity.h"

namespace talus::app {

Failure current_failure() {
  using protocol::ErrorCode;
  try {
    throw;
  } catch (const Cancelled& e) {
    return {ErrorCode::cancelled, e.what()};
  } catch (const Unstable& e) {
    return {ErrorCode::unstable, e.what()};
  } catch (const OutsideValidity& e) {
    return {ErrorCode::outside_validity, e.what()};
  } catch (const std::invalid_argument& e) {
    return {ErrorCode::invalid_scene, e.what()};
  } catch (const std::exception& e) {
    return {ErrorCode::internal, e.what()};
  } catch (...) {
    return {ErrorCode::internal, "unknown exception"};
  }
}

int report_failure(const Failure& f) {
  std::fprintf(stderr, "error %s: %s\n", protocol::name(f.code), f.message.c_str());
  return protocol::exit_status(f.code);
}

bool write_output(const char* command, const std::string& path, const std::string& text) {
  if (common::replace_file(path, text, false)) return true;
  std::fprintf(stderr, "talus-engine %s: cannot write %s\n", command, path.c_str());
  return false;
}

}  // namespace talus::app
