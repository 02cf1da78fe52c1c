// Euler angles in all 24 conventions: 12 axis sequences (6 Tait–Bryan such as xyz,
// 6 proper such as zxz) × 2 frames (extrinsic: about the fixed axes; intrinsic: about
// the moving axes). SciPy's spelling and meaning: extrinsic "xyz" is Rz(c) Ry(b) Rx(a),
// intrinsic "XYZ" is Rx(a) Ry(b) Rz(c).
//
// The sequence and the frame are template parameters, so each convention is one
// instantiation of the same two kernels, with the axis permutation and its sign
// folded at compile time.
#pragma once

#include "quatkit/convert.hpp"

namespace quatkit {

enum class axis : int { x = 0, y = 1, z = 2 };
enum class frame { extrinsic, intrinsic };

namespace euler_detail {

// Component n (0 = x, 1 = y, 2 = z) of the vector part, picked at compile time
// (by name, never by indexing the quaternion's memory: see make_quat).
template <int N, class T> inline T component(quat<T> q) {
  static_assert(0 <= N && N < 3);
  if constexpr (N == 0) return q.x;
  else if constexpr (N == 1) return q.y;
  else return q.z;
}

// The elemental rotation by `angle` about a coordinate axis: [sin(θ/2) e_n, cos(θ/2)].
// math::sin and math::cos vectorise through glibc's libmvec (quatkit/vector_math.hpp).
template <axis A, class T> inline quat<T> elemental(T angle) {
  const T half = T(0.5) * angle;
  const T s = math::sin(half), c = math::cos(half);
  if constexpr (A == axis::x) return make_quat(s, T(0), T(0), c);
  else if constexpr (A == axis::y) return make_quat(T(0), s, T(0), c);
  else return make_quat(T(0), T(0), s, c);
}

// sin and cos of a half angle |h| <= π/2 (the half of |angle| <= π) as the quarter-turn
// series in h² (elementary.hpp: within 0.75 eps of sin h / h and 0.45 eps of cos h,
// absolute, as a unit quaternion's components are measured): no call, no range
// reduction. h² is not formed below the series' rounding (tiny_root): no underflow
// flag, and the same sums.
template <class T> inline std::pair<T, T> quarter_turn_sin_cos(T h) {
  const T h2 = h * zero_unless(!magnitude_below(h, tiny_root<T>), h);
  return {h * sinc_of_square(h2), cos_of_square(h2)};
}

// The product e_A(s1, c1) e_B(s2, c2) of two elemental rotations about different axes,
// [s1 c2 e_A + c1 s2 e_B + s1 s2 (e_A × e_B), c1 c2] with e_A × e_B = ±e_C: the 4
// products that are not zero, where a Hamilton product forms 16.
template <int A, int B, class T> inline quat<T> elemental_product(T s1, T c1, T s2, T c2) {
  static_assert(A != B);
  constexpr int C = 3 - A - B;
  constexpr T sign = (B - A + 3) % 3 == 1 ? T(1) : T(-1);  // e_A × e_B = sign e_C
  T v[3];
  v[A] = s1 * c2, v[B] = c1 * s2, v[C] = sign * (s1 * s2);
  return make_quat(v[0], v[1], v[2], c1 * c2);
}

// e_D(s, c) q written out: [c v + s w e_D + s e_D × v, c w − s v_D], 8 multiplies where
// a Hamilton product forms 16.
template <int D, class T> inline quat<T> elemental_times(T s, T c, quat<T> q) {
  constexpr int D1 = (D + 1) % 3, D2 = (D + 2) % 3;  // (e_D × v)_D1 = −v_D2, (e_D × v)_D2 = v_D1
  const T v[3] = {q.x, q.y, q.z};
  T out[3];
  out[D] = c * v[D] + s * q.w;
  out[D1] = c * v[D1] - s * v[D2], out[D2] = c * v[D2] + s * v[D1];
  return make_quat(out[0], out[1], out[2], c * q.w - s * v[D]);
}

// Below this ratio |(c, d)| / |(a, b)| (or its inverse) the middle rotation is at its
// singular value to within rounding: a quaternion built at the lock (from_euler of
// ±π/2, or SciPy's) shows a ratio under 1 ulp, from the rounding of c and d alone.
// The dropped part of q is then at most tau × |q| (4 ulps), so the round trip
// from_euler(to_euler(q)) still holds to rounding. A wider threshold (SciPy uses 1e-7
// on the angle) would zero the third angle of rotations 1e-8 rad from the lock and
// break that round trip at the 1e-8 level.
template <class T> inline constexpr T lock_ratio = T(4) * std::numeric_limits<T>::epsilon();

// Extrinsic Euler angles (a1, a2, a3) about the fixed axes I, J, K (q = e_K(a3) e_J(a2)
// e_I(a1)), by the direct method of Bernardes & Viollet, "Quaternion to Euler angles
// conversion: a direct, general and computationally efficient method", PLoS ONE 17(11):
// e0276302 (2022), doi:10.1371/journal.pone.0276302.
//
// Proper sequences (K = I): with k the third axis and ε = ±1 the parity of (I, J, k),
// expanding e_I(a3) e_J(a2) e_I(a1) gives
//   a = w = cos(a2/2) cos((a1+a3)/2),   b = q_I = cos(a2/2) sin((a1+a3)/2),
//   c = q_J = sin(a2/2) cos((a3−a1)/2), d = ε q_k = sin(a2/2) sin((a3−a1)/2).
// Tait–Bryan sequences (K ≠ I, ε the parity of (I, J, K)): e_K(a3) = r e_I(ε a3) r*
// with r the quarter turn about e_J taking e_I to ε e_K, so r* q is the proper sequence
// (I, J, I) with angles (a1, a2 + π/2, ε a3); r* q ∝ [a, b, c, d] below.
//
// Instead of the paper's half-sum and half-difference angles (which need wrapping back
// into [−π, π]), the first and third angles come from one atan2 each of products of
// (a, b) and (c, d): their angle difference and sum, already in [−π, π]. The middle
// angle is atan2(2|ab||cd|, |ab|² − |cd|²) (proper) or the Tait–Bryan sine written in
// q's components, 2(w q_J − ε q_I q_K), whose small values keep full relative accuracy.
// Near the lock the first and third angles are ill-conditioned (only their sum or
// difference is defined), but they are exactly those that rebuild q.
//
// At the lock (middle proper angle 0 or π to within lock_ratio) the free angle is set
// to 0: the third of the user's sequence, which is a3 for an extrinsic one
// (ZeroFirst = false) and a1 for an intrinsic one read here reversed (ZeroFirst = true).
// Cost: 3 atan2, 1 sqrt, about 20 multiplies.
template <class T, int I, int J, int K, bool ZeroFirst> inline vec3<T> extrinsic_angles(quat<T> q) {
  static_assert(I != J && J != K, "no axis twice in a row");
  constexpr bool proper = I == K;
  constexpr int k = proper ? 3 - I - J : K;  // the axis orthogonal to I and J
  constexpr T eps = (J - I + 3) % 3 == 1 ? T(1) : T(-1);  // parity of (I, J, k): +1 for xyz, yzx, zxy

  q = safe_direction(q);  // scale-free formulas below; only the squares must not overflow
  const T w = q.w, qi = component<I>(q), qj = component<J>(q), qk = component<k>(q);
  T a, b, c, d;
  if constexpr (proper) {
    a = w, b = qi, c = qj, d = eps * qk;
  } else {
    a = w - qj, b = qi + eps * qk, c = qj + w, d = eps * qk - qi;
  }
  const T p = a * a + b * b, r = c * c + d * d;  // ∝ cos²(θ/2), sin²(θ/2) of the proper middle angle θ
  // r <= tau² p written as r / tau² <= p: tau is a power of two, so the two agree
  // exactly, but tau² r underflowed (raising the flag) where r is below ~2^-922
  // (float: ~2^-84), as near the identity.
  constexpr T inverse_tau2 = T(1) / (lock_ratio<T> * lock_ratio<T>);

  T middle;
  if constexpr (proper) {
    middle = math::atan2(T(2) * std::sqrt(p * r), p - r);  // θ in [0, π]
  } else {
    middle = math::atan2(T(2) * (w * qj - eps * qi * qk), std::sqrt(p * r));  // θ − π/2 in [−π/2, π/2]
  }

  // At θ = 0 only a1 + a3 = 2 atan2(b, a) is defined, at θ = π only a3 − a1 =
  // 2 atan2(d, c); the free angle is then atan2(0, 1) = +0. The three cases pick the
  // arguments of the same two atan2 calls by masks: as branches they would leave the
  // loop scalar on AVX2. (The zero quaternion is at θ = 0 with every atan2(0, +0) = 0:
  // the identity's angles; NaN input is in no lock case and gives NaN throughout.)
  const bool defined = !std::isnan(p + r);
  const bool at_zero = defined & less_equal(r * inverse_tau2, p);
  const bool at_pi = defined & !at_zero & less_equal(p * inverse_tau2, r);
  const bool locked = at_zero | at_pi;
  const T lock_y = select(at_zero, T(2) * a * b, T(2) * c * d);
  const T lock_x = select(at_zero, a * a - b * b, c * c - d * d);
  const T first_y = b * c - a * d, first_x = a * c + b * d;  // a1 = half-sum − half-difference
  const T third_y = b * c + a * d, third_x = a * c - b * d;  // a3 = half-sum + half-difference
  T first, third;
  if constexpr (ZeroFirst) {
    first = math::atan2(select(locked, T(0), first_y), select(locked, T(1), first_x));
    third = math::atan2(select(locked, lock_y, third_y), select(locked, lock_x, third_x));
  } else {
    first = math::atan2(select(locked, lock_y, first_y), select(locked, lock_x, first_x)) *
            select(at_pi, T(-1), T(1));
    third = math::atan2(select(locked, T(0), third_y), select(locked, T(1), third_x));
  }
  if constexpr (!proper) third *= eps;  // the proper third angle was ε a3
  return vec3<T>(first, middle, third);
}

}  // namespace euler_detail

// Unit quaternion (w >= 0) of Euler angles (radians) in sequence (A1, A2, A3):
// extrinsic q = e3 e2 e1 (the first rotation, about a fixed axis, is applied first),
// intrinsic q = e1 e2 e3 (each later rotation is about the already moved axis).
// Three half-angle sin/cos pairs and two Hamilton products (32 multiplies).
template <class T, axis A1, axis A2, axis A3, frame F> inline quat<T> from_euler(vec3<T> angles) {
  static_assert(A1 != A2 && A2 != A3, "no axis twice in a row");
  const quat<T> e1 = euler_detail::elemental<A1>(angles.x);
  const quat<T> e2 = euler_detail::elemental<A2>(angles.y);
  const quat<T> e3 = euler_detail::elemental<A3>(angles.z);
  const quat<T> q = F == frame::extrinsic ? e3 * (e2 * e1) : e1 * (e2 * e3);
  // NaN angles give NaN without raising the "invalid" flag (numpy would turn it into a
  // warning): nonnegative_w decides the sign on the bits.
  return nonnegative_w(q);
}

// Euler angles (radians) in sequence (A1, A2, A3) of the rotation q / |q| (sign-blind).
// First and third in [−π, π]; second in [−π/2, π/2] (Tait–Bryan) or [0, π] (proper).
// At gimbal lock the third angle is 0 and the first carries the rest; the zero
// quaternion gives the identity's angles (0, 0, 0). An intrinsic sequence is the
// extrinsic one reversed, with the angles reversed.
template <class T, axis A1, axis A2, axis A3, frame F> inline vec3<T> to_euler(quat<T> q) {
  constexpr int i = static_cast<int>(A1), j = static_cast<int>(A2), k = static_cast<int>(A3);
  if constexpr (F == frame::extrinsic) {
    return euler_detail::extrinsic_angles<T, i, j, k, false>(q);
  } else {
    const vec3<T> e = euler_detail::extrinsic_angles<T, k, j, i, true>(q);
    return vec3<T>(e.z, e.y, e.x);
  }
}

// The ufunc's kernel of from_euler, with a fast path (loops/adapters.hpp) for angles
// within a half turn, |angle| <= π, where nearly every call's are: the half angles'
// sin and cos as series (quarter_turn_sin_cos) and the two products written out (the
// same products as from_euler's, less the zero terms), no call. apply takes the same
// formula there (on zero angles elsewhere, which raise no flag), so an element's bits
// do not depend on its neighbours; elsewhere from_euler.
template <class T, axis A1, axis A2, axis A3, frame F> struct from_euler_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static bool on_fast_path(vec3<T> angles) {  // magnitude bits: no flag, and NaN fails
    const auto bound = magnitude_bits(pi_v<T>);
    return (magnitude_bits(angles.x) <= bound) & (magnitude_bits(angles.y) <= bound) &
           (magnitude_bits(angles.z) <= bound);
  }
  static quat<T> fast(vec3<T> angles) {
    constexpr int i = static_cast<int>(A1), j = static_cast<int>(A2), k = static_cast<int>(A3);
    const auto [s1, c1] = euler_detail::quarter_turn_sin_cos(T(0.5) * angles.x);
    const auto [s2, c2] = euler_detail::quarter_turn_sin_cos(T(0.5) * angles.y);
    const auto [s3, c3] = euler_detail::quarter_turn_sin_cos(T(0.5) * angles.z);
    using euler_detail::elemental_product, euler_detail::elemental_times;
    if constexpr (F == frame::extrinsic)  // e3 (e2 e1)
      return nonnegative_w(elemental_times<k>(s3, c3, elemental_product<j, i>(s2, c2, s1, c1)));
    else  // e1 (e2 e3)
      return nonnegative_w(elemental_times<i>(s1, c1, elemental_product<j, k>(s2, c2, s3, c3)));
  }
  static quat<T> apply(vec3<T> angles) {
    const bool on = on_fast_path(angles);
    return select(on, fast(select(on, angles, vec3<T>(T(0)))), from_euler<T, A1, A2, A3, F>(angles));
  }
};

}  // namespace quatkit
