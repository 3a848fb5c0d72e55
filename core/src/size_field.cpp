#include "surfsynth/size_field.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

namespace surfsynth {

SizeField::SizeField(const std::vector<Vec3>& positions, const std::vector<Triangle>& faces,
                     const ClosestPointTree& surface)
    : positions_(positions), faces_(faces), surface_(surface), factor_(positions.size(), 1.0) {}

double SizeField::at(const Vec3& p) const {
  if (smallest_ >= 1.0) return 1.0;
  const ClosestHit hit = surface_.closest(p, hint_);
  hint_ = hit.primitive;
  const Triangle& t = faces_[size_t(hit.primitive)];
  return (factor_[t[0]] + factor_[t[1]] + factor_[t[2]]) / 3.0;
}

namespace {
double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
}  // namespace

int64_t SizeField::shorten_where_missed(const std::vector<Vec3>& mesh_positions, const std::vector<Triangle>& mesh_faces,
                                        double tolerance, double floor, double length, double grading) {
  if (neighbours_.empty()) {
    neighbours_.resize(positions_.size());
    for (const Triangle& t : faces_)
      for (int i = 0; i < 3; ++i) {
        neighbours_[t[i]].push_back(t[(i + 1) % 3]);
        neighbours_[t[(i + 1) % 3]].push_back(t[i]);
      }
    for (auto& n : neighbours_) std::sort(n.begin(), n.end()), n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  const ClosestPointTree tree(mesh_positions, mesh_faces);
  int64_t missed = 0;
  int32_t hint = kNone;
  for (size_t i = 0; i < positions_.size(); ++i) {
    if (neighbours_[i].empty()) continue;  // in no face
    const ClosestHit hit = tree.closest(positions_[i], hint);
    hint = hit.primitive;
    const double d = std::sqrt(hit.distance2);
    if (d <= tolerance) continue;
    ++missed;
    factor_[i] = std::max(floor, factor_[i] * std::max(0.5, std::sqrt(tolerance / d)));
  }
  if (missed == 0) return 0;
  // Grading, factor_i <= factor_j + grading * |p_i - p_j| / length: Dijkstra from the short parts.
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (size_t i = 0; i < factor_.size(); ++i)
    if (factor_[i] < 1.0) queue.push({factor_[i], int32_t(i)});
  while (!queue.empty()) {
    const auto [f, i] = queue.top();
    queue.pop();
    if (f > factor_[i]) continue;
    for (int32_t j : neighbours_[i]) {
      const double g = f + grading * distance(positions_[i], positions_[j]) / length;
      if (g < factor_[j]) factor_[j] = g, queue.push({g, j});
    }
  }
  smallest_ = *std::min_element(factor_.begin(), factor_.end());
  return missed;
}

}  // namespace surfsynth
