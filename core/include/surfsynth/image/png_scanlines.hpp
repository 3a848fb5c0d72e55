#pragma once
// Undoing PNG's per-row prediction filters (PNG specification, section 9). The surfsynth package reads
// PNG itself so that 16-bit maps stay 16-bit (the image libraries at hand decode 16-bit colour to 8);
// zlib inflation happens in Python, and this loop, which is sequential along each row (the Paeth and
// average predictors read the pixel just decoded), runs here.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace surfsynth {

// filtered: `rows` rows, each one filter-type byte followed by `row_bytes` bytes; bytes_per_pixel
// (1..8) is the distance to the "left" byte. Returns rows * row_bytes unfiltered bytes. Throws
// InputError on a short buffer or an unknown filter type (a corrupt file).
std::vector<uint8_t> unfilter_png_scanlines(const uint8_t* filtered, size_t size, size_t rows, size_t row_bytes,
                                            int bytes_per_pixel);

}  // namespace surfsynth
