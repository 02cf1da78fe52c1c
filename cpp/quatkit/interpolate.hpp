// Interpolation of rotations: Shoemake's Slerp and Squad (reference text), normalized
// lerp and Squad's control points. The keyframe tracks evaluate these per segment
// (loops/track.hpp, quatkit/track_search.hpp).
//
// Inputs are rotations: every kernel normalizes its quaternions first and returns unit
// quaternions. Signs follow the inputs (never canonicalized), docs/conventions.md.
#pragma once

#include "quatkit/algebra.hpp"
#include "quatkit/elementary.hpp"

namespace quatkit {

// Ordered comparisons (<, >=, ...) raise the "invalid" flag on NaN, which numpy turns
// into a RuntimeWarning; every comparison below that may meet NaN is a quiet one
// (std::isnan, ==, or common.hpp's less_equal and negative on the bit patterns), so NaN
// input gives NaN quietly.

// The kernels and their helpers on the hot path are forced inline (into each other and
// into the loop adapter): a float quaternion crossing a call boundary travels in two
// SSE registers and is reassembled through memory, a store-forwarding stall.
#if defined(__GNUC__)
#define QUATKIT_ALWAYS_INLINE [[gnu::always_inline]] inline
#else
#define QUATKIT_ALWAYS_INLINE inline
#endif

// The per-element kernels are written without branches (selects on values computed
// for every element, divisors patched where they would be zero) so that a batch
// vectorises, libm calls included (vector_math.hpp). NaN in any input gives NaN
// throughout, by a final select.

// The final rescaling of a result that is a unit quaternion up to rounding.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> renormalize(quat<T> q) { return q * (T(1) / std::sqrt(norm_of(q))); }

// ----------------------------------------------------------------- arc geometry

// The angle Ω between unit 4-vectors p and q, over all of [0, π]: |p − q| = 2 sin(Ω/2)
// and |p + q| = 2 cos(Ω/2), so Ω = 2 atan2(|p − q|, |p + q|) keeps full relative
// accuracy near 0 and near π, where acos(p·q) loses half the digits.
template <class T> QUATKIT_ALWAYS_INLINE T arc_angle(quat<T> p, quat<T> q) {
  return T(2) * math::atan2(std::sqrt(norm_of(p - q)), std::sqrt(norm_of(p + q)));
}

// The unit tangent u at p of the great circle from p towards q, so that
// q = cos Ω p + sin Ω u. The tangential part of q − p (or of q + p past a quarter
// circle, whichever is shorter) is sin Ω u with no cancellation. When q = ±p there
// is no circle: u is then p ⊗ [0, 0, 1, 0], a turn about p's own z axis (the axis
// to_axis_angle reports for the identity), so the result stays a unit quaternion.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> tangent_towards(quat<T> p, quat<T> q) {
  const quat<T> d = select(negative(glm::dot(p, q)), q + p, q - p);
  const quat<T> u = d - p * glm::dot(d, p);
  const T len = std::sqrt(norm_of(u));
  const quat<T> about_z = p * make_quat<T>(0, 0, 1, 0);
  return select(magnitude_bits(len) != 0, u / patched(len), about_z);
}

// Shoemake's slerp* on unit p and q as given (no hemisphere flip): the point at t of
// the great circle arc from p to q (t outside [0, 1] continues the circle).
// The reference text's
//   Slerp(p, q; t) = p sin((1 − t)Ω) / sin Ω + q sin(tΩ) / sin Ω
// is evaluated as a p + b q with b = sin(tΩ) / sin Ω and a = cos(tΩ) − cos Ω · b
// (the sine of a difference), where sin Ω = |p − q| |p + q| / 2 and
// cos Ω = (|p + q|² − |p − q|²) / 4 come from the same two lengths as Ω: one atan2
// and one sine-cosine pair per call, and sin(tΩ) / sin Ω keeps its relative accuracy
// as Ω → 0 (p = q gives b = 0, a = 1: exactly p).
// Past three quarters of the half circle, sin Ω → 0 as q → −p and a, b would grow
// without bound; there the point is cos(tΩ) p + sin(tΩ) u on the circle's unit
// tangent u (tangent_towards), which stays defined at q = −p.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> slerp_unit_unflipped(quat<T> p, quat<T> q, T t) {
  const T d = std::sqrt(norm_of(q - p)), s = std::sqrt(norm_of(q + p));
  const T omega = T(2) * math::atan2(d, s);
  const T c = math::cos(t * omega), n = math::sin(t * omega);
  const T b = n / patched(T(0.5) * d * s);
  const T a = c - T(0.25) * (s - d) * (s + d) * b;
  const quat<T> near_side = p * a + q * b;
  const quat<T> far_side = p * c + tangent_towards(p, q) * n;
  return renormalize(select(less_equal(omega, T(0.75) * pi_v<T>), near_side, far_side));
}

