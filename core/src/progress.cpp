#include "surfsynth/progress.hpp"

#include "surfsynth/errors.hpp"

namespace surfsynth {

void Progress::report(const std::string& stage, int64_t done, int64_t total, bool force) {
  if (!callback_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && done != total && std::chrono::duration<double>(now - last_).count() < interval_) return;
  last_ = now;
  if (!callback_(stage, done, total)) throw Cancelled();
}

}  // namespace surfsynth
