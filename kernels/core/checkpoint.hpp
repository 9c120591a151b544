// Cancellation and progress inside a long kernel. The caller's flag is polled with a relaxed
// atomic load (a plain load on x86), cheap enough for every block of a few thousand items; when
// it is raised the kernel calls halt(), which throws: the caller's own exception when it gave
// one (the engine gives lode::Cancelled), else Interrupted. Thrown inside a TBB loop, the
// exception cancels the loop's other tasks and comes out of parallel_for in the calling thread,
// so a kernel stops within one block whatever its depth; its partial results are dropped by the
// caller, who asked for the stop.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>

namespace lode::kernels {

/// What halt() throws when the caller gave no exception of its own.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Checkpoint {
  /// Raised by the caller to stop the kernel; null: never.
  const std::atomic<bool>* cancel = nullptr;
  /// Throws the caller's exception for a stop at `where` (the kernel's name for its loop).
  std::function<void(const char* where)> stop;
  /// The fraction (0..1) of the kernel's work done. Called from any worker thread (the callee
  /// serialises), with fractions that may arrive slightly out of order.
  std::function<void(double fraction)> progress;

  [[nodiscard]] bool raised() const noexcept { return cancel && cancel->load(std::memory_order_relaxed); }
  void poll(const char* where) const {
    if (raised()) halt(where);
  }
  [[noreturn]] void halt(const char* where) const {
    if (stop) stop(where);
    throw Interrupted(std::string(where) + ": cancelled");
  }
  void report(double fraction) const {
    if (progress) progress(fraction);
  }
};

/// Counts the items of a kernel's work done, from any thread, polling the cancel flag at each
/// add() and reporting progress each time another hundredth of `total` is done (so a callback
/// that draws is called at most ~100 times per kernel). Call add() per block, not per item.
class WorkMeter {
 public:
  WorkMeter(const Checkpoint* checkpoint, std::size_t total, const char* where)
      : cp_(checkpoint), total_(total), where_(where) {}
  void add(std::size_t items) {
    if (!cp_) return;
    cp_->poll(where_);
    if (!cp_->progress || total_ == 0) return;
    const std::size_t after = done_.fetch_add(items, std::memory_order_relaxed) + items;
    // Each hundredth once, by the thread that got there first (the callee still sees them
    // slightly out of order when two threads report at once).
    const std::size_t hundredths = std::min<std::size_t>(100, after * 100 / total_);
    std::size_t shown = shown_.load(std::memory_order_relaxed);
    while (hundredths > shown)
      if (shown_.compare_exchange_weak(shown, hundredths, std::memory_order_relaxed)) {
        cp_->report(static_cast<double>(hundredths) / 100.0);
        break;
      }
  }

 private:
  const Checkpoint* cp_;
  std::size_t total_;
  const char* where_;
  std::atomic<std::size_t> done_{0}, shown_{0};
};

}  // namespace lode::kernels