template <class T> QUATKIT_ALWAYS_INLINE quat<T> nan_if(bool nan, quat<T> q) { return select(nan, nan_quat<T>(), q); }

// The representative of q on p's side of the sphere (q negated when p·q < 0).
// (A multiplication by the sign of p·q rather than a select between q and −q, which
// the compiler splits into two copies of the rest of the kernel: a branch, not a
// blend. p·q = −0 also flips; at p·q = 0 both arcs are equally short.)
template <class T> QUATKIT_ALWAYS_INLINE quat<T> beside(quat<T> p, quat<T> q) {
  return q * std::copysign(T(1), glm::dot(p, q));
}

// ---------------------------------------------------------------- per element

// Slerp on the shorter arc: q is negated when p·q < 0, so Ω ≤ π/2 and the rotation
// turns by at most half a turn. p = ±q gives p (no 0/0); t outside [0, 1] extrapolates.
// 3 normalizations, 2 square roots, one atan2 and one sine-cosine pair.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> slerp(quat<T> p, quat<T> q, T t) {
  const bool nan = any_nan(p) | any_nan(q) | std::isnan(t);
  p = normalize(p);
  return nan_if(nan, slerp_unit_unflipped(p, beside(p, normalize(q)), t));
}

// Slerp on the shorter arc for t in [0, 1] and quaternions of moderate size (no
// rescaling, no NaN), with no vector math call: the reference text's
//   Slerp(p, q; t) = p sin((1 − t)Ω) / sin Ω + q sin(tΩ) / sin Ω
// written as a p + b q with a = (1 − t) S((1 − t)² Ω²) / S(Ω²), b = t S(t² Ω²) / S(Ω²),
// S(x) = sin(√x) / √x (sinc_of_square: Ω ≤ π/2 on the shorter arc, so every argument
// is within its quarter-turn reach). Ω² itself comes without a square root: with
// d = |q − p| = 2 sin(Ω/2) and s = |q + p| = 2 cos(Ω/2), z² = d² / s² = tan²(Ω/2) is in
// [0, 1] and Ω/2 = atan z = z atan_of_root_over_root(z²), so Ω² = 4 z² A(z²)².
// Symmetric in (p, t) and (q, 1 − t); t = 0 gives p and t = 1 gives q before the final
// renormalize. 3 square roots, 4 divisions, one fitted polynomial and three series.
// t² and (1 − t)² are not formed below their rounding in the series (tiny_root): the
// same bits, no underflow flag.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> slerp_short_arc(quat<T> p, quat<T> q, T t) {
  p = p * (T(1) / std::sqrt(norm_of(p)));
  q = beside(p, q * (T(1) / std::sqrt(norm_of(q))));
  const T z2 = norm_of(q - p) / norm_of(q + p);  // s² >= 2 on the shorter arc
  const T half = atan_of_root_over_root(z2);
  const T omega2 = T(4) * z2 * (half * half);
  const T u = T(1) - t;
  const T tt = t * zero_unless(!magnitude_below(t, tiny_root<T>), t);
  const T uu = u * zero_unless(!magnitude_below(u, tiny_root<T>), u);
  const T inverse = T(1) / sinc_of_square(omega2);
  const T a = u * sinc_of_square(zero_below_rounding(uu * omega2)) * inverse;
  const T b = t * sinc_of_square(zero_below_rounding(tt * omega2)) * inverse;
  return renormalize(p * a + q * b);
}

