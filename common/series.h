// The time series of an impact run (MODEL.md 5.2), the row both sides agree on: the engine
// records it, the worker sends it as {"columns", "rows"}, talusd stores and serves it.
// Positive up unless said. Forces are means over the series interval (exact impulse);
// kinematics and energies are instantaneous at the interval's end.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace talus::common {

struct SeriesRow {
  double t = 0;             // end of the interval [s]
  double f_boul = 0;        // F_boul: vertical force of the medium on the boulder [N]
  double v_boul = 0;        // V_boul: boulder vertical velocity [m/s]
  double z_boul = 0;        // Z_boul: penetration below the first-contact height [m]
  double f_bott = 0;        // F_bott: vertical force on the bottom wall [N]
  double df_bott = 0;       // F_bott - F_bott(0) [N]
  double e_kb = 0;          // boulder kinetic energy [J]
  double e_k = 0;           // kinetic energy of every body [J]
  double e_s = 0;           // elastic energy in the contacts [J]
  double e_mgh = 0;         // potential energy [J]
  double e_ds = 0;          // plastic work, sliding [J]
  double e_db = 0;          // plastic work, bending [J]
  double e_dtw = 0;         // plastic work, twisting [J]
  double coordination = 0;  // mean contacts per grain
};

// The column names, in the order of values().
const std::vector<std::string>& series_columns();
std::vector<double> values(const SeriesRow& row);

// Any table of numbers as the protocol carries series (a triaxial test's too, common/triaxial.h):
// {"columns": [...], "rows": [[...], ...]} with non-finite values null; and as CSV, a header line
// of the column names, then one line per row (common/numbers.h convention).
nlohmann::json table_json(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& rows);
std::string table_csv(const std::vector<std::string>& columns, const std::vector<std::vector<double>>& rows);

// The impact series as table_json and table_csv.
nlohmann::json series_json(const std::vector<SeriesRow>& rows);
std::string series_csv(const std::vector<SeriesRow>& rows);

}  // namespace talus::common
