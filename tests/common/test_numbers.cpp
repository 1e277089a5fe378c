// The one convention for numbers leaving Talus: non-finite is "no value" (null, empty field).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/numbers.h"
#include "common/series.h"

using namespace talus::common;

TEST(Numbers, NonFiniteIsNullInJsonAndEmptyInCsv) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(json_number(std::nan("")).is_null());
  EXPECT_TRUE(json_number(inf).is_null());
  EXPECT_TRUE(json_number(-inf).is_null());
  EXPECT_EQ(json_number(1.5), 1.5);
  EXPECT_EQ(csv_number(std::nan("")), "");
  EXPECT_EQ(csv_number(0.1), "0.1");
  EXPECT_EQ(csv_number(1234567890.0), "1234567890");  // ten significant digits, no exponent
  EXPECT_EQ(csv_line({"a", "", "3"}), "a,,3\n");
}

TEST(Numbers, SeriesCsvAndJsonHaveOneColumnPerField) {
  SeriesRow r;
  r.t = 0.5;
  r.f_boul = std::nan("");
  const std::string csv = series_csv({r});
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(std::count(header.begin(), header.end(), ',') + 1, long(series_columns().size()));
  EXPECT_EQ(csv.substr(csv.find('\n') + 1, 5), "0.5,,");
  const auto j = series_json({r});
  EXPECT_EQ(j["rows"][0].size(), series_columns().size());
  EXPECT_TRUE(j["rows"][0][1].is_null());
}
