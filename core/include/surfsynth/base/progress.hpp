#pragma once
// Progress reporting and cancellation for long native work. The callback runs on the thread that
// called into the core (never on a TBB worker), at most every `interval` seconds plus once at the end
// of each stage; returning false cancels the run by throwing Cancelled, so nothing half-made escapes.
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

namespace surfsynth {

// What is being done: a stage's name ("expand", "sampling", "bake: closest points", ...) and, inside
// the coarse-to-fine loop, the pyramid level k of K. Callers read the parts; text() is for people.
struct ProgressStage {
  ProgressStage(std::string stage_name, int stage_level = -1, int level_count = 0)  // implicit: a name alone
      : name(std::move(stage_name)), level(stage_level), levels(level_count) {}
  ProgressStage(const char* stage_name) : ProgressStage(std::string(stage_name)) {}
  std::string name;
  int level = -1;  // k, or -1 outside the levels
  int levels = 0;  // K when level >= 0
  std::string text() const;  // "level k/K-1: name", or the name alone
};

// (stage, done, total) -> keep going?
using ProgressCallback = std::function<bool(const ProgressStage& stage, int64_t done, int64_t total)>;

class Progress {
 public:
  explicit Progress(ProgressCallback callback = {}, double interval_seconds = 0.1)
      : callback_(std::move(callback)), interval_(interval_seconds) {}

  // Reports when the interval has passed (or always when `force`); throws Cancelled on a false return.
  void report(const ProgressStage& stage, int64_t done, int64_t total, bool force = false);

 private:
  ProgressCallback callback_;
  double interval_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace surfsynth
