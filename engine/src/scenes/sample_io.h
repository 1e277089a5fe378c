// The sample cache: a prepared sample saved in a versioned, checksummed binary file named by a
// hash of everything that determines it, so every impact on it reuses it. Files are written to
// a temporary name and renamed into place (atomic), so concurrent writers never corrupt one; a
// file that fails its checks is rebuilt, never trusted.
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "scenes/deposition.h"

namespace talus {

// Bump when the file layout or the physics that prepares a sample changes.
// 3: the deposition method (in the key and the file).
constexpr std::uint32_t kSampleFormat = 3;

// Hash of the medium, the deposition options that shape the sample, and the format version.
std::string sample_key(const Medium& medium, const DepositionOptions& options);

bool save_sample(const std::string& path, const Sample& sample);
// nullopt when missing, truncated, foreign, of another version or failing its checksum; for a
// file that exists but is refused, `rejected` says why (a missing file leaves it empty).
std::optional<Sample> load_sample(const std::string& path, std::string* rejected = nullptr);

// Samples a process keeps in memory, least recently used dropped first. A campaign's jobs come
// location by location across its cases (location_order.h; the claim prefers the worker's bed
// within a location), so a worker moves over all of a diagram's beds at every location: the 3D
// diagram's 9 thicknesses, more with the automatic domain's boxes. A load from disk recomputes
// the bed's quality (bed_quality.h: 1.6 s for the 19 000 grains of H = 15 R_m on 20 m, more for
// the tallest bed), which a memory of 4 paid at most of those moves. A sample is 32 bytes a
// grain: 16 beds of the tallest (64 000 grains) hold 33 MB.
inline constexpr std::size_t kSamplesInMemory = 16;

// Samples of a process: kept in memory after first use, backed by the disk cache (a worker
// serves many runs in a row on the same sample).
class SampleStore {
 public:
  explicit SampleStore(std::string cache_dir = "") : dir_(std::move(cache_dir)) {}
  // `reused`: true when no deposition ran for this call.
  const Sample& get(const Medium& medium, const DepositionOptions& options, bool* reused = nullptr);
  std::size_t prepared() const { return prepared_; }      // depositions run
  std::size_t loaded() const { return loaded_; }          // read from the disk cache
  std::size_t memory_hits() const { return hits_; }
  // Cache files refused (corrupt, truncated, foreign, another version) and rebuilt, and why the
  // last of them was ("" before any).
  std::size_t rejected() const { return rejected_; }
  const std::string& last_rejected() const { return last_rejected_; }

 private:
  std::string dir_;
  std::vector<std::pair<std::string, Sample>> memory_;    // at most kSamplesInMemory, most recently used last
  std::size_t prepared_ = 0, loaded_ = 0, hits_ = 0, rejected_ = 0;
  std::string last_rejected_;
};

}  // namespace talus
