// Interpolation of rotations: Shoemake's Slerp and Squad (reference text), normalized
// lerp and Squad's control points. The keyframe tracks evaluate these per segment
// (loops/track.hpp, quatkit/track_search.hpp).
//
// Inputs are rotations: every kernel normalizes its quaternions first and returns unit
// quaternions. Signs follow the inputs (never canonicalized), docs/conventions.md.
#pragma once

#include <algorithm>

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

// The local times of a slerp at t in [0, 1] for short_arc_direction and short_arc_weights:
// t, u = 1 − t, and their squares, which are not formed below their rounding in the series
// (tiny_root): the same bits, no underflow flag.
template <class T> struct arc_time {
  T t, u, tt, uu;
};
template <class T> QUATKIT_ALWAYS_INLINE arc_time<T> arc_time_of(T t) {
  const T u = T(1) - t;
  return {t, u, t * zero_unless(!magnitude_below(t, tiny_root<T>), t), u * zero_unless(!magnitude_below(u, tiny_root<T>), u)};
}

// The weights of Slerp(p, q; t) up to a positive factor, for p·q >= 0 (so Ω <= π/2)
// and t in [0, 1], with no vector math call, from z² = tan²(Ω/2) in [0, 1]: the
// reference text's
//   Slerp(p, q; t) = p sin((1 − t)Ω) / sin Ω + q sin(tΩ) / sin Ω
// (unit p and q) times sin Ω / Ω (in [2/π, 1]), that is (1 − t) S((1 − t)² Ω²) p̂ +
// t S(t² Ω²) q̂ with S(x) = sin(√x) / √x, half_turn_sinc_cos' fitted polynomial (every
// argument is within its quarter-turn reach; Estrin's scheme, a short chain of dependent
// operations). Ω² comes without a square root: Ω/2 = atan z = z atan_of_root_over_root(z²),
// so Ω² = 4 z² A(z²)². Symmetric in (p, t) and (q, 1 − t); t = 0 gives S(Ω²) p̂ and t = 1
// gives S(Ω²) q̂. Three fitted polynomials.
template <class T> struct arc_weights {
  T on_p, on_q;
};
template <class T> QUATKIT_ALWAYS_INLINE arc_weights<T> short_arc_weights(T z2, const arc_time<T>& at) {
  const T half = atan_of_root_over_root(z2);
  const T omega2 = T(4) * z2 * (half * half);
  return {at.u * half_turn_sinc_cos(at.uu * omega2).first, at.t * half_turn_sinc_cos(at.tt * omega2).first};
}

// Slerp(p, q; t) up to a positive factor, for p and q of one length with p·q >= 0 and t
// in [0, 1]: short_arc_weights on p and q, with z² = d² / s² from d = |q − p| =
// 2 sin(Ω/2) |p| and s = |q + p| = 2 cos(Ω/2) |p|. One division and three fitted polynomials.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> short_arc_direction(quat<T> p, quat<T> q, const arc_time<T>& at) {
  const arc_weights<T> w = short_arc_weights(norm_of(q - p) / norm_of(q + p), at);  // s² >= 2 |p|² on the shorter arc
  return p * w.on_p + q * w.on_q;
}

// q rescaled to p's length, q |p| / |q|, for p and q of moderate size (moderate_size:
// the ratio of their norms stays finite and normal).
template <class T> QUATKIT_ALWAYS_INLINE quat<T> to_length_of(quat<T> p, quat<T> q) {
  return q * std::sqrt(norm_of(p) / norm_of(q));
}

