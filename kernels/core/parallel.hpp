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

/// out = map(i) for every i in [0, n) with keep(i), in increasing i whatever the thread count;
/// counted, then written, in parallel over fixed blocks. `Out` is a vector-like container.
template <class Out, class Keep, class Map>
void parallel_filter(std::size_t n, Keep&& keep, Map&& map, Out& out) {
  const std::size_t blocks = std::clamp<std::size_t>(n / 16384, 1, 256);
  const std::size_t block = (n + blocks - 1) / blocks;
  std::vector<std::size_t> start(blocks + 1, 0);
  parallel_blocks(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      std::size_t k = 0;
      for (std::size_t i = b * block; i < std::min(n, (b + 1) * block); ++i) k += keep(i) ? 1 : 0;
      start[b + 1] = k;
    }
  });
  for (std::size_t b = 0; b < blocks; ++b) start[b + 1] += start[b];
  out.resize(start[blocks]);
  parallel_blocks(blocks, 1, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      std::size_t at = start[b];
      for (std::size_t i = b * block; i < std::min(n, (b + 1) * block); ++i)
        if (keep(i)) out[at++] = map(i);
    }
  });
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
