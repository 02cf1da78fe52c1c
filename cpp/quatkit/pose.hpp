// Poses (rigid transforms): a pose (q, t) acts on points as x' = rotate(q, x) + t, the
// rotation first, then the translation, as the homogeneous matrix [R t; 0 1] does. Any
// non-zero q acts as q / |q| and zero as the identity (as in rotate and to_matrix).
// Dual quaternions [real | dual]: the pose (q, t) is [q̂ | ½ [t, 0] ⊗ q̂], q̂ = q / |q|.
//
// A pose is one value: a NaN in any component of an input pose or dual quaternion makes
// every component of the result NaN (whole_pose), as it would every component of a
// product.
#pragma once

#include <tuple>

#include "quatkit/algebra.hpp"
#include "quatkit/common.hpp"
#include "quatkit/convert.hpp"
#include "quatkit/rotation.hpp"

namespace quatkit {

// A pose (q, t): a kernel returning one has the two outputs (4) and (3).
template <class T> using pose = std::tuple<quat<T>, vec3<T>>;

// (q, t), or NaN throughout where either has a NaN component: decided on the bits, so
// quiet NaN input raises no flag.
template <class T> inline pose<T> whole_pose(quat<T> q, vec3<T> t) {
  const bool poisoned = any_nan(q) | any_nan(t);
  return {select(poisoned, nan_quat<T>(), q), select(poisoned, nan_vec3<T>(), t)};
}
template <class T> inline dual_quat<T> whole_dual_quaternion(dual_quat<T> d) {
  const bool poisoned = any_nan(d.real) | any_nan(d.dual);
  return {select(poisoned, nan_quat<T>(), d.real), select(poisoned, nan_quat<T>(), d.dual)};
}

// q, with the zero quaternion (which rotate and to_matrix treat as the identity) made
// [0, 0, 0, 1].
template <class T> inline quat<T> real_or_identity(quat<T> q) {
  return select(max_abs_bits(q) == 0, identity_quat<T>(), q);
}

// The unit quaternion q / |q| that q acts as (normalize: its sign kept, within 3 ulp);
// [0, 0, 0, 1] for zero q.
template <class T> inline quat<T> unit_rotation(quat<T> q) { return normalize(real_or_identity(q)); }

// Rᵀ v: v rotated back by the rotation matrix R, rotate(q⁻¹, v) for R = to_matrix(q).
// GLM's v * R is Rᵀ v (column c dotted with v): 9 multiplies, 6 adds.
template <class T> inline vec3<T> rotate_back(const mat3<T>& r, vec3<T> v) { return v * r; }

// Pose 2 first, then pose 1: x ↦ R₁ (R₂ x + t₂) + t₁ = R₁R₂ x + (R₁ t₂ + t₁), so
// (q₁ ⊗ q₂, rotate(q₁, t₂) + t₁): multiply's order and bits for the rotation,
// transform's (to_matrix of q₁, one matrix–vector product) for the translation.
template <class T> inline pose<T> compose_poses(quat<T> q1, vec3<T> t1, quat<T> q2, vec3<T> t2) {
  return whole_pose(multiply(q1, q2), transform_kernel<T>::apply(q1, t1, t2));
}

// The inverse pose x ↦ Rᵀ (x − t) = Rᵀ x − Rᵀ t: (q̂*, −Rᵀ t), q̂ = unit_rotation(q), so
// q⁻¹ has unit norm and q's sign of w. Rᵀ t from R = to_matrix(q), which is exact in
// scale for any non-zero q (no rounding of q̂ enters t), and the identity for zero q,
// where q⁻¹ = [0, 0, 0, 1] too. compose_poses of a pose and its inverse is the identity
// pose to rounding, in either order.
template <class T> inline pose<T> invert_pose(quat<T> q, vec3<T> t) {
  return whole_pose(conjugate(unit_rotation(q)), -rotate_back(to_matrix(q), t));
}

// Points back through poses: x = Rᵀ (x' − t) (transform's inverse), staged like
// transform_kernel: to_matrix once for a pose broadcast over a point cloud, then 3
// subtractions, 9 multiplies and 6 adds per point. The difference comes first, so a
// point near the pose's origin keeps the relative accuracy of x' − t.
template <class T> struct inverse_transform_kernel {
  static mat3<T> prepare(quat<T> q) { return to_matrix(q); }
  static vec3<T> finish(const mat3<T>& m, vec3<T> t, vec3<T> v) { return rotate_back(m, v - t); }
  static vec3<T> apply(quat<T> q, vec3<T> t, vec3<T> v) { return finish(prepare(q), t, v); }
};

// The homogeneous matrix [R t; 0 1], R = to_matrix(q). Its last row is [0, 0, 0, 1]
// whatever the pose, NaN included, so that pose_from_matrix takes back every matrix
// made here.
template <class T> inline mat4<T> pose_to_matrix(quat<T> q, vec3<T> t) {
  const auto [rotation, translation] = whole_pose(q, t);
  const mat3<T> r = to_matrix(rotation);
  return mat4<T>(vec4<T>(r[0], T(0)), vec4<T>(r[1], T(0)), vec4<T>(r[2], T(0)), vec4<T>(translation, T(1)));
}

// The blocks of a homogeneous matrix [R t; 0 1] (GLM's columns: m[3] is the last one).
template <class T> inline mat3<T> rotation_block(const mat4<T>& m) { return mat3<T>(m); }
template <class T> inline vec3<T> translation_column(const mat4<T>& m) { return vec3<T>(m[3]); }

// The pose of a homogeneous matrix: from_matrix of its 3 x 3 block (the nearest
// rotation, w >= 0, with from_matrix's fast path for rotation blocks) and its last
// column. The last row is not read: the façade checks that it is [0, 0, 0, 1].
template <class T> struct pose_from_matrix_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  using rotation = from_matrix_kernel<T>;
  static pose<T> apply(mat4<T> m) { return whole_pose(rotation::apply(rotation_block(m)), translation_column(m)); }
  static bool on_fast_path(mat4<T> m) { return rotation::on_fast_path(rotation_block(m)); }
  static pose<T> fast(mat4<T> m) { return whole_pose(rotation::fast(rotation_block(m)), translation_column(m)); }
};

