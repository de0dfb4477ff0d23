#pragma once
// Lane-parallel float arithmetic for the rollout kernels (tile_mlp, the cart-pole
// model's column step): a 16-lane float vector in GCC/Clang vector extensions, which
// compile to one AVX-512 register with -march=native on this machine, to two AVX2 or
// four SSE registers elsewhere (the portable preset), and the few functions the
// networks and the cart-pole model need, written so that every lane runs the same
// instruction sequence.
//
// Why own functions instead of libm or Eigen's: each lane's result must depend only
// on that lane's input (a rollout's fitness must not depend on which other rollouts
// share its vector), and the functions must inline into the kernels' loops. Error
// bounds (checked by tests/trainer_model/simd_test.cpp over dense grids):
//   tanh_f   absolute error <= 3e-6 on every float (rational [7/6], clamped at 7.5);
//   sin_f, cos_f  absolute error <= 2e-7 on [-pi, pi] (reduction to [-pi/2, pi/2],
//            Taylor polynomials of degree 11 and 12); other arguments are first
//            reduced by 2 pi in double;
//   exp_f    relative error <= 5e-7 on [-87, 88]; log_f relative error <= 5e-7 on
//            normal positive floats (absolute 1e-7 near 1).
// The networks are fitted to ~1e-3 and run in float (6e-8 resolution): tanh's 3e-6 is
// below both; docs/notes/trainer.md ("The column engine") gives the fitness change
// it causes.
//
// Thread contract: pure functions, real-time safe.
#include <cstddef>
#include <cstring>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace fuzzyrl::trainer::simd {

inline constexpr int kLanes = 16;
using vf = float __attribute__((vector_size(kLanes * sizeof(float))));
using vi = int __attribute__((vector_size(kLanes * sizeof(int))));

// Eight doubles (one AVX-512 register), their comparison masks, and eight floats.
inline constexpr int kLanesD = 8;
using vd = double __attribute__((vector_size(kLanesD * sizeof(double))));
using vm = long long __attribute__((vector_size(kLanesD * sizeof(long long))));
using vf8 = float __attribute__((vector_size(kLanesD * sizeof(float))));

inline vd load_d(const double* p) {
  vd v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store_d(double* p, vd v) { std::memcpy(p, &v, sizeof v); }
inline vd splat_d(double x) { return vd{} + x; }
inline vd abs_d(vd x) { return x < 0.0 ? -x : x; }
// Eight floats widened, eight doubles narrowed (round to nearest).
inline vd load_widen(const float* p) {
  vf8 v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, vd);
}
inline void store_narrow(float* p, vd v) {
  const vf8 f = __builtin_convertvector(v, vf8);
  std::memcpy(p, &f, sizeof f);
}

