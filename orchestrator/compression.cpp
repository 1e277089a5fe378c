// zlib deflate/inflate of the stored series (compression.h).
#include "compression.h"

#include <zlib.h>

#include <cstdint>
#include <stdexcept>

namespace talus::orch {

namespace {

constexpr std::size_t kLengthBytes = 8;          // the original length, little-endian
constexpr int kLevel = 6;                         // zlib's default speed/size trade-off
constexpr std::uint64_t kMaxInflated = 1ull << 32;  // no stored series comes near 4 GiB: corrupt

}  // namespace

std::string deflate_text(const std::string& text) {
  uLongf size = compressBound(uLong(text.size()));
  std::string out(size + kLengthBytes, '\0');
  const std::uint64_t n = text.size();
  for (std::size_t i = 0; i < kLengthBytes; ++i) out[i] = char((n >> (8 * i)) & 0xff);
  if (compress2(reinterpret_cast<Bytef*>(out.data() + kLengthBytes), &size,
                reinterpret_cast<const Bytef*>(text.data()), uLong(text.size()), kLevel) != Z_OK)
    throw std::runtime_error("zlib: compress failed");
  out.resize(size + kLengthBytes);
  return out;
}

std::string inflate_text(const std::string& bytes) {
  if (bytes.size() < kLengthBytes) throw std::runtime_error("zlib: truncated");
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kLengthBytes; ++i) n |= std::uint64_t(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (n > kMaxInflated) throw std::runtime_error("zlib: implausible size");
  std::string out(n, '\0');
  uLongf size = uLongf(n);
  if (uncompress(reinterpret_cast<Bytef*>(out.data()), &size,
                 reinterpret_cast<const Bytef*>(bytes.data() + kLengthBytes),
                 uLong(bytes.size() - kLengthBytes)) != Z_OK ||
      size != n)
    throw std::runtime_error("zlib: corrupt data");
  return out;
}

}  // namespace talus::orch
