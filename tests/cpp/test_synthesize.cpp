// The synthesis driver and its level samplers: the exact samplers agree pick for pick, the identity
// sampler gives the lattice back, every sampler is reproducible at any thread count, and the search
// benchmark compares the two exact searches on the same states.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "surface_fixtures.hpp"
#include "surfsynth/hierarchy/analysis_pyramid.hpp"
#include "surfsynth/synthesis/search_comparison.hpp"
#include "surfsynth/hierarchy/surface_hierarchy.hpp"
#include "surfsynth/base/errors.hpp"
#include "surfsynth/synthesis/synthesize.hpp"

using namespace surfsynth;

namespace {

constexpr int kLevels = 3;

// A 32 px sample with structure at several scales: smooth blobs plus fine noise.
AnalysisPyramid small_analysis() {
  constexpr int n = 32;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> values(n * n * 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c)
        values[(y * n + x) * 3 + c] =
            0.5f + 0.3f * float(std::sin(0.4 * x + c) * std::cos(0.3 * y)) + 0.2f * (u(rng) - 0.5f);
  AnalysisOptions options;
  options.sample.levels = kLevels;
  options.sample.max_size = 0;
  return build_analysis_pyramid(values.data(), n, n, 3, options);
}

std::shared_ptr<const Hierarchy> sphere_hierarchy() {
  const fixtures::Mesh sphere = fixtures::octasphere(3);
  SurfaceHierarchy built = build_surface_hierarchy(sphere.positions, sphere.faces, kLevels, 200, 1);
  return std::make_shared<const Hierarchy>(std::move(built.hierarchy));
}

SynthesisResult run(const std::shared_ptr<const Hierarchy>& surface, const AnalysisPyramid& analysis,
                    SynthesisOptions options) {
  PyramidOperators ops(surface, false);
  Progress progress;
  return synthesize(ops, analysis, options, progress);
}

void expect_same_result(const SynthesisResult& a, const SynthesisResult& b) {
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.rotation, b.rotation);
  ASSERT_EQ(a.values.size(), b.values.size());
  for (size_t i = 0; i < a.values.size(); ++i) ASSERT_EQ(a.values[i], b.values[i]) << "face " << i;
}

}  // namespace

TEST(Synthesis, FastAndExhaustiveSamplersPickTheSame) {
  const AnalysisPyramid analysis = small_analysis();
  const auto surface = sphere_hierarchy();
  for (SamplingMode sampling : {SamplingMode::Penalized, SamplingMode::Greedy}) {
    SynthesisOptions options;
    options.seed = 3;
    options.sampling = sampling;
    options.search = SearchMode::Exhaustive;
    const SynthesisResult exhaustive = run(surface, analysis, options);
    options.search = SearchMode::Fast;
    const SynthesisResult fast = run(surface, analysis, options);
    expect_same_result(exhaustive, fast);
    ASSERT_EQ(fast.levels.size(), size_t(kLevels));
    EXPECT_GT(fast.levels.back().exact_evaluations, 0);  // the fast sampler did run its search
    EXPECT_EQ(exhaustive.levels.back().exact_evaluations, 0);
  }
}

TEST(Synthesis, IdentitySamplerGivesTheLatticeBack) {
  const AnalysisPyramid analysis = small_analysis();
  SynthesisOptions options;
  options.debug_identity = true;
  const SynthesisResult r = run(analysis.operators->hierarchy, analysis, options);
  const FaceValues& finest = analysis.grids[0].gaussian[kLevels - 1];
  ASSERT_EQ(r.values.size(), finest.size());
  double worst = 0;
  for (size_t i = 0; i < finest.size(); ++i)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(r.values[i][c] - finest[i][c])));
  EXPECT_LT(worst, 1e-5);  // the inverse steps rebuild G(k) from the copied details: rounding only
  for (size_t i = 0; i < r.source.size(); ++i) ASSERT_EQ(r.source[i], int32_t(i));
  EXPECT_DOUBLE_EQ(r.coherence, 1.0);
}

TEST(Synthesis, EverySamplerIsReproducibleAtAnyThreadCount) {
  const AnalysisPyramid analysis = small_analysis();
  const auto surface = sphere_hierarchy();
  for (SearchMode search : {SearchMode::Fast, SearchMode::Exhaustive, SearchMode::Coherent}) {
    SynthesisOptions options;
    options.seed = 11;
    options.search = search;
    options.threads = 1;
    const SynthesisResult one = run(surface, analysis, options);
    options.threads = 2;
    const SynthesisResult two = run(surface, analysis, options);
    expect_same_result(one, two);
    EXPECT_EQ(one.source_corners, two.source_corners);
    options.seed = 12;
    const SynthesisResult other = run(surface, analysis, options);
    EXPECT_NE(one.source, other.source) << to_string(search) << ": the seed must matter";
  }
}

TEST(Synthesis, CoherentSamplerKeepsPatches) {
  const AnalysisPyramid analysis = small_analysis();
  const auto surface = sphere_hierarchy();
  SynthesisOptions options;
  options.search = SearchMode::Coherent;
  const SynthesisResult coherent = run(surface, analysis, options);
  options.search = SearchMode::Fast;
  const SynthesisResult fast = run(surface, analysis, options);
  EXPECT_GT(coherent.levels.back().continued, coherent.levels.back().faces / 2);
  // Independent exact picks continue each other only by chance (often on a sample this small).
  EXPECT_GT(coherent.coherence, fast.coherence + 0.3) << coherent.coherence << " vs " << fast.coherence;
}

TEST(Synthesis, SearchComparisonAgreesOnTheSameStates) {
  const AnalysisPyramid analysis = small_analysis();
  const auto surface = sphere_hierarchy();
  PyramidOperators ops(surface, false);
  Progress progress;
  SynthesisOptions options;
  options.threads = 1;
  const SearchComparison c = compare_searches(ops, analysis, options, 300, progress);
  EXPECT_EQ(c.queries, 300);
  EXPECT_EQ(c.identical, c.queries);
  EXPECT_GT(c.seconds_exhaustive, 0);
  EXPECT_GT(c.seconds_fast, 0);
}

TEST(SynthesisOptions, EveryNumberOfTheFieldTableIsRangeCheckedByName) {
  EXPECT_NO_THROW(check_synthesis_options(SynthesisOptions{}));
  int checked = 0;
  for (const SynthesisField& f : kSynthesisFields) {
    SynthesisOptions o;
    bool number = false;
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(o.*member)>;
          if constexpr (std::is_same_v<T, int> || std::is_same_v<T, double>) {
            o.*member = T(f.lowest - 1);
            number = true;
          }
        },
        f.member);
    if (!number) continue;
    ++checked;
    try {
      check_synthesis_options(o);
      ADD_FAILURE() << f.name << " below its range passed the check";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(f.name, 0), 0u) << e.what();
    }
  }
  EXPECT_EQ(checked, 8);  // every int and double row
  EXPECT_STREQ(to_string(parse_search_mode("fast")), "fast");
  EXPECT_THROW(parse_sampling_mode("penalised"), InputError);  // one spelling
  EXPECT_EQ(parse_continuation(kContinuations[0].name), SynthesisOptions{}.continuation);
}
