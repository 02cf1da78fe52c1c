// Shared building blocks of the kernels: the one place that fixes component order,
// and the power-of-two rescaling that keeps sums of squares from overflowing.
//
// Pure math on GLM types: no Python, no numpy, no strides.
//
// "The reference text" in the kernels' comments is the Computer Graphics Algorithms
// FAQ's article "Quaternion" (CGAFaq), whose formulas and conventions the kernels
// follow; docs/conventions.md states them and the text's sign fixes.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "quatkit/vector_math.hpp"

#include <glm/ext/quaternion_common.hpp>
#include <glm/ext/quaternion_float.hpp>
#include <glm/ext/quaternion_double.hpp>
#include <glm/ext/quaternion_geometric.hpp>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace quatkit {

template <class T> using quat = glm::qua<T, glm::defaultp>;
template <class T> using vec3 = glm::vec<3, T, glm::defaultp>;
template <class T> using vec2 = glm::vec<2, T, glm::defaultp>;
template <class T> using vec4 = glm::vec<4, T, glm::defaultp>;
// GLM matrices are column-major: m[c][r] is row r, column c.
template <class T> using mat3 = glm::mat<3, 3, T, glm::defaultp>;
template <class T> using mat4 = glm::mat<4, 4, T, glm::defaultp>;

// A dual quaternion real + ε dual (ε² = 0): 8 scalars, the real part's [x, y, z, w]
// and then the dual part's, both scalar last.
template <class T> struct dual_quat {
  quat<T> real, dual;
};

// Exponential coordinates of a pose (6): the rotation vector ω, then the translational
// part ρ (SciPy's as_exp_coords layout; screw.hpp).
template <class T> struct twist {
  vec3<T> rotation, translation;
};

// GLM trap: the constructor qua(w, x, y, z) takes the scalar first while memory holds
// x, y, z, w. Every quaternion is built here, by name, so the order lives in one place.
template <class T> inline quat<T> make_quat(T x, T y, T z, T w) {
  quat<T> q;
  q.x = x;
  q.y = y;
  q.z = z;
  q.w = w;
  return q;
}

template <class T> inline quat<T> make_quat(vec3<T> v, T w) { return make_quat(v.x, v.y, v.z, w); }

template <class T> inline vec3<T> vector_part(quat<T> q) { return vec3<T>(q.x, q.y, q.z); }

template <class T> inline quat<T> identity_quat() { return make_quat<T>(0, 0, 0, 1); }

template <class T> inline quat<T> nan_quat() {
  const T n = std::numeric_limits<T>::quiet_NaN();
  return make_quat(n, n, n, n);
}

template <class T> inline vec3<T> nan_vec3() { return vec3<T>(std::numeric_limits<T>::quiet_NaN()); }

// The reference text's norm: the sum of squares, not its root.
template <class T> inline T norm_of(quat<T> q) { return q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w; }

// Comparisons in kernels are the quiet ones (std::isless and kin): an ordinary `<`
// on a NaN raises the "invalid" flag, which numpy would report as a warning for
// NaN input. Selects written with them also let the compiler vectorise branches.

template <class T> struct float_bits;
// Magnitude bits are compared as signed integers (the sign bit is cleared, so they
// are non-negative): x86 vector units compare signed 64-bit integers, not unsigned.
template <> struct float_bits<double> {
  using uint = std::int64_t;
  static constexpr int mantissa = 52;
  static constexpr uint exponent_mask = 0x7ff, exponent_max = 2046;
  static constexpr uint magnitude_mask = INT64_MAX;
};
template <> struct float_bits<float> {
  using uint = std::int32_t;
  static constexpr int mantissa = 23;
  static constexpr uint exponent_mask = 0xff, exponent_max = 254;
  static constexpr uint magnitude_mask = INT32_MAX;
};

template <class T> inline typename float_bits<T>::uint magnitude_bits(T x) {
  typename float_bits<T>::uint bits;
  std::memcpy(&bits, &x, sizeof(T));
  return bits & float_bits<T>::magnitude_mask;
}

// c ? a : b on integers as mask arithmetic. The compiler would thread the branches
// of a plain select through the code that follows (sqrt and all), which leaves a loop
// that only AVX-512's masked instructions can vectorise; this stays straight-line.
template <class U> inline U mask_select(bool c, U a, U b) { return b ^ ((a ^ b) & -U(c)); }

// c ? a : b on floats, through their bits (see mask_select).
template <class T> inline T select(bool c, T a, T b) {
  using U = typename float_bits<T>::uint;
  U ua, ub;
  std::memcpy(&ua, &a, sizeof(T));
  std::memcpy(&ub, &b, sizeof(T));
  const U r = mask_select(c, ua, ub);
  T out;
  std::memcpy(&out, &r, sizeof(T));
  return out;
}

