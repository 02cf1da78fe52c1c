// Quaternion algebra: products, inverses, norms, distances, exp and log.
//
// Quaternions are glm::qua<T> holding [x, y, z, w] = [v, w]; formulas follow the
// reference text (common.hpp) with the sign fixes listed in docs/conventions.md.
#pragma once

#include <cstdint>
#include <cstring>
#include <type_traits>

#include "quatkit/common.hpp"
#include "quatkit/elementary.hpp"

namespace quatkit {

// Hamilton product p ⊗ q = [p.w q.v + q.w p.v + p.v × q.v, p.w q.w − p.v·q.v]:
// "q first, then p" when rotating. GLM's operator* is exactly this product
// (16 multiplies, 12 adds); GLM's cross() on quaternions is the same product, so
// the name here is the mathematical one.
template <class T> inline quat<T> multiply(quat<T> p, quat<T> q) { return p * q; }

// [−v, w]
template <class T> inline quat<T> conjugate(quat<T> q) { return make_quat(-q.x, -q.y, -q.z, q.w); }
// Three sign flips: exact, no flag, on a row as on columns (loops/adapters.hpp).
template <class T> struct conjugate_kernel {
  static constexpr bool any_width = true;
  static constexpr bool componentwise = true;
  static quat<T> apply(quat<T> q) { return conjugate(q); }
};

// The largest component's magnitude bits of a vector or quaternion far enough inside
// the normal range (2^-250 .. 2^250 in double, 2^-30 .. 2^30 in float) that its length
// needs no rescaling (safe_direction) to neither overflow nor underflow: the test of
// inverse, log_magnitude and the conversions' fast paths (convert.hpp), which skip it.
// Integer comparisons: no flag, even for NaN (which fails, its exponent being the largest).
template <class T> inline bool moderate_size(typename float_bits<T>::uint largest) {
  using B = float_bits<T>;
  constexpr typename B::uint one = (B::exponent_mask >> 1) << B::mantissa, reach = std::is_same_v<T, float> ? 30 : 250;
  return (largest > one - (reach << B::mantissa)) & (largest < one + (reach << B::mantissa));
}

// conjugate(q) / N(q) as b_i × (2^-e / N(b)), b = 2^-e q, so that huge and tiny q neither
// overflow nor flush to zero on the way. 2^-e is unit_scale_of_bits for a largest
// component below 2 (a scale of 1 or more, exact on every component) or past
// moderate_size, and 1 between (where N(q) can neither overflow nor underflow, and a
// scale below 1 would round tiny components through subnormal values). Where q's largest
// component is subnormal, 2^-e is clamped at the largest power of two and N(b) can be
// small, so 2^-e / N(b) would overflow (giving inf, and NaN for zero components, where
// 1/q may be finite): there the last 2^128 (float: 2^64) of the scale goes on after the
// product (N(b) >= 2^-102, float 2^-44, so the rest of the quotient stays finite).
// Zero gives the IEEE 0/0 (NaN and numpy's "invalid value" warning).
template <class T> inline quat<T> inverse(quat<T> q) {
  using B = float_bits<T>;
  const auto bits = max_abs_bits(q);
  const bool unscaled = (bits >= magnitude_bits(T(2))) & moderate_size<T>(bits);
  const T scale = select(unscaled, T(1), unit_scale_of_bits<T>(bits));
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

// The norms of the unscaled fast paths of inverse and magnitude: 2^-500 <= N(q) <= 2^498
// (float 2^-48, 2^58) puts q's largest component in [2^-251, 2^249] ([2^-25, 2^29]), within
// moderate_size's reach but for the lowest binade. There q's sum of squares has the bits
// of its scaled one times the scale's square: the scaling is exact on every square that
// does not underflow, and the sum of the squares as rounded equals the sum of the exact
// squares, on either side. A square that underflows is off by at most half the smallest
// subnormal (2^-1075, float 2^-150); an addition passes a difference on only where a
// rounding boundary of its sum lies within it, which needs the operand that differs within
// a factor of about 2^54 (float 2^25) of the sum, so after the three additions a
// difference is left only in a sum below about 2^-860 (float 2^-50). The scaled side's sum
// is at least 1.
template <class T> inline constexpr T smallest_fast_norm = std::is_same_v<T, float> ? T(0x1p-48) : T(0x1p-500);
template <class T> inline constexpr T largest_fast_norm = std::is_same_v<T, float> ? T(0x1p58) : T(0x1p498);

// Whether N(q) is within the fast norms: a plain comparison, made only by the fast loop,
// where NaN's flag costs at most a recheck of its block.
template <class T> inline bool within_fast_norms(quat<T> q) {
  const T n = norm_of(q);
  return (n >= smallest_fast_norm<T>) & (n <= largest_fast_norm<T>);
}

// The ufunc's kernel of inverse, with a fast path (loops/adapters.hpp) for N(q) within
// the fast norms: conjugate(q) × (1 / N(q)), unscaled. apply gives its bits there: for a
// largest component of 2 or more it takes the same formula, and below 2 its scale s =
// 2^-e is at least 1 and exact on every component, N(b) = s² N(q), s / N(b) rounds to
// (1 / N(q)) / s, and b_i × (s / N(b)) is the real number q_i × (1 / N(q)) rounded once,
// as here.
template <class T> struct inverse_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static bool on_fast_path(quat<T> q) { return within_fast_norms(q); }
  static quat<T> fast(quat<T> q) { return conjugate(q) * (T(1) / norm_of(q)); }
  static quat<T> apply(quat<T> q) { return inverse(q); }
};

// The ufunc's kernel of magnitude, with a fast path for smallest_fast_norm <= N(q) <=
// largest_fast_norm: sqrt(N(q)), unscaled. apply gives its bits there: N(b) = s² N(q)
// with s² an even power of two, which a correctly rounded square root takes out exactly.
template <class T> struct magnitude_kernel {
  static constexpr bool any_width = true;
  static bool on_fast_path(quat<T> q) { return within_fast_norms(q); }
  static T fast(quat<T> q) { return std::sqrt(norm_of(q)); }
  static T apply(quat<T> q) { return magnitude(q); }
};

// q / |q|; finite and exact in direction for huge q. Zero gives 0/0 (NaN, warning).
// Four divisions by the root of the sum of squares, as q / sqrt(x² + y² + z² + w²) is
// written in NumPy: each component within 2 ulp of the exact quotient (the sum of
// squares and its root round, the quotient rounds once), and a q whose norm rounds to 1
// comes back unchanged.
template <class T> inline quat<T> normalize(quat<T> q) {
  const quat<T> s = safe_direction(q);
  const T length = std::sqrt(norm_of(s));
  return make_quat<T>(s.x / length, s.y / length, s.z / length, s.w / length);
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

// c, or 0 where |c| < 2^-400 (float 2^-60): in a sum of squares of the fast paths (exp
// and log), a square that could only underflow (and raise the flag) left out.
template <class T> inline T kept_in_square(T c) {
  return zero_unless(!magnitude_below(c, T(std::is_same_v<T, float> ? 0x1p-60 : 0x1p-400)), c);
}
template <class T> inline T kept_square(vec3<T> v) {
  const vec3<T> k(kept_in_square(v.x), kept_in_square(v.y), kept_in_square(v.z));
  return glm::dot(k, k);
}

// The ufunc's kernel of exp, with a fast path (loops/adapters.hpp) for |w| <= exp_reach
// (512, float 32) and components of v below 8 with |v|² <= sinc_cos_reach (θ < 2π),
// which NaN fails: e^w as exp_of_moderate and sin|v| / |v|, cos|v| as
// sinc_cos_of_square of |v|², no square root, division or call. |v|² leaves out the
// squares kept_in_square drops: beside those kept they are below the rounding, and
// alone sinc_cos_of_square gives 1 and 1 anyway. apply takes fast's result there
// (computed on the identity elsewhere, so that it raises no flag): the same bits on
// either loop, wherever the fast loop's own test (on_fast_path) puts an element.
template <class T> struct exp_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  // The domain, tested without a flag (integer comparisons; |v|² formed only below 8).
  static bool in_domain(quat<T> q) {
    const vec3<T> v = vector_part(q);
    const bool moderate = (max_abs_bits(v) < magnitude_bits(T(8))) & (magnitude_bits(q.w) <= magnitude_bits(exp_reach<T>));
    const T x = kept_square(select(moderate, v, vec3<T>(T(0))));
    return moderate & (magnitude_bits(x) <= magnitude_bits(sinc_cos_reach<T>));
  }
  // The fast loop's test, with plain comparisons (a NaN's or an extreme |v|²'s flag costs
  // a recheck of its block): true only where in_domain is, whose |v|² is no larger.
  static bool on_fast_path(quat<T> q) {
    const vec3<T> v = vector_part(q);
    return (glm::dot(v, v) <= sinc_cos_reach<T>) & (std::fabs(q.w) <= exp_reach<T>);
  }
  static quat<T> fast(quat<T> q) {
    const vec3<T> v = vector_part(q);
    const auto [sinc_theta, cos_theta] = sinc_cos_of_square(kept_square(v));
    const T ew = exp_of_moderate(q.w);
    return make_quat(kept_zero(v, v * (ew * sinc_theta)), ew * cos_theta);
  }
  static quat<T> apply(quat<T> q) {
    const bool on = in_domain(q);
    return select(on, fast(select(on, q, identity_quat<T>())), exp(q));
  }
};

// ln|q| = ln N(q) / 2, with no square root: as accurate (N's rounding is halved where
// ln|q| ≈ 0, and a unit q gives exactly 0). A q whose largest component is below 1/2
// or beyond 2^250 (float: 2^30) is scaled to [1, 4) by 2^-e first and e ln 2 added
// back, in two parts so that e times the first is exact.
template <class T> inline T log_magnitude(quat<T> q) {
  using B = float_bits<T>;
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
  const T e_value = integer_value<T>(e);
  return (half_ln_n + e_value * ln2_low<T>) + e_value * ln2_high<T>;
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
// the vector t d φ, whose extra roundings cost accuracy. |q|^t is pow's, not
// exp(t ln|q|), whose error grows with |t ln|q||; and pow(0, 0) = 1 makes q^0 the
// identity for every finite q, zero included.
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
