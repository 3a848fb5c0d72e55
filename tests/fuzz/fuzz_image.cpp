// libFuzzer harness: bytes -> an H x W x C float image (C 0..5, H and W 0..72) and options ->
// build_analysis_pyramid. Bad images must be refused with InputError; the rest must give two
// pyramids of finite values on an m x m sample with m a multiple of 2^(levels-1).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fuzz_bytes.hpp"
#include "surfsynth/hierarchy/analysis_pyramid.hpp"
#include "surfsynth/base/errors.hpp"

using namespace surfsynth;

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_image: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Bytes in(data, size);
  const int64_t height = in.range(0, 72), width = in.range(0, 72), channels = in.range(0, 5);
  AnalysisOptions options;
  options.sample.levels = int(in.range(0, 5));
  const int max_sizes[] = {0, 8, 12, 16, 24, 32, 48, 256};
  options.sample.max_size = max_sizes[in.u8() % 8];
  options.upsample = (in.u8() & 1) ? UpsampleMode::Centre : UpsampleMode::Paper;
  // Exactly height * width * channels values: an over-read is an ASan report.
  std::vector<float> pixels(size_t(height * width * channels));
  const bool constant = in.u8() < 16;
  for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = constant && i >= size_t(channels) ? pixels[i % channels] : in.pixel();

  AnalysisPyramid pyramid;
  try {
    pyramid = build_analysis_pyramid(pixels.empty() ? nullptr : pixels.data(), height, width, channels, options);
  } catch (const InputError&) {
    return 0;
  }
  const int levels = options.sample.levels;
  if (pyramid.size <= 0 || pyramid.size % (1 << (levels - 1)) != 0) fail("sample side is not a multiple of 2^(K-1)");
  if (pyramid.size > std::min(height, width)) fail("sample side larger than the image");
  if (options.sample.max_size && pyramid.size > options.sample.max_size) fail("sample side above max_size");
  for (const Pyramid& grid : pyramid.grids) {
    if (int(grid.gaussian.size()) != levels) fail("wrong number of Gaussian levels");
    for (const auto& level : grid.gaussian)
      for (const Rgb& c : level)
        for (float v : c)
          if (!std::isfinite(v)) fail("non-finite Gaussian value");
  }
  return 0;
}
