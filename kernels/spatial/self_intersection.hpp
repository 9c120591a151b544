// Self-intersection check of a triangle mesh: a box tree over the faces (one float box per
// face, kernels/spatial/face_box_tree.hpp) finds candidate pairs; each pair is then decided
// exactly in double by faces_intersect_improperly (pairs that share a vertex or an edge only
// count when they meet elsewhere). The whole-mesh form skips pairs around vertices whose fan it
// certifies (kernels/spatial/fan_certificate.hpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "kernels/core/checkpoint.hpp"
#include "kernels/core/mesh_view.hpp"
#include "kernels/topology/corner_table.hpp"

namespace lode::kernels {

struct SelfIntersectionOptions {
  /// Stop collecting after this many pairs (the count stays exact up to the limit).
  std::size_t max_pairs = std::numeric_limits<std::size_t>::max();
  /// Faces to ignore (non-zero entry): deleted or degenerate faces. Empty: none.
  std::span<const uint8_t> skip_face = {};
  /// The mesh's vertex-to-corner incidence, when the caller has it (else built here, ~30 ms at
  /// 1M faces); it must describe the mesh's current faces.
  const VertexCorners* vertex_corners = nullptr;
  /// Raised by the caller to stop the search early (checked between blocks of leaves); the
  /// pairs found so far are returned and the caller, who raised it, knows they are incomplete.
  const std::atomic<bool>* cancel = nullptr;
  /// Polled between blocks of leaves (its stop throws: nothing is returned) and told the
  /// fraction of the blocks searched.
  const Checkpoint* checkpoint = nullptr;
};

/// Every pair of faces (f, g), f < g, that intersect improperly, sorted.
std::vector<std::pair<uint32_t, uint32_t>> self_intersections(const MeshView& mesh,
                                                              const SelfIntersectionOptions& options = {});

/// Pairs (f, g) with f in `faces` and g any face of the mesh (f != g) that intersect
/// improperly, sorted with f < g in each pair. For checking the region an edit touched
/// against the whole mesh without testing the untouched rest against itself.
std::vector<std::pair<uint32_t, uint32_t>> self_intersections_of(const MeshView& mesh, std::span<const uint32_t> faces,
                                                                 const SelfIntersectionOptions& options = {});

}  // namespace lode::kernels
