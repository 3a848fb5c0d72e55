#pragma once
// Gaussian convolution over the faces of one level (§4.5, eq. 5-6), the same on the analysis grid and
// on the surface: W_ij = exp(-(d_ij / sigma)^2 / 2) * area_j, d_ij the distance between face
// centroids, sigma the largest centroid distance between edge-adjacent faces of the level (the paper's;
// KernelWidth::Mean takes their mean, for measuring), support Omega(i) grown through edge adjacency
// while d_ij <= 3 sigma.
#include <cstdint>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

// The kernel of one level (or of the rows first_row.. of it) as compressed rows: face i's support is
// indices[offsets[i - first_row] .. offsets[i - first_row + 1]).
struct Kernel {
  double sigma = 0.0;
  int32_t first_row = 0;
  std::vector<int64_t> offsets;  // rows + 1
  std::vector<int32_t> indices;  // support faces j (i itself included)
  std::vector<float> weights;    // unnormalised W_ij

  int32_t face_count() const { return static_cast<int32_t>(offsets.size()) - 1; }
  int64_t begin(int32_t face) const { return offsets[face - first_row]; }
  int64_t end(int32_t face) const { return offsets[face - first_row + 1]; }
};

// Which centroid distance of edge-adjacent faces sets sigma.
enum class KernelWidth {
  Largest,  // the paper's (§4.5): the largest. On an irregular surface that is an outlier, 1.6-1.9 times
            // the typical one relative to the face size, so its kernels are wider than the lattice's
  Mean,     // the mean: the lattice's sigma to rounding (all its distances are equal), and on a surface
            // a kernel as wide relative to its faces as the lattice's (measurement: metrics.py's bands)
};
KernelWidth parse_kernel_width(const std::string& name);  // "largest" or "mean"; InputError otherwise

// What every row of a level's kernel shares: sigma, the support radius and the area normalisation.
struct KernelShape {
  double sigma = 0.0;
  double radius = 0.0;
  double area_scale = 1.0;
};
KernelShape kernel_shape(const Level& level, double support_sigmas = 3.0, KernelWidth width = KernelWidth::Largest);

// Rows [begin, end) of the level's kernel: the pyramid of a large surface builds and drops them a
// block at a time instead of holding the whole kernel (the largest array of a level).
Kernel build_kernel_rows(const Level& level, const KernelShape& shape, int32_t begin, int32_t end);
// The rows of the given faces, read by position: row r (kernel.begin(r)) is faces[r]'s. For sums over
// a few faces, or over faces that are not contiguous (a reduce reads the centre children only).
Kernel build_kernel_rows_at(const Level& level, const KernelShape& shape, const std::vector<int32_t>& faces);

// Largest centroid distance between two edge-adjacent faces (0 for a level without interior edges).
double max_adjacent_centroid_distance(const Level& level);
// Their mean (0 for a level without interior edges).
double mean_adjacent_centroid_distance(const Level& level);

// Builds the kernel of a level; support_sigmas = 3 is the paper's cut-off.
Kernel build_kernel(const Level& level, double support_sigmas = 3.0, KernelWidth width = KernelWidth::Largest);

// The normalised weighted sum over face's support of value_of(j), for the j that take(j) accepts:
// eq. 6 when every face is taken, eq. 7-8 when only the faces that inherited a value are (expand).
// Returns false, leaving out alone, when no face of the support was taken.
template <class Take, class ValueOf>
bool weighted_mean(const Kernel& kernel, int32_t face, Take take, ValueOf value_of, Rgb& out) {
  double acc[3] = {0, 0, 0}, total = 0;
  for (int64_t e = kernel.begin(face); e < kernel.end(face); ++e) {
    const int32_t j = kernel.indices[e];
    if (!take(j)) continue;
    const double w = kernel.weights[e];
    const Rgb& v = value_of(j);
    acc[0] += w * v[0];
    acc[1] += w * v[1];
    acc[2] += w * v[2];
    total += w;
  }
  if (!(total > 0)) return false;
  out = {float(acc[0] / total), float(acc[1] / total), float(acc[2] / total)};
  return true;
}

// v'_i = sum_j W_ij v_j / sum_j W_ij (eq. 6) for one face.
Rgb convolve_face(const Kernel& kernel, const FaceValues& values, int32_t face);

// Eq. 6 for every face, in parallel.
FaceValues convolve(const Kernel& kernel, const FaceValues& values);

}  // namespace surfsynth
