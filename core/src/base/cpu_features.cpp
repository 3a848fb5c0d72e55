#include "surfsynth/base/cpu_features.hpp"

#ifdef SURFSYNTH_X86_64
#include <cpuid.h>
#endif

namespace surfsynth {

namespace {

bool detect_avx2() {
#ifdef SURFSYNTH_X86_64
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  if (!(c & bit_OSXSAVE) || !(c & bit_AVX)) return false;
  // The OS saves the AVX registers on a context switch: XCR0 bits 1 (SSE) and 2 (AVX).
  unsigned xcr0_low = 0, xcr0_high = 0;
  __asm__ volatile("xgetbv" : "=a"(xcr0_low), "=d"(xcr0_high) : "c"(0));
  if ((xcr0_low & 6u) != 6u) return false;
  if (__get_cpuid_max(0, nullptr) < 7) return false;
  __cpuid_count(7, 0, a, b, c, d);
  return (b & bit_AVX2) != 0;
#else
  return false;
#endif
}

}  // namespace

bool cpu_has_avx2() {
  static const bool has = detect_avx2();
  return has;
}

}  // namespace surfsynth
