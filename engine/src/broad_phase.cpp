// Neighbour search (broad_phase.h): the cell grid, the Verlet lists and their rebuild.
#include "broad_phase.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace talus {

namespace {
int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

// n elements in v, growing its buffer by a 1/16 margin when short: the lists change by a few
// contacts between rebuilds, and the default growth would double a buffer held twice over.
template <class T>
void fit(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 16);
  v.resize(n);
}

// A contact that already existed (with `b` among old[begin, end), sorted by b) is carried into its
// new slot c, history and constants; false when it is new.
bool carry(const std::vector<Contact>& old, std::uint32_t begin, std::uint32_t end, std::int32_t b, Contact& c) {
  auto it = std::lower_bound(old.begin() + begin, old.begin() + end, b,
                             [](const Contact& o, std::int32_t ob) { return o.b < ob; });
  if (it == old.begin() + end || it->b != b) return false;
  c = *it;
  return true;
}
}  // namespace

void BroadPhase::bin(const Bodies& B, std::size_t n_grid, double cell) {
  Vec3 lo = Vec3::Constant(0), hi = Vec3::Constant(0);
  if (n_grid > 0) lo = hi = B.x[0];
  for (std::size_t i = 1; i < n_grid; ++i) {
    lo = lo.cwiseMin(B.x[i]);
    hi = hi.cwiseMax(B.x[i]);
  }
  // Grains flung far away must not blow the grid up: cells grow until there are at most a few
  // per grain (a larger cell never misses a pair, it only tests more).
  const double budget = std::max<double>(4.0 * n_grid, 64.0);
  for (;;) {
    nx_ = 1 + int((hi.x() - lo.x()) / cell);
    ny_ = 1 + int((hi.y() - lo.y()) / cell);
    nz_ = 1 + int((hi.z() - lo.z()) / cell);
    if (double(nx_) * ny_ * nz_ <= budget) break;
    cell *= 1.25;
  }
  cell_ = cell;
  origin_ = lo;
  const std::size_t ncell = std::size_t(nx_) * ny_ * nz_;
  cell_of_.resize(n_grid);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n_grid; ++i) {
    const Vec3 q = (B.x[i] - origin_) / cell_;
    const int cx = clampi(int(q.x()), 0, nx_ - 1), cy = clampi(int(q.y()), 0, ny_ - 1),
              cz = clampi(int(q.z()), 0, nz_ - 1);
    cell_of_[i] = std::uint32_t((std::size_t(cz) * ny_ + cy) * nx_ + cx);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(n_grid);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n_grid; ++i) cell_items_[fill[cell_of_[i]]++] = std::uint32_t(i);
}

// Calls visit(j) for every grain j in the cells within k of grain i's (i's own included).
template <class Visit>
void BroadPhase::for_each_in_block(const Bodies&, std::size_t i, int k, Visit&& visit) const {
  const std::uint32_t c = cell_of_[i];
  const int cx = int(c % nx_), cy = int((c / nx_) % ny_), cz = int(c / (std::size_t(nx_) * ny_));
  for (int z = std::max(cz - k, 0); z <= std::min(cz + k, nz_ - 1); ++z)
    for (int y = std::max(cy - k, 0); y <= std::min(cy + k, ny_ - 1); ++y)
      for (int x = std::max(cx - k, 0); x <= std::min(cx + k, nx_ - 1); ++x) {
        const std::size_t cell = (std::size_t(z) * ny_ + y) * nx_ + x;
        for (std::uint32_t q = cell_start_[cell]; q < cell_start_[cell + 1]; ++q) visit(cell_items_[q]);
      }
}

