// Prepared samples (sample_io.h): their key, file format and cache.
#include "scenes/sample_io.h"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/file_replace.h"
#include "common/hash.h"

namespace talus {

namespace {

constexpr char kMagic[8] = {'T', 'A', 'L', 'U', 'S', 'S', 'M', 'P'};

using common::fnv1a;

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    const std::size_t n = buf.size();
    buf.resize(n + sizeof(T));
    std::memcpy(buf.data() + n, &v, sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint32_t>(std::uint32_t(s.size()));
    buf.insert(buf.end(), s.begin(), s.end());
  }
  std::vector<char> buf;
};

class Reader {
 public:
  Reader(const char* p, std::size_t n) : p_(p), end_(p + n) {}
  template <class T>
  bool get(T& v) {
    if (std::size_t(end_ - p_) < sizeof(T)) return false;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return true;
  }
  bool get_string(std::string& s) {
    std::uint32_t n;
    if (!get(n) || std::size_t(end_ - p_) < n) return false;
    s.assign(p_, n);
    p_ += n;
    return true;
  }
  bool done() const { return p_ == end_; }

 private:
  const char* p_;
  const char* end_;
};

void put_medium(Writer& w, const Medium& m) {
  w.put(m.dimension); w.put(m.mean_radius); w.put(m.radius_spread);
  w.put(m.length); w.put(m.width); w.put(m.density); w.put(m.seed);
}
bool get_medium(Reader& r, Medium& m) {
  return r.get(m.dimension) && r.get(m.mean_radius) && r.get(m.radius_spread) && r.get(m.length) &&
         r.get(m.width) && r.get(m.density) && r.get(m.seed);
}

}  // namespace

std::string sample_key(const Medium& m, const DepositionOptions& o) {
  Writer w;
  put_medium(w, m);
  w.put(o.thickness); w.put(o.damping); w.put(o.settle_ratio); w.put(o.time_step_factor);
  w.put(o.method); w.put(o.friction_deg);
  w.put(kSampleFormat);
  std::ostringstream s;
  s << (m.dimension == 2 ? "2d-" : "3d-") << std::hex << fnv1a(w.buf.data(), w.buf.size());
  return s.str();
}

bool save_sample(const std::string& path, const Sample& s) {
  Writer w;
  w.buf.assign(std::begin(kMagic), std::end(kMagic));
  w.put(kSampleFormat);
  put_medium(w, s.medium);
  w.put(s.method);
  w.put(s.target); w.put(s.height); w.put(s.porosity); w.put(s.bulk_density);
  w.put(s.coordination); w.put(s.settle_time); w.put(s.steps);
  w.put_string(s.criterion);
  w.put<std::uint64_t>(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    w.put(s.x[i].x()); w.put(s.x[i].y()); w.put(s.x[i].z()); w.put(s.r[i]);
  }
  w.put(fnv1a(w.buf.data(), w.buf.size()));
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  // Not durable: a sample lost in a crash is deposited again, a torn one fails its checksum.
  return common::replace_file(path, std::string_view(w.buf.data(), w.buf.size()), false);
}

std::optional<Sample> load_sample(const std::string& path, std::string* rejected) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  auto refuse = [&](const char* why) -> std::optional<Sample> {
    if (rejected) *rejected = why;
    return std::nullopt;
  };
  std::vector<char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (buf.size() < 8 + 4 + 8 || std::memcmp(buf.data(), kMagic, 8) != 0)
    return refuse("not a Talus sample file (truncated or foreign)");
  std::uint64_t sum;
  std::memcpy(&sum, buf.data() + buf.size() - 8, 8);
  if (fnv1a(buf.data(), buf.size() - 8) != sum) return refuse("checksum mismatch (corrupt or truncated)");
  Reader r(buf.data() + 8, buf.size() - 16);
  std::uint32_t version;
  Sample s;
  std::uint64_t n;
  if (!r.get(version) || version != kSampleFormat) return refuse("another format version");
  if (!get_medium(r, s.medium) || !r.get(s.method) ||
      !(s.method == DepositionMethod::cut || s.method == DepositionMethod::count) || !r.get(s.target) ||
      !r.get(s.height) || !r.get(s.porosity) || !r.get(s.bulk_density) || !r.get(s.coordination) ||
      !r.get(s.settle_time) || !r.get(s.steps) || !r.get_string(s.criterion) || !r.get(n))
    return refuse("unreadable header fields");
  s.x.resize(n);
  s.r.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    if (!r.get(s.x[i].x()) || !r.get(s.x[i].y()) || !r.get(s.x[i].z()) || !r.get(s.r[i]))
      return refuse("fewer grains than its header says");
  if (!r.done()) return refuse("more bytes than its grains");
  s.quality = bed_quality(s.medium, s.height, s.x, s.r);
  return s;
}

const Sample& SampleStore::get(const Medium& m, const DepositionOptions& o, bool* reused) {
  const std::string key = sample_key(m, o);
  for (auto it = memory_.begin(); it != memory_.end(); ++it)
    if (it->first == key) {
      ++hits_;
      if (reused) *reused = true;
      std::rotate(it, it + 1, memory_.end());  // now the most recently used
      return memory_.back().second;
    }
  Sample s;
  bool from_disk = false;
  if (!dir_.empty()) {
    std::string why;
    if (auto loaded = load_sample(dir_ + "/" + key + ".sample", &why)) {
      s = std::move(*loaded);
      from_disk = true;
      ++loaded_;
    } else if (!why.empty()) {
      ++rejected_;
      last_rejected_ = why;
    }
  }
  if (!from_disk) {
    s = deposit(m, o);
    ++prepared_;
    if (!dir_.empty()) save_sample(dir_ + "/" + key + ".sample", s);
  }
  if (reused) *reused = from_disk;
  if (memory_.size() >= kSamplesInMemory) memory_.erase(memory_.begin());
  memory_.emplace_back(key, std::move(s));
  return memory_.back().second;
}

}  // namespace talus
