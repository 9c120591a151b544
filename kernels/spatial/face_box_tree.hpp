// A bounding-box tree over a set of a mesh's faces, built for one pass of overlap queries: the
// self-intersection check builds one per call (a linear BVH in the manner of Lauterbach et al.
// 2009, with an implicit tree instead of a radix tree). Faces are put in Morton order of their
// box centres, each leaf holds kLeafFaces consecutive faces, and the tree over the leaves is
// implicit (node i of level k covers leaves [i << k, (i + 1) << k)), so the build is one radix
// sort and log2(leaves) passes of box unions, with no pointers and nothing allocated per node.
// Embree's rtcCollide, which it replaces, spent as long building its tree over user geometry
// as colliding (20 ms of 46 ms on 100k faces).
//
// Boxes are float, in a frame centred on the faces. They need no outward rounding: a box is the
// image of the face's double extent under x -> float(x - origin), which is monotone (each of its
// two roundings is), so two extents that meet in double still meet in float, and no pair the
// exact test could confirm is lost.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/mesh_view.hpp"

namespace lode::kernels {

struct FloatBox {
  float lo[3], hi[3];
};

// Branch-free: the pair loops of the self-intersection check test some 20 boxes per face, and
// about half miss, so a short-circuit test mispredicts (it was a third of the check's time).
inline bool boxes_overlap(const FloatBox& a, const FloatBox& b) {
  return static_cast<bool>(static_cast<int>(a.hi[0] >= b.lo[0]) & static_cast<int>(b.hi[0] >= a.lo[0]) &
                           static_cast<int>(a.hi[1] >= b.lo[1]) & static_cast<int>(b.hi[1] >= a.lo[1]) &
                           static_cast<int>(a.hi[2] >= b.lo[2]) & static_cast<int>(b.hi[2] >= a.lo[2]));
}

/// The faces (`faces`, or every face of the mesh when it is empty) in Morton order of their box
/// centres on a 1024^3 grid over their extent, equal codes in input order, written to `out`
/// (faces.size() or num_faces() entries). `origin` receives the centre of that extent. The order
/// is deterministic and only ever affects speed: neighbouring faces end up in the same leaf.
void morton_face_order(const MeshView& mesh, std::span<const uint32_t> faces, std::array<double, 3>& origin,
                       std::span<uint32_t> out);

/// A face's extent in the frame at `origin`, rounded to float (the rounding is monotone, so
/// boxes that meet in double meet in float).
FloatBox float_face_box(const MeshView& mesh, uint32_t f, const std::array<double, 3>& origin);

class FaceBoxTree {
 public:
  static constexpr std::size_t kLeafFaces = 16;  // measured: 4 and 8 were 5-20% slower, 32 no faster

  /// The tree over `faces` (empty: every face of the mesh).
  explicit FaceBoxTree(const MeshView& mesh, std::span<const uint32_t> faces = {});

  [[nodiscard]] std::size_t size() const { return order_.size(); }
  /// The face at a position of the tree's order.
  [[nodiscard]] uint32_t face(std::size_t pos) const { return order_[pos]; }
  [[nodiscard]] const FloatBox& box(std::size_t pos) const { return boxes_[pos]; }
  /// Any face's box in the tree's frame (comparable with the tree's boxes).
  [[nodiscard]] FloatBox box_of(const MeshView& mesh, uint32_t f) const;

  [[nodiscard]] std::size_t leaves() const { return level_start_[1]; }
  [[nodiscard]] const FloatBox& leaf_box(std::size_t leaf) const { return nodes_[leaf]; }
  /// Positions of a leaf: [leaf * kLeafFaces, min(size(), (leaf + 1) * kLeafFaces)).
  [[nodiscard]] std::size_t leaf_end(std::size_t leaf) const { return std::min(order_.size(), (leaf + 1) * kLeafFaces); }

  /// Calls visit(leaf) for every leaf >= first whose box overlaps b, in increasing order.
  template <class Visit>
  void for_each_leaf_overlap(const FloatBox& b, std::size_t first, Visit&& visit) const {
    if (first >= leaves()) return;
    uint32_t stack_level[128], stack_index[128];
    stack_level[0] = static_cast<uint32_t>(level_start_.size() - 2), stack_index[0] = 0;
    int sp = 1;
    while (sp > 0) {
      --sp;
      const uint32_t k = stack_level[sp], i = stack_index[sp];
      // Nodes wholly before `first` are skipped unopened.
      if ((static_cast<std::size_t>(i + 1) << k) <= first) continue;
      if (!boxes_overlap(nodes_[level_start_[k] + i], b)) continue;
      if (k == 0) {
        visit(static_cast<std::size_t>(i));
        continue;
      }
      const std::size_t below = level_start_[k] - level_start_[k - 1];  // nodes on level k - 1
      // Right child first on the stack, so the left is opened first (increasing order).
      if (2 * static_cast<std::size_t>(i) + 1 < below) stack_level[sp] = k - 1, stack_index[sp++] = 2 * i + 1;
      stack_level[sp] = k - 1, stack_index[sp++] = 2 * i;
    }
  }

  /// Calls visit(pos) for every position >= first whose box overlaps b, in increasing order.
  template <class Visit>
  void for_each_overlap(const FloatBox& b, std::size_t first, Visit&& visit) const {
    for_each_leaf_overlap(b, first / kLeafFaces, [&](std::size_t leaf) {
      for (std::size_t p = std::max(first, leaf * kLeafFaces); p < leaf_end(leaf); ++p)
        if (boxes_overlap(boxes_[p], b)) visit(p);
    });
  }

 private:
  std::array<double, 3> origin_{};
  template <class T>
  using Array = std::vector<T, HugePageAllocator<T>>;
  Array<uint32_t> order_;  // position -> face
  Array<FloatBox> boxes_;  // position -> face box
  Array<FloatBox> nodes_;  // every level's node boxes, leaves first
  std::vector<std::size_t> level_start_;  // level k's nodes: [level_start_[k], level_start_[k + 1])
};

}  // namespace lode::kernels
