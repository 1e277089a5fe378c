// The store's clock and the campaign state derived from its job counts (records.h).
#include "records.h"

#include <chrono>

namespace talus::orch {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string CampaignRow::state() const {
  if (cancelled) return "cancelled";
  if (counts.pending() == 0) return "completed";
  if (counts.running > 0 || counts.done + counts.failed > 0) return "running";
  return "queued";
}

}  // namespace talus::orch
