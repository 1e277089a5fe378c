#include "common/series.h"

#include "common/numbers.h"

namespace talus::common {

const std::vector<std::string>& series_columns() {
  static const std::vector<std::string> c{"t",       "F_boul", "V_boul", "Z_boul", "F_bott",
                                          "dF_bott", "E_kb",   "E_k",    "E_s",    "E_mgh",
                                          "E_ds",    "E_db",   "E_dtw",  "coordination"};
  return c;
}

std::vector<double> values(const SeriesRow& r) {
  return {r.t,   r.f_boul, r.v_boul, r.z_boul, r.f_bott, r.df_bott, r.e_kb,
          r.e_k, r.e_s,    r.e_mgh,  r.e_ds,   r.e_db,   r.e_dtw,   r.coordination};
}

nlohmann::json table_json(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const std::vector<double>& row : rows) {
    nlohmann::json r = nlohmann::json::array();
    for (double v : row) r.push_back(json_number(v));
    out.push_back(std::move(r));
  }
  return {{"columns", columns}, {"rows", std::move(out)}};
}

std::string table_csv(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& rows) {
  std::string out = csv_line(columns);
  for (const std::vector<double>& row : rows) {
    std::vector<std::string> fields;
    for (double v : row) fields.push_back(csv_number(v));
    out += csv_line(fields);
  }
  return out;
}

namespace {
std::vector<std::vector<double>> table(const std::vector<SeriesRow>& rows) {
  std::vector<std::vector<double>> t;
  t.reserve(rows.size());
  for (const SeriesRow& row : rows) t.push_back(values(row));
  return t;
}
}  // namespace

nlohmann::json series_json(const std::vector<SeriesRow>& rows) { return table_json(series_columns(), table(rows)); }

std::string series_csv(const std::vector<SeriesRow>& rows) { return table_csv(series_columns(), table(rows)); }

}  // namespace talus::common
