#pragma once

// IDENT_ALSO_FOR_AVX2 before a function compiles it a second time for AVX2
// (GCC's target_clones, on x86-64), the loader choosing the version for the
// CPU. No FMA: both versions round alike, so results do not depend on the
// machine. Not under AddressSanitizer or ThreadSanitizer: the loader runs
// the chooser before their runtimes are ready, and it crashes.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define IDENT_ALSO_FOR_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define IDENT_ALSO_FOR_AVX2
#endif
