// Corner table connectivity (Rossignac, "3D compression made simple: Edgebreaker with
// Zip&Wrap on a corner-table", 2001; Campagna, Kobbelt & Seidel, "Directed Edges — a scalable
// representation for triangle meshes", 1998), built in O(F) in parallel.
//
// Corner c = 3*face + k sits at vertex tri[c]. The edge opposite c runs from tri[next(c)] to
// tri[prev(c)]; opp[c] is the corner across that edge in the neighbouring face, or kNoCorner
// when the edge is a border, non-manifold, inconsistently oriented or degenerate. edge_status
// says which. vcorner[v] is one corner at v; for a vertex on a border it is the corner that
// starts its fan (swing_prev of it is kNoCorner), so walking swing_next visits the whole fan.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "kernels/core/huge_page_allocator.hpp"

namespace lode::kernels {

inline constexpr uint32_t kNoCorner = 0xFFFFFFFFu;
inline constexpr uint32_t kNoVertex = 0xFFFFFFFFu;

[[nodiscard]] constexpr uint32_t next_corner(uint32_t c) noexcept { return c % 3 == 2 ? c - 2 : c + 1; }
[[nodiscard]] constexpr uint32_t prev_corner(uint32_t c) noexcept { return c % 3 == 0 ? c + 2 : c - 1; }
[[nodiscard]] constexpr uint32_t face_of(uint32_t c) noexcept { return c / 3; }

/// What the edge opposite a corner is.
enum class EdgeStatus : uint8_t {
  manifold = 0,      ///< exactly one other face, opposite direction: opp is set
  border = 1,        ///< no other face
  non_manifold = 2,  ///< three or more faces share the undirected edge
  flipped = 3,       ///< exactly one other face, same direction (inconsistent orientation)
  degenerate = 4,    ///< both ends are the same vertex id
};

struct CornerTable {
  // On huge pages: a 1M-face table is 15 MB whose first touch, one 4 KiB page at a time, was
  // the largest source of page faults left in `lode reconstruct` (three tables a run).
  template <class T>
  using Array = std::vector<T, HugePageAllocator<T>>;
  Array<uint32_t> opp;          ///< 3F entries
  Array<uint32_t> vcorner;      ///< V entries; kNoCorner for vertices in no face
  Array<EdgeStatus> edge_status;///< 3F entries, per corner (the edge opposite it)

  [[nodiscard]] std::size_t num_corners() const noexcept { return opp.size(); }
};

/// Vertex-to-corner incidence in compressed rows: corners of vertex v are
/// corners[offset[v] .. offset[v+1]), in increasing corner order.
/// Built and dropped within one call, so its arrays take huge pages (huge_page_allocator.hpp).
struct VertexCorners {
  std::vector<uint32_t, HugePageAllocator<uint32_t>> offset;   ///< V + 1 entries
  std::vector<uint32_t, HugePageAllocator<uint32_t>> corners;  ///< 3F entries
};

/// Builds the vertex-to-corner incidence in O(F) (parallel count, scan, fill, per-row sort).
VertexCorners build_vertex_corners(std::span<const uint32_t> tri, std::size_t num_vertices);

/// Builds the corner table. Never loops or crashes on defective meshes: border, non-manifold,
/// flipped and degenerate edges are classified in edge_status and left unpaired.
/// Precondition: every id in tri is < num_vertices.
CornerTable build_corner_table(std::span<const uint32_t> tri, std::size_t num_vertices);
CornerTable build_corner_table(std::span<const uint32_t> tri, const VertexCorners& vc);

/// The corner at the same vertex in the face across the edge tri[c] -> tri[next(c)], or
/// kNoCorner. Repeated swing_next walks a vertex's fan in one rotational sense.
[[nodiscard]] inline uint32_t swing_next(const CornerTable& ct, uint32_t c) noexcept {
  const uint32_t o = ct.opp[prev_corner(c)];
  return o == kNoCorner ? kNoCorner : prev_corner(o);
}
/// The inverse of swing_next: across the edge tri[prev(c)] -> tri[c].
[[nodiscard]] inline uint32_t swing_prev(const CornerTable& ct, uint32_t c) noexcept {
  const uint32_t o = ct.opp[next_corner(c)];
  return o == kNoCorner ? kNoCorner : next_corner(o);
}

}  // namespace lode::kernels
