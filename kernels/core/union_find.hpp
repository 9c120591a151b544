// A concurrent union-find over ids 0..n-1 (parent array, path halving, compare-and-swap links)
// that always links the larger root under the smaller: whatever the order of the unions, and
// so whatever the thread count, every set's root is its smallest id.
#pragma once

#include <atomic>
#include <cstdint>
#include <span>
#include <utility>

namespace lode::kernels {

inline uint32_t find_root(std::span<uint32_t> parent, uint32_t x) {
  for (;;) {
    const uint32_t p = std::atomic_ref<uint32_t>(parent[x]).load(std::memory_order_relaxed);
    if (p == x) return x;
    // Path halving; a lost race only skips a shortcut, never breaks the forest.
    const uint32_t gp = std::atomic_ref<uint32_t>(parent[p]).load(std::memory_order_relaxed);
    uint32_t expected = p;
    std::atomic_ref<uint32_t>(parent[x]).compare_exchange_weak(expected, gp, std::memory_order_relaxed);
    x = gp;
  }
}

inline void unite(std::span<uint32_t> parent, uint32_t a, uint32_t b) {
  for (;;) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a == b) return;
    if (a < b) std::swap(a, b);  // link the larger root under the smaller
    uint32_t expected = a;
    if (std::atomic_ref<uint32_t>(parent[a]).compare_exchange_strong(expected, b, std::memory_order_relaxed)) return;
  }
}

}  // namespace lode::kernels
