#include "surfsynth/base/progress.hpp"

#include "surfsynth/base/errors.hpp"

namespace surfsynth {

std::string ProgressStage::text() const {
  if (level < 0) return name;
  return "level " + std::to_string(level) + "/" + std::to_string(levels - 1) + ": " + name;
}

void Progress::report(const ProgressStage& stage, int64_t done, int64_t total, bool force) {
  if (!callback_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && done != total && std::chrono::duration<double>(now - last_).count() < interval_) return;
  last_ = now;
  if (!callback_(stage, done, total)) throw Cancelled();
}

}  // namespace surfsynth
