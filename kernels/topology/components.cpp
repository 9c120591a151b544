// Concurrent union-find over vertices; see components.hpp.
#include "kernels/topology/components.hpp"

#include <atomic>

#include "kernels/core/parallel.hpp"
#include "kernels/core/union_find.hpp"

namespace lode::kernels {
Components connected_components(std::span<const uint32_t> tri, std::size_t num_vertices) {
  const std::size_t nf = tri.size() / 3;
  // Per-vertex arrays on huge pages, filled by parallel passes (label only at the roots, the
  // only entries read): at 1M faces their ~2,000 first-touch faults on 4 KiB pages cost ~25 ms
  // on the project's VM, as much as the work.
  std::vector<uint32_t, HugePageNoInitAllocator<uint32_t>> parent(num_vertices), label(num_vertices);
  std::vector<uint8_t, HugePageNoInitAllocator<uint8_t>> used(num_vertices);
  parallel_blocks(num_vertices, 1 << 16, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t v = lo; v < hi; ++v) parent[v] = static_cast<uint32_t>(v), used[v] = 0;
  });
  parallel_blocks(nf, 8192, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f) {
      unite(parent, tri[3 * f], tri[3 * f + 1]);
      unite(parent, tri[3 * f], tri[3 * f + 2]);
      // Only vertices used by faces make components (the same byte from any thread).
      for (int k = 0; k < 3; ++k) std::atomic_ref<uint8_t>(used[tri[3 * f + k]]).store(1, std::memory_order_relaxed);
    }
  });
  // Every vertex straight under its root (the smallest id of its set; linking a vertex to its
  // root is what path halving does too), then the roots numbered in vertex order.
  parallel_blocks(num_vertices, 1 << 14, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t v = lo; v < hi; ++v)
      std::atomic_ref<uint32_t>(parent[v]).store(find_root(parent, static_cast<uint32_t>(v)), std::memory_order_relaxed);
  });
  Components out;
  for (std::size_t v = 0; v < num_vertices; ++v)
    if (parent[v] == v && used[v]) label[v] = out.count++;  // only roots' labels are read
  out.face_component.resize(nf);
  parallel_blocks(nf, 1 << 14, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t f = lo; f < hi; ++f) out.face_component[f] = label[parent[tri[3 * f]]];
  });
  out.faces_per_component.assign(out.count, 0);
  for (std::size_t f = 0; f < nf; ++f) ++out.faces_per_component[out.face_component[f]];
  return out;
}

}  // namespace lode::kernels