// Slerp*(p, q; t) up to a positive factor, for p and q of one length L on any arc
// Ω in [0, π] (no flip) and t in [0, 1], with no vector math call. With h = Ω/2 and
// e = q + p, of length 2L cos h, the reference text's sin((1 − t)Ω) p + sin(tΩ) q is
//   (sin((1 − t)Ω) − sin(tΩ)) p + sin(tΩ) e = 2 cos h (sin((1 − 2t)h) p + L sin(2th) ê),
// ê = e / |e|, and with sin x = x S(x²), sin 2x = 2x S(x²) C(x²) (sinc_of_square,
// cos_of_square: |(1 − 2t)h| and th are at most a quarter turn) it is, up to the
// factor 2h cos h, (1 − 2t) S((1 − 2t)² h²) p + 2t S(t² h²) C(t² h²) L ê. No division
// by sin Ω: stable up to q = −p, where ê is undefined and is taken as p ⊗ [0, 0, 1, 0]
// (tangent_towards' choice). h = atan2(|q − p|, |q + p|) from the smaller over the
// larger of the two squared lengths w (atan_of_root_over_root): h² = w A(w)² on the near
// side, (π/2 − √w A(w))² past a quarter turn. Two divisions, two square roots, one
// fitted polynomial and three series.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> arc_direction(quat<T> p, quat<T> q, const arc_time<T>& at) {
  const quat<T> e = q + p;
  const T d2 = norm_of(q - p), s2 = norm_of(e);
  const bool near = less_equal(d2, s2);
  const T w = select(near, d2, s2) / select(near, s2, d2);  // the larger is >= 2 L² > 0
  const T a = atan_of_root_over_root(w);
  const T far_half = pi_v<T> / T(2) - std::sqrt(w) * a;
  const T h2 = select(near, w * (a * a), far_half * far_half);
  const quat<T> tangent = select(max_abs_bits(e) == 0, p * make_quat<T>(0, 0, 1, 0), safe_direction(e));
  const T v = T(1) - T(2) * at.t;
  const T vv = v * zero_unless(!magnitude_below(v, tiny_root<T>), v);
  const T th2 = zero_below_rounding(at.tt * h2);
  return p * (v * sinc_of_square(zero_below_rounding(vv * h2))) +
         to_length_of(p, tangent) * (T(2) * at.t * sinc_of_square(th2) * cos_of_square(th2));
}

// tan²(Ω/2) of the angle Ω between p and q and the ratio |p| / |q| of their lengths, from
// their squared lengths pp, qq and c = |p·q| (that is, with q on p's side), for p and q
// of moderate size (moderate_size: every product below stays normal). With
// r = √(pp qq) = |p| |q| and cos Ω = c / r,
//   z² = (1 − cos Ω) / (1 + cos Ω) = (r − c) / (r + c),   |p| / |q| = r / qq,
// both from one reciprocal R = 1 / ((r + c) qq): z² = (r − c) (qq R) and
// |p| / |q| = r ((r + c) R). r − c is exact to a few roundings of r (absolute): z²'s
// error is absolute, and the weights' (1 − x/6 + ...) carry it only as that. Where
// rounding makes c exceed r (q along p), z² is 0. Exactly invariant under power-of-two
// scalings of p and of q. One square root, one division.
template <class T> struct arc_shape {
  T z2, ratio;
};
template <class T> QUATKIT_ALWAYS_INLINE arc_shape<T> arc_shape_of(T pp, T qq, T c) {
  const T r = std::sqrt(pp * qq);
  const T sum = r + c;
  const T shared = T(1) / (sum * qq);
  return {std::max(r - c, T(0)) * (qq * shared), r * (sum * shared)};
}

// Slerp on the shorter arc for t in [0, 1] and quaternions of moderate size (no
// rescaling, no NaN), with no vector math call: short_arc_weights'
// a p + b q' for q' = ±q |p| / |q| on p's side (the sign of p·q), taken as
// a p + (±b |p| / |q|) q with z² and |p| / |q| from arc_shape_of, renormalized.
// 2 square roots, 2 divisions and three fitted polynomials.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> slerp_short_arc(quat<T> p, quat<T> q, T t) {
  const T pq = glm::dot(p, q);
  const T side = std::copysign(T(1), pq);  // p·q = −0 also flips (beside)
  const arc_shape<T> shape = arc_shape_of(norm_of(p), norm_of(q), pq * side);
  const arc_weights<T> w = short_arc_weights(shape.z2, arc_time_of(t));
  return renormalize(p * w.on_p + q * (side * shape.ratio * w.on_q));
}

