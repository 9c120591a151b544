// Generalized winding numbers of a triangle soup (Jacobson, Kavan & Sorkine-Hornung 2013,
// "Robust inside-outside segmentation using generalized winding numbers"), evaluated fast with a
// tree of dipoles (Barill, Dickson, Schmidt, Levin & Jacobson 2018, "Fast winding numbers for
// soups and clouds"): far from a cluster of faces its solid angle is that of a dipole at the
// cluster's area-weighted centre with the cluster's summed area vector; near it the exact solid
// angles of the faces (Van Oosterom & Strackee 1983) are summed. w is ~1 inside a closed surface
// and ~0 outside, and degrades gracefully with holes, self-intersections and non-manifold parts,
// which is what makes it a robust inside/outside test for real wireframes.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "kernels/core/huge_page_allocator.hpp"
#include "kernels/core/mesh_view.hpp"

namespace lode::kernels {

class WindingTree {
 public:
  /// Positions are taken relative to `origin` (the local frame of mine coordinates).
  WindingTree(const MeshView& mesh, const std::array<double, 3>& origin);

  /// Winding number at a point given in the same local frame. `beta` trades accuracy for
  /// speed (clusters farther than beta times their radius use the dipole).
  [[nodiscard]] double winding(const std::array<double, 3>& p, double beta = 2.0) const;

 private:
  struct Node {
    std::array<double, 3> centre{}, area{};  // area-weighted centroid, sum of area vectors
    double radius = 0;
    uint32_t first = 0, count = 0;            // leaf: faces [first, first + count) of order_
    uint32_t left = 0, right = 0;             // children (0: leaf)
  };
  std::vector<std::array<std::array<double, 3>, 3>, HugePageAllocator<std::array<std::array<double, 3>, 3>>>
      tri_;  // faces in tree order, local frame
  std::vector<Node> nodes_;
  void build(uint32_t id, uint32_t first, uint32_t count, std::span<uint32_t> order,
             std::span<const std::array<double, 3>> centroid, int depth);
};

}  // namespace lode::kernels
