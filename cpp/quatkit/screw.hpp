// Screw motions: the SE(3) exponential and logarithm in SciPy's exponential coordinates
// ξ = [ω, ρ] (RigidTransform.from_exp_coords / as_exp_coords), powers of poses and
// screw linear interpolation. A pose (q, t) is as in pose.hpp.
//
// With θ = |ω| and W = [ω]× (W x = ω × x),
//   exp ξ = (exp ω, V ρ),  V = I + a W + b W²,  a = (1 − cos θ)/θ²,  b = (θ − sin θ)/θ³,
//   log (q, t) = (ω, V⁻¹ t),  V⁻¹ = I − ½ W + c W²,  c = (1 − g)/θ²,  g = (θ/2) cot(θ/2),
// ω the rotation vector of q (|ω| <= π). W² x = (ω · x) ω − θ² x, so that
//   V ρ = (sin θ / θ) ρ + a ω × ρ + b (ω · ρ) ω,   V⁻¹ t = g t − ½ ω × t + c (ω · t) ω:
// each coefficient of the perpendicular part (sin θ / θ, g) is computed whole, not as
// 1 − b θ² or 1 − c θ², which cancel near a half turn.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

#include "quatkit/common.hpp"
#include "quatkit/convert.hpp"
#include "quatkit/elementary.hpp"
#include "quatkit/interpolate.hpp"
#include "quatkit/pose.hpp"

