// The model's validity limits as the engine meets them (common/validity.h names them): a run
// whose numerics are sound but whose state the model no longer describes. Kept apart from
// Unstable (stability.h), a numerical blow-up.
#pragma once
#include <stdexcept>
#include <string>

#include "common/validity.h"

namespace talus {

// Thrown by the step loop when an overlap goes beyond Settings::max_overlap of the smaller
// radius while the step is within the critical step (world.cpp): protocol code
// outside_validity. The message is common::outside_validity_message(limit, ...): it names the
// limit, by how much it was exceeded and when.
class OutsideValidity : public std::runtime_error {
 public:
  OutsideValidity(const std::string& limit, const std::string& detail)
      : std::runtime_error(common::outside_validity_message(limit, detail)), limit_(limit) {}
  static constexpr const char* code = "outside_validity";
  const std::string& limit() const { return limit_; }

 private:
  std::string limit_;
};

}  // namespace talus
