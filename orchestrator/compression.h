// zlib around a string: the time series of a result are stored compressed (results.series).
// Format: 8 bytes of little-endian original length, then one zlib stream. inflate_text(deflate_text(s))
// == s for every s, and a truncated or corrupt blob throws instead of returning garbage
// (tests/daemon/test_store.cpp, Store.SeriesCompression).
#pragma once
#include <string>

namespace talus::orch {

std::string deflate_text(const std::string& text);
std::string inflate_text(const std::string& bytes);  // throws std::runtime_error

}  // namespace talus::orch
