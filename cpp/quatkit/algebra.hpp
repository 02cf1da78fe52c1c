// Quaternion algebra: products, inverses, norms, distances, exp and log.
//
// Quaternions are glm::qua<T> holding [x, y, z, w] = [v, w]; formulas follow the
// reference text (seed/quaternion-faq.txt) with the sign fixes of CONVENTIONS.md.
#pragma once

#include <array>
#include <type_traits>

#include "quatkit/common.hpp"

namespace quatkit {

// Hamilton product p ⊗ q = [p.w q.v + q.w p.v + p.v × q.v, p.w q.w − p.v·q.v]:
// "q first, then p" when rotating. GLM's operator* is exactly this product
// (16 multiplies, 12 adds); GLM's cross() on quaternions is the same product, so
// the name here is the mathematical one.
template <class T> inline quat<T> multiply(quat<T> p, quat<T> q) { return p * q; }

// [−v, w]
template <class T> inline quat<T> conjugate(quat<T> q) { return make_quat(-q.x, -q.y, -q.z, q.w); }

// conjugate(q) / N(q), formed on q scaled by a power of two 2^-e (exact) and scaled
// back, so that huge and tiny q neither overflow nor flush to zero on the way: one
// rounding, b_i × (2^-e / N(b)). Where q's largest component is subnormal, 2^-e is
// clamped at the largest power of two and N(b) can be small, so 2^-e / N(b) would
// overflow (giving inf, and NaN for zero components, where 1/q may be finite): there
// the last 2^128 (float: 2^64) of the scale goes on after the product (N(b) >= 2^-102,
// float 2^-44, so the rest of the quotient stays finite).
// Zero gives the IEEE 0/0 (NaN and numpy's "invalid value" warning).
template <class T> inline quat<T> inverse(quat<T> q) {
  using B = float_bits<T>;
  const auto bits = max_abs_bits(q);
  const T scale = unit_scale_of_bits<T>(bits);
  const quat<T> b = q * scale;
  constexpr T rest = std::is_same_v<T, float> ? T(0x1p64) : T(0x1p128);
  const bool subnormal = (bits >> B::mantissa) == 0;
  const T after = select(subnormal, rest, T(1));
  return (conjugate(b) * ((scale / after) / norm_of(b))) * after;
}

// N(q) = x² + y² + z² + w² (the reference text's norm; overflows like any sum of squares).
template <class T> inline T norm(quat<T> q) { return norm_of(q); }

// |q| = sqrt(N(q)), computed without overflow or underflow for any finite q.
template <class T> inline T magnitude(quat<T> q) {
  const auto bits = max_abs_bits(q);
  return std::sqrt(norm_of(q * unit_scale_of_bits<T>(bits))) * inverse_unit_scale_of_bits<T>(bits);
}

// q / |q|; finite and exact in direction for huge q. Zero gives 0/0 (NaN, warning).
// One division and four multiplies rather than four divisions: within 1.5 ulp.
template <class T> inline quat<T> normalize(quat<T> q) {
  const quat<T> s = safe_direction(q);
  return s * (T(1) / std::sqrt(norm_of(s)));
}

// The 4-D dot product p·q.
template <class T> inline T dot(quat<T> p, quat<T> q) { return glm::dot(p, q); }

// |p·q| / (|p| |q|): 1 for the same rotation, 0 for rotations half a turn apart.
template <class T> inline T similarity(quat<T> p, quat<T> q) {
  p = safe_direction(p);
  q = safe_direction(q);
  return std::fabs(glm::dot(p, q)) / std::sqrt(norm_of(p) * norm_of(q));
}

// Angle in [0, π] of the rotation taking p to q: r = p* ⊗ q, angle = 2 atan2(|r.v|, |r.w|).
// atan2 keeps tiny angles accurate where acos(|p·q|) would lose half the digits,
// and |r.w| makes it blind to the sign of either quaternion.
template <class T> inline T angular_distance(quat<T> p, quat<T> q) {
  const quat<T> r = conjugate(safe_direction(p)) * safe_direction(q);
  return T(2) * math::atan2(safe_length(vector_part(r)), std::fabs(r.w));
}

// ±q, with the sign that makes the first non-zero of (w, x, y, z) positive.
template <class T> inline quat<T> canonical(quat<T> q) {
  // Decided on the bit patterns: float compares of NaN input would raise "invalid"
  // once vectorised. A NaN lead leaves q as it is.
  using B = float_bits<T>;
  const auto bits = [](T v) {
    typename B::uint b;
    std::memcpy(&b, &v, sizeof(T));
    return b;
  };
  const typename B::uint w = bits(q.w), x = bits(q.x), y = bits(q.y), z = bits(q.z);
  const auto nonzero = [](typename B::uint b) { return (b & B::magnitude_mask) != 0; };
  const typename B::uint lead = nonzero(w) ? w : nonzero(x) ? x : nonzero(y) ? y : z;
  const typename B::uint nan_from = B::exponent_mask << B::mantissa;
  const bool flip = lead < 0 && (lead & B::magnitude_mask) <= nan_from;  // sign bit set, not NaN
  return flip ? -q : q;
}

// |x| < bound for a bound >= 0, compared as magnitude bits: no flag, and NaN is never
// below (its bits are above every number's). Cheaper than order_key's comparison.
template <class T> inline bool magnitude_below(T x, T bound) { return magnitude_bits(x) < magnitude_bits(bound); }

// sin(θ)/θ; the Taylor series below 1e-3 (its first omitted term, θ⁶/5040, is under
// double's rounding there) avoids 0/0 at θ = 0.
template <class T> inline T sinc(T theta) {
  const bool small = less(std::fabs(theta), T(1e-3));
  // θ² formed only where the series is used, and not below its rounding (1 − θ²/6
  // rounds to 1 from |θ| < 2^-13 in float, 2^-27 in double): the same bits, no
  // underflow flag for a tiny θ, and a series that stays finite for a huge one (whose
  // θ⁴ would overflow, and inf times its weight 0 is NaN).
  const T tiny_root = T(std::is_same_v<T, float> ? 0x1p-13 : 0x1p-27);
  const T t2 = theta * zero_unless(small & !magnitude_below(theta, tiny_root), theta);
  // Multiplied by the rounded reciprocals rather than divided (two divisions would
  // cost more than the sin): below 1e-3 the terms after 1 are under 2e-7, so the
  // reciprocals' rounding moves the sum by less than 1e-22.
  const T series = T(1) + t2 * (T(1) / T(120) * t2 - T(1) / T(6));
  // The divisor patched by adding 1 where theta is exactly zero (that quotient is not
  // used): a select in the divisor would become a conditional division, which does
  // not vectorise.
  const T ratio = math::sin(theta) / (theta + one_if_zero(theta));
  // Blended by 0/1 weights, not selected: the compiler would move sin into the branch
  // that needs it, and a branch does not vectorise. Both terms are finite.
  const T w = select(small, T(1), T(0));
  return series * w + ratio * (T(1) - w);
}

// x >= 0, or 0 where a series 1 − c x + ... (c <= 1/2) rounds to 1 anyway: its powers,
// which would underflow and raise the flag, are then not formed. The same bits either way.
template <class T> inline T zero_below_rounding(T x) {
  return zero_unless(!magnitude_below(x, T(std::is_same_v<T, float> ? 0x1p-24 : 0x1p-53)), x);
}

// The Taylor series of sin(h)/h and cos(h) as polynomials in x = h², for |h| <= π/2
// (from_rotvec's fast path, convert.hpp: no square root, division or range reduction)
// or, with fewer terms, |h| <= π/4 (from_axis_angle's, after one quadrant's
// reduction). The series alternate with falling terms, so the first omitted one
// bounds the truncation: below 1e-18 in double and 3e-8 in float, half an ulp of 1.
// Measured against mpmath (3001 points of h², each step one multiply_add), the
// quarter-range sums are within 0.75 eps of sin(h)/h (relative) and 0.45 eps of cos
// (absolute: cos(π/2) is 0), in both types. Horner from the last term.
namespace series {
// 1 / n!, rounded once: n! is exact in double up to 22!, 23! is its one rounding.
constexpr double inverse_factorial(int n) {
  double f = 1;
  for (int k = 2; k <= n; ++k) f *= k;
  return 1 / f;
}
template <class T, int first, int terms> constexpr std::array<T, terms> coefficients() {
  std::array<T, terms> c{};
  for (int k = 0; k < terms; ++k) c[k] = T(inverse_factorial(2 * k + first));
  return c;
}
// Σ_k (−x)^k / (2k + first)! over k < terms (the coefficients fixed at compile time).
template <class T, int first, int terms> inline T alternating(T x) {
  static constexpr std::array<T, terms> c = coefficients<T, first, terms>();
  T sum = c[terms - 1];
#pragma GCC unroll 32
  for (int k = terms - 2; k >= 0; --k) sum = multiply_add(-x, sum, c[k]);
  return sum;
}
enum class reach { quarter_turn, eighth_turn };  // |h| <= π/2, |h| <= π/4
template <class T, reach r> inline constexpr int sin_terms =
    std::is_same_v<T, float> ? (r == reach::quarter_turn ? 7 : 5) : (r == reach::quarter_turn ? 11 : 9);
template <class T, reach r> inline constexpr int cos_terms =
    std::is_same_v<T, float> ? (r == reach::quarter_turn ? 7 : 6) : (r == reach::quarter_turn ? 12 : 9);
}  // namespace series

template <class T, series::reach r = series::reach::quarter_turn> inline T sinc_of_square(T h2) {
  return series::alternating<T, 1, series::sin_terms<T, r>>(h2);
}
template <class T, series::reach r = series::reach::quarter_turn> inline T cos_of_square(T h2) {
  return series::alternating<T, 0, series::cos_terms<T, r>>(h2);
}

// Σ c[lo + k] x^k over k < count by Estrin's scheme: the lower half plus x^half times
// the upper half, recursively (half the largest power of two below count), with
// powers[j] = x^(2^j). Its chain of dependent operations grows with log2(count)
// rather than count.
constexpr std::size_t power_of_two_below(std::size_t m) {  // the largest 2^j < m, for m >= 2
  std::size_t p = 1;
  while (2 * p < m) p *= 2;
  return p;
}
constexpr int log2_of(std::size_t power_of_two) { return power_of_two > 1 ? 1 + log2_of(power_of_two / 2) : 0; }

template <std::size_t lo, std::size_t count, class T, std::size_t n>
inline T estrin(const std::array<T, n>& c, const T* powers) {
  if constexpr (count == 1) {
    return c[lo];
  } else {
    constexpr std::size_t half = power_of_two_below(count);
    return multiply_add(powers[log2_of(half)], estrin<lo + half, count - half>(c, powers), estrin<lo, half>(c, powers));
  }
}

// Σ c[k] x^k for |x| <= 1: Horner's rule for the first three terms, whose rounding
// dominates the result's, and Estrin's scheme for the rest. A long polynomial in a
// vector loop is bound by its chain of dependent operations (each vector waits on
// its own); this one's is about a third of Horner's, for four more multiplies, and
// it is as accurate (scripts/fit_atan.py).
template <class T, std::size_t n> inline T polynomial(const std::array<T, n>& c, T x) {
  constexpr std::size_t head = 3, tail = n - head;
  static_assert(n > head + 1);
  constexpr int levels = log2_of(power_of_two_below(tail)) + 1;
  T powers[levels];
  powers[0] = x;
  for (int j = 1; j < levels; ++j) powers[j] = powers[j - 1] * powers[j - 1];
  T sum = estrin<head, tail>(c, powers);
#pragma GCC unroll 8
  for (int k = int(head) - 1; k >= 0; --k) sum = multiply_add(x, sum, c[k]);
  return sum;
}

// atan(√x)/√x for 0 <= x <= 1 (to_rotvec and to_axis_angle, convert.hpp): the
// polynomial interpolating it at Chebyshev nodes, of degree 20 in double and 9 in
// float, evaluated within 0.56 (double) and 0.61 (float) eps of it on a grid of 20001
// points (scripts/fit_atan.py derives and checks the coefficients).
template <class T> inline T atan_of_root_over_root(T x) {
  static constexpr std::array<double, 21> in_double = {
      1.0, -0.3333333333333286, 0.19999999999929946, -0.14285714281592693, 0.11111110982087126,
      -0.09090906605656898, 0.0769227555520563, -0.06666371187721098, 0.05880342002401543,
      -0.052527255573225747, 0.04719723992321112, -0.042125723963855326, 0.03651081352721035,
      -0.02970071773623423, 0.021740213830758134, -0.013674139288399478, 0.007038646202989813,
      -0.0028047655531701315, 0.0008033604181626027, -0.00014617088163625013, 1.2631178430477426e-05};
  static constexpr std::array<float, 10> in_float = {
      1.0f, -0.33333277702331543f, 0.1999807506799698f, -0.1426001638174057f, 0.1093234121799469f,
      -0.08349724858999252f, 0.05708955600857735f, -0.03035186417400837f, 0.010487649589776993f,
      -0.0017011701129376888f};
  x = zero_below_rounding(x);
  if constexpr (std::is_same_v<T, float>)
    return polynomial(in_float, x);
  else
    return polynomial(in_double, x);
}

// d's component where it is ±0, else u's: for u = d × (a factor that may overflow),
// a zero direction component stays zero rather than 0 times inf (NaN).
template <class T> inline T kept_zero(T d, T u) { return select(magnitude_bits(d) == 0, d, u); }
template <class T> inline vec3<T> kept_zero(vec3<T> d, vec3<T> u) {
  return vec3<T>(kept_zero(d.x, u.x), kept_zero(d.y, u.y), kept_zero(d.z, u.z));
}

// exp([v, w]) = e^w [v sin|v| / |v|, cos|v|] for any quaternion. A zero component of
// v stays zero where e^w overflows (0 times inf would be NaN), as complex exp keeps
// the imaginary zero of exp(1000 + 0i).
template <class T> inline quat<T> exp(quat<T> q) {
  const vec3<T> v = vector_part(q);
  const T theta = safe_length(v);
  const T ew = math::exp(q.w);
  return make_quat(kept_zero(v, v * (ew * sinc(theta))), ew * math::cos(theta));
}

// The largest component's magnitude bits of a vector or quaternion far enough inside
// the normal range (2^-250 .. 2^250 in double, 2^-30 .. 2^30 in float) that its length
// needs no rescaling (safe_direction) to neither overflow nor underflow: the test of
// log_magnitude and of the conversions' fast paths (convert.hpp), which skip it.
// Integer comparisons: no flag, even for NaN (which fails, its exponent being the largest).
template <class T> inline bool moderate_size(typename float_bits<T>::uint largest) {
  using B = float_bits<T>;
  constexpr typename B::uint one = (B::exponent_mask >> 1) << B::mantissa, reach = std::is_same_v<T, float> ? 30 : 250;
  return (largest > one - (reach << B::mantissa)) & (largest < one + (reach << B::mantissa));
}

// ln|q| = ln N(q) / 2, with no square root: as accurate (N's rounding is halved where
// ln|q| ≈ 0, and a unit q gives exactly 0). A q whose largest component is below 1/2
// or beyond 2^250 (float: 2^30) is scaled to [1, 4) by 2^-e first and e ln 2 added
// back, in two parts so that e times the first is exact.
template <class T> inline T log_magnitude(quat<T> q) {
  using B = float_bits<T>;
  constexpr bool single = std::is_same_v<T, float>;
  constexpr T ln2_high = single ? T(0.693145751953125) : T(6.93147180369123816490e-01);
  constexpr T ln2_low = single ? T(1.428606765330187e-06) : T(1.90821492927058770002e-10);
  const auto bits = max_abs_bits(q);
  // N unscaled where the largest component is from 1/2 (every unit q) to 2^250 (float
  // 2^30): no square overflows, and one that underflows would in the scaled N too,
  // but for components within a factor 2 of 2^-511 (float 2^-63) beside a largest
  // below 1 (the flag is then raised; the value is the same).
  using U = typename B::uint;
  const U bias = B::exponent_mask >> 1, half = (bias - 1) << B::mantissa;
  const bool moderate = (bits >= half) & moderate_size<T>(bits);
  const T scale = select(moderate, T(1), unit_scale_of_bits<T>(bits));  // 2^-e, a normal number
  const U e = bias - (magnitude_bits(scale) >> B::mantissa);
  const T half_ln_n = T(0.5) * math::log(norm_of(q * scale));
  const T e_value = T(std::int32_t(e));  // through int32: AVX-512F has no int64 conversion to double
  return (half_ln_n + e_value * ln2_low) + e_value * ln2_high;
}

// log(q) = [v/|v| · atan2(|v|, w), ln|q|] for any quaternion, the principal branch
// (vector part of length ≤ π). A negative real [0, 0, 0, −a] has no preferred axis;
// it gets [π, 0, 0, ln a]. Zero gives ln 0 = −inf with numpy's divide warning.
template <class T> inline quat<T> log(quat<T> q) {
  const vec3<T> v = vector_part(q);
  // The axis from v scaled by a power of two, then the angle: v · (angle / |v|) would
  // overflow for subnormal v (angle / |v| ≈ π / 1e-42 in float32).
  const auto bits = max_abs_bits(v);
  const vec3<T> b = v * unit_scale_of_bits<T>(bits);
  const T bl = std::sqrt(glm::dot(b, b));
  const bool axisless = bl == 0;
  const vec3<T> axis = b * (T(1) / (bl + one_if_zero(bl)));  // one division, not three
  const T angle = math::atan2(bl * inverse_unit_scale_of_bits<T>(bits), q.w);
  const T lnm = log_magnitude(q);
  const vec3<T> negative_real(negative(q.w) ? pi_v<T> : T(0), T(0), T(0));
  const T no_axis = select(axisless, T(1), T(0));  // a blend, as in sinc: both terms are finite
  return make_quat(negative_real * no_axis + axis * (angle * (T(1) - no_axis)), lnm);
}

// q^t = exp(t log q): for a unit q, the rotation by t times its angle about its axis.
// With log q = [d φ, ln|q|] (d the unit axis, or [1, 0, 0] for a negative real, or 0
// for a positive one; φ = atan2(|v|, w) in [0, π]) that is |q|^t [d sin(tφ), cos(tφ)]:
// log's pieces, then one sin and one cos of tφ, rather than exp's length and sinc of
// the vector t d φ, whose extra roundings cost accuracy (worst measured error of
// q^t on the accuracy samples: 11.8 ulp before, 7.4 now). |q|^t is pow's, not
// exp(t ln|q|): that one's error grows with |t ln|q|| (189 ulp for |q| = 1e199, t = 1),
// and pow(0, 0) = 1 makes q^0 the identity for every finite q, zero included.
template <class T> inline quat<T> power(quat<T> q, T t) {
  const vec3<T> v = vector_part(q);
  const auto bits = max_abs_bits(v);
  const vec3<T> b = v * unit_scale_of_bits<T>(bits);
  const T bl = std::sqrt(glm::dot(b, b));
  const T no_axis = select(bl == 0, T(1), T(0));
  const vec3<T> axis = b * (T(1) / (bl + one_if_zero(bl)));
  const vec3<T> d = vec3<T>(select(negative(q.w), T(1), T(0)), T(0), T(0)) * no_axis + axis * (T(1) - no_axis);
  const T angle = math::atan2(bl * inverse_unit_scale_of_bits<T>(bits), q.w);
  const T scale = math::pow(magnitude(q), t);
  const T turn = t * angle;
  return make_quat(kept_zero(d, d * (scale * math::sin(turn))), scale * math::cos(turn));
}

}  // namespace quatkit
