// Build of the Morton-ordered implicit box tree; see face_box_tree.hpp.
#include "kernels/spatial/face_box_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/core/parallel.hpp"
#include "kernels/core/radix_sort.hpp"

namespace lode::kernels {
namespace {

// 10 bits of each axis interleaved: x in bit 0, y in bit 1, z in bit 2, and so on up.
uint32_t spread_bits(uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

FloatBox merge(const FloatBox& a, const FloatBox& b) {
  FloatBox r;
  for (int k = 0; k < 3; ++k) r.lo[k] = std::min(a.lo[k], b.lo[k]), r.hi[k] = std::max(a.hi[k], b.hi[k]);
  return r;
}

// Morton code in the upper 32 bits (30 used), position in the lower: sorted stably on the code
// (kernels/core/radix_sort.hpp), equal codes stay in face order (deterministic).
using Keys = std::vector<uint64_t, HugePageAllocator<uint64_t>>;

}  // namespace

FloatBox float_face_box(const MeshView& m, uint32_t f, const std::array<double, 3>& origin) {
  FloatBox b;
  const uint32_t a = m.tri[3 * f], c = m.tri[3 * f + 1], d = m.tri[3 * f + 2];
  const std::span<const double> axis[3] = {m.x, m.y, m.z};
  // Clamped to float's range first (a conversion out of range is undefined in C++; clamping
  // is monotone too, so the boxes stay conservative).
  constexpr double kMax = std::numeric_limits<float>::max();
  for (int k = 0; k < 3; ++k) {
    const double p = axis[k][a], q = axis[k][c], r = axis[k][d];
    b.lo[k] = static_cast<float>(std::clamp(std::min({p, q, r}) - origin[k], -kMax, kMax));
    b.hi[k] = static_cast<float>(std::clamp(std::max({p, q, r}) - origin[k], -kMax, kMax));
  }
  return b;
}

FloatBox FaceBoxTree::box_of(const MeshView& m, uint32_t f) const { return float_face_box(m, f, origin_); }

void morton_face_order(const MeshView& m, std::span<const uint32_t> faces, std::array<double, 3>& origin,
                       std::span<uint32_t> out) {
  const bool all = faces.empty();
  const std::size_t n = all ? m.num_faces() : faces.size();
  auto face_at = [&](std::size_t i) { return all ? static_cast<uint32_t>(i) : faces[i]; };
  origin = {0, 0, 0};
  if (n == 0) return;

  // The frame: centred on the faces' double extent (min and max are exact, so the reduction
  // gives the same bits in any order).
  struct Extent {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  };
  const Extent ext = deterministic_reduce(
      n, 16384, Extent{},
      [&](std::size_t lo, std::size_t hi) {
        Extent e;
        const std::span<const double> axis[3] = {m.x, m.y, m.z};
        for (std::size_t i = lo; i < hi; ++i)
          for (int c = 0; c < 3; ++c) {
            const uint32_t v = m.tri[3 * face_at(i) + static_cast<std::size_t>(c)];
            for (int k = 0; k < 3; ++k) e.lo[k] = std::min(e.lo[k], axis[k][v]), e.hi[k] = std::max(e.hi[k], axis[k][v]);
          }
        return e;
      },
      [](Extent a, const Extent& b) {
        for (int k = 0; k < 3; ++k) a.lo[k] = std::min(a.lo[k], b.lo[k]), a.hi[k] = std::max(a.hi[k], b.hi[k]);
        return a;
      });
  for (int k = 0; k < 3; ++k) origin[k] = 0.5 * ext.lo[k] + 0.5 * ext.hi[k];

  Keys keys(n);
  float base[3], scale[3];
  for (int k = 0; k < 3; ++k) {
    constexpr double kMax = std::numeric_limits<float>::max();
    base[k] = static_cast<float>(std::clamp(ext.lo[k] - origin[k], -kMax, kMax));
    const double span = ext.hi[k] - ext.lo[k];
    scale[k] = span > 0 ? static_cast<float>(std::min(1023.0 / span, 1e30)) : 0.0f;
  }
  parallel_blocks(n, 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      const FloatBox b = float_face_box(m, face_at(i), origin);
      uint32_t code = 0;
      for (int k = 0; k < 3; ++k) {
        const float c = (0.5f * (b.lo[k] + b.hi[k]) - base[k]) * scale[k];
        // NaN (an overflowed extent) goes to cell 0: the order only affects speed.
        const auto q = static_cast<uint32_t>(c >= 0.0f ? std::min(c, 1023.0f) : 0.0f);
        code |= spread_bits(q) << k;
      }
      keys[i] = (static_cast<uint64_t>(code) << 32) | i;
    }
  });
  Keys tmp;
  stable_radix_sort(keys, tmp, [](uint64_t k) { return k >> 32; }, 30);
  parallel_blocks(n, 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t p = lo; p < hi; ++p) out[p] = face_at(static_cast<uint32_t>(keys[p]));
  });
}

FaceBoxTree::FaceBoxTree(const MeshView& m, std::span<const uint32_t> faces) {
  const std::size_t n = faces.empty() ? m.num_faces() : faces.size();
  level_start_ = {0, 0};
  if (n == 0) return;
  // The boxes are computed again after the sort: cheaper than a second array of them.
  order_.resize(n);
  morton_face_order(m, faces, origin_, order_);
  boxes_.resize(n);
  parallel_blocks(n, 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t p = lo; p < hi; ++p) boxes_[p] = box_of(m, order_[p]);
  });

  // Levels, leaves first: level 0 unites kLeafFaces boxes, each level above unites pairs.
  level_start_ = {0};
  std::size_t count = (n + kLeafFaces - 1) / kLeafFaces;
  for (std::size_t c = count;; c = (c + 1) / 2) {
    level_start_.push_back(level_start_.back() + c);
    if (c == 1) break;
  }
  nodes_.resize(level_start_.back());
  parallel_blocks(count, 4096, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t leaf = lo; leaf < hi; ++leaf) {
      const std::size_t p0 = leaf * kLeafFaces, p1 = std::min(n, p0 + kLeafFaces);
      FloatBox b = boxes_[p0];
      for (std::size_t p = p0 + 1; p < p1; ++p) b = merge(b, boxes_[p]);
      nodes_[leaf] = b;
    }
  });
  for (std::size_t k = 1; k + 1 < level_start_.size(); ++k) {
    const std::size_t below = level_start_[k - 1], here = level_start_[k], size = level_start_[k + 1] - here;
    const std::size_t below_size = here - below;
    parallel_blocks(size, 8192, [&](std::size_t lo, std::size_t hi) {
      for (std::size_t i = lo; i < hi; ++i) {
        const std::size_t l = below + 2 * i;
        nodes_[here + i] = 2 * i + 1 < below_size ? merge(nodes_[l], nodes_[l + 1]) : nodes_[l];
      }
    });
  }
}

}  // namespace lode::kernels
