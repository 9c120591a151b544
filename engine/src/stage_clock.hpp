// Per-stage timing and the progress/cancel protocol shared by every pipeline.
#pragma once

#include <algorithm>
#include <chrono>
#include <string>

#include "kernels/core/checkpoint.hpp"
#include "lode/control.hpp"
#include "lode/error.hpp"

namespace lode {

class StageClock {
 public:
  StageClock(Timings& out, const RunControl& control, std::string operation)
      : out_(out), control_(control), operation_(std::move(operation)), start_(Clock::now()), last_(start_) {}

  /// Closes the running stage under `name`, reports progress and honours cancellation.
  void stage(const std::string& name, double fraction_done) {
    const auto now = Clock::now();
    out_.emplace_back(name, std::chrono::duration<double>(now - last_).count());
    last_ = now;
    last_fraction_ = fraction_done;
    if (control_.progress) control_.progress(name, fraction_done);
    if (control_.cancel && control_.cancel->load(std::memory_order_relaxed))
      throw Cancelled(operation_ + ": cancelled after stage '" + name + "'");
  }
  /// A step inside the running stage (not timed apart): reports `fraction` under the stage's
  /// name and honours cancellation, so a stage of several long steps stops between them.
  void within(const std::string& name, double fraction) const {
    if (control_.progress) control_.progress(name, fraction);
    if (control_.cancel && control_.cancel->load(std::memory_order_relaxed))
      throw Cancelled(operation_ + ": cancelled during stage '" + name + "'");
  }
  /// For the kernels of the stage running now, which stage(name, to) will close: they poll the
  /// caller's cancel flag (lode::Cancelled naming the stage) and report their progress as the
  /// overall fraction between the last stage's and `to`. Keep the clock alive while they run.
  [[nodiscard]] kernels::Checkpoint checkpoint(const std::string& name, double to) const {
    kernels::Checkpoint cp;
    cp.cancel = control_.cancel;
    cp.stop = [what = operation_ + ": cancelled during stage '" + name + "'"](const char*) { throw Cancelled(what); };
    if (control_.progress)
      cp.progress = [&control = control_, name, from = last_fraction_, to](double f) {
        control.progress(name, from + std::clamp(f, 0.0, 1.0) * (to - from));
      };
    return cp;
  }
  void finish() { out_.emplace_back("total", std::chrono::duration<double>(Clock::now() - start_).count()); }

 private:
  using Clock = std::chrono::steady_clock;
  Timings& out_;
  const RunControl& control_;
  std::string operation_;
  Clock::time_point start_, last_;
  double last_fraction_ = 0;
};

}  // namespace lode