namespace quatkit {

// θ² for θ >= 0, or 0 below tiny_root, where every series below rounds to its first
// term: the same bits, and no underflow flag.
template <class T> inline T square_unless_tiny(T theta) {
  return theta * zero_unless(!magnitude_below(theta, tiny_root<T>), theta);
}

// Where the screw coefficients switch from their series to the closed forms: θ < 1.
// There the closed forms cancel (θ − sin θ loses up to a factor θ / (θ − sin θ) <= 6.3,
// 1 − g a factor 1 / (1 − g) <= 12 at θ = 1, both falling with θ), while the series
// below need a handful of terms. Above it a cancelled coefficient loses a few ulps of
// itself, but its term is at most b θ² |ρ| <= 0.16 |ρ| (c θ² |t| <= 0.085 |t|) at θ = 1:
// about an ulp of the result. θ is compared as magnitude bits (NaN is not below).
template <class T> inline bool screw_series_range(T theta) { return magnitude_below(theta, T(1)); }

// b = (θ − sin θ)/θ³ = Σ_k (−θ²)^k / (2k + 3)!. The series alternates with falling
// terms, so the first omitted one bounds it: for θ < 1, 1/19! (double, 8 terms) and
// 1/13! (float, 5 terms) beside b >= 0.158, under half an ulp. Above, the closed form,
// evaluated on θ = 1 where the series is used (no division by a tiny θ³).
template <class T> inline T screw_translation_weight(T theta) {
  constexpr int terms = std::is_same_v<T, float> ? 5 : 8;
  const bool small = screw_series_range(theta);
  const T series = series::alternating<T, 3, terms>(square_unless_tiny(zero_unless(small, theta)));
  const T d = select(small, T(1), theta);
  const T closed = (d - math::sin(d)) / (d * d * d);
  return select(small, series, closed);
}

// c = (1 − (θ/2) cot(θ/2))/θ² = Σ_{k>=0} ζ(2k + 2) / (2π² (4π²)^k) θ^(2k), from
// x cot x = 1 − 2 Σ_{n>=1} ζ(2n) (x/π)^(2n). The terms are positive and fall by about
// θ²/(4π²) <= 0.0253 for θ < 1: 10 terms (double) and 5 (float) leave out under half an
// ulp of c >= 1/12. The coefficients are mpmath's ζ values rounded once.
template <class T> inline T screw_log_weight_series(T theta2) {
  static constexpr std::array<double, 10> in_double = {
      0.08333333333333333,    0.001388888888888889,  3.306878306878307e-05,  8.267195767195768e-07,
      2.08767569878681e-08,   5.284190138687493e-10, 1.3382536530684679e-11, 3.3896802963225827e-13,
      8.586062056277845e-15,  2.174868698558062e-16};
  static constexpr std::array<float, 5> in_float = {0.083333336f, 0.0013888889f, 3.3068784e-05f, 8.267196e-07f,
                                                    2.0876757e-08f};
  if constexpr (std::is_same_v<T, float>)
    return polynomial(in_float, theta2);
  else
    return polynomial(in_double, theta2);
}

// The SE(3) exponential (exp ω, V ρ): the rotation is from_rotvec's (w >= 0),
// a = ½ sinc(θ/2)² and sin θ / θ = sinc(θ/2) cos(θ/2) from the half angle (no
// cancellation at any θ), b from screw_translation_weight. ω = 0 gives (identity, ρ)
// exactly. A NaN anywhere gives NaN throughout.
template <class T> inline pose<T> pose_exp(twist<T> xi) {
  const vec3<T> w = xi.rotation, rho = xi.translation;
  const T theta = safe_length(w);
  const T half = T(0.5) * theta;
  const T sinc_half = sinc(half);
  const T a = T(0.5) * sinc_half * sinc_half;
  const T sinc_full = sinc_half * math::cos(half);
  const T b = screw_translation_weight(theta);
  const vec3<T> t = sinc_full * rho + a * glm::cross(w, rho) + (b * glm::dot(w, rho)) * w;
  return whole_pose(from_rotvec(w), t);
}

// The SE(3) logarithm (ω, V⁻¹ t) with ω = to_rotvec(q) (|ω| <= π, its bits; sign-blind).
// Below θ = 1, c from its series and g = 1 − c θ² (>= 0.91: no cancellation); above, g
// = (θ/2) ŵ / |v̂| from the unit rotation with ŵ >= 0 (cos and sin of θ/2; few ulps, so
// 1 − g within a few eps absolute and c θ² within a few eps of 1) and c = (1 − g)/θ².
// At θ = π, g = 0 and c = 1/π²: finite up to and at the half turn. A NaN anywhere gives
// NaN throughout.
template <class T> inline twist<T> pose_log(quat<T> q, vec3<T> t) {
  const vec3<T> w = to_rotvec(q);
  const T theta = safe_length(w);
  const bool small = screw_series_range(theta);
  const T theta2 = square_unless_tiny(zero_unless(small, theta));
  const T c_series = screw_log_weight_series(theta2);
  const quat<T> r = nonnegative_w(unit_rotation(q));
  const T d = select(small, T(1), theta);
  const T s = std::sqrt(glm::dot(vector_part(r), vector_part(r)));
  const T g_closed = (T(0.5) * d) * r.w / patched(zero_unless(!small, s));
  const T g = select(small, T(1) - c_series * theta2, g_closed);
  const T c = select(small, c_series, (T(1) - g_closed) / (d * d));
  const vec3<T> rho = g * t - T(0.5) * glm::cross(w, t) + (c * glm::dot(w, t)) * w;
  const bool poisoned = any_nan(q) | any_nan(t);  // a pose is one value (pose.hpp)
  return {select(poisoned, nan_vec3<T>(), w), select(poisoned, nan_vec3<T>(), rho)};
}

// exp(n log(q, t)), with w >= 0, for every n but three exact ones: n = 0 gives the
// identity ([0, 0, 0, 1], 0), n = 1 the pose as given (q's norm and sign included),
// n = −1 invert_pose's bits. n broadcasts. A NaN in the pose or in n gives NaN
// throughout, whatever n.
template <class T> inline pose<T> pose_power(quat<T> q, vec3<T> t, T n) {
  const twist<T> xi = pose_log(q, t);
  const auto [qn, tn] = pose_exp(twist<T>{xi.rotation * n, xi.translation * n});
  const auto [qi, ti] = invert_pose(q, t);
  const bool zero = n == T(0), one = n == T(1), minus_one = n == T(-1);
  quat<T> rq = select(zero, identity_quat<T>(), select(one, q, select(minus_one, qi, qn)));
  vec3<T> rt = select(zero, vec3<T>(T(0)), select(one, t, select(minus_one, ti, tn)));
  const bool poisoned = any_nan(q) | any_nan(t) | nan_bits<T>(magnitude_bits(n));
  return {select(poisoned, nan_quat<T>(), rq), select(poisoned, nan_vec3<T>(), rt)};
}

// The SE(3) exponential for |ω| <= π (a logarithm's rotation vector times s in [0, 1]),
// with no vector math call. With h = θ/2 <= π/2 and S = sin h / h, C = cos h as series
// in h² = |ω|²/4 (sinc_of_square, cos_of_square: the quarter-turn reach), the rotation is
// [½ S ω, C] (from_rotvec_kernel's series) and the coefficients of V are
//   sin θ / θ = S C,   a = (1 − cos θ)/θ² = ½ S²,   b = (θ − sin θ)/θ³ = (1 − S C)/θ²
// (sin θ = 2h S C), b as screw_translation_weight's series below θ = 1 and this closed
// form above, where it cancels as screw_translation_weight's does. No square root, one
// division. |ω|² leaves out the squares that kept_in_square drops (they would underflow;
// beside the kept ones they are below the rounding, and alone the series round to their
// first terms anyway).
template <class T> inline pose<T> pose_exp_within_half_turn(vec3<T> w, vec3<T> rho) {
  constexpr int terms = std::is_same_v<T, float> ? 5 : 8;
  const T theta2 = kept_square(w);
  const T h2 = zero_below_rounding(T(0.25) * theta2);
  const T sinc_half = sinc_of_square(h2), cos_half = cos_of_square(h2);
  const T sinc_full = sinc_half * cos_half, a = T(0.5) * sinc_half * sinc_half;
  const bool small = magnitude_below(theta2, T(1));
  const T series = series::alternating<T, 3, terms>(zero_below_rounding(zero_unless(small, theta2)));
  // (patched, not a select of the divisor: the compiler would divide by θ² = 0 there)
  const T b = select(small, series, (T(1) - sinc_full) / patched(theta2));
  return {nonnegative_w(make_quat(w * (T(0.5) * sinc_half), cos_half)),
          sinc_full * rho + a * glm::cross(w, rho) + (b * glm::dot(w, rho)) * w};
}

// The motion from pose 1 to pose 2 on the shorter arc, invert_pose(p, t₁) ∘ (±q̂₂, t₂) for
// p = q̂₁, q̂ = unit_rotation(q), and q̂₂ flipped to p's hemisphere (p · q̂₂ >= 0): the
// relative rotation then has w >= 0, its log the shorter arc.
template <class T> inline pose<T> relative_motion(quat<T> p, vec3<T> t1, quat<T> q2, vec3<T> t2) {
  const quat<T> r = unit_rotation(q2);
  const auto [qi, ti] = invert_pose(p, t1);
  return compose_poses(qi, ti, select(less(dot(p, r), T(0)), -r, r), t2);
}

// Screw linear interpolation (Kavan et al. 2006): pose 1 times the s-th power of the
// motion from pose 1 to pose 2, compose_poses((q̂₁, t₁), pose_power(relative_motion(q̂₁, ...), s)).
// Constant speed along the screw; s = 0 gives (q̂₁, t₁) exactly, and the result stays in
// q̂₁'s hemisphere (q̂₁ ⊗ a rotation of w >= 0) rather than being made w >= 0.
template <class T> inline pose<T> sclerp(quat<T> q1, vec3<T> t1, quat<T> q2, vec3<T> t2, T s) {
  const quat<T> p = unit_rotation(q1);
  const auto [qm, tm] = relative_motion(p, t1, q2, t2);
  const auto [qs, ts] = pose_power(qm, tm, s);
  return compose_poses(p, t1, qs, ts);
}

// Every component of t below 2^500 (float 2^60) in magnitude, zero included, on the bits
// (no flag; NaN and infinity fail): the translations of sclerp's fast path, whose
// differences, rotations and products by the screw coefficients (each at most a few
// units) stay finite.
template <class T> inline bool modest_translation(vec3<T> t) {
  return max_abs_bits(t) < magnitude_bits(T(std::is_same_v<T, float> ? 0x1p60f : 0x1p500));
}

// The ufunc's kernel of sclerp, with a fast path (loops/adapters.hpp) for what nearly
// every call holds: s in [+0, 1], rotations of moderate size (moderate_size: NaN and
// zero fail) and modest translations. The relative motion's log has |ω| <= π, so its
// s-th multiple is within pose_exp_within_half_turn's reach: no vector math call, no
// NaN to carry and none of pose_power's exact cases to select (s = 0 gives the identity
// there too, s = 1 the relative motion to rounding). apply takes that formula there (on
// the identity pose and s = 0 elsewhere, so that it raises no flag) and sclerp elsewhere.
template <class T> struct sclerp_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static bool on_fast_path(quat<T> q1, vec3<T> t1, quat<T> q2, vec3<T> t2, T s) {
    return moderate_size<T>(max_abs_bits(q1)) & moderate_size<T>(max_abs_bits(q2)) & modest_translation(t1) &
           modest_translation(t2) & in_unit_interval(s);
  }
  static pose<T> fast(quat<T> q1, vec3<T> t1, quat<T> q2, vec3<T> t2, T s) {
    const quat<T> p = unit_rotation(q1);
    const auto [qm, tm] = relative_motion(p, t1, q2, t2);
    const twist<T> xi = pose_log(qm, tm);
    const auto [qs, ts] = pose_exp_within_half_turn(xi.rotation * s, xi.translation * s);
    return compose_poses(p, t1, qs, ts);
  }
  static pose<T> apply(quat<T> q1, vec3<T> t1, quat<T> q2, vec3<T> t2, T s) {
    const bool on = on_fast_path(q1, t1, q2, t2, s);
    const quat<T> one = identity_quat<T>();
    const vec3<T> none(T(0));
    const auto [q_fast, t_fast] =
        fast(select(on, q1, one), select(on, t1, none), select(on, q2, one), select(on, t2, none), zero_unless(on, s));
    const auto [q_full, t_full] = sclerp(q1, t1, q2, t2, s);
    return {select(on, q_fast, q_full), select(on, t_fast, t_full)};
  }
};

