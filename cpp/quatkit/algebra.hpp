// Quaternion algebra: products, inverses, norms, distances, exp and log.
//
// Quaternions are glm::qua<T> holding [x, y, z, w] = [v, w]; formulas follow the
// reference text (seed/quaternion-faq.txt) with the sign fixes of CONVENTIONS.md.
#pragma once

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
// back, so that huge and tiny q neither overflow nor flush to zero on the way.
// Zero gives the IEEE 0/0 (NaN and numpy's "invalid value" warning).
template <class T> inline quat<T> inverse(quat<T> q) {
  const T scale = unit_scale<T>(q);
  const quat<T> b = q * scale;
  return conjugate(b) * (scale / norm_of(b));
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

// sin(θ)/θ; the Taylor series below 1e-3 (its first omitted term, θ⁶/5040, is under
// double's rounding there) avoids 0/0 at θ = 0.
template <class T> inline T sinc(T theta) {
  const bool small = less(std::fabs(theta), T(1e-3));
  const T t2 = theta * theta;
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

// exp([v, w]) = e^w [v sin|v| / |v|, cos|v|] for any quaternion.
template <class T> inline quat<T> exp(quat<T> q) {
  const vec3<T> v = vector_part(q);
  const T theta = safe_length(v);
  const T ew = math::exp(q.w);
  return make_quat(v * (ew * sinc(theta)), ew * math::cos(theta));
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
  const T lnm = math::log(magnitude(q));
  const vec3<T> negative_real(negative(q.w) ? pi_v<T> : T(0), T(0), T(0));
  const T no_axis = select(axisless, T(1), T(0));  // a blend, as in sinc: both terms are finite
  return make_quat(negative_real * no_axis + axis * (angle * (T(1) - no_axis)), lnm);
}

// q^t = exp(t log q): for a unit q, the rotation by t times its angle about its axis.
// With log q = [d φ, ln|q|] (d the unit axis, or [1, 0, 0] for a negative real, or 0
// for a positive one; φ = atan2(|v|, w) in [0, π]) that is |q|^t [d sin(tφ), cos(tφ)]:
// log's pieces, then one sin and one cos of tφ, rather than exp's length and sinc of
// the vector t d φ, whose extra roundings cost accuracy (worst measured error of
// q^t on the accuracy samples: 11.8 ulp before, 7.4 now).
template <class T> inline quat<T> power(quat<T> q, T t) {
  const vec3<T> v = vector_part(q);
  const auto bits = max_abs_bits(v);
  const vec3<T> b = v * unit_scale_of_bits<T>(bits);
  const T bl = std::sqrt(glm::dot(b, b));
  const T no_axis = select(bl == 0, T(1), T(0));
  const vec3<T> axis = b * (T(1) / (bl + one_if_zero(bl)));
  const vec3<T> d = vec3<T>(select(negative(q.w), T(1), T(0)), T(0), T(0)) * no_axis + axis * (T(1) - no_axis);
  const T angle = math::atan2(bl * inverse_unit_scale_of_bits<T>(bits), q.w);
  const T scale = math::exp(t * math::log(magnitude(q)));
  const T turn = t * angle;
  return make_quat(d * (scale * math::sin(turn)), scale * math::cos(turn));
}

}  // namespace quatkit