// c ? a : b on every component, as masks. A plain select between two quaternions
// or vectors is a branch to GCC, which AVX-512 can vectorise (masked instructions)
// and AVX2 cannot: one such select leaves the whole AVX2 loop scalar.
template <class T> inline quat<T> select(bool c, quat<T> a, quat<T> b) {
  return make_quat(select(c, a.x, b.x), select(c, a.y, b.y), select(c, a.z, b.z), select(c, a.w, b.w));
}
template <class T> inline vec3<T> select(bool c, vec3<T> a, vec3<T> b) {
  return vec3<T>(select(c, a.x, b.x), select(c, a.y, b.y), select(c, a.z, b.z));
}

// The bits of the largest |component|. For non-negative floats the bit patterns
// order like the values (NaN above inf), so this is an integer max: a float max
// instruction (maxpd) would raise "invalid" on NaN input.
template <class T> inline typename float_bits<T>::uint max_abs_bits(quat<T> q) {
  const auto a = magnitude_bits(q.x), b = magnitude_bits(q.y), c = magnitude_bits(q.z), d = magnitude_bits(q.w);
  const auto ab = a > b ? a : b, cd = c > d ? c : d;
  return ab > cd ? ab : cd;
}
template <class T> inline typename float_bits<T>::uint max_abs_bits(vec3<T> v) {
  const auto a = magnitude_bits(v.x), b = magnitude_bits(v.y), c = magnitude_bits(v.z);
  const auto ab = a > b ? a : b;
  return ab > c ? ab : c;
}

// Whether a component is NaN: its magnitude bits above infinity's (no flag, and no sum
// of the components to overflow).
template <class T> inline bool nan_bits(typename float_bits<T>::uint magnitude) {
  using B = float_bits<T>;
  return magnitude > (B::exponent_mask << B::mantissa);
}
template <class T> inline bool any_nan(vec3<T> v) { return nan_bits<T>(max_abs_bits(v)); }
template <class T> inline bool any_nan(quat<T> q) { return nan_bits<T>(max_abs_bits(q)); }

// The power of two 2^-e that brings a value with these magnitude bits to [1, 4) (e
// its exponent, clamped so that 2^-e stays a normal number); 1 for infinite or NaN,
// and 2^(emax) for zero or subnormal values. Bit arithmetic only: exact,
// branch-free and vectorisable, unlike frexp/ldexp. Multiplying a quaternion by it
// changes no rounding of a scale-free result (every product is scaled by a power of
// two) while keeping its sum of squares far from overflow and underflow.
template <class T> inline T unit_scale_of_bits(typename float_bits<T>::uint bits, bool nan_if_not_finite = false) {
  using B = float_bits<T>;
  using U = typename B::uint;
  const U e = (bits >> B::mantissa) & B::exponent_mask;
  const U clamped = e < B::exponent_max - 1 ? e : B::exponent_max - 1;
  const U one = (B::exponent_mask >> 1) << B::mantissa;
  const U quiet_nan = (B::exponent_mask << B::mantissa) | (U(1) << (B::mantissa - 1));
  const U scale_bits = mask_select<U>(e != B::exponent_mask, (B::exponent_max - clamped) << B::mantissa,
                                      nan_if_not_finite ? quiet_nan : one);
  T scale;
  std::memcpy(&scale, &scale_bits, sizeof(T));
  return scale;
}

// unit_scale_of_bits of v's largest component, but NaN when a component is infinite or
// NaN: a direction with an infinite component is undefined, and the product makes
// every component NaN.
template <class T, class V> inline T direction_scale(V v) { return unit_scale_of_bits<T>(max_abs_bits(v), true); }

// Quiet comparisons done on the bit patterns, for selects in vectorised loops: GCC
// vectorises neither branches nor selects on the quiet std::isless family (or, for SSE
// across a quaternion's components, turns them into signaling cmpnltps), and the
// ordinary operators would raise "invalid" on NaN. order_key maps a float to an
// integer that orders like it (-0 and +0 equal); NaN orders above +inf (or below
// -inf) instead of being unordered, which only matters where NaN has already
// poisoned the result.
template <class T> inline typename float_bits<T>::uint order_key(T x) {
  typename float_bits<T>::uint b;
  std::memcpy(&b, &x, sizeof(T));
  const typename float_bits<T>::uint magnitude = b & float_bits<T>::magnitude_mask;
  return mask_select<typename float_bits<T>::uint>(b < 0, -magnitude, magnitude);
}
template <class T> inline bool less(T a, T b) { return order_key(a) < order_key(b); }
template <class T> inline bool less_equal(T a, T b) { return order_key(a) <= order_key(b); }
template <class T> inline bool negative(T x) { return order_key(x) < 0; }