// The ufunc's kernel: slerp, with a fast path (loops/adapters.hpp) for what nearly
// every call holds: t in [+0, 1] and p, q of moderate size (moderate_size, which NaN
// and zero fail), there slerp_short_arc. slerp_short_arc is exactly invariant under
// power-of-two scalings of p or q (every product and quotient scales exactly), so
// apply, which takes it on p and q rescaled (safe_direction) wherever t is in [+0, 1]
// and both are finite and nonzero, gives the same bits as the fast path there and for
// p, q of any scale; slerp's full kernel elsewhere. (The short-arc formula is
// evaluated on placeholder inputs where it is not taken, so that it raises no flag.)
template <class T> struct slerp_kernel {
  static bool unit_interval(T t) {
    using U = typename float_bits<T>::uint;
    U t_bits;
    std::memcpy(&t_bits, &t, sizeof(T));
    constexpr U one_bits = U(float_bits<T>::exponent_mask >> 1) << float_bits<T>::mantissa;
    return (t_bits >= 0) & (t_bits <= one_bits);
  }
  static bool on_fast_path(quat<T> p, quat<T> q, T t) {
    return moderate_size<T>(max_abs_bits(p)) & moderate_size<T>(max_abs_bits(q)) & unit_interval(t);
  }
  static quat<T> fast(quat<T> p, quat<T> q, T t) { return slerp_short_arc(p, q, t); }
  static quat<T> apply(quat<T> p, quat<T> q, T t) {
    using B = float_bits<T>;
    constexpr typename B::uint infinite = B::exponent_mask << B::mantissa;
    const auto p_bits = max_abs_bits(p), q_bits = max_abs_bits(q);
    const bool on = (p_bits != 0) & (p_bits < infinite) & (q_bits != 0) & (q_bits < infinite) & unit_interval(t);
    const quat<T> one = identity_quat<T>();
    const quat<T> short_arc = slerp_short_arc(select(on, safe_direction(p), one), select(on, safe_direction(q), one),
                                              zero_unless(on, t));
    return select(on, short_arc, slerp(p, q, t));
  }
};

// Slerp plus `spins` extra full turns (GLM's slerp with a spin count, Graphics Gems
// III p. 96): along the same great circle as slerp(p, q, t), through the angle
// t (Ω + kπ) from p instead of tΩ, so at t = 1 it arrives at (−1)^k q, the same
// rotation after k more full turns about the arc's axis (a quaternion angle of π is a
// rotation of 2π). k = 0 is slerp; negative k turns the other way; a fractional k is
// the same formula, ending elsewhere on the circle. When p = ±q the arc has no axis
// and the turns are about p's own z axis (tangent_towards).
template <class T> QUATKIT_ALWAYS_INLINE quat<T> slerp_spins(quat<T> p, quat<T> q, T t, T spins) {
  const bool nan = any_nan(p) | any_nan(q) | std::isnan(t) | std::isnan(spins);  // | not ||: no branches
  p = normalize(p);
  q = beside(p, normalize(q));
  const T angle = t * (arc_angle(p, q) + spins * pi_v<T>);
  const quat<T> turned = renormalize(p * math::cos(angle) + tangent_towards(p, q) * math::sin(angle));
  return nan_if(nan, select(spins == 0, slerp_unit_unflipped(p, q, t), turned));
}

// Normalized lerp on the shorter arc: normalize((1 − t) p + t q), q negated when
// p·q < 0. Cheaper than slerp (no trigonometry), not constant speed.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> nlerp(quat<T> p, quat<T> q, T t) {
  const bool nan = any_nan(p) | any_nan(q) | std::isnan(t);
  p = normalize(p);
  return nan_if(nan, renormalize(p * (T(1) - t) + beside(p, normalize(q)) * t));
}

// The reference text's Squad with Shoemake's non-flipping slerp*:
//   squad(q1, a1, b2, q2; t) = slerp*(slerp*(q1, q2; t), slerp*(a1, b2; t); 2t(1 − t)).
// Three slerps; the keys' hemispheres are the caller's (a track makes them consistent).
template <class T> QUATKIT_ALWAYS_INLINE quat<T> squad(quat<T> q1, quat<T> a1, quat<T> b2, quat<T> q2, T t) {
  const bool nan = any_nan(q1) | any_nan(a1) | any_nan(b2) | any_nan(q2) | std::isnan(t);
  const quat<T> outer = slerp_unit_unflipped(normalize(q1), normalize(q2), t);
  const quat<T> inner = slerp_unit_unflipped(normalize(a1), normalize(b2), t);
  return nan_if(nan, slerp_unit_unflipped(outer, inner, T(2) * t * (T(1) - t)));
}

// Shoemake's intermediate point for the key cur between prev and next:
//   a = cur ⊗ exp(−(log(cur⁻¹ ⊗ next) + log(cur⁻¹ ⊗ prev)) / 4),
// as the formula gives it (no hemisphere flips inside). On unit quaternions cur⁻¹ is
// the conjugate and each log is pure (its real part ln 1 is dropped).
template <class T> inline quat<T> squad_control(quat<T> prev, quat<T> cur, quat<T> next) {
  const bool nan = any_nan(prev) | any_nan(cur) | any_nan(next);
  cur = normalize(cur);
  const quat<T> inv = conjugate(cur);
  const vec3<T> sum = vector_part(quatkit::log(inv * normalize(next))) + vector_part(quatkit::log(inv * normalize(prev)));
  return nan_if(nan, renormalize(cur * quatkit::exp(make_quat(sum * T(-0.25), T(0)))));
}

}  // namespace quatkit
