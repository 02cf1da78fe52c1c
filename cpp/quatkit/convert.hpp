// Conversions between quaternions and rotation matrices, axis-angle pairs and
// rotation vectors. Constructors return the unit quaternion with w >= 0.
#pragma once

#include <tuple>

#include "quatkit/algebra.hpp"

namespace quatkit {

// The representative of ±q with w >= 0 (a constructor's result, CONVENTIONS.md).
// (A product with the sign of w rather than a select between q and −q, which the
// compiler would turn into a branch; w = −0 is flipped too, harmlessly.)
template <class T> inline quat<T> nonnegative_w(quat<T> q) { return q * std::copysign(T(1), q.w); }

// The reference text's robust conversion (Shoemake): s = 2 / N(q), 0 when N(q) = 0,
// so any non-zero q gives the rotation matrix of q / |q| and zero gives the identity.
// (glm::mat3_cast assumes |q| = 1 and returns a scaled, non-orthogonal matrix for any
// other q; that is why it is not used.) q is first scaled by a power of two (exact,
// and the matrix is scale-free): N(q) of a huge q would overflow and s underflow to 0.
// 4 + 9 + 12 multiplies and one division, no square root, no branch.
template <class T> inline mat3<T> to_matrix(quat<T> q) {
  q = safe_direction(q);
  // After the rescaling N(q) is 0 or at least ~1e-25, so adding the smallest normal
  // number changes no non-zero N, and turns 2/0 into a finite s that multiplies only
  // zeros: the text's "s = 0 when N(q) = 0" without a branch or a division by zero.
  const T s = T(2) / (norm_of(q) + std::numeric_limits<T>::min());
  const T xs = q.x * s, ys = q.y * s, zs = q.z * s;
  const T wxs = q.w * xs, wys = q.w * ys, wzs = q.w * zs;
  const T xxs = q.x * xs, xys = q.x * ys, xzs = q.x * zs;
  const T yys = q.y * ys, yzs = q.y * zs, zzs = q.z * zs;
  mat3<T> m;  // m[c][r]: GLM is column-major
  m[0][0] = T(1) - (yys + zzs), m[1][0] = xys - wzs, m[2][0] = xzs + wys;
  m[0][1] = xys + wzs, m[1][1] = T(1) - (xxs + zzs), m[2][1] = yzs - wxs;
  m[0][2] = xzs - wys, m[1][2] = yzs + wxs, m[2][2] = T(1) - (xxs + yys);
  return m;
}

// Shoemake's largest-component method. The diagonal gives 4w² = 1 + tr and
// 4x² = 1 + 2 m00 − tr (likewise y, z); the largest of the four, t = 4c², is at
// least 1 for a rotation (they sum to 4). With c = √t / 2 the other components are
// the off-diagonal sums and differences over 4c, so 4c·q has the largest component
// t and the others those sums and differences themselves: q is found by normalizing
// that, with no square root or division of its own and no loss of precision (every
// term is a sum of entries of size ≤ 1). Written with 0/1 weights rather than
// branches so that a batch vectorises. The result is normalized (a slightly
// non-orthogonal input still gives a unit quaternion) and given w >= 0
// (glm::quat_cast may return either sign).
template <class T> inline quat<T> from_matrix(mat3<T> m) {
  // a(r, c): row r, column c
  auto a = [&m](int r, int c) { return m[c][r]; };
  const T tw = T(1) + a(0, 0) + a(1, 1) + a(2, 2);
  const T tx = T(1) + a(0, 0) - a(1, 1) - a(2, 2);
  const T ty = T(1) - a(0, 0) + a(1, 1) - a(2, 2);
  const T tz = T(1) - a(0, 0) - a(1, 1) + a(2, 2);
  const bool use_w = less_equal(tx, tw) & less_equal(ty, tw) & less_equal(tz, tw);
  const bool use_x = !use_w & less_equal(ty, tx) & less_equal(tz, tx);
  const bool use_y = !use_w & !use_x & less_equal(tz, ty);
  const T ww = select(use_w, T(1), T(0)), wx = select(use_x, T(1), T(0)), wy = select(use_y, T(1), T(0));
  const T wz = T(1) - ww - wx - wy;
  const T t = ww * tw + wx * tx + wy * ty + wz * tz;
  const T dx = a(2, 1) - a(1, 2), dy = a(0, 2) - a(2, 0), dz = a(1, 0) - a(0, 1);  // 4w·(x, y, z)
  const T sxy = a(0, 1) + a(1, 0), sxz = a(0, 2) + a(2, 0), syz = a(1, 2) + a(2, 1);
  const quat<T> q = make_quat(ww * dx + wx * t + wy * sxy + wz * sxz,
                              ww * dy + wx * sxy + wy * t + wz * syz,
                              ww * dz + wx * sxz + wy * syz + wz * t,
                              ww * t + wx * dx + wy * dy + wz * dz);
  // normalize rather than q / |q|: an infinite entry (not a rotation) gives NaN in
  // every component instead of in one.
  return nonnegative_w(normalize(q));
}

// Rotation by `angle` (radians) about `axis`, which need not be unit: [u sin(θ/2), cos(θ/2)].
// A zero axis gives the identity. u comes from the axis scaled by a power of two
// (exact, so the same bits as axis / |axis| wherever that is finite): sin / |axis|
// itself overflows for a subnormal axis, and |axis| for one near the float maximum.
// An infinite or NaN component leaves no direction: NaN throughout. (Selects between
// computed values rather than early returns, so that a batch vectorises.)
template <class T> inline quat<T> from_axis_angle(vec3<T> axis, T angle) {
  const vec3<T> b = safe_direction(axis);
  const T len = std::sqrt(glm::dot(b, b));
  // A zero axis takes angle 0, which makes the identity below (whatever the angle:
  // selecting the input rather than the output, see zero_unless).
  const T half = zero_unless(magnitude_bits(len) != 0, T(0.5) * angle);
  const T w = math::cos(half) + (len - len);  // + NaN when there is no axis: NaN throughout
  return nonnegative_w(make_quat(b * (math::sin(half) / (len + one_if_zero(len))), w));
}

// Unit axis and angle in [0, π] of the rotation q / |q| (sign-blind: ±q agree);
// the identity, with no axis of its own, reports (0, 0, 1). A non-finite component
// gives NaN throughout (safe_direction makes every component NaN).
template <class T> inline std::tuple<vec3<T>, T> to_axis_angle(quat<T> q) {
  q = nonnegative_w(safe_direction(q));
  // The axis from v scaled by a power of two (the same bits as v / |v| wherever |v|
  // is normal): a subnormal |v| has lost the precision the axis needs.
  const vec3<T> v = vector_part(q);
  const auto bits = max_abs_bits(v);
  const vec3<T> b = v * unit_scale_of_bits<T>(bits);
  const T length = std::sqrt(glm::dot(b, b));
  const T s = length * inverse_unit_scale_of_bits<T>(bits);  // safe_length(v)
  const bool zero = magnitude_bits(length) == 0;
  const vec3<T> axis = b * (T(1) / (length + one_if_zero(length)));  // one division, not three (within 1.5 ulp)
  // Selected scalar by scalar (see from_axis_angle).
  return {vec3<T>(select(zero, T(0), axis.x), select(zero, T(0), axis.y), select(zero, T(1), axis.z)),
          T(2) * math::atan2(s, q.w)};
}

// Rotation vector r = angle × axis → [r̂ sin(θ/2), cos(θ/2)], θ = |r|, with w >= 0.
// sin(θ/2)/θ = sinc(θ/2) / 2 keeps θ → 0 free of 0/0.
template <class T> inline quat<T> from_rotvec(vec3<T> r) {
  const T theta = safe_length(r);
  const T half = T(0.5) * theta;
  return nonnegative_w(make_quat(r * (T(0.5) * sinc(half)), math::cos(half)));
}

// Rotation vector of q / |q| with |r| <= π: angle 2 atan2(|v|, w) on the w >= 0 sign.
// Small |v| stay accurate (atan2(s, w) / s → 1 / w with no cancellation). Zero v
// gives zero (0 times a patched quotient), NaN input NaN.
template <class T> inline vec3<T> to_rotvec(quat<T> q) {
  q = nonnegative_w(safe_direction(q));
  const vec3<T> v = vector_part(q);
  const T s = safe_length(v);
  return v * (T(2) * math::atan2(s, q.w) / (s + one_if_zero(s)));
}

}  // namespace quatkit
