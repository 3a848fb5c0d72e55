#pragma once
// Run-time CPU features that pick the hand-vectorised search paths. Every path gives the same
// results (the vector code only prunes or computes the same lane-ordered sums), so the choice never
// changes an output, only its speed.
//
// Detected with cpuid and xgetbv, not __builtin_cpu_supports: that builtin needs the compiler
// runtime's CPU model (libgcc, compiler-rt), which the MinGW and macOS cross targets do not link.

#if defined(__x86_64__) || defined(_M_X64)
#define SURFSYNTH_X86_64 1
#endif

namespace surfsynth {

// True when the CPU and the operating system support AVX2 (false on every non-x86-64 target).
bool cpu_has_avx2();

}  // namespace surfsynth