// t in [+0, 1], on the bits (no flag; NaN and −0 fail).
template <class T> QUATKIT_ALWAYS_INLINE bool in_unit_interval(T t) {
  using U = typename float_bits<T>::uint;
  U t_bits;
  std::memcpy(&t_bits, &t, sizeof(T));
  constexpr U one_bits = U(float_bits<T>::exponent_mask >> 1) << float_bits<T>::mantissa;
  return (t_bits >= 0) & (t_bits <= one_bits);
}

// Whether p and q are finite and nonzero (max_abs_bits of each): what safe_direction
// needs to give a direction.
template <class T> QUATKIT_ALWAYS_INLINE bool finite_nonzero(quat<T> p) {
  using B = float_bits<T>;
  constexpr typename B::uint infinite = B::exponent_mask << B::mantissa;
  const auto bits = max_abs_bits(p);
  return (bits != 0) & (bits < infinite);
}

// The ufunc's kernel of a two-key interpolation `full` whose fast path (loops/adapters.hpp)
// is the short-arc formula `short_arc`, for what nearly every call holds: t in [+0, 1]
// and p, q of moderate size (moderate_size, which NaN and zero fail). short_arc must be
// exactly invariant under power-of-two scalings of p or q (every product and quotient
// scales exactly), so apply, which takes it on p and q rescaled (safe_direction)
// wherever t is in [+0, 1] and both are finite and nonzero, gives the same bits as the
// fast path there and for p, q of any scale; `full` elsewhere. (short_arc is evaluated
// on placeholder inputs where it is not taken, so that it raises no flag.)
template <class T, quat<T> (*short_arc)(quat<T>, quat<T>, T), quat<T> (*full)(quat<T>, quat<T>, T)>
struct short_arc_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static bool on_fast_path(quat<T> p, quat<T> q, T t) {
    return moderate_size<T>(max_abs_bits(p)) & moderate_size<T>(max_abs_bits(q)) & in_unit_interval(t);
  }
  static quat<T> fast(quat<T> p, quat<T> q, T t) { return short_arc(p, q, t); }
  static quat<T> apply(quat<T> p, quat<T> q, T t) {
    const bool on = finite_nonzero(p) & finite_nonzero(q) & in_unit_interval(t);
    const quat<T> one = identity_quat<T>();
    const quat<T> arc = short_arc(select(on, safe_direction(p), one), select(on, safe_direction(q), one), zero_unless(on, t));
    return select(on, arc, full(p, q, t));
  }
};

// The ufunc's kernel: slerp, with slerp_short_arc on the fast path.
template <class T> struct slerp_kernel : short_arc_kernel<T, &slerp_short_arc<T>, &slerp<T>> {};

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

// Nlerp for t in [0, 1] and p, q of moderate size (no rescaling, no NaN): the same
// normalize((1 − t) p̂ + t q̂) on the shorter arc with one normalization instead of
// three, as the direction of (1 − t) p + t q |p| / |q| (to_length_of), q negated when p·q < 0.
// Its length is at least |p| / √2 (the two weights are >= 0 and p·q >= 0), so the
// final rescaling never meets zero. 2 square roots, 2 divisions.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> nlerp_short_arc(quat<T> p, quat<T> q, T t) {
  return renormalize(p * (T(1) - t) + beside(p, to_length_of(p, q)) * t);
}

// The ufunc's kernel: nlerp, with nlerp_short_arc on the fast path (short_arc_kernel).
template <class T> struct nlerp_kernel : short_arc_kernel<T, &nlerp_short_arc<T>, &nlerp<T>> {};

