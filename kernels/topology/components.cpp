// Concurrent union-find over vertices; see components.hpp.
#include "kernels/topology/components.hpp"

#include "kernels/core/parallel.hpp"
#include "kernels/core/union_find.hpp"

namespace lode::kernels {
Components connected_components(std::span<const uint32_t> tri, std::size_t num_vertices) {
  const std::size_t nf = tri.size() / 3;
  std::vector<uint32_t> parent(num_vertices);
  for (std::size_t v = 0; v < num_vertices; ++v) parent[v] = static_cast<uint32_t>(v);
  parallel_blocks(nf, 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f) {
      unite(parent, tri[3 * f], tri[3 * f + 1]);
      unite(parent, tri[3 * f], tri[3 * f + 2]);
    }
  });
  // Number the roots in vertex order; only vertices used by faces make components.
  std::vector<uint8_t> used(num_vertices, 0);
  for (uint32_t v : tri) used[v] = 1;
  std::vector<uint32_t> label(num_vertices, 0xFFFFFFFFu);
  Components out;
  for (std::size_t v = 0; v < num_vertices; ++v) {
    if (!used[v]) continue;
    const uint32_t r = find_root(parent, static_cast<uint32_t>(v));
    if (r == v) label[v] = out.count++;
  }
  out.face_component.resize(nf);
  out.faces_per_component.assign(out.count, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const uint32_t l = label[find_root(parent, tri[3 * f])];
    out.face_component[f] = l;
    ++out.faces_per_component[l];
  }
  return out;
}

}  // namespace lode::kernels