// The pairs of a fast grain b with slow grains a < b, which a's own search (its neighbouring cells,
// its margin) cannot reach: listed once per rebuild, for a's row.
void BroadPhase::list_fast_pairs(const Bodies& B, std::size_t n_grid) {
  fast_.clear();
  for (std::size_t i = 0; i < n_grid; ++i)
    if (margin_[i] > half_) fast_.push_back(std::uint32_t(i));
  fast_first_.assign(n_grid + 1, 0);
  fast_pair_.clear();
  if (fast_.empty()) return;
  std::vector<std::pair<std::uint32_t, std::uint32_t>>& found = fast_found_;
  found.clear();
  for (std::uint32_t b : fast_) {
    for_each_in_block(B, b, fast_cells_, [&](std::uint32_t a) {
      if (a >= b || margin_[a] > half_) return;
      const double reach = B.r[a] + B.r[b] + margin_[a] + margin_[b];
      if ((B.x[a] - B.x[b]).squaredNorm() < reach * reach) found.emplace_back(a, b);
    });
  }
  std::sort(found.begin(), found.end());
  for (const auto& [a, b] : found) ++fast_first_[a + 1];
  for (std::size_t i = 0; i < n_grid; ++i) fast_first_[i + 1] += fast_first_[i];
  fast_pair_.reserve(found.size());
  for (const auto& ab : found) fast_pair_.push_back(ab.second);
}

// Calls visit(j) for every body j > i within r_i + r_j + h_i + h_j of body i, j ascending (not two
// fixed bodies).
template <class Visit>
void BroadPhase::for_each_candidate(const Bodies& B, std::size_t n_grid, std::size_t i,
                                    Visit&& visit) const {
  const std::size_t n = B.size();
  const Vec3 xi = B.x[i];
  const double ri = B.r[i], hi = margin_[i];
  // Two bodies that both stay where they are (a crop's fixed band, auto_domain.h) exchange forces
  // that move nothing: no contact between them.
  const bool held = B.motion[i] == Motion::fixed;
  auto near = [&](std::size_t j) {
    const double reach = ri + B.r[j] + hi + margin_[j];
    return !(held && B.motion[j] == Motion::fixed) && (B.x[j] - xi).squaredNorm() < reach * reach;
  };
  if (i < n_grid) {
    // Grid neighbours, gathered then visited in ascending order (at most a few dozen): a slow
    // grain's among the slow ones of its neighbouring cells, then those fast grains found; a fast
    // grain's among all of a wider block.
    thread_local std::vector<std::uint32_t> found;
    found.clear();
    const bool fast = hi > half_;
    for_each_in_block(B, i, fast ? fast_cells_ : 1, [&](std::uint32_t j) {
      if (j > i && (fast || !(margin_[j] > half_)) && near(j)) found.push_back(j);
    });
    if (!fast)
      for (std::uint32_t k = fast_first_[i]; k < fast_first_[i + 1]; ++k) found.push_back(fast_pair_[k]);
    std::sort(found.begin(), found.end());
    for (std::uint32_t j : found) visit(j);
  }
  // Boulders (indices >= n_grid) against everything below them in index order.
  for (std::size_t j = std::max(n_grid, i + 1); j < n; ++j)
    if (near(j)) visit(j);
}

void BroadPhase::rebuild(const Bodies& B, std::size_t n_grid, const std::vector<Wall>& walls,
                         const std::vector<Material>& materials, const SkinRule& skin, int threads,
                         ContactSet& set) {
  const std::size_t n = B.size();
  ++rebuilds_;
  double rmax = 0;
  for (std::size_t i = 0; i < n_grid; ++i) rmax = std::max(rmax, B.r[i]);
  margin_.resize(n);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) margin_[i] = skin.margin(B.v[i].norm());
  half_ = skin.half;
  // A slow pair is within a cell of each other's; a fast grain's pairs reach up to
  // 2 r_max + half + cap.
  bin(B, n_grid, 2 * rmax + 2 * skin.half);
  fast_cells_ = std::max(1, int(std::ceil((2 * rmax + skin.half + std::max(skin.cap, skin.half)) / cell_)));
  list_fast_pairs(B, n_grid);

  // The lists just used become `old`, the history to carry, and are kept as the next rebuild's
  // buffers: a rebuild writes into memory it already holds instead of fresh pages (the lists are
  // held twice at all times, as they were before at the peak of each rebuild).
  std::swap(spare_, set);
  const ContactSet& old = spare_;
  const bool history = old.first.size() == n + 1 && old.wall_first.size() == n + 1;

  // Sphere-sphere, in one search: each body's candidates into its scratch row (kRow slots; a
  // rare longer list is searched again), then counted, placed and filled in its own slice.
  constexpr std::size_t kRow = 32;
  scratch_.resize(n * kRow);
  count_.assign(n + 1, 0);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t k = 0;
    std::uint32_t* row = scratch_.data() + i * kRow;
    for_each_candidate(B, n_grid, i, [&](std::size_t j) {
      if (k < kRow) row[k] = std::uint32_t(j);
      ++k;
    });
    count_[i + 1] = k;
  }
  set.first.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) set.first[i + 1] = set.first[i] + count_[i + 1];
  fit(set.pairs, set.first[n]);
