#pragma once
// Small numeric kernels of the exact solver, inline because every closed-form evaluation uses
// them: NaN-aware fmax/fmin, minimal complex arithmetic, e^{ix}, e^x and phi1. Model takes the
// forcing angle's sine and cosine at the start and the stop from expi too.

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace liftoff::detail::exact {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 2.0 * M_PI;

// Two doubles side by side (a GCC and Clang vector extension): one SSE2 operation serves a pair
// of independent terms, each lane computed as its scalar form would be, to the same bits.
typedef double V2 __attribute__((vector_size(16)));

// std::fmax and std::fmin with their NaN rule (a NaN argument loses), inlined: without
// -ffast-math the std versions are library calls.
inline double fmax_(double a, double b) { return (a > b || b != b) ? a : b; }
inline double fmin_(double a, double b) { return (a < b || b != b) ? a : b; }

// Minimal complex arithmetic: std::complex's operator* calls __muldc3 (inf/NaN recovery) unless
// -ffast-math, which costs more than the rest of an evaluation.
struct Cx {
  double re, im;
};
inline Cx operator+(Cx a, Cx b) { return {a.re + b.re, a.im + b.im}; }
inline Cx operator-(Cx a, Cx b) { return {a.re - b.re, a.im - b.im}; }
inline Cx operator*(Cx a, Cx b) { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
inline Cx operator*(double s, Cx a) { return {s * a.re, s * a.im}; }
inline Cx conj(Cx a) { return {a.re, -a.im}; }
inline Cx inverse(Cx a) {
  const double d = a.re * a.re + a.im * a.im;
  return {a.re / d, -a.im / d};
}
// cos x + i sin x, inlined: Cody-Waite reduction by multiples of pi/2 (three parts, exact
// products for |n| < 2^20) and fdlibm's kernels on |r| <= pi/4, within about an ulp of the
// library's; libm beyond |x| = 1e5 (and for non-finite x). The pieces below serve expi (one
// angle, the sine's and cosine's polynomials side by side) and expi2 (two angles side by side),
// written once for T = double and T = V2.
namespace expi_kernel {

// fdlibm's __kernel_sin (S1, then S2-S6 in z = r^2) and __kernel_cos (C1-C6) coefficients.
constexpr double S1 = -1.66666666666666324348e-01;
constexpr double S[5] = {8.33333333332248946124e-03, -1.98412698298579493134e-04, 2.75573137070700676789e-06,
                         -2.50507602534068634195e-08, 1.58969099521155010221e-10};
constexpr double C[6] = {4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05,
                         -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11};

// x = n pi/2 + r: n rounded to nearest by the 1.5 * 2^52 shift (|x| <= 1e5 keeps the product far
// below 2^51), r with pi/2 in three parts.
template <class T>
T quarter_turns(T x) {
  return (x * 0.63661977236758134308 + 6755399441055744.0) - 6755399441055744.0;
}
template <class T>
T reduce(T x, T n) {
  return ((x - n * 1.57079632673412561417e+00) - n * 6.07710050630396597660e-11) - n * 2.02226624871116645580e-21;
}
// sin r and cos r from z = r^2 and the kernels' polynomials sr = S2 + S3 z + ... and cr = z (C1 +
// C2 z + ...), each evaluated by Estrin's scheme (pairs, then z^2, z^4: half the chain of
// dependent operations of Horner's, and the same terms).
template <class T>
void finish(T r, T z, T sr, T cr, T& sn, T& cs) {
  sn = r + z * r * (S1 + z * sr);
  const T hz = 0.5 * z, w = 1.0 - hz;
  cs = w + (((1.0 - w) - hz) + z * cr);
}
// cos + i sin of r + q pi/2.
inline Cx quadrant(long q, double sn, double cs) {
  switch (q & 3) {
    case 0: return {cs, sn};
    case 1: return {-sn, cs};
    case 2: return {-cs, -sn};
    default: return {sn, -cs};
  }
}

}  // namespace expi_kernel

inline Cx expi(double x) {
  using namespace expi_kernel;
  if (!(std::fabs(x) <= 1e5)) return {std::cos(x), std::sin(x)};
  const double n = quarter_turns(x), r = reduce(x, n), z = r * r, z2 = z * z, z4 = z2 * z2;
  // The sine's polynomial in lane 0 (its last pair S6 + z * 0 = S6) and the cosine's in lane 1.
  const V2 p01 = V2{S[0], C[0]} + z * V2{S[1], C[1]}, p23 = V2{S[2], C[2]} + z * V2{S[3], C[3]};
  const V2 p45 = V2{S[4], C[4]} + z * V2{0.0, C[5]};
  const V2 poly = (p01 + z2 * p23) + z4 * p45;
  double sn, cs;
  finish(r, z, poly[0], z * poly[1], sn, cs);
  return quadrant(static_cast<long>(n), sn, cs);
}
// expi of two angles at once, lane by lane the operations of expi (so the same bits): the modal
// ground form needs e^{i wd tau} and e^{i w tau} at every evaluation.
inline void expi2(double x0, double x1, Cx& e0, Cx& e1) {
  using namespace expi_kernel;
  if (!(std::fabs(x0) <= 1e5) || !(std::fabs(x1) <= 1e5)) {
    e0 = expi(x0);
    e1 = expi(x1);
    return;
  }
  const V2 x = {x0, x1};
  const V2 n = quarter_turns(x), r = reduce(x, n), z = r * r, z2 = z * z, z4 = z2 * z2;
  const V2 sr = ((S[0] + z * S[1]) + z2 * (S[2] + z * S[3])) + z4 * S[4];
  const V2 cr = z * (((C[0] + z * C[1]) + z2 * (C[2] + z * C[3])) + z4 * (C[4] + z * C[5]));
  V2 sn, cs;
  finish(r, z, sr, cr, sn, cs);
  e0 = quadrant(static_cast<long>(n[0]), sn[0], cs[0]);
  e1 = quadrant(static_cast<long>(n[1]), sn[1], cs[1]);
}
// e^x, inlined: x = n ln2 + r with ln2 in two parts (the first with 32 trailing zero bits, so
// that n ln2_hi is exact), |r| <= ln2 / 2, e^r by its Taylor series to degree 13 (the first term
// left out is below 5e-18 relative) and 2^n from its bits; within about an ulp of the
// library's. The library for |x| >= 708, where 2^n leaves the normal range, and non-finite x.
inline double exp_(double x) {
  if (!(std::fabs(x) < 708.0)) return std::exp(x);
  const double n = (x * 1.44269504088896338700 + 6755399441055744.0) - 6755399441055744.0;
  const double r = (x - n * 6.93147180369123816490e-01) - n * 1.90821492927058770002e-10;
  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  // 1 + (r + r^2 (1/2 + r/6 + ... + r^11/13!)): the sum's large terms added last, exactly as
  // far as they go, and the polynomial (Estrin's scheme: pairs, then r^2, r^4, r^8) only
  // contributes its rounding times r^2.
  constexpr double c[12] = {1.0 / 2,       1.0 / 6,        1.0 / 24,        1.0 / 120,
                            1.0 / 720,     1.0 / 5040,     1.0 / 40320,     1.0 / 362880,
                            1.0 / 3628800, 1.0 / 39916800, 1.0 / 479001600, 1.0 / 6227020800.0};
  // The pairs two at a time: lanes (p01, p45), (p23, p67) give (q0, q1); then (p89, pab).
  const V2 pa = V2{c[0], c[4]} + V2{c[1], c[5]} * r, pb = V2{c[2], c[6]} + V2{c[3], c[7]} * r;
  const V2 pc = V2{c[8], c[10]} + V2{c[9], c[11]} * r;
  const V2 q01 = pa + r2 * pb;
  const double q2 = pc[0] + r2 * pc[1];
  const double tail = (q01[0] + r4 * q01[1]) + r8 * q2;
  const double er = 1.0 + (r + r2 * tail);
  const std::uint64_t bits = static_cast<std::uint64_t>(static_cast<std::int64_t>(n) + 1023) << 52;
  double scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return er * scale;
}

// Imaginary part of a product, without forming the real part.
inline double im_mul(Cx a, Cx b) { return a.re * b.im + a.im * b.re; }

// phi1(z) = (e^z - 1) / z = sum_k z^k / (k+1)! by its Taylor series; used for |z| < 1/2, where
// 16 terms reach 1e-19. Estrin's scheme (pairs, then powers z^2, z^4, z^8) keeps the chain of
// dependent complex products four deep instead of fifteen.
inline Cx phi1(Cx z) {
  constexpr double c[16] = {1.0,
                            1.0 / 2,
                            1.0 / 6,
                            1.0 / 24,
                            1.0 / 120,
                            1.0 / 720,
                            1.0 / 5040,
                            1.0 / 40320,
                            1.0 / 362880,
                            1.0 / 3628800,
                            1.0 / 39916800,
                            1.0 / 479001600,
                            1.0 / 6227020800.0,
                            1.0 / 87178291200.0,
                            1.0 / 1307674368000.0,
                            1.0 / 20922789888000.0};
  Cx p[8];
  for (int k = 0; k < 8; ++k) p[k] = Cx{c[2 * k], 0.0} + c[2 * k + 1] * z;
  const Cx z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  Cx q[4];
  for (int k = 0; k < 4; ++k) q[k] = p[2 * k] + z2 * p[2 * k + 1];
  const Cx r0 = q[0] + z4 * q[1], r1 = q[2] + z4 * q[3];
  return r0 + z8 * r1;
}

}  // namespace liftoff::detail::exact
