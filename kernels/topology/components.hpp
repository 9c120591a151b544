// Connected components of a triangle mesh (faces joined through shared vertices), by a
// concurrent union-find that always links the larger root under the smaller one, so the root
// of every set is its smallest vertex id whatever the order of the unions: the labelling is
// deterministic under any thread count.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "kernels/core/huge_page_allocator.hpp"

namespace lode::kernels {

struct Components {
  uint32_t count = 0;
  /// per face: component index, numbered by smallest vertex id (on huge pages: 4 MB at 1M faces)
  std::vector<uint32_t, HugePageNoInitAllocator<uint32_t>> face_component;
  std::vector<uint32_t> faces_per_component;
};

Components connected_components(std::span<const uint32_t> tri, std::size_t num_vertices);

}  // namespace lode::kernels
