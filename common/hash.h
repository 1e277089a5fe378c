// FNV-1a, 64 bit: the content hash of campaigns and sample keys, and the checksum of cached
// sample files. Not cryptographic: it names and guards content, it does not authenticate it.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace talus::common {

inline constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;  // 0xcbf29ce484222325
inline constexpr std::uint64_t kFnvPrime = 1099511628211ull;

// Continues a hash `h` over n bytes (start from kFnvOffset).
std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = kFnvOffset);
// 16 lower-case hex digits.
std::string hex16(std::uint64_t h);
// hex16(fnv1a(text)).
std::string hash_text(std::string_view text);

}  // namespace talus::common
