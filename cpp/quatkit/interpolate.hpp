// Interpolation of rotations: Shoemake's Slerp and Squad (reference text), normalized
// lerp, Squad's control points, and keyframe tracks evaluated by binary search.
//
// Inputs are rotations: every kernel normalizes its quaternions first and returns unit
// quaternions. Signs follow the inputs (never canonicalized), CONVENTIONS.md.
#pragma once

#include <algorithm>

#include "quatkit/algebra.hpp"
#include "quatkit/sequence_view.hpp"

namespace quatkit {

// Ordered comparisons (<, >=, ...) raise the "invalid" flag on NaN, which numpy turns
// into a RuntimeWarning; every comparison below that may meet NaN is one of the quiet
// std::isless family, so NaN input gives NaN quietly.


// The kernels and their helpers on the hot path are forced inline (into each other and
// into the loop adapter): a float quaternion crossing a call boundary travels in two
// SSE registers and is reassembled through memory, a store-forwarding stall that made
// float32 slerp slower than float64 (perf, GCC 12: 117 → 74 ns per element).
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

template <class T> QUATKIT_ALWAYS_INLINE bool has_nan(quat<T> q) {
  return std::isnan(q.x + q.y + q.z + q.w);  // a NaN component, or infinities of both signs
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
  const bool nan = has_nan(p) | has_nan(q) | std::isnan(t);
  p = normalize(p);
  return nan_if(nan, slerp_unit_unflipped(p, beside(p, normalize(q)), t));
}

// Slerp plus `spins` extra full turns (GLM's slerp with a spin count, Graphics Gems
// III p. 96): along the same great circle as slerp(p, q, t), through the angle
// t (Ω + kπ) from p instead of tΩ, so at t = 1 it arrives at (−1)^k q, the same
// rotation after k more full turns about the arc's axis (a quaternion angle of π is a
// rotation of 2π). k = 0 is slerp; negative k turns the other way; a fractional k is
// the same formula, ending elsewhere on the circle. When p = ±q the arc has no axis
// and the turns are about p's own z axis (tangent_towards).
template <class T> QUATKIT_ALWAYS_INLINE quat<T> slerp_spins(quat<T> p, quat<T> q, T t, T spins) {
  const bool nan = has_nan(p) | has_nan(q) | std::isnan(t) | std::isnan(spins);  // | not ||: no branches
  p = normalize(p);
  q = beside(p, normalize(q));
  const T angle = t * (arc_angle(p, q) + spins * pi_v<T>);
  const quat<T> turned = renormalize(p * math::cos(angle) + tangent_towards(p, q) * math::sin(angle));
  return nan_if(nan, select(spins == 0, slerp_unit_unflipped(p, q, t), turned));
}

// Normalized lerp on the shorter arc: normalize((1 − t) p + t q), q negated when
// p·q < 0. Cheaper than slerp (no trigonometry), not constant speed.
template <class T> QUATKIT_ALWAYS_INLINE quat<T> nlerp(quat<T> p, quat<T> q, T t) {
  const bool nan = has_nan(p) | has_nan(q) | std::isnan(t);
  p = normalize(p);
  return nan_if(nan, renormalize(p * (T(1) - t) + beside(p, normalize(q)) * t));
}

// The reference text's Squad with Shoemake's non-flipping slerp*:
//   squad(q1, a1, b2, q2; t) = slerp*(slerp*(q1, q2; t), slerp*(a1, b2; t); 2t(1 − t)).
// Three slerps; the keys' hemispheres are the caller's (a track makes them consistent).
template <class T> QUATKIT_ALWAYS_INLINE quat<T> squad(quat<T> q1, quat<T> a1, quat<T> b2, quat<T> q2, T t) {
  const bool nan = has_nan(q1) | has_nan(a1) | has_nan(b2) | has_nan(q2) | std::isnan(t);
  const quat<T> outer = slerp_unit_unflipped(normalize(q1), normalize(q2), t);
  const quat<T> inner = slerp_unit_unflipped(normalize(a1), normalize(b2), t);
  return nan_if(nan, slerp_unit_unflipped(outer, inner, T(2) * t * (T(1) - t)));
}

// Shoemake's intermediate point for the key cur between prev and next:
//   a = cur ⊗ exp(−(log(cur⁻¹ ⊗ next) + log(cur⁻¹ ⊗ prev)) / 4),
// as the formula gives it (no hemisphere flips inside). On unit quaternions cur⁻¹ is
// the conjugate and each log is pure (its real part ln 1 is dropped).
template <class T> inline quat<T> squad_control(quat<T> prev, quat<T> cur, quat<T> next) {
  const bool nan = has_nan(prev) | has_nan(cur) | has_nan(next);
  cur = normalize(cur);
  const quat<T> inv = conjugate(cur);
  const vec3<T> sum = vector_part(quatkit::log(inv * normalize(next))) + vector_part(quatkit::log(inv * normalize(prev)));
  return nan_if(nan, renormalize(cur * quatkit::exp(make_quat(sum * T(-0.25), T(0)))));
}

// ---------------------------------------------------------------------- tracks
//
// A track is times (n) strictly increasing and keys (n, 4), for squad also the
// control points (n, 4). The façade validates the times, makes the keys' hemispheres
// consistent and computes the control points once per call; these kernels evaluate
// one query each: a search for the segment (find_segment), then one interpolation. Queries
// before the first time or after the last hold the end keys; a NaN query gives NaN,
// and so does an empty track.

// The i with times[i] <= t < times[i + 1], given lo < hi with times[lo] <= t < times[hi].
template <class T>
inline std::ptrdiff_t bisect_segment(const sequence<T>& times, T t, std::ptrdiff_t lo, std::ptrdiff_t hi) {
  while (hi - lo > 1) {  // invariant: times[lo] <= t < times[hi]
    const std::ptrdiff_t mid = lo + (hi - lo) / 2;
    if (std::islessequal(times[mid], t))
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

// The i with times[i] <= t < times[i + 1], for times[0] < t < times[n − 1] (n >= 2).
// A binary search, started where t would fall if the keys were evenly spaced and
// widened from there by doubling steps until it brackets t (exponential search):
// evenly or smoothly spaced keys take O(1) steps, all of them near the first (a
// query into a large track misses the cache once or twice rather than at every
// level of a plain bisection), and any spacing at most about twice ⌈log2 n⌉.
template <class T> inline std::ptrdiff_t find_segment(const sequence<T>& times, T t) {
  const std::ptrdiff_t last = times.size() - 1;
  const T first_time = times[0], last_time = times[last];
  // In [0, 1], or 0 if the span overflows; NaN if t − times[0] is infinite too (a huge
  // span, or times[0] = −∞), whose conversion to an index is undefined: it guesses 0.
  const T fraction = (t - first_time) / (last_time - first_time);
  const std::ptrdiff_t guess =
      std::isgreater(fraction, T(0)) ? std::min<std::ptrdiff_t>(std::ptrdiff_t(fraction * T(last)), last - 1) : 0;
  std::ptrdiff_t lo, hi;  // invariant: times[lo] <= t < times[hi]
  if (std::islessequal(times[guess], t)) {
    lo = guess, hi = guess + 1;
    for (std::ptrdiff_t step = 1; std::islessequal(times[hi], t); step *= 2) lo = hi, hi = std::min(hi + step, last);
  } else {  // guess >= 1 here, as times[0] < t
    lo = guess - 1, hi = guess;
    for (std::ptrdiff_t step = 1; std::isgreater(times[lo], t); step *= 2) hi = lo, lo = std::max<std::ptrdiff_t>(lo - step, 0);
  }
  return bisect_segment(times, t, lo, hi);
}

// The same i when it is known to lie in [lo, hi], with hi <= n − 2 and
// times[hi + 1] > t (a bucket's bracket, loops/track.hpp). A short bracket, the usual
// one, is counted off without a branch: of times[lo + 1 .. lo + 3], those at indices
// up to i are <= t and the others are not, and an index past hi reads times[hi + 1]
// instead, which is > t, so the count stops at i and no read leaves the track. A
// longer bracket (keys clustered in time) is bisected.
template <class T>
inline std::ptrdiff_t find_segment_between(const sequence<T>& times, T t, std::ptrdiff_t lo, std::ptrdiff_t hi) {
  if (hi - lo > 3) return bisect_segment(times, t, lo, hi + 1);
  const std::ptrdiff_t past = hi + 1;
  std::ptrdiff_t i = lo;
  for (std::ptrdiff_t j = 1; j <= 3; ++j) i += std::islessequal(times[std::min(lo + j, past)], t);
  return i;
}

// Where a query falls on a track of n keys: on segment i at local time u in [0, 1),
// or holding the first or the last key (before the first time, after the last), or
// nowhere (a NaN query, an empty track).
enum class track_place { segment, first_key, last_key, none };
template <class T> struct track_position {
  track_place place;
  std::ptrdiff_t i;
  T u;
};

// find(t) gives the segment of a t strictly inside the track: find_segment, or the
// same i found faster by a caller that knows more (a table over a track shared by many
// queries, loops/track.hpp).
template <class T, class Find>
inline track_position<T> locate(const sequence<T>& times, std::ptrdiff_t n, T t, Find find) {
  if (n == 0 || std::isnan(t)) return {track_place::none, 0, T(0)};
  if (!std::isgreater(t, times[0])) return {track_place::first_key, 0, T(0)};
  if (!std::isless(t, times[n - 1])) return {track_place::last_key, n - 1, T(0)};
  const std::ptrdiff_t i = find(t);
  const T t0 = times[i];
  return {track_place::segment, i, (t - t0) / (times[i + 1] - t0)};
}

template <class T> inline track_position<T> locate(const sequence<T>& times, std::ptrdiff_t n, T t) {
  return locate(times, n, t, [&times](T query) { return find_segment(times, query); });
}

// The result of a query that falls on no segment: NaN, or the end key it holds.
template <class T> inline quat<T> off_segment(const sequence<quat<T>>& keys, const track_position<T>& at) {
  return at.place == track_place::none ? nan_quat<T>() : normalize(keys[at.i]);
}

// Evaluates `between(i, u)` on the segment holding t (u in [0, 1) its local time), or
// the end key outside the track. (One query at a time: the ufuncs evaluate blocks of
// queries instead, loops/track.hpp, with the same results.)
template <class T, class Between>
inline quat<T> evaluate_track(const sequence<T>& times, const sequence<quat<T>>& keys, T t, Between between) {
  const track_position<T> at = locate(times, keys.size(), t);
  return at.place == track_place::segment ? between(at.i, at.u) : off_segment(keys, at);
}

template <class T> inline quat<T> track_slerp(sequence<T> times, sequence<quat<T>> keys, T t) {
  return evaluate_track(times, keys, t, [&keys](std::ptrdiff_t i, T u) { return slerp(keys[i], keys[i + 1], u); });
}

template <class T> inline quat<T> track_nlerp(sequence<T> times, sequence<quat<T>> keys, T t) {
  return evaluate_track(times, keys, t, [&keys](std::ptrdiff_t i, T u) { return nlerp(keys[i], keys[i + 1], u); });
}

// Segment i is squad(keys[i], controls[i], controls[i + 1], keys[i + 1]; u).
template <class T>
inline quat<T> track_squad(sequence<T> times, sequence<quat<T>> keys, sequence<quat<T>> controls, T t) {
  return evaluate_track(times, keys, t, [&keys, &controls](std::ptrdiff_t i, T u) {
    return squad(keys[i], controls[i], controls[i + 1], keys[i + 1], u);
  });
}

}  // namespace quatkit
