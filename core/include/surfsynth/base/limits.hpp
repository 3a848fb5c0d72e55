#pragma once
// The limits and defaults every layer uses. The C++ checks read them here; the binding exports them
// (surfsynth.limits), so the Python package, the add-on's properties and the docs read the same values.
#include <cstdint>
#include <limits>

namespace surfsynth::limits {

// Pyramid levels K. Each level has 4x the faces of the one before: with the smallest useful base
// (kMinBaseFaces) 10 levels already reach 2^20 finest faces, and a sample needs 2^(K-1) px per side.
inline constexpr int kMaxLevels = 10;
inline constexpr int kDefaultLevels = 4;  // the paper's choice

// Faces of the base G0: a tetrahedron has 4, and the remesher's target is at least that.
inline constexpr int64_t kMinBaseFaces = 4;
// The smallest base the synthesis derives from a scale (smaller is a ValueError naming the smallest
// useful scale): below 8 faces a face's neighbourhood covers most of the surface. Asked for directly,
// base_faces may go down to kMinBaseFaces (tests and experiments).
inline constexpr int64_t kMinScaledBaseFaces = 8;
// Remeshing alone: the largest face count asked for (about 3 GB of OpenMesh connectivity).
inline constexpr int64_t kMaxRemeshFaces = 50'000'000;
// Finest faces of a surface hierarchy, and so of a synthesis: the coherent search holds about 400 bytes
// per finest face over all levels (1.63 GB measured at 4.2M faces), the exact ones about 1.6 KB: 2^24
// faces is the most that fits a 16 GB desktop beside Blender. One limit for the hierarchy and the
// synthesis: a surface hierarchy exists to be synthesized on.
inline constexpr int64_t kMaxFinestFaces = int64_t(1) << 24;

// Seeds are the native random engine's 64-bit unsigned integers.
inline constexpr uint64_t kMaxSeed = std::numeric_limits<uint64_t>::max();

// Copies of the sample across the object's bounding-box diagonal when neither a scale nor a face count
// is given.
inline constexpr double kDefaultScale = 3.0;

// The sample's largest side kept for synthesis. The exact searches' cost grows with the sample's area
// (about 48k candidate faces at 128 px, 200k at 256), so they keep the paper's small samples; the
// coherent search costs the same per face at any size, so it keeps a user's photo up to 1024 px.
inline constexpr int kExactMaxSampleSize = 128;
inline constexpr int kCoherentMaxSampleSize = 1024;
// A coherent run analyses the sample smaller than its max size when the scale would ask for more finest
// faces than this (about half a minute on two cores).
inline constexpr int64_t kCoherentFaceBudget = int64_t(1) << 21;

// Threads a caller may ask for (0 or none: all cores).
inline constexpr int kMaxThreads = 1024;

// Bakes: a 16K image of 4 float channels is 4 GB, the most a desktop holds beside Blender; a margin
// wider than 1024 texels fills more than the islands it pads.
inline constexpr int kMaxBakeSize = 16384;
inline constexpr int kMaxBakeMargin = 1024;

// The coherent search's knobs. Past these nothing was gained in measurements and the cost grows:
// a visit holds at most 256 candidates (its hash), which 6 proposals x (1 + k) and the random ones fill.
inline constexpr int kMaxCoherenceK = 64;
inline constexpr int kMaxPasses = 16;          // passes per level, finest or coarser
inline constexpr int kMaxRandomCandidates = 64;
inline constexpr double kMaxCoherenceBias = 100.0;
inline constexpr double kMaxStartPatchArea = 16.0;  // in sample areas

}  // namespace surfsynth::limits
