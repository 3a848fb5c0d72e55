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

// The version of `name` to call: name##_avx2 where the CPU has AVX2, else name##_portable (the only
// one built off x86-64).
#ifdef SURFSYNTH_X86_64
#define SURFSYNTH_PICK_AVX2(name) (::surfsynth::cpu_has_avx2() ? name##_avx2 : name##_portable)
#else
#define SURFSYNTH_PICK_AVX2(name) (name##_portable)
#endif
