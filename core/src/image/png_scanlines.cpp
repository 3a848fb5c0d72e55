#include "surfsynth/image/png_scanlines.hpp"

#include <cstdlib>
#include <string>

#include "surfsynth/base/errors.hpp"

namespace surfsynth {

namespace {

uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return uint8_t(a);
  return uint8_t(pb <= pc ? b : c);
}

}  // namespace

std::vector<uint8_t> unfilter_png_scanlines(const uint8_t* filtered, size_t size, size_t rows, size_t row_bytes,
                                            int bytes_per_pixel) {
  if (bytes_per_pixel < 1 || bytes_per_pixel > 8) throw InputError("PNG: bytes per pixel must be 1..8");
  if (row_bytes == 0 || rows == 0 || size / (row_bytes + 1) < rows)
    throw InputError("PNG: the image data is shorter than its header says (a truncated file?)");
  std::vector<uint8_t> out(rows * row_bytes);
  const size_t bpp = size_t(bytes_per_pixel);
  for (size_t y = 0; y < rows; ++y) {
    const uint8_t type = filtered[y * (row_bytes + 1)];
    const uint8_t* in = filtered + y * (row_bytes + 1) + 1;
    uint8_t* row = out.data() + y * row_bytes;
    const uint8_t* up = y > 0 ? row - row_bytes : nullptr;
    for (size_t x = 0; x < row_bytes; ++x) {
      const int a = x >= bpp ? row[x - bpp] : 0;
      const int b = up ? up[x] : 0;
      const int c = up && x >= bpp ? up[x - bpp] : 0;
      int predicted;
      switch (type) {
        case 0: predicted = 0; break;
        case 1: predicted = a; break;
        case 2: predicted = b; break;
        case 3: predicted = (a + b) / 2; break;
        case 4: predicted = paeth(a, b, c); break;
        default:
          throw InputError("PNG: row " + std::to_string(y) + " has the unknown filter type " + std::to_string(type) +
                           " (a corrupt file?)");
      }
      row[x] = uint8_t(in[x] + predicted);
    }
  }
  return out;
}

}  // namespace surfsynth
