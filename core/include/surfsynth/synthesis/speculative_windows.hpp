#pragma once
// Speculate and validate, the one scheduler of the samplers that visit faces one by one (the exact fast
// search and the coherent search; docs/design.md "fast search"): a level's visits are taken in windows;
// each window's visits are evaluated in parallel on the state at its start, then committed one by one in
// visiting order, and a visit is evaluated again at its turn when an earlier visit of the same window
// changed a face of its neighbourhood, or when the sampler knows its evaluation went stale (a candidate
// it listed was picked since). The result is exactly the one-by-one result, whatever the window and the
// thread count: the window only trades parallel work against evaluations made again.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "surfsynth/synthesis/neighbourhood.hpp"

namespace surfsynth {

class SpeculativeWindows {
 public:
  // Neighbourhoods of a level of `faces` faces (the faces a visit reads); the window is window_for(faces)
  // unless given (tests: any window gives the same result).
  SpeculativeWindows(const Neighbourhoods& neighbourhoods, int32_t faces, int32_t window = 0)
      : neighbourhoods_(neighbourhoods), committed_in_(faces, -1), size_(window > 0 ? window : window_for(faces)) {}

  // Queries conflict with about 36 W / 2F of a window: about 2% at this size. The window depends on the
  // level size alone, so that nothing depends on the thread count.
  static int32_t window_for(int32_t faces) { return std::clamp<int32_t>(faces / 1024 / 32 * 32, 32, 512); }
  int32_t size() const { return size_; }

  // Visits order[begin..]. speculate(first, end) evaluates the visits first..end-1 (in parallel, into
  // the sampler's slots 0..end-first-1); commit(t, slot, window, neighbourhood_unchanged) takes visit
  // t, evaluating it again unless neighbourhood_unchanged and its slot is still good, and returns true
  // when every speculation went stale (a rise of cmin rescales every score), which ends the window.
  // `window` numbers windows across calls, so a sampler may mark its own state with it.
  template <class Speculate, class Commit>
  void run(const std::vector<int32_t>& order, int32_t begin, Speculate&& speculate, Commit&& commit) {
    const int32_t nf = int32_t(order.size());
    for (int32_t t = begin; t < nf; ++window_) {
      const int32_t first = t, end = std::min(nf, t + size_);
      speculate(first, end);
      for (; t < end; ++t) {
        const int32_t i = order[t];
        const int32_t* nb = neighbourhoods_.of(i);
        bool unchanged = true;
        for (int q = 0; unchanged && q < neighbourhoods_.size; ++q)
          unchanged = nb[q] == kNone || committed_in_[nb[q]] != window_;
        committed_in_[i] = window_;
        if (commit(t, t - first, window_, unchanged)) {
          ++t;
          break;
        }
      }
    }
  }

 private:
  const Neighbourhoods& neighbourhoods_;
  std::vector<int32_t> committed_in_;  // face -> the window that committed it
  int32_t size_;
  int32_t window_ = 0;
};

}  // namespace surfsynth
