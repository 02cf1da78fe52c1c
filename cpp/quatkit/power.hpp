// The ufunc's kernels of log and power (algebra.hpp), with fast paths.
#pragma once

#include "quatkit/algebra.hpp"
#include "quatkit/convert.hpp"
#include "quatkit/elementary.hpp"

namespace quatkit {

// The ufunc's kernel of log, with a fast path (loops/adapters.hpp) for q whose components
// are below 2^100 (float 2^20) with |v|² >= 2^-200 (float 2^-100), which NaN fails; the
// squares kept_in_square drops are left out of |v|² and N(q) (below their rounding).
// There, with ℓ = |v| (one square root), L = max(ℓ, |w|) and D = 1 / (ℓ L) (one
// division), g = ℓ D is 1/|w| or 1/ℓ and z = min(ℓ, |w|) g their ratio in [0, 1], and
// θ / ℓ for θ = atan2(ℓ, w), with P = atan_of_root_over_root(z²):
//   ℓ <= |w|, w >= 0:  θ = z P,             θ / ℓ = P g
//   ℓ <= |w|, w < 0:   θ = π − z P,         θ / ℓ = π |w| D − P g
//   ℓ > |w|:           θ = π/2 − (w/ℓ) P,   θ / ℓ = (π/2) g − w D P
// and ln|q| = ln N(q) / 2 as log_of_normal: no vector math call. The vector part is
// v θ/ℓ + 0, which makes a zero component +0 as log's blend does. apply takes fast's
// result there (computed on [½, ½, ½, ½] elsewhere, so that it raises no flag): the
// same bits wherever the fast loop's own test (on_fast_path) puts an element.
template <class T> struct log_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static constexpr T largest = std::is_same_v<T, float> ? T(0x1p20) : T(0x1p100);
  static constexpr T smallest_square = std::is_same_v<T, float> ? T(0x1p-100) : T(0x1p-200);
  // The domain, tested without a flag (integer comparisons; |v|² formed only below largest).
  static bool in_domain(quat<T> q) {
    const bool moderate = max_abs_bits(q) < magnitude_bits(largest);
    const T x = kept_square(select(moderate, vector_part(q), vec3<T>(T(0))));
    return moderate & !magnitude_below(x, smallest_square);
  }
  // The fast loop's test, with plain comparisons (a NaN's or an extreme |v|²'s flag costs
  // a recheck of its block): true only where in_domain is (|v|² < largest²/2 bounds each
  // component, and 2 smallest_square leaves room for the squares kept_square drops).
  static bool on_fast_path(quat<T> q) {
    const vec3<T> v = vector_part(q);
    const T x = glm::dot(v, v);
    return (x >= T(2) * smallest_square) & (x < T(0.5) * largest * largest) & (std::fabs(q.w) < largest);
  }
  static quat<T> fast(quat<T> q) {
    const vec3<T> v = vector_part(q);
    const T x = kept_square(v), w = q.w, kept_w = kept_in_square(w);
    const T length = std::sqrt(x), abs_w = std::fabs(w);
    const bool past_eighth_turn = magnitude_bits(length) > magnitude_bits(w);
    const T d = T(1) / (length * select(past_eighth_turn, length, abs_w));
    const T g = length * d;
    const T z = select(past_eighth_turn, abs_w, length) * g;
    const T p = atan_of_root_over_root(z * zero_unless(!magnitude_below(z, tiny_root<T>), z));
    const T factor = select(past_eighth_turn, -(w * d), std::copysign(g, w));
    const T base = select(past_eighth_turn, T(0.5) * pi_v<T> * g, zero_unless(negative(w), pi_v<T> * (abs_w * d)));
    const T angle_over_length = multiply_add(p, factor, base);
    return make_quat(v * angle_over_length + vec3<T>(T(0)), T(0.5) * log_of_normal(multiply_add(kept_w, kept_w, x)));
  }
  static quat<T> apply(quat<T> q) {
    const bool on = in_domain(q);
    return select(on, fast(select(on, q, make_quat<T>(0.5, 0.5, 0.5, 0.5))), log(q));
  }
};