// The reference text's Squad with Shoemake's non-flipping slerp*:
//   squad(q1, a1, b2, q2; t) = slerp*(slerp*(q1, q2; t), slerp*(a1, b2; t); 2t(1 − t)).
// Three slerps; the keys' hemispheres are the caller's (a track makes them consistent).
template <class T> QUATKIT_ALWAYS_INLINE quat<T> squad(quat<T> q1, quat<T> a1, quat<T> b2, quat<T> q2, T t) {
  const bool nan = any_nan(q1) | any_nan(a1) | any_nan(b2) | any_nan(q2) | std::isnan(t);
  const quat<T> outer = slerp_unit_unflipped(normalize(q1), normalize(q2), t);
  const quat<T> inner = slerp_unit_unflipped(normalize(a1), normalize(b2), t);
  return nan_if(nan, slerp_unit_unflipped(outer, inner, T(2) * t * (T(1) - t)));
}

// Squad on keys and control points of moderate size, q1·q2 >= 0 and t in [0, 1], with
// no vector math call: the three slerps* of squad, each second operand rescaled to its
// first's length (to_length_of), the keys' arc (a quarter turn at most) through
// short_arc_direction and the two others, which may be longer (control points of a
// fast-turning track, and so the points between them), through arc_direction. No
// operand is normalized (each arc needs only its two lengths equal), the two first
// arcs share their local times, and only the result is rescaled. 8 square roots,
// 9 divisions, five fitted polynomials and six series.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> squad_arcs(quat<T> q1, quat<T> a1, quat<T> b2, quat<T> q2, T t) {
  const arc_time<T> at = arc_time_of(t);
  const quat<T> outer = short_arc_direction(q1, to_length_of(q1, q2), at);
  const quat<T> inner = arc_direction(a1, to_length_of(a1, b2), at);
  return renormalize(arc_direction(outer, to_length_of(outer, inner), arc_time_of(T(2) * t * (T(1) - t))));
}

// The ufunc's kernel: squad, with a fast path (loops/adapters.hpp) for keys on one
// hemisphere (q1·q2 >= 0, as on a track), t in [+0, 1] and operands of moderate size,
// there squad_arcs. As for slerp_kernel, squad_arcs is exactly invariant under
// power-of-two scalings of its operands, and the sign of q1·q2 is taken on the keys
// scaled to [1, 4) (safe_direction) on both paths, so apply, which takes squad_arcs on
// the scaled operands wherever t is in [+0, 1], all are finite and nonzero and
// q1·q2 >= 0, gives the fast path's bits there and for operands of any scale; squad
// elsewhere.
template <class T> struct squad_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static bool same_side(quat<T> q1, quat<T> q2) { return !negative(glm::dot(safe_direction(q1), safe_direction(q2))); }
  static bool on_fast_path(quat<T> q1, quat<T> a1, quat<T> b2, quat<T> q2, T t) {
    return moderate_size<T>(max_abs_bits(q1)) & moderate_size<T>(max_abs_bits(a1)) &
           moderate_size<T>(max_abs_bits(b2)) & moderate_size<T>(max_abs_bits(q2)) & in_unit_interval(t) &
           same_side(q1, q2);
  }
  static quat<T> fast(quat<T> q1, quat<T> a1, quat<T> b2, quat<T> q2, T t) { return squad_arcs(q1, a1, b2, q2, t); }
  static quat<T> apply(quat<T> q1, quat<T> a1, quat<T> b2, quat<T> q2, T t) {
    const bool on = finite_nonzero(q1) & finite_nonzero(a1) & finite_nonzero(b2) & finite_nonzero(q2) &
                    in_unit_interval(t) & same_side(q1, q2);
    const quat<T> one = identity_quat<T>();
    const quat<T> arcs = squad_arcs(select(on, safe_direction(q1), one), select(on, safe_direction(a1), one),
                                    select(on, safe_direction(b2), one), select(on, safe_direction(q2), one),
                                    zero_unless(on, t));
    return select(on, arcs, squad(q1, a1, b2, q2, t));
  }
};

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
