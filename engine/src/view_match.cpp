// Matching two meshes by bits, for the view: vertex positions by sorting their bit patterns
// (equal runs share an id), faces by sorting their position-id triples in a canonical rotation.
// Sorting instead of hashing keeps memory at a few words per element at 1M faces and makes the
// result independent of the thread count.
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <bit>
#include <tuple>

#include "engine/src/view_internal.hpp"

namespace lode::view_detail {

namespace {

struct PositionKey {
  uint64_t x, y, z;
  uint32_t index;  ///< vertex of `before` (< nb) or nb + vertex of `after`
  friend bool operator<(const PositionKey& a, const PositionKey& b) noexcept {
    return std::tie(a.x, a.y, a.z, a.index) < std::tie(b.x, b.y, b.z, b.index);
  }
};

struct FaceKey {
  std::array<uint32_t, 3> ids;
  uint32_t face;
  friend bool operator<(const FaceKey& a, const FaceKey& b) noexcept {
    return std::tie(a.ids, a.face) < std::tie(b.ids, b.face);
  }
};

// The rotation that starts at the smallest id: the same face written from another corner
// matches, a reversed face does not (its normal differs, so the ghost must show it).
FaceKey face_key(const std::vector<uint32_t>& tri, const std::vector<uint32_t>& ids, uint32_t f) {
  std::array<uint32_t, 3> p = {ids[tri[3 * f]], ids[tri[3 * f + 1]], ids[tri[3 * f + 2]]};
  const auto first = std::min_element(p.begin(), p.end()) - p.begin();
  std::rotate(p.begin(), p.begin() + first, p.end());
  return {p, f};
}

std::vector<FaceKey> sorted_face_keys(const Mesh& m, const std::vector<uint32_t>& ids) {
  std::vector<FaceKey> keys(m.num_faces());
  for (uint32_t f = 0; f < keys.size(); ++f) keys[f] = face_key(m.tri, ids, f);
  tbb::parallel_sort(keys.begin(), keys.end());
  return keys;
}

// Marks each key of `a` whose triple occurs in `b` (both sorted).
void mark_common(const std::vector<FaceKey>& a, const std::vector<FaceKey>& b, std::vector<uint8_t>& shared) {
  std::size_t j = 0;
  for (const FaceKey& k : a) {
    while (j < b.size() && b[j].ids < k.ids) ++j;
    if (j < b.size() && b[j].ids == k.ids) shared[k.face] = 1;
  }
}

}  // namespace

PositionIds match_positions(const Mesh& before, const Mesh& after) {
  const std::size_t nb = before.num_vertices(), na = after.num_vertices();
  std::vector<PositionKey> keys(nb + na);
  auto fill = [&](const Mesh& m, std::size_t base) {
    for (std::size_t v = 0; v < m.num_vertices(); ++v)
      keys[base + v] = {std::bit_cast<uint64_t>(m.x[v]), std::bit_cast<uint64_t>(m.y[v]),
                        std::bit_cast<uint64_t>(m.z[v]), static_cast<uint32_t>(base + v)};
  };
  fill(before, 0);
  fill(after, nb);
  tbb::parallel_sort(keys.begin(), keys.end());
  PositionIds r;
  r.before.resize(nb);
  r.after.resize(na);
  uint32_t id = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (i > 0 && std::tie(keys[i].x, keys[i].y, keys[i].z) != std::tie(keys[i - 1].x, keys[i - 1].y, keys[i - 1].z)) {
      ++id;
    }
    if (r.id_in_before.size() <= id) r.id_in_before.resize(id + 1, 0), r.id_in_after.resize(id + 1, 0);
    if (keys[i].index < nb) {
      r.before[keys[i].index] = id;
      r.id_in_before[id] = 1;
    } else {
      r.after[keys[i].index - nb] = id;
      r.id_in_after[id] = 1;
    }
  }
  return r;
}

FaceMatch match_faces(const Mesh& before, const Mesh& after, const PositionIds& ids) {
  const std::vector<FaceKey> kb = sorted_face_keys(before, ids.before), ka = sorted_face_keys(after, ids.after);
  FaceMatch m;
  m.after_shared.assign(after.num_faces(), 0);
  m.before_shared.assign(before.num_faces(), 0);
  mark_common(ka, kb, m.after_shared);
  mark_common(kb, ka, m.before_shared);
  return m;
}

}  // namespace lode::view_detail