#pragma omp parallel for schedule(dynamic, 256) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t k = set.first[i];
    auto add = [&](std::size_t j) {
      Contact& c = set.pairs[k++];
      if (history && carry(old.pairs, old.first[i], old.first[i + 1], std::int32_t(j), c)) return;
      c = Contact{};
      c.a = std::int32_t(i);
      c.b = std::int32_t(j);
      c.k = pair_constants(materials[B.material[i]], B.r[i], materials[B.material[j]], B.r[j]);
    };
    if (count_[i + 1] <= kRow) {
      const std::uint32_t* row = scratch_.data() + i * kRow;
      for (std::uint32_t q = 0; q < count_[i + 1]; ++q) add(row[q]);
    } else {
      for_each_candidate(B, n_grid, i, add);
    }
  }
  // Reverse index: the pairs in which body i is b, in pair order.
  set.rev_first.assign(n + 1, 0);
  for (const Contact& c : set.pairs) ++set.rev_first[c.b + 1];
  for (std::size_t i = 0; i < n; ++i) set.rev_first[i + 1] += set.rev_first[i];
  fit(set.rev, set.pairs.size());
  {
    std::vector<std::uint32_t> fill(set.rev_first.begin(), set.rev_first.end() - 1);
    for (std::size_t p = 0; p < set.pairs.size(); ++p) set.rev[fill[set.pairs[p].b]++] = std::uint32_t(p);
  }

  // Sphere-wall candidates.
  set.wall_first.assign(n + 1, 0);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t k = 0;
    const double reach = B.r[i] + 2 * margin_[i];
    for (const Wall& wall : walls) k += wall.distance(B.x[i]) < reach;
    set.wall_first[i + 1] = k;
  }
  for (std::size_t i = 0; i < n; ++i) set.wall_first[i + 1] += set.wall_first[i];
  fit(set.walls, set.wall_first[n]);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t k = set.wall_first[i];
    const double reach = B.r[i] + 2 * margin_[i];
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (!(walls[w].distance(B.x[i]) < reach)) continue;
      Contact& c = set.walls[k++];
      if (history && carry(old.walls, old.wall_first[i], old.wall_first[i + 1], std::int32_t(w), c)) continue;
      c = Contact{};
      c.a = std::int32_t(i);
      c.b = std::int32_t(w);
      c.k = pair_constants(materials[B.material[i]], B.r[i], materials[walls[w].material],
                           B.r[i], walls[w].moments);
    }
  }
  ref_ = B.x;
}

std::size_t BroadPhase::bytes() const {
  const auto u32 = sizeof(std::uint32_t);
  return ref_.capacity() * sizeof(Vec3) + margin_.capacity() * sizeof(double) + spare_.bytes() +
         (cell_of_.capacity() + cell_start_.capacity() + cell_items_.capacity() + count_.capacity() +
          scratch_.capacity() + fast_.capacity() + fast_first_.capacity() + fast_pair_.capacity()) * u32;
}

}  // namespace talus
