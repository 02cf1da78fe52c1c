// The ufunc's kernel of power (algebra.hpp), with a fast path for rotations.
#pragma once

#include "quatkit/algebra.hpp"
#include "quatkit/convert.hpp"
#include "quatkit/elementary.hpp"

namespace quatkit {

// q^t for |N(q) − 1| <= 2^-20 and |t| <= 1, with no vector math call. With φ = atan2(|v|, w)
// (half_angle's polynomial on |w|, and π − that where w < 0, π in two parts) and x = tφ
// in [−π, π], sin x = x S(y) C(y) and cos x = C(y)² − (x/2)² S(y)² (the double-angle
// formulas on x/2, within the series' quarter-turn reach), y = x²/4, S and C the series
// of sinc_of_square and cos_of_square. |q|^t = exp(t ln(1 + e) / 2) with e = N(q) − 1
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
  const T s = sinc_of_square(y), c = cos_of_square(y);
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
// there (on placeholder inputs elsewhere, so that it raises no flag): the same bits.
template <class T> struct power_kernel {
  static bool on_fast_path(quat<T> q, T t) {
    // N(q) formed only for q of moderate size (no overflow, nor a flag for it).
    const bool moderate = moderate_size<T>(max_abs_bits(q));
    const T e = norm_of(select(moderate, q, identity_quat<T>())) - T(1);
    const bool has_axis = max_abs_bits(vector_part(q)) != 0;
    return moderate & magnitude_below(e, T(0x1p-20)) & (has_axis | !negative(q.w)) &
           (magnitude_bits(t) <= magnitude_bits(T(1)));
  }
  static quat<T> fast(quat<T> q, T t) { return power_of_rotation(q, t); }
  static quat<T> apply(quat<T> q, T t) {
    const bool on = on_fast_path(q, t);
    const quat<T> rotation = power_of_rotation(select(on, q, identity_quat<T>()), zero_unless(on, t));
    return select(on, rotation, power(q, t));
  }
};

}  // namespace quatkit