// ½ [t, 0] ⊗ r = ½ [r.w t + t × r.v, 0 − t · r.v]: the dual part of the pose (r, t) for a
// unit r: the product with the zero w's terms left out, 15 multiplies and 9 adds (0 − x
// rather than −x keeps the product's +0 for t · r.v = 0). The halving comes first
// (exact but below the normal range), so that no sum overflows.
template <class T> inline quat<T> dual_part(quat<T> r, vec3<T> t) {
  const vec3<T> h = t * T(0.5), v = vector_part(r);
  return make_quat(r.w * h + glm::cross(h, v), T(0) - glm::dot(h, v));
}

// The unit dual quaternion [q̂ | ½ [t, 0] ⊗ q̂] of the pose (q, t), q̂ = unit_rotation(q):
// q's sign is kept, and t is the translation whatever |q| (the pose acts as q̂ does).
template <class T> inline dual_quat<T> to_dual_quaternion(quat<T> q, vec3<T> t) {
  const quat<T> r = unit_rotation(q);
  return whole_dual_quaternion(dual_quat<T>{r, dual_part(r, t)});
}

// [a | b] with a zero real part taken as [0, 0, 0, 1] (SciPy's rule), both parts
// multiplied by the power of two 2^-e that brings a's largest component to [1, 4):
// exact, and both uses below are homogeneous of degree 0 in [a | b], so N(a) can be
// formed without overflow or underflow. An infinite component of a gives NaN.
template <class T> inline dual_quat<T> scaled(dual_quat<T> d) {
  const quat<T> a = real_or_identity(d.real);
  const T s = direction_scale<T>(a);
  return {a * s, d.dual * s};
}

// The translation of the dual quaternion [a | b], any non-zero a: t = 2 vec(b ⊗ a*) / N(a)
// = 2 (a.w u − b.w v + v × u) / N(a) for u = vec b, v = vec a. The part λa of b along a,
// which normalization removes, adds λ N(a) to the scalar part of b ⊗ a* only, so t needs
// no normalization first (one rounding fewer). 19 multiplies, 12 adds, one division.
template <class T> inline vec3<T> translation_of(dual_quat<T> d) {
  const dual_quat<T> s = scaled(d);
  const vec3<T> u = vector_part(s.dual), v = vector_part(s.real);
  return (s.real.w * u - s.dual.w * v + glm::cross(v, u)) * (T(2) / norm_of(s.real));
}

// The pose of the dual quaternion [a | b], any non-zero a, as SciPy's
// RigidTransform.from_dual_quat reads it: the rotation a / |a|, given w >= 0 (the
// constructors' rule; the translation does not depend on the sign), and
// translation_of. A zero a gives the identity rotation and t = 2 vec b.
template <class T> inline pose<T> from_dual_quaternion(dual_quat<T> dq) {
  return whole_pose(nonnegative_w(unit_rotation(dq.real)), translation_of(dq));
}

// The unit dual quaternion nearest [a | b] as SciPy normalizes it, its dual norm made
// 1 + 0ε: r = a / |a| (normalize's bits) and d = b / |a| − (r · b / |a|) r, orthogonal
// to r. The sign is kept; a zero a becomes [0, 0, 0, 1] (and d loses its w). 4
// divisions and 8 multiplies past normalize's, 7 adds.
template <class T> inline dual_quat<T> normalize_dual_quaternion(dual_quat<T> dq) {
  const dual_quat<T> s = scaled(dq);
  const T length = std::sqrt(norm_of(s.real));
  const quat<T> r = normalize(s.real), d = make_quat<T>(s.dual.x / length, s.dual.y / length, s.dual.z / length,
                                                       s.dual.w / length);
  return whole_dual_quaternion(dual_quat<T>{r, d - r * dot(r, d)});
}

}  // namespace quatkit
