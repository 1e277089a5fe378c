// The order in which a case's impact locations run when the campaign adds them adaptively
// (campaign spec `locations.adaptive`, README "Adaptive locations"): space-filling, so that the
// first n locations run are spread over the whole area whatever n the case stops at, and the
// bounce fraction of a prefix is a fair sample of the area rather than of one corner.
#pragma once
#include <vector>

namespace talus::orch {

struct Point2 {
  double x = 0, y = 0;
};

// The rank of each point (0 = runs first): greedy farthest point. First the point nearest the
// points' centroid, then each time the point whose distance to the nearest already ranked one
// is largest; ties go to the lower index. Deterministic; O(n^2) (n <= 10 000 locations).
std::vector<int> space_filling_ranks(const std::vector<Point2>& points);

}  // namespace talus::orch
