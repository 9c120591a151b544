// A stable least-significant-digit radix sort, parallel over fixed blocks (per-block bucket
// counts, then a stable scatter from each block): a stable sort has one answer, so the result
// does not depend on the thread count. For large arrays of records with small integer keys
// (the distance band's leaf of each (leaf, face) pair), where a comparison sort spends
// log2(n) passes over the data and this spends bits / kRadixBits.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/core/parallel.hpp"

namespace lode::kernels {

inline constexpr int kRadixBits = 11;  // 2048 buckets a pass

/// The key_bits for keys below `count` (0 when there is at most one key value).
inline int radix_key_bits(uint64_t count) noexcept { return count > 1 ? static_cast<int>(std::bit_width(count - 1)) : 0; }

/// Sorts `data` stably by key(element), keys below 2^key_bits; `tmp` is scratch (resized).
template <class Vec, class Key>
void stable_radix_sort(Vec& data, Vec& tmp, Key&& key, int key_bits) {
  constexpr std::size_t kBuckets = std::size_t{1} << kRadixBits;
  const std::size_t n = data.size();
  if (n < 2 || key_bits <= 0) return;
  // Blocks of at least 16k elements, at most 64: the counts stay small next to the data.
  const std::size_t blocks = std::clamp<std::size_t>(n / 16384, 1, 64);
  tmp.resize(n);
  const std::size_t block = (n + blocks - 1) / blocks;
  // count[digit * blocks + b]: bucket-major, so the offsets are one sequential prefix sum.
  std::vector<std::size_t> count(kBuckets * blocks);
  for (int shift = 0; shift < key_bits; shift += kRadixBits) {
    auto digit = [&](const auto& e) { return static_cast<std::size_t>((key(e) >> shift) & (kBuckets - 1)); };
    // Each block counts into its own array (no cache line shared between threads), then
    // writes its column.
    parallel_blocks(blocks, 1, [&](std::size_t b0, std::size_t b1) {
      std::vector<std::size_t> local(kBuckets);
      for (std::size_t b = b0; b < b1; ++b) {
        std::fill(local.begin(), local.end(), 0);
        for (std::size_t i = b * block; i < std::min(n, (b + 1) * block); ++i) ++local[digit(data[i])];
        for (std::size_t d = 0; d < kBuckets; ++d) count[d * blocks + b] = local[d];
      }
    });
    // Offsets: bucket by bucket, and within a bucket block by block (stability).
    std::size_t sum = 0;
    for (std::size_t& c : count) {
      const std::size_t here = c;
      c = sum;
      sum += here;
    }
    parallel_blocks(blocks, 1, [&](std::size_t b0, std::size_t b1) {
      std::vector<std::size_t> at(kBuckets);
      for (std::size_t b = b0; b < b1; ++b) {
        for (std::size_t d = 0; d < kBuckets; ++d) at[d] = count[d * blocks + b];
        for (std::size_t i = b * block; i < std::min(n, (b + 1) * block); ++i) tmp[at[digit(data[i])]++] = data[i];
      }
    });
    data.swap(tmp);
  }
}

}  // namespace lode::kernels
