#pragma once

// Four doubles as one value (GCC and clang vector extensions), loaded and
// stored without alignment, for the kernels of least_squares.cc and
// all_finite.cc. Their arithmetic is lane by lane whatever the target: one
// AVX register in a function's AVX2 clone, two SSE2 ones (or NEON)
// elsewhere, with the same results to the bit.
// (GCC warns that passing them by value changes the ABI without AVX; they
// never cross a call, the helpers are inlined. The warning comes at the end
// of the file, so it is off for all of a file that includes this.)
#pragma GCC diagnostic ignored "-Wpsabi"

namespace ident {
namespace internal {
namespace quad {

typedef double Quad __attribute__((vector_size(32)));
typedef double UnalignedQuad
    __attribute__((vector_size(32), aligned(8), may_alias));

inline Quad Load(const double* p) {
  return *reinterpret_cast<const UnalignedQuad*>(p);
}
inline void Store(double* p, Quad v) {
  *reinterpret_cast<UnalignedQuad*>(p) = v;
}
/// The lanes summed as (0 + 1) + (2 + 3).
inline double Sum(Quad v) { return (v[0] + v[1]) + (v[2] + v[3]); }
inline Quad Broadcast(double w) {
  const Quad v = {w, w, w, w};
  return v;
}

}  // namespace quad
}  // namespace internal
}  // namespace ident
