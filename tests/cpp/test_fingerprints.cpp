// Fingerprints: hashes of the core's outputs on a fixed set of inputs (remeshing, the analysis
// pyramid, synthesis in every search mode), checked against tests/data/fingerprints.txt. The same
// file is checked by the native build and by the cross-built suites (Windows under Wine), so results
// are the same bit for bit on every platform, compiler and standard library, and any change of an
// output is a visible change of that file.
//
// To rewrite the baseline after a change meant to alter outputs:
//   SURFSYNTH_WRITE_FINGERPRINTS=tests/data/fingerprints.txt build/tests/surfsynth_tests --gtest_filter='Fingerprints.*'
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "surface_fixtures.hpp"
#include "surfsynth/hierarchy/analysis_pyramid.hpp"
#include "surfsynth/remesh/remesh.hpp"
#include "surfsynth/hierarchy/surface_hierarchy.hpp"
#include "surfsynth/synthesis/synthesize.hpp"

using namespace surfsynth;

namespace {

// FNV-1a over the bytes of each array in turn (every platform built for is little-endian IEEE-754).
class Digest {
 public:
  template <class T>
  Digest& add(const std::vector<T>& values) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
    mix(values.size());
    for (size_t i = 0; i < values.size() * sizeof(T); ++i) hash_ = (hash_ ^ bytes[i]) * 1099511628211ull;
    return *this;
  }
  std::string hex() const {
    std::ostringstream out;
    out << std::hex;
    out.width(16);
    out.fill('0');
    out << hash_;
    return out.str();
  }

 private:
  void mix(uint64_t n) {
    for (int i = 0; i < 8; ++i) hash_ = (hash_ ^ ((n >> (8 * i)) & 0xff)) * 1099511628211ull;
  }
  uint64_t hash_ = 14695981039346656037ull;
};

// A 32 px sample from integer hashing only (no libm, no std:: distributions, which differ between
// standard libraries): value noise at three scales, in three channels.
std::vector<float> procedural_sample(int n) {
  auto noise = [](uint32_t x, uint32_t y, uint32_t c) {
    uint32_t h = x * 374761393u + y * 668265263u + c * 2246822519u;
    h = (h ^ (h >> 13)) * 1274126177u;
    return float((h ^ (h >> 16)) & 0xffff) / 65535.0f;
  };
  std::vector<float> values(size_t(n) * n * 3, 0.0f);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c)
        values[(size_t(y) * n + x) * 3 + c] =
            0.5f * noise(x / 8, y / 8, c) + 0.3f * noise(x / 4, y / 4, c + 3) + 0.2f * noise(x, y, c + 6);
  return values;
}

std::map<std::string, std::string> compute_fingerprints() {
  std::map<std::string, std::string> out;
  const std::vector<std::pair<std::string, fixtures::Mesh>> meshes = {
      {"sphere", fixtures::octasphere(3)}, {"torus", fixtures::torus(40, 16)}, {"cylinder", fixtures::cylinder(30, 15)}};
  for (const auto& [name, mesh] : meshes)
    for (const std::string mode : {"auto", "off"}) {
      RemeshOptions options;
      options.target_faces = 1500;
      options.seed = 1;
      options.two_colourable = parse_mode(kTwoColourableModes, "two_colourable", mode);
      const RemeshResult r = remesh(mesh.positions, mesh.faces, options);
      out["remesh/" + name + "/" + mode] = Digest().add(r.positions).add(r.faces).add(r.parity).hex();
    }

  constexpr int kLevels = 3, kSize = 32;
  const std::vector<float> sample = procedural_sample(kSize);
  AnalysisOptions analysis_options;
  analysis_options.sample.levels = kLevels;
  analysis_options.sample.max_size = 0;
  const AnalysisPyramid analysis = build_analysis_pyramid(sample.data(), kSize, kSize, 3, analysis_options);
  for (int g = 0; g < 2; ++g) {
    Digest d;
    for (const FaceValues& level : analysis.grids[g].gaussian) d.add(level);
    for (const FaceValues& level : analysis.grids[g].laplacian) d.add(level);
    out["analysis/grid" + std::to_string(g)] = d.hex();
  }

  const fixtures::Mesh sphere = fixtures::octasphere(3);
  auto surface = std::make_shared<const Hierarchy>(
      build_surface_hierarchy(sphere.positions, sphere.faces, kLevels, 200, 1).hierarchy);
  for (const SearchMode search : {SearchMode::Fast, SearchMode::Exhaustive, SearchMode::Coherent}) {
    SynthesisOptions options;
    options.seed = 3;
    options.search = search;
    PyramidOperators ops(surface, false);
    Progress progress;
    const SynthesisResult r = synthesize(ops, analysis, options, progress);
    out[std::string("synthesize/sphere/") + to_string(search)] =
        Digest().add(r.values).add(r.source).add(r.rotation).add(r.source_corners).hex();
  }
  return out;
}

std::map<std::string, std::string> read_baseline(const std::string& path) {
  std::map<std::string, std::string> baseline;
  std::ifstream in(path);
  std::string name, hash;
  while (in >> name >> hash) baseline[name] = hash;
  return baseline;
}

}  // namespace

TEST(Fingerprints, MatchTheBaselineOnEveryPlatform) {
  const std::map<std::string, std::string> found = compute_fingerprints();
  if (const char* write = std::getenv("SURFSYNTH_WRITE_FINGERPRINTS")) {
    std::ofstream out(write);
    for (const auto& [name, hash] : found) out << name << ' ' << hash << '\n';
    GTEST_SKIP() << "wrote " << found.size() << " fingerprints to " << write;
  }
  const std::string path = fixtures::test_data_dir() + "/fingerprints.txt";
  const std::map<std::string, std::string> baseline = read_baseline(path);
  ASSERT_FALSE(baseline.empty()) << "no fingerprints in " << path;
  for (const auto& [name, hash] : found) {
    const auto it = baseline.find(name);
    ASSERT_NE(it, baseline.end()) << name << " is not in " << path;
    EXPECT_EQ(it->second, hash) << name << " differs from " << path;
  }
  EXPECT_EQ(baseline.size(), found.size()) << path << " lists fingerprints no longer computed";
}
