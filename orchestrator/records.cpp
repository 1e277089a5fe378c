// The store's clock and the campaign state derived from its job counts (records.h).
#include "records.h"

#include <chrono>

namespace talus::orch {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string CampaignRow::state() const {
  if (cancelled) return kCampaignStates[3];
  if (piloting()) return kCampaignStates[4];
  if (counts.pending() == 0) return kCampaignStates[2];
  if (counts.running > 0 || counts.done + counts.failed > 0) return kCampaignStates[1];
  return kCampaignStates[0];
}

}  // namespace talus::orch