// q^t for |N(q) − 1| <= 2^-20 and |t| <= 1, with no vector math call. With φ = atan2(|v|, w)
// (half_angle's polynomial on |w|, and π − that where w < 0, π in two parts) and x = tφ
// in [−π, π], sin x = x S(y) C(y) and cos x = C(y)² − (x/2)² S(y)² (the double-angle
// formulas on x/2, within the polynomials' quarter-turn reach), y = x²/4, S and C the
// polynomials of half_turn_sinc_cos. |q|^t = exp(t ln(1 + e) / 2) with e = N(q) − 1
// (exact) is 1 + s + s²/2 for s = t (e − e²/2) / 2: |s| <= 2^-21, so the dropped terms
// are below 2^-62. A negative real q has no axis and is left to power (on_fast_path).
template <class T> inline quat<T> power_of_rotation(quat<T> q, T t) {
  const vec3<T> v = vector_part(q);
  const T length = std::sqrt(glm::dot(v, v));
  const T h = half_angle<false>(length, std::fabs(q.w));
  constexpr T pi_high = T(2) * half_pi_high<T>, pi_low = T(2) * half_pi_low<T>;
  const T phi = select(negative(q.w), (pi_high - h) + pi_low, h);
  const T x = t * phi;
  const T y = T(0.25) * x * zero_unless(!magnitude_below(x, tiny_root<T>), x);
  const auto [s, c] = half_turn_sinc_cos(y);
  const T half_sin = T(0.5) * x * s;
  const T cos_x = (c - half_sin) * (c + half_sin);
  const T e = norm_of(q) - T(1);
  // t below 2^-900 (float 2^-100) leaves 1 exactly, and t s could only underflow.
  const T t_scale = zero_unless(!magnitude_below(t, T(std::is_same_v<T, float> ? 0x1p-100 : 0x1p-900)), t);
  const T log_part = t_scale * (T(0.5) * multiply_add(T(-0.5) * e, e, e));
  const T scale = multiply_add(log_part, multiply_add(T(0.5), log_part, T(1)), T(1));
  const T along = scale * (t * (phi / patched(length)) * s * c);
  return make_quat(v * along, scale * cos_x);
}

// The fast path (loops/adapters.hpp): q within 2^-20 of unit norm, with an axis or w >= 0,
// and |t| <= 1 (moderate_size, which NaN fails, first); there power_of_rotation, which apply also takes
// there (on placeholder inputs elsewhere, so that it raises no flag): the same bits
// wherever the fast loop's own test (on_fast_path) puts an element.
template <class T> struct power_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  // The domain, tested without a flag (integer comparisons).
  static bool in_domain(quat<T> q, T t) {
    // N(q) formed only for q of moderate size (no overflow, nor a flag for it).
    const bool moderate = moderate_size<T>(max_abs_bits(q));
    const T e = norm_of(select(moderate, q, identity_quat<T>())) - T(1);
    const bool has_axis = max_abs_bits(vector_part(q)) != 0;
    return moderate & magnitude_below(e, T(0x1p-20)) & (has_axis | !negative(q.w)) &
           (magnitude_bits(t) <= magnitude_bits(T(1)));
  }
  // The fast loop's test, with plain comparisons (a NaN's or an extreme N(q)'s flag costs
  // a recheck of its block): true only where in_domain is (N(q) within 2^-20 of 1 puts
  // q's largest component in [1/2, 1], and |v|² > 0 means an axis).
  static bool on_fast_path(quat<T> q, T t) {
    const vec3<T> v = vector_part(q);
    const T x = glm::dot(v, v);
    return (std::fabs((x + q.w * q.w) - T(1)) < T(0x1p-20)) & ((x > T(0)) | (q.w >= T(0))) & (std::fabs(t) <= T(1));
  }
  static quat<T> fast(quat<T> q, T t) { return power_of_rotation(q, t); }
  static quat<T> apply(quat<T> q, T t) {
    const bool on = in_domain(q, t);
    const quat<T> rotation = power_of_rotation(select(on, q, identity_quat<T>()), zero_unless(on, t));
    return select(on, rotation, power(q, t));
  }
};

}  // namespace quatkit
