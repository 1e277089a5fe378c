// The CSV table writer and the tables talusd answers with (csv.h).
#include "csv.h"

#include "calibration_report.h"
#include "common/numbers.h"
#include "common/validity.h"
#include "views.h"

namespace talus::api {

using nlohmann::json;

namespace {

std::string cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number()) return common::csv_number(v.get<double>());
  return common::csv_field(v.is_string() ? v.get<std::string>() : v.dump());
}

// The names of the limits a row's validity {ok, flags} breaks, ';'-separated.
std::string flag_names(const json& validity) {
  std::string flags;
  if (validity.is_object())
    for (const json& f : validity["flags"]) flags += (flags.empty() ? "" : ";") + f["name"].get<std::string>();
  return flags;
}

}  // namespace

std::string csv_table(const std::vector<std::string>& columns, const json& rows) {
  std::string out = common::csv_line(columns);
  for (const json& row : rows) {
    std::vector<std::string> fields;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (row.is_array()) fields.push_back(i < row.size() ? cell(row[i]) : "");
      else fields.push_back(row.contains(columns[i]) ? cell(row[columns[i]]) : "");
    }
    out += common::csv_line(fields);
  }
  return out;
}

std::string diagram_csv(const orch::Diagram& d) {
  const json cases = orch::diagram_json(d)["cases"];
  json rows = json::array();
  for (json row : cases) {
    row["alpha_cri"] = d.criteria.alpha_cri;
    row["p_cri"] = d.criteria.p_cri;
    rows.push_back(row);
  }
  std::vector<std::string> columns = {"case",     "radius_rm", "thickness_rm", "locations", "n", "bounced",
                                      "fraction", "verdict",   "complete",     "decided"};
  // How sure the verdict is, beside it.
  const std::vector<std::string> confidence = {"level", "looks", "look_level", "low", "high"};
  for (const std::string& name : confidence) columns.push_back("confidence_" + name);
  columns.insert(columns.end(), {"significant", "failed", "pending", "outside_validity"});
  for (const std::string& limit : common::validity_limits()) columns.push_back("outside_validity_" + limit);
  columns.insert(columns.end(), {"alpha_cri", "p_cri"});
  for (json& row : rows) {
    const json counts = row["outside_validity"];
    row["outside_validity"] = counts["jobs"];
    for (const std::string& limit : common::validity_limits())
      row["outside_validity_" + limit] = counts["by_limit"][limit];
    for (const std::string& name : confidence) row["confidence_" + name] = row["confidence"][name];
    row["significant"] = row["confidence"]["significant"];
  }
  return csv_table(columns, rows);
}

std::string cases_csv(const json& case_rows) {
  std::vector<std::string> columns = {"case",    "radius_rm", "thickness_rm", "locations", "done",    "failed",
                                      "pending", "bounced",   "fraction",     "verdict",   "complete"};
  for (const char* name : kCaseMetrics) {
    columns.push_back(std::string(name) + "_mean");
    columns.push_back(std::string(name) + "_s");
  }
  columns.push_back("rebounded");
  const std::vector<std::string> restitution = {"n", "mean", "s", "low", "high"};
  for (const char* name : orch::kRestitutionMetrics)
    for (const std::string& field : restitution) columns.push_back(std::string(name) + "_" + field);
  json flat = json::array();
  for (json r : case_rows) {
    for (const char* name : kCaseMetrics) {
      r[std::string(name) + "_mean"] = r["metrics"][name]["mean"];
      r[std::string(name) + "_s"] = r["metrics"][name]["s"];
    }
    r["rebounded"] = r["restitution"]["rebounded"];
    for (const char* name : orch::kRestitutionMetrics)
      for (const std::string& field : restitution)
        r[std::string(name) + "_" + field] = r["restitution"][name][field];
    flat.push_back(r);
  }
  return csv_table(columns, flat);
}

std::string locations_csv(const json& location_rows) {
  const std::vector<std::string> columns = {
      "location", "x",          "y",          "id",         "state", "attempts", "bounced", "t_prime", "min_window_force",
      "weight", "max_f_boul", "rebound_velocity", "max_penetration", "final_penetration", "impact_duration", "error_code",
      "validity_flags"};
  json flat = json::array();
  for (json r : location_rows) {
    r["error_code"] = r["error"].is_object() ? r["error"]["code"] : json(nullptr);
    r["validity_flags"] = flag_names(r["validity"]);
    flat.push_back(r);
  }
  return csv_table(columns, flat);
}

std::string calibration_csv(const json& report) {
  std::vector<std::string> columns = {"combination"};
  std::vector<std::string> searched;
  if (report["search"].is_object())
    for (const auto& [name, _] : report["search"].items()) searched.push_back(name);
  columns.insert(columns.end(), searched.begin(), searched.end());
  columns.insert(columns.end(), {"sigma_3", "job", "state", "error_code"});
  for (const char* name : orch::kTestMetrics) columns.push_back(name);
  columns.insert(columns.end(), {"validity_flags", "in_envelope", "excluded"});
  const std::vector<std::string> envelope = {"circles", "friction_deg_origin", "friction_deg", "cohesion", "r2"};
  for (const std::string& name : envelope) columns.push_back("envelope_" + name);
  columns.insert(columns.end(), {"difference_deg", "verdict", "chosen"});
  json rows = json::array();
  for (const json& c : report["combinations"])
    for (json t : c["tests"]) {
      t["combination"] = c["index"];
      for (const std::string& name : searched) t[name] = c["values"][name];
      t["error_code"] = t["error"].is_object() ? t["error"]["code"] : json(nullptr);
      t["validity_flags"] = flag_names(t["validity"]);
      for (const std::string& name : envelope)
        t["envelope_" + name] = c["envelope"].is_object() ? c["envelope"][name] : json(nullptr);
      t["difference_deg"] = c["difference_deg"];
      t["verdict"] = c["verdict"]["result"];
      t["chosen"] = report["chosen"].is_object() && report["chosen"]["combination"] == c["index"];
      rows.push_back(t);
    }
  return csv_table(columns, rows);
}

std::string series_csv(const json& series) {
  return csv_table(series["columns"].get<std::vector<std::string>>(), series["rows"]);
}

std::string energy_propagation_csv(const json& ep) {
  static const std::vector<std::string> part_columns = {"crown", "part", "r_in", "r_out", "too_small"};
  std::vector<std::string> columns = {"t"};
  columns.insert(columns.end(), part_columns.begin(), part_columns.end());
  const auto values = ep["columns"].get<std::vector<std::string>>();
  columns.insert(columns.end(), values.begin(), values.end());
  const json& parts = ep["parts"];
  json rows = json::array();
  for (const json& f : ep["frames"])
    for (std::size_t p = 0; p < parts.size() && p < f["values"].size(); ++p) {
      json row = json::array({f["t"]});
      for (const std::string& c : part_columns) row.push_back(parts[p].value(c, json(nullptr)));
      for (const json& v : f["values"][p]) row.push_back(v);
      rows.push_back(std::move(row));
    }
  return csv_table(columns, rows);
}

std::string force_chains_csv(const json& fc) {
  std::vector<std::string> columns = {"t"};
  const auto values = fc["columns"].get<std::vector<std::string>>();
  columns.insert(columns.end(), values.begin(), values.end());
  json rows = json::array();
  for (const json& f : fc["frames"]) {
    json row = json::array({f["t"]});
    for (const json& v : f["values"]) row.push_back(v);
    rows.push_back(std::move(row));
  }
  return csv_table(columns, rows);
}

}  // namespace talus::api
