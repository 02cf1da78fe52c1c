// Davenport angles: three rotations about arbitrary unit axes n1, n2, n3 with the
// middle axis perpendicular to the other two (Shuster & Markley, "Generalization of the
// Euler angles", J. Astronaut. Sci. 51(2), 2003). Extrinsic q = e3(a3) e2(a2) e1(a1)
// about the fixed axes, intrinsic q = e1(a1) e2(a2) e3(a3) about the moving ones, with
// e_i(a) = [n_i sin(a/2), cos(a/2)]. The axes are one operand, the rows of a (3, 3)
// matrix, normalized here; they may differ per element.
#pragma once

#include <cmath>

#include "quatkit/convert.hpp"
#include "quatkit/euler.hpp"

namespace quatkit {

namespace davenport_detail {

// Row r of a (3, 3) operand (GLM keeps columns: m[c][r]).
template <class T> inline vec3<T> row(mat3<T> m, int r) { return vec3<T>(m[0][r], m[1][r], m[2][r]); }

// The extrinsic problem about (n1, n2, n3) carried to the coordinate sequence x, y, x.
// With φ the signed angle about n2 from n1 to n3 (cos φ = n1·n3, sin φ = (n1×n3)·n2),
// take u = s n1 and φ' = φ (s = 1) where φ is in (−π, 0], u = −n1 and φ' = φ − π
// (s = −1) otherwise, so that φ' is in (−π, 0] and the rotation r = e_{n2}(φ') takes u
// to n3. Then e3(a) = r e_u(a) r* and r* commutes with e2, so
//   r* q = e_u(a3) e_{n2}(a2 − φ') e_u(s a1),
// a proper sequence about (u, n2, u). m, the rotation taking x, y, z to the
// right-handed frame u, n2, u × n2, carries it to the coordinates:
//   m* r* q m = e_x(a3) e_y(a2 − φ') e_x(s a1),
// proper extrinsic Euler angles x, y, x (the method of Bernardes & Viollet, PLoS ONE
// 17(11): e0276302, 2022, applied in the frame of the axes). Its middle angle is in
// [0, π], so a2 = that + φ' is in [φ', π + φ']: [−π/2, π/2] for perpendicular n1, n3
// and [0, π] for n3 = ±n1 (parallel_sine), as Euler angles.
// r is [n2 sin(φ'/2), cos(φ'/2)] up to a positive or negative factor: ∝ [n2 s', 1 + c']
// for c' >= 0 and ∝ [n2 (1 − c'), s'] for c' < 0 (c', s' = cos φ', sin φ'), neither
// with a cancellation.
template <class T> struct axes_frame {
  quat<T> left, right;    // q ↦ left ⊗ q ⊗ right = m* r* q m, and m
  vec3<T> n1, n3;         // the unit first and last axes
  T sign, cos_offset, sin_offset;  // s, cos φ', sin φ'
};

// Below this |sin φ| the first and last unit axes count as parallel (see frame_of).
template <class T> inline constexpr T parallel_sine = T(8) * std::numeric_limits<T>::epsilon();

template <class T> inline axes_frame<T> frame_of(vec3<T> a1, vec3<T> a2, vec3<T> a3) {
  const vec3<T> n1 = unit_direction(a1), n2 = unit_direction(a2), n3 = unit_direction(a3);
  const T c = glm::dot(n1, n3), s = glm::dot(glm::cross(n1, n3), n2);
  // flip where φ is in (0, π], a sine within parallel_sine of 0 taken as 0: for a last axis
  // parallel to the first (n3 = ±n1 up to the rounding of normalizing them), the sign of
  // s is rounding, and a parallel pair is the proper case, φ = 0 or π.
  const bool parallel = less_equal(std::fabs(s), parallel_sine<T>);
  const bool flip = (!parallel & !less_equal(s, T(0))) | (parallel & negative(c));
  const T sign = select(flip, T(-1), T(1));
  const T cos_offset = sign * c, sin_offset = sign * s;
  const vec3<T> u = n1 * sign;
  mat3<T> basis;  // columns u, n2, u × n2
  basis[0] = u, basis[1] = n2, basis[2] = glm::cross(u, n2);
  const quat<T> m = from_rotation_matrix(basis);
  const bool wide = negative(cos_offset);
  const T along = select(wide, T(1) - cos_offset, sin_offset), scalar = select(wide, sin_offset, T(1) + cos_offset);
  const quat<T> r = normalize(make_quat(n2 * along, scalar));
  return {conjugate(r * m), m, n1, n3, sign, cos_offset, sin_offset};
}

// Davenport angles of q about f's axes (extrinsic). The first and third come from the
// proper x, y, x angles of left ⊗ q ⊗ right (euler_detail::extrinsic_angles, gimbal
// lock included: its free angle, the third of the user's sequence, is set to 0;
// ZeroFirst as there). The middle a2 = θ + φ' is atan2(S c' + C s', C c' − S s') of
// θ's cosine and sine times |q|²: S = 2 √(p r) of the carried quaternion (as in
// extrinsic_angles), and C = s n3ᵀ R(q) n1 |q|² = s [(n1·n3)(w² − |v|²) + 2 (v·n1)(v·n3)
// + 2 w v·(n1 × n3)] straight from q, which keeps its small values accurate: for
// perpendicular n1, n3 it is the sine of a2, and this is to_euler's Tait–Bryan formula.
// (+ 0: the zero quaternion's −0 there would make the middle angle π, not the identity's 0.)
template <class T, bool ZeroFirst> inline vec3<T> extrinsic_angles(quat<T> q, const axes_frame<T>& f) {
  q = safe_direction(q);
  const quat<T> carried = f.left * q * f.right;
  const vec3<T> e = euler_detail::extrinsic_angles<T, 0, 1, 0, ZeroFirst>(carried);
  const quat<T> c = safe_direction(carried);  // the scale extrinsic_angles works in
  const T p = c.w * c.w + c.x * c.x, r = c.y * c.y + c.z * c.z;
  const vec3<T> v = vector_part(q);
  const T b = glm::dot(f.n1, f.n3) * (q.w * q.w - glm::dot(v, v)) + T(2) * glm::dot(v, f.n1) * glm::dot(v, f.n3) +
              T(2) * q.w * glm::dot(v, glm::cross(f.n1, f.n3));
  // C in c's scale: |c|² / |q|² is a power of two up to the rounding of left and right
  const T cosine = f.sign * b * (norm_of(c) / patched(norm_of(q))), sine = T(2) * std::sqrt(p * r);
  const T middle = math::atan2(sine * f.cos_offset + cosine * f.sin_offset, cosine * f.cos_offset - sine * f.sin_offset + T(0));
  return vec3<T>(f.sign * e.x, middle, e.z);
}

}  // namespace davenport_detail

// What SciPy asks of a set of Davenport axes n1, n2, n3 (the rows of `a`, row-major),
// which the façade checks before either direction's ufunc runs: every axis non-zero
// (zero_axis, the first zero row, or −1), and the middle axis perpendicular to the
// others, as |n̂1·n̂2| and |n̂2·n̂3| (first_middle, middle_last) at most a bound. Each row
// is divided by its largest magnitude (no overflow or underflow in its norm), then by
// its length ((b0² + b1²) + b2²), each dot product summed left to right. A NaN component
// makes its row's scale NaN and the cosines it enters NaN, which no bound fails.
struct davenport_axes_condition {
  int zero_axis;
  double first_middle, middle_last;
};
inline davenport_axes_condition davenport_axes_condition_of(const double a[9]) {
  davenport_axes_condition condition{-1, 0, 0};
  double n[3][3];
  for (int r = 0; r < 3; ++r) {
    double scale = std::fabs(a[3 * r]);
    for (int c = 1; c < 3; ++c) {
      const double x = std::fabs(a[3 * r + c]);
      scale = x > scale || std::isnan(x) ? x : scale;  // NaN, once met, stays
    }
    if (scale == 0 && condition.zero_axis < 0) condition.zero_axis = r;
    double b[3];
    for (int c = 0; c < 3; ++c) b[c] = a[3 * r + c] / scale;
    const double length = std::sqrt((b[0] * b[0] + b[1] * b[1]) + b[2] * b[2]);
    for (int c = 0; c < 3; ++c) n[r][c] = b[c] / length;
  }
  auto cosine = [&n](int i, int j) { return std::fabs((n[i][0] * n[j][0] + n[i][1] * n[j][1]) + n[i][2] * n[j][2]); };
  condition.first_middle = cosine(0, 1);
  condition.middle_last = cosine(1, 2);
  return condition;
}

// Unit quaternion (w >= 0) of Davenport angles (radians) about the rows of `axes`
// (normalized here): extrinsic e3 e2 e1, intrinsic e1 e2 e3. Three half-angle sin/cos
// pairs and two Hamilton products, as from_euler.
template <class T, frame F> inline quat<T> from_davenport(vec3<T> angles, mat3<T> axes) {
  auto elemental = [&axes](int i, T angle) {
    const T half = T(0.5) * angle;
    return make_quat(unit_direction(davenport_detail::row(axes, i)) * math::sin(half), math::cos(half));
  };
  const quat<T> e1 = elemental(0, angles.x), e2 = elemental(1, angles.y), e3 = elemental(2, angles.z);
  return nonnegative_w(F == frame::extrinsic ? e3 * (e2 * e1) : e1 * (e2 * e3));
}

// Davenport angles (radians) about the rows of `axes` of the rotation q / |q|
// (sign-blind). First and third in [−π, π]; second in [φ', π + φ'] (see frame_of),
// SciPy's ranges: [φ, φ + π] for φ <= 0 and [φ − π, φ] for φ > 0, with φ the angle
// about the middle axis from the first axis to the last. At gimbal lock the
// third angle is 0 and the first carries the rest, as to_euler. An intrinsic sequence
// is the extrinsic one with the axes and the angles reversed.
template <class T, frame F> inline vec3<T> to_davenport(quat<T> q, mat3<T> axes) {
  using davenport_detail::row;
  if constexpr (F == frame::extrinsic) {
    return davenport_detail::extrinsic_angles<T, false>(q, davenport_detail::frame_of(row(axes, 0), row(axes, 1), row(axes, 2)));
  } else {
    const vec3<T> e =
        davenport_detail::extrinsic_angles<T, true>(q, davenport_detail::frame_of(row(axes, 2), row(axes, 1), row(axes, 0)));
    return vec3<T>(e.z, e.y, e.x);
  }
}

}  // namespace quatkit
