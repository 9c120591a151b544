// A per-element index that is reset sparsely: between uses every entry is kNone, so a kernel
// that touches k entries of an n-element mesh pays O(k), not O(n) (and no page faults for a
// fresh O(n) array). A resident model owns these and lends them to its kernels, which is what
// lets the cost of a small update follow its region rather than the model's size.
//
// The entries live in pages of 1,024 that are allocated the first time one of their entries is
// set, so the memory follows the region too: an update of a 1M-face model used to hold several
// whole-mesh arrays of these (2 MB each at 500k vertices) for a ROI of a few per cent of it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

namespace lode::kernels {

class IndexScratch {
 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  /// Makes room for ids below n (their entries read kNone).
  void ensure(std::size_t n) {
    const std::size_t pages = (n + kPage - 1) >> kPageBits;
    if (pages_.size() < pages) pages_.resize(pages);
  }
  [[nodiscard]] uint32_t get(uint32_t i) const noexcept {
    const std::size_t p = i >> kPageBits;
    if (p >= pages_.size() || !pages_[p]) return kNone;
    return pages_[p][i & kMask];
  }
  /// i must be below the last ensure(n). Not thread-safe (it may allocate a page).
  void set(uint32_t i, uint32_t value) {
    std::unique_ptr<uint32_t[]>& page = pages_[i >> kPageBits];
    if (!page) {
      page = std::make_unique_for_overwrite<uint32_t[]>(kPage);
      std::fill_n(page.get(), kPage, kNone);
    }
    uint32_t& slot = page[i & kMask];
    if (slot == kNone) used_.push_back(i);
    slot = value;
  }
  /// Back to all-kNone, in time proportional to the entries set since the last reset (the
  /// pages stay allocated for the next use).
  void reset() noexcept {
    for (uint32_t i : used_) pages_[i >> kPageBits][i & kMask] = kNone;
    used_.clear();
  }

 private:
  static constexpr uint32_t kPageBits = 10, kPage = 1u << kPageBits, kMask = kPage - 1;
  std::vector<std::unique_ptr<uint32_t[]>> pages_;
  std::vector<uint32_t> used_;
};

}  // namespace lode::kernels
