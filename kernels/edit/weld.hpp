// Vertex welding: vertices closer than a tolerance become one (the lowest id of each cluster
// represents it, keeping its bits), found with a uniform grid of cell size `tolerance` so each
// vertex is compared with the 27 cells around it. Clusters are closed transitively
// (single linkage), which is what merging duplicated seams of a wireframe needs.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "kernels/core/checkpoint.hpp"

namespace lode::kernels {

struct Weld {
  std::vector<uint32_t> representative;  ///< per vertex: the vertex it merges into (itself when kept)
  std::size_t merged = 0;                ///< vertices merged into another
};

/// tolerance <= 0: only bit-identical positions merge. `checkpoint`: polled every 4096 vertices
/// of the neighbour search (27 binary searches each: ~1 s at 1M vertices), told its progress.
Weld weld_vertices(std::span<const double> x, std::span<const double> y, std::span<const double> z, double tolerance,
                   const Checkpoint* checkpoint = nullptr);

}  // namespace lode::kernels
