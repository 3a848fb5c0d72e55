#pragma once
// The count penalty of the paper's sampling (§3.2, Algorithm 2): candidate m's distance is scaled by
// base^(c(m) - cmin), c(m) the times m was picked at this level, so that over-used candidates give
// way and the sample's first-order statistics survive.
#include <cmath>
#include <cstdint>
#include <vector>
#include "surfsynth/base/portable_math.hpp"

namespace surfsynth {

// factor[m] = base^(2 (c(m) - cmin)) on squared distances, kept up to
// date in amortised O(1) per pick (cmin rises only after every candidate has been picked again).
class CountPenalty {
 public:
  CountPenalty(int32_t candidates, double base, bool active)
      : counts_(candidates, 0), factor_(candidates, 1.0), lower_(candidates, 1.0f), histogram_{candidates},
        base_(base), active_(active) {}

  const std::vector<double>& factor() const { return factor_; }
  // A float copy rounded down, for the search's lower bounds.
  const std::vector<float>& factor_lower() const { return lower_; }

  // Counts a pick of candidate m; returns true when every factor changed (cmin rose).
  bool picked(int32_t m) {
    const int32_t c = ++counts_[m];
    if (histogram_.size() <= size_t(c)) histogram_.push_back(0);
    --histogram_[c - 1];
    ++histogram_[c];
    if (!active_) return false;
    if (histogram_[cmin_] == 0) {
      ++cmin_;
      for (size_t j = 0; j < counts_.size(); ++j) set(int32_t(j), power(counts_[j] - cmin_));
      return true;
    }
    set(m, power(c - cmin_));
    return false;
  }

 private:
  void set(int32_t m, double f) {
    factor_[m] = f;
    float lo = static_cast<float>(f);
    if (double(lo) > f) lo = std::nextafter(lo, 0.0f);
    lower_[m] = lo;
  }

  double power(int32_t delta) {
    while (powers_.size() <= size_t(delta)) powers_.push_back(pmath::pow(base_, 2.0 * double(powers_.size())));
    return powers_[delta];
  }

  std::vector<int32_t> counts_;
  std::vector<double> factor_;
  std::vector<float> lower_;
  std::vector<int32_t> histogram_;  // how many candidates have each count
  std::vector<double> powers_;
  int32_t cmin_ = 0;
  double base_;
  bool active_;
};

}  // namespace surfsynth
