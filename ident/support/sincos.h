#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace ident {

/// |x| up to which SinCos reduces the argument itself (k = x 2/pi fits 17
/// bits, so k times each 33-bit part of pi/2 is exact); beyond, or for a
/// non-finite x, it calls std::sin and std::cos.
constexpr double kSinCosReducedRange = 1e5;

/// sin(x) and cos(x) at once, within 1-2 ulp of std::sin and std::cos
/// (tests/sincos_test.cc measures it). Every joint of every state needs
/// both: glibc's sincos was 20-30 % of the regressor's and the inverse
/// dynamics' time, and this one is branch-free in the reduced range, so a
/// loop over a chain's joints vectorises.
///
/// x = k pi/2 + r with |r| <= pi/4 (Cody-Waite: pi/2 in three parts), then
/// Taylor polynomials to degree 17 and 18, whose first omitted terms are
/// below 1e-19 on that interval, and a swap by the quadrant k mod 4.
/// The branch-free core for |x| <= kSinCosReducedRange.
inline void SinCosInRange(double x, double* s, double* c) {
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kPiOver2High = 0x1.921fb54400000p+0;  // 33 bits
  constexpr double kPiOver2Mid = 0x1.0b4611a600000p-34;  // next 33 bits
  constexpr double kPiOver2Low = 0x1.3198a2e037073p-69;  // the rest
  // Round to nearest by the 1.5 * 2^52 shift: no SSE4.1 needed, and the
  // integer k sits in the low bits of the shifted value.
  constexpr double kShift = 0x1.8p52;
  const double shifted = x * kTwoOverPi + kShift;
  const double k = shifted - kShift;
  std::uint64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  const double r = ((x - k * kPiOver2High) - k * kPiOver2Mid) - k * kPiOver2Low;
  const double r2 = r * r;
  // 1/n! with alternating signs, highest degree first.
  const double sin_r =
      r + r * r2 *
              (-0x1.5555555555555p-3 +
               r2 * (0x1.1111111111111p-7 +
                     r2 * (-0x1.a01a01a01a01ap-13 +
                           r2 * (0x1.71de3a556c734p-19 +
                                 r2 * (-0x1.ae64567f544e4p-26 +
                                       r2 * (0x1.6124613a86d09p-33 +
                                             r2 * (-0x1.ae7f3e733b81fp-41 +
                                                   r2 * 0x1.952c77030ad4ap-49)))))));
  const double cos_r =
      1.0 +
      r2 * (-0.5 +
            r2 * (0x1.5555555555555p-5 +
                  r2 * (-0x1.6c16c16c16c17p-10 +
                        r2 * (0x1.a01a01a01a01ap-16 +
                              r2 * (-0x1.27e4fb7789f5cp-22 +
                                    r2 * (0x1.1eed8eff8d898p-29 +
                                          r2 * (-0x1.93974a8c07c9dp-37 +
                                                r2 * (0x1.ae7f3e733b81fp-45 +
                                                      r2 * -0x1.6827863b97d97p-53))))))));
  // Quadrant k mod 4: (sin, cos) = (sr, cr), (cr, -sr), (-sr, -cr),
  // (-cr, sr). Picked and sign-flipped with bit operations, which
  // vectorise (SSE2 has no 64-bit integer compare for a select).
  std::uint64_t sr, cr;
  std::memcpy(&sr, &sin_r, sizeof sr);
  std::memcpy(&cr, &cos_r, sizeof cr);
  const std::uint64_t odd = 0 - (bits & 1);  // all ones for k odd
  const std::uint64_t sign = std::uint64_t{1} << 63;
  const std::uint64_t sin_bits = ((cr & odd) | (sr & ~odd)) ^ ((bits << 62) & sign);
  const std::uint64_t cos_bits =
      ((sr & odd) | (cr & ~odd)) ^ (((bits + 1) << 62) & sign);
  std::memcpy(s, &sin_bits, sizeof sin_bits);
  std::memcpy(c, &cos_bits, sizeof cos_bits);
}

inline void SinCos(double x, double* s, double* c) {
  if (std::abs(x) <= kSinCosReducedRange) {
    SinCosInRange(x, s, c);
  } else {
    *s = std::sin(x);
    *c = std::cos(x);
  }
}

/// SinCos of x[0..count), in a loop that vectorises when all are in range.
inline void SinCos(const double* x, int count, double* s, double* c) {
  bool in_range = true;
  for (int i = 0; i < count; ++i) {
    in_range &= std::abs(x[i]) <= kSinCosReducedRange;
  }
  if (in_range) {
    for (int i = 0; i < count; ++i) SinCosInRange(x[i], &s[i], &c[i]);
  } else {
    for (int i = 0; i < count; ++i) SinCos(x[i], &s[i], &c[i]);
  }
}

}  // namespace ident
