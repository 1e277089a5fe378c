// The bouncing occurrence diagram (MODEL.md 5.3) as SVG.
#pragma once
#include <string>

#include "aggregate.h"

namespace talus::api {

// A readable bouncing occurrence diagram: R_b/R_m on x, H/R_m on y, one mark per case (bounce,
// no bounce, no result yet; partial cases drawn lighter; a verdict that is not significant at
// d.confidence hatched with a "?", its interval in the tooltip), the regime boundary, the
// criteria in the title and the incomplete cases listed under it.
std::string diagram_svg(const orch::Diagram& d, const std::string& campaign_id, const std::string& name);

// Text safe inside an XML element or attribute (control characters other than tab and newline
// become spaces).
std::string xml_escape(const std::string& s);

}  // namespace talus::api
