#pragma once
// Progress reporting and cancellation for long native work. The callback runs on the thread that
// called into the core (never on a TBB worker), at most every `interval` seconds plus once at the end
// of each stage; returning false cancels the run by throwing Cancelled, so nothing half-made escapes.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace surfsynth {

// (stage, done, total) -> keep going?
using ProgressCallback = std::function<bool(const std::string& stage, int64_t done, int64_t total)>;

class Progress {
 public:
  explicit Progress(ProgressCallback callback = {}, double interval_seconds = 0.1)
      : callback_(std::move(callback)), interval_(interval_seconds) {}

  // Reports when the interval has passed (or always when `force`); throws Cancelled on a false return.
  void report(const std::string& stage, int64_t done, int64_t total, bool force = false);

 private:
  ProgressCallback callback_;
  double interval_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace surfsynth