inline vf load(const float* p) {
  vf v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store(float* p, vf v) { std::memcpy(p, &v, sizeof v); }
inline vf splat(float x) { return vf{} + x; }

// min and max with the x86 rule for NaN: the second operand is returned when either
// is NaN (so vmin(c, x) passes a NaN x through). One instruction with AVX-512.
#if defined(__AVX512F__) && defined(__clang__)
inline vf vmin(vf a, vf b) { return _mm512_min_ps(a, b); }
inline vf vmax(vf a, vf b) { return _mm512_max_ps(a, b); }
#elif defined(__AVX512F__)
// GCC's _mm512_min_ps passes an "undefined" vector that -Wmaybe-uninitialized flags;
// the builtin with every lane selected is the same instruction.
inline vf vmin(vf a, vf b) { return __builtin_ia32_minps512_mask(a, b, a, static_cast<__mmask16>(-1), _MM_FROUND_CUR_DIRECTION); }
inline vf vmax(vf a, vf b) { return __builtin_ia32_maxps512_mask(a, b, a, static_cast<__mmask16>(-1), _MM_FROUND_CUR_DIRECTION); }
#else
inline vf vmin(vf a, vf b) { return a < b ? a : b; }
inline vf vmax(vf a, vf b) { return a > b ? a : b; }
#endif

// tanh(x) ~ x P(x^2) / Q(x^2), |x| clamped to 7.5 where tanh is 1 - 6e-7; the
// coefficients were fitted for the smallest maximum absolute error on [0, 7.5]
// (iterated weighted least squares). NaN stays NaN (the clamp passes it through).
inline vf tanh_f(vf x) {
  const vf c = splat(7.5F);
  const vf xc = vmin(c, vmax(-c, x));
  const vf z = xc * xc;
  vf p = splat(3.6636842887100007e-06F);
  p = p * z + 0.0022188814205130305F;
  p = p * z + 0.12236079270861237F;
  p = p * z + 0.9999929257344647F;
  vf q = splat(0.00013612117162207366F);
  q = q * z + 0.02079864086410738F;
  q = q * z + 0.4556707670173044F;
  q = q * z + 1.0F;
  return xc * p / q;
}

// The logistic function through tanh: 1 / (1 + e^-x) = (1 + tanh(x / 2)) / 2.
inline vf logistic_f(vf x) { return 0.5F + 0.5F * tanh_f(0.5F * x); }

// e^x: x = n ln 2 + r with |r| <= ln 2 / 2, e^r by its Taylor polynomial to r^6
// (relative error < 3e-7), 2^n into the exponent bits; x clamped to [-87, 88] (no
// infinities or subnormals).
inline vf exp_f(vf x) {
  const vf xc = vmin(splat(88.0F), vmax(splat(-87.0F), x));
  constexpr float kShift = 12582912.0F;  // 1.5 * 2^23: adding it rounds to an integer
  const vf shifted = xc * 1.44269504F + kShift;
  const vf n = shifted - kShift;
  const vf r = (xc - n * 0.693145751953125F) - n * 1.428606765330187e-06F;
  vf p = splat(1.0F / 720.0F);
  p = p * r + 1.0F / 120.0F;
  p = p * r + 1.0F / 24.0F;
  p = p * r + 1.0F / 6.0F;
  p = p * r + 0.5F;
  p = p * r + 1.0F;
  p = p * r + 1.0F;
  const vi bits = (__builtin_convertvector(n, vi) + 127) << 23;
  vf scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

// ln x for normal x > 0: x = 2^e m with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(s),
// s = (m - 1) / (m + 1), by its series to s^9 (absolute error < 1e-7 on ln m).
inline vf log_f(vf x) {
  vi bits;
  std::memcpy(&bits, &x, sizeof bits);
  vi e = (bits >> 23) - 127;
  const vi mbits = (bits & 0x007fffff) | 0x3f800000;
  vf m;
  std::memcpy(&m, &mbits, sizeof m);
  const vi big = m > 1.41421356F;
  m = big ? m * 0.5F : m;
  e = e - big;  // big is -1 where true
  const vf s = (m - 1.0F) / (m + 1.0F);
  const vf z = s * s;
  vf p = splat(1.0F / 9.0F);
  p = p * z + 1.0F / 7.0F;
  p = p * z + 1.0F / 5.0F;
  p = p * z + 1.0F / 3.0F;
  p = p * z + 1.0F;
  return __builtin_convertvector(e, vf) * 0.693147181F + 2.0F * s * p;
}

// sin and cos of x in [-pi, pi] (see the header comment for other arguments).
inline void sincos_f(vf x, vf& s, vf& c) {
  constexpr float kPi = 3.14159265358979F;
  constexpr float kHalfPi = 1.57079632679490F;
  // Reflect into [-pi/2, pi/2]: sin(pi - x) = sin x, cos(pi - x) = -cos x.
  const vf hi = splat(kPi) - x;
  const vf lo = splat(-kPi) - x;
  const vi reflect_hi = x > kHalfPi;
  const vi reflect_lo = x < -kHalfPi;
  const vf y = reflect_hi ? hi : (reflect_lo ? lo : x);
  const vf sign = (reflect_hi | reflect_lo) ? splat(-1.0F) : splat(1.0F);
  const vf z = y * y;
  vf ps = splat(-2.5052108385441718775e-08F);  // -1/11!
  ps = ps * z + 2.7557319223985890653e-06F;    // 1/9!
  ps = ps * z - 1.9841269841269841253e-04F;    // -1/7!
  ps = ps * z + 8.3333333333333332177e-03F;    // 1/5!
  ps = ps * z - 1.6666666666666665741e-01F;    // -1/3!
  s = y + y * z * ps;
  vf pc = splat(2.0876756987868098979e-09F);   // 1/12!
  pc = pc * z - 2.7557319223985888276e-07F;    // -1/10!
  pc = pc * z + 2.4801587301587301566e-05F;    // 1/8!
  pc = pc * z - 1.3888888888888889419e-03F;    // -1/6!
  pc = pc * z + 4.1666666666666664354e-02F;    // 1/4!
  pc = pc * z - 0.5F;
  c = sign * (1.0F + z * pc);
}

// sin and cos of x in [-pi, pi] in double (the cart-pole equations model): the same
// reflection into [-pi/2, pi/2], then Taylor polynomials to degree 21 and 22, whose
// truncation is below 2e-20 there. Absolute error about 2e-16 (rounding of the
// reflection and of Horner's scheme; simd_test.cpp).
inline void sincos_d(vd x, vd& s, vd& c) {
  constexpr double kPi = 3.141592653589793;
  constexpr double kHalfPi = 1.5707963267948966;
  const vm reflect_hi = x > kHalfPi;
  const vm reflect_lo = x < -kHalfPi;
  const vd y = reflect_hi ? splat_d(kPi) - x : (reflect_lo ? splat_d(-kPi) - x : x);
  const vd sign = (reflect_hi | reflect_lo) ? splat_d(-1.0) : splat_d(1.0);
  const vd z = y * y;
  vd ps = splat_d(1.95729410633912626e-20);  // 1/21!
  ps = ps * z - 8.22063524662432950e-18;     // -1/19!
  ps = ps * z + 2.81145725434552060e-15;     // 1/17!
  ps = ps * z - 7.64716373181981641e-13;     // -1/15!
  ps = ps * z + 1.60590438368216133e-10;     // 1/13!
  ps = ps * z - 2.50521083854417202e-08;     // -1/11!
  ps = ps * z + 2.75573192239858925e-06;     // 1/9!
  ps = ps * z - 1.98412698412698413e-04;     // -1/7!
  ps = ps * z + 8.33333333333333322e-03;     // 1/5!
  ps = ps * z - 1.66666666666666657e-01;     // -1/3!
  s = y + y * z * ps;
  vd pc = splat_d(-8.89679139245057408e-22);  // -1/22!
  pc = pc * z + 4.11031762331216484e-19;      // 1/20!
  pc = pc * z - 1.56192069685862253e-16;      // -1/18!
  pc = pc * z + 4.77947733238738525e-14;      // 1/16!
  pc = pc * z - 1.14707455977297245e-11;      // -1/14!
  pc = pc * z + 2.08767569878681002e-09;      // 1/12!
  pc = pc * z - 2.75573192239858883e-07;      // -1/10!
  pc = pc * z + 2.48015873015873016e-05;      // 1/8!
  pc = pc * z - 1.38888888888888894e-03;      // -1/6!
  pc = pc * z + 4.16666666666666644e-02;      // 1/4!
  pc = pc * z - 0.5;
  c = sign * (1.0 + z * pc);
}

}  // namespace fuzzyrl::trainer::simd
