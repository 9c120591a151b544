// Deterministic parallel helpers over oneTBB. Results never depend on scheduling: work is cut
// into fixed-size blocks whose partial results are combined in block order, so the same input
// gives the same bits with 1 or N threads.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace lode::kernels {

/// Runs f(begin, end) over [0, n) in blocks of `grain`; serial when n <= grain.
template <class F>
void parallel_blocks(std::size_t n, std::size_t grain, F&& f) {
  if (n == 0) return;
  if (n <= grain) {
    f(std::size_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end()); });
}

namespace detail {
/// The fixed blocks of parallel_filter and parallel_ranks, and in start[b] how many items of
/// the blocks before b keep(i) holds for (start[count]: all of them).
struct KeptBlocks {
  std::size_t count = 1, size = 0;
  std::vector<std::size_t> start;
};
template <class Keep>
KeptBlocks count_kept(std::size_t n, Keep& keep) {
  KeptBlocks b;
  b.count = std::clamp<std::size_t>(n / 16384, 1, 256);
  b.size = (n + b.count - 1) / b.count;
  b.start.assign(b.count + 1, 0);
  parallel_blocks(b.count, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t k = b0; k < b1; ++k) {
      std::size_t c = 0;
      for (std::size_t i = k * b.size; i < std::min(n, (k + 1) * b.size); ++i) c += keep(i) ? 1 : 0;
      b.start[k + 1] = c;
    }
  });
  for (std::size_t k = 0; k < b.count; ++k) b.start[k + 1] += b.start[k];
  return b;
}
}  // namespace detail

/// out = map(i) for every i in [0, n) with keep(i), in increasing i whatever the thread count;
/// counted, then written, in parallel over fixed blocks. `Out` is a vector-like container.
template <class Out, class Keep, class Map>
void parallel_filter(std::size_t n, Keep&& keep, Map&& map, Out& out) {
  const detail::KeptBlocks b = detail::count_kept(n, keep);
  out.resize(b.start[b.count]);
  parallel_blocks(b.count, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t k = b0; k < b1; ++k) {
      std::size_t at = b.start[k];
      for (std::size_t i = k * b.size; i < std::min(n, (k + 1) * b.size); ++i)
        if (keep(i)) out[at++] = map(i);
    }
  });
}

/// rank[i] = how many j < i keep(j) holds for, when it holds for i, else `none`: dense new ids
/// in the old order. Returns how many it holds for. Same blocks as parallel_filter.
template <class Ranks, class Keep>
std::size_t parallel_ranks(std::size_t n, Keep&& keep, Ranks& rank, typename Ranks::value_type none) {
  using T = typename Ranks::value_type;
  const detail::KeptBlocks b = detail::count_kept(n, keep);
  parallel_blocks(b.count, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t k = b0; k < b1; ++k) {
      std::size_t at = b.start[k];
      for (std::size_t i = k * b.size; i < std::min(n, (k + 1) * b.size); ++i) rank[i] = keep(i) ? static_cast<T>(at++) : none;
    }
  });
  return b.start[b.count];
}

/// Deterministic reduction: T partial = block(begin, end) over fixed blocks of `block` items,
/// combined left to right with combine(acc, partial). Floating-point sums come out identical
/// whatever the thread count because block boundaries and combine order are fixed.
template <class T, class Block, class Combine>
T deterministic_reduce(std::size_t n, std::size_t block, T init, Block&& block_fn, Combine&& combine) {
  if (n == 0) return init;
  const std::size_t nblocks = (n + block - 1) / block;
  std::vector<T> partial(nblocks, init);
  auto run = [&](std::size_t b) {
    const std::size_t lo = b * block;
    partial[b] = block_fn(lo, std::min(n, lo + block));
  };
  if (nblocks == 1) {
    run(0);
  } else {
    tbb::parallel_for(std::size_t{0}, nblocks, run);
  }
  T acc = init;
  for (const T& p : partial) acc = combine(acc, p);
  return acc;
}

}  // namespace lode::kernels
