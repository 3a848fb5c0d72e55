#pragma once
// Gaussian and Laplacian pyramids over any hierarchy (§4.1, §4.4, §4.7), written once for both sides.
// Levels are indexed by resolution: G(k-1) = reduce(G(k)), L(k) = G(k) - expand(G(k-1)) for k >= 1,
// and the inverse step G(k) = L(k) + expand(G(k-1)) rebuilds the finest level exactly.
#include <memory>
#include <string>
#include <vector>

#include "surfsynth/hierarchy/convolution.hpp"
#include "surfsynth/hierarchy/hierarchy.hpp"

namespace surfsynth {

// Which children inherit their parent's value when upsampling (S(j) = 1 in eq. 7).
enum class UpsampleMode {
  Paper,   // §4.4: white faces inherit, black faces get zero; needs a 2-coloured hierarchy
  Centre,  // only centre children inherit: the analogue of zero insertion, needs no colouring
};

// Parses "paper" or "centre"; throws InputError naming the argument otherwise.
UpsampleMode parse_upsample_mode(const std::string& name);
const char* to_string(UpsampleMode mode);

// The per-level kernels of a hierarchy, shared by every pyramid over it. Built all at once by
// default; with build = false each level's kernel is built by ensure_kernel and can be dropped by
// release_kernel, so that synthesis holds one level's kernel at a time (they are the largest arrays).
struct PyramidOperators {
  explicit PyramidOperators(std::shared_ptr<const Hierarchy> hierarchy, bool build = true,
                            KernelWidth width = KernelWidth::Largest);

  void ensure_kernel(int k);
  void release_kernel(int k);

  std::shared_ptr<const Hierarchy> hierarchy;
  KernelWidth width = KernelWidth::Largest;  // synthesis and analysis: the paper's; measurement may ask Mean
  std::vector<Kernel> kernels;  // kernels[k] for k >= 1; kernels[0] is empty (never needed)
};

// G(k-1) from G(k): convolve at level k, then each parent takes its centre child's value. Uses
// ops.kernels[k] when it is built, else builds the centre children's rows a block at a time.
FaceValues reduce(const PyramidOperators& ops, int k, const FaceValues& gaussian_k);

// Level-k values from level k-1 values: upsample (S(j) per mode), then the normalised convolution of
// eq. 7-8, dividing by the weights of the faces that inherited a value. Uses ops.kernels[k] when it is
// built, else builds its rows a block at a time (same values, a block's memory). Throws InputError
// when the paper mode is asked of an uncoloured hierarchy.
FaceValues expand(const PyramidOperators& ops, int k, const FaceValues& coarse,
                    UpsampleMode mode);

struct Pyramid {
  std::vector<FaceValues> gaussian;   // gaussian[k], k = 0 coarsest
  std::vector<FaceValues> laplacian;  // laplacian[k] for k >= 1; laplacian[0] is empty
};

// Both pyramids of the finest-level values (#F of the finest level).
Pyramid build_pyramid(const PyramidOperators& ops, const FaceValues& finest, UpsampleMode mode);

// Per level k >= 1, the area-weighted mean squared Laplacian (per channel) of finest's pyramid, over at
// most `faces` faces of each level drawn at random (seeded; every face when the level has no more).
// Without held kernels, rows are built only where they are read: the reduce's centre children and the
// drawn faces, instead of the whole finest level that a full pyramid's expand convolves.
std::vector<double> band_energies(const PyramidOperators& ops, const FaceValues& finest, UpsampleMode mode,
                                  int32_t faces, uint64_t seed);

// One inverse Laplacian step (eq. 9): G(k) = L(k) + expand(G(k-1)).
FaceValues inverse_step(const PyramidOperators& ops, int k, const FaceValues& laplacian_k,
                         const FaceValues& gaussian_k_minus_1, UpsampleMode mode);

// The finest level rebuilt from gaussian[0] and the Laplacian levels.
FaceValues reconstruct(const PyramidOperators& ops, const Pyramid& pyramid, UpsampleMode mode);

}  // namespace surfsynth
