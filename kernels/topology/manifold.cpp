// Fan count per vertex with a tiny union-find over its corners; see manifold.hpp.
#include "kernels/topology/manifold.hpp"

#include <algorithm>

#include "kernels/core/parallel.hpp"

namespace lode::kernels {

std::vector<uint32_t> non_manifold_vertices(std::span<const uint32_t> tri, const VertexCorners& vc) {
  const std::size_t nv = vc.offset.size() - 1;
  std::vector<uint8_t> bad(nv, 0);
  parallel_blocks(nv, 16384, [&](std::size_t lo, std::size_t hi) {
    std::vector<uint32_t> parent;
    std::vector<std::pair<uint32_t, uint32_t>> far;  // (far vertex, corner index)
    for (std::size_t v = lo; v < hi; ++v) {
      const uint32_t b = vc.offset[v], k = vc.offset[v + 1] - b;
      if (k <= 1) continue;
      // Corners whose faces share a far vertex (an edge out of v) are joined; sorting by far
      // vertex joins them in O(k log k), where comparing every pair was quadratic in the
      // valence (a triangle repeated 300,000 times has that valence).
      far.clear();
      parent.resize(k);
      for (uint32_t i = 0; i < k; ++i) {
        const uint32_t c = vc.corners[b + i];
        for (const uint32_t w : {tri[next_corner(c)], tri[prev_corner(c)]})
          if (w != v) far.emplace_back(w, i);  // (w == v: a degenerate face)
        parent[i] = i;
      }
      auto find = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
      };
      std::sort(far.begin(), far.end());
      for (std::size_t s = 1; s < far.size(); ++s)
        if (far[s].first == far[s - 1].first) {
          const uint32_t ra = find(far[s - 1].second), rb = find(far[s].second);
          if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
        }
      uint32_t roots = 0;
      for (uint32_t i = 0; i < k; ++i) roots += find(i) == i ? 1u : 0u;
      if (roots > 1) bad[v] = 1;
    }
  });
  std::vector<uint32_t> out;
  for (std::size_t v = 0; v < nv; ++v)
    if (bad[v]) out.push_back(static_cast<uint32_t>(v));
  return out;
}

}  // namespace lode::kernels