// The robotics interpolation of poses: slerp of the rotations (the shorter arc, unit
// result) and the translation moved linearly, t₁ (1 − s) + t₂ s (exact at s = 0 and 1).
// The segment of interpolate_poses' "slerp" method.
// Its rotation is slerp's own kernel (slerp_kernel: the fast path's bits where it holds),
// so a pose track's rotations are the rotation track's, bit for bit.
template <class T> inline pose<T> slerp_and_lerp(quat<T> q1, vec3<T> t1, quat<T> q2, vec3<T> t2, T s) {
  return whole_pose(slerp_kernel<T>::apply(q1, q2, s), t1 * (T(1) - s) + t2 * s);
}
template <class T> struct slerp_and_lerp_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static bool on_fast_path(quat<T> q1, vec3<T>, quat<T> q2, vec3<T>, T s) { return slerp_kernel<T>::on_fast_path(q1, q2, s); }
  static pose<T> fast(quat<T> q1, vec3<T> t1, quat<T> q2, vec3<T> t2, T s) {
    return whole_pose(slerp_kernel<T>::fast(q1, q2, s), t1 * (T(1) - s) + t2 * s);
  }
  static pose<T> apply(quat<T> q1, vec3<T> t1, quat<T> q2, vec3<T> t2, T s) { return slerp_and_lerp(q1, t1, q2, t2, s); }
};

}  // namespace quatkit
