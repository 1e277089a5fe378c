// Calibration campaigns (schemas/calibration.schema.json, MODEL.md 5.8): quasi-static triaxial
// tests of one contact law, or of every combination of searched contact values, at several
// confining pressures. Validation (the schema, then the semantic checks and the engine's own
// checks on every expanded scene, each violation at the calibration's pointer), normalization
// (the scene schema fills the defaults of the blocks a calibration shares with a scene) and
// expansion.
//
// How a calibration maps onto the store's tables (no table of its own, no migration):
//   campaigns  a row of kind kKindCalibration (campaign.h), spec verbatim and normalized;
//   cases      one per search combination (one without `search`): case k takes the k-th of the
//              row-major product of the search lists, the parameters in name order (the
//              normalized object's order); radius_rm and thickness_rm are 0 (no boulder, no
//              layer) and the sample is "": a triaxial test compacts its own sample, so nothing
//              is shared between jobs, cached, or prepared ahead (no samples row);
//   jobs       one per (case, confining pressure), <campaign>-<case>-<pressure index>: its
//              location is the index of its sigma_3 in confining_pressures (also its claim rank:
//              every combination's first pressure runs before any second), x = y = 0, and its
//              scene is of kind triaxial (schemas/scene.schema.json).
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "campaign.h"

namespace talus::orch {

// Whether a POST /v1/campaigns body asks for a calibration ("kind": "calibration").
bool is_calibration(const json& spec);

// Every violation: schema first, then (when the schema accepted the spec) the semantic checks
// (distinct pressures and search values, a search needs a target, the job limit), then the
// engine's scene checks on every expanded scene mapped back (/triaxial/confining_pressure to
// /confining_pressures/i, a searched /contact/p to /search/p/j).
std::vector<Violation> calibration_violations(const json& spec, const Limits& limits);

// Validates (throws InvalidCampaign) and expands: a Plan of kind kKindCalibration, a case per
// combination and a location per confining pressure.
Plan plan_calibration(const json& spec, const Limits& limits);

// The number of search combinations of a normalized calibration (1 without search).
std::size_t calibration_combinations(const json& normalized);
// The searched values of combination k: {parameter: value}; {} without search.
json combination_values(const json& normalized, int k);
// The triaxial scene of combination k at confining pressure confining_pressures[pressure].
json calibration_scene(const json& normalized, int k, int pressure);

}  // namespace talus::orch