// q scaled by a power of two so that its largest component is in [1, 4): the same
// direction, exactly, with a norm that can be formed safely. Zero stays zero, NaN
// stays NaN, and a quaternion with an infinite component becomes NaN.
template <class T> inline quat<T> safe_direction(quat<T> q) { return q * direction_scale<T>(q); }
template <class T> inline vec3<T> safe_direction(vec3<T> v) { return v * direction_scale<T>(v); }

// 1 / unit_scale_of_bits(bits), also a power of two and exact (2^-1023 and 2^-127,
// the inverses of the largest scales, are subnormal but exact). Multiplying by it
// gives the same bits as dividing by the scale (one rounding of the same real
// number either way), at the cost of a multiply instead of a division.
template <class T> inline T inverse_unit_scale_of_bits(typename float_bits<T>::uint bits) {
  using B = float_bits<T>;
  using U = typename B::uint;
  const U e = (bits >> B::mantissa) & B::exponent_mask;
  const U clamped = e < B::exponent_max - 1 ? e : B::exponent_max - 1;
  const U one = (B::exponent_mask >> 1) << B::mantissa;
  const U inverse_bits = mask_select<U>(e != B::exponent_mask,
                                        mask_select<U>(clamped > 0, clamped << B::mantissa, U(1) << (B::mantissa - 1)), one);
  T inverse;
  std::memcpy(&inverse, &inverse_bits, sizeof(T));
  return inverse;
}

// sqrt(x² + y² + z²) without overflow or underflow on the way.
template <class T> inline T safe_length(vec3<T> v) {
  const auto bits = max_abs_bits(v);
  const vec3<T> b = v * unit_scale_of_bits<T>(bits);
  return std::sqrt(glm::dot(b, b)) * inverse_unit_scale_of_bits<T>(bits);
}

// 1 where x is ±0, else 0: added to a divisor that may be zero where the quotient
// is not used, so that the division needs no branch (a conditional division does
// not vectorise) and raises no flag.
template <class T> inline T one_if_zero(T x) { return select(magnitude_bits(x) == 0, T(1), T(0)); }
template <class T> inline T patched(T divisor) { return divisor + one_if_zero(divisor); }  // 1 where 0

// v / |v| for any v: each component v_i over the rounded length, rounded once. Where
// |v| (safe_length) is normal that is v / |v| itself. A subnormal |v| has kept fewer
// bits (the smallest, one), so v / |v| would miss unit length by that relative
// rounding; but then every component is subnormal too, d = 2^k v (safe_direction's
// rescaling) is exact, and d / |d|, with |d| >= 2^-51 (float 2^-22), is the same
// quotient. (d / |d| everywhere would not do: beside a large component a small one of
// d can round to a subnormal, a second rounding.) The selects pick numerator and
// divisor: three divisions and one square root, no branch. Zero gives zero (a patched
// divisor); an infinite or NaN component, NaN throughout.
template <class T> inline vec3<T> unit_direction(vec3<T> v) {
  using B = float_bits<T>;
  const auto bits = max_abs_bits(v);
  const vec3<T> d = v * unit_scale_of_bits<T>(bits, true);
  const T length_d = std::sqrt(glm::dot(d, d));
  const T length = length_d * inverse_unit_scale_of_bits<T>(bits);
  const bool subnormal = (magnitude_bits(length) >> B::mantissa) == 0;
  return select(subnormal, d, v) / patched(select(subnormal, length_d, length));
}

// c ? x : +0, as a bit mask. Where a select feeds a vector math call, the compiler
// turns a plain select into a branch (it specialises the call's argument on each
// side), and a branch does not vectorise; a mask it leaves alone.
template <class T> inline T zero_unless(bool c, T x) { return select(c, x, T(0)); }

// a b + c rounded once. The polynomials' steps (algebra.hpp) are written with it: one
// instruction instead of two on every CPU the fast loop's clones run on (AVX-512 and
// x86-64-v3 both have FMA, adapters.hpp), and, being correctly rounded, the same bits
// wherever it runs, the C library's fma in the exact loop and the baseline clone
// included (there a call, slow but right). The build otherwise forbids contraction
// (CMakeLists.txt), which would fuse a b − b a into a nonzero.
template <class T> inline T multiply_add(T a, T b, T c) { return std::fma(a, b, c); }

template <class T> inline constexpr T pi_v = T(3.141592653589793238462643383279502884L);

}  // namespace quatkit
