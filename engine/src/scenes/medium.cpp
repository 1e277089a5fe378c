// The radius law's moments (medium.h).
#include "scenes/medium.h"

#include "common/grain_count.h"

namespace talus {

double Medium::mean_r2() const { return common::mean_r2(mean_radius, radius_spread); }
double Medium::mean_r3() const { return common::mean_r3(mean_radius, radius_spread); }

}  // namespace talus
