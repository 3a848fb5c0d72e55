#pragma once
// Reading a fuzzer's bytes as small numbers: every read succeeds (zeros once the input runs out), so
// any byte string decodes to some input.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace surfsynth::fuzz {

class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint16_t u16() { return uint16_t(u8() | (u8() << 8)); }
  // An integer in [lo, hi].
  int64_t range(int64_t lo, int64_t hi) { return lo + int64_t(u16()) % (hi - lo + 1); }
  // A coordinate: mostly a small lattice value in [-2, 2], sometimes a raw double (NaN, inf, huge,
  // denormal), sometimes scaled far up or down.
  double coordinate() {
    const uint8_t kind = u8();
    if (kind < 200) return (int(u8()) - 128) / 32.0;
    if (kind < 220) {
      double d;
      uint8_t raw[8];
      for (uint8_t& b : raw) b = u8();
      std::memcpy(&d, raw, 8);
      return d;
    }
    if (kind < 240) return (int(u8()) - 128) * 1e-7;
    return (int(u8()) - 128) * 1e6;
  }
  // A pixel value: mostly in [0, 1], sometimes outside it or not finite.
  float pixel() {
    const uint8_t kind = u8();
    if (kind < 240) return u8() / 255.0f;
    switch (kind % 4) {
      case 0: return std::numeric_limits<float>::quiet_NaN();
      case 1: return std::numeric_limits<float>::infinity();
      case 2: return -1e30f;
      default: return (int(u8()) - 128) * 10.0f;
    }
  }
  bool empty() const { return pos_ >= size_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace surfsynth::fuzz
