// Conversions between quaternions and rotation matrices, axis-angle pairs and
// rotation vectors. Constructors return the unit quaternion with w >= 0.
#pragma once

#include <tuple>
#include <utility>

#include "quatkit/algebra.hpp"
#include "quatkit/elementary.hpp"
#include "quatkit/solvers.hpp"

namespace quatkit {

// The representative of ±q with w >= 0 (a constructor's result, docs/conventions.md).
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
// term is a sum of entries of size ≤ 1). Each choice of c is a select rather than a
// branch, so that a batch vectorises: a blend per component, cheaper than 0/1 weights
// multiplied in and summed (which also turn a finite matrix whose unused sums
// overflow into NaN). Each choice reads all six off-diagonal entries, so
// a NaN or infinite entry still reaches every component.
// The result is normalized and given w >= 0 (glm::quat_cast may return either sign).
// Exact for rotation matrices; from_matrix_kernel takes it only for those.
template <class T> inline quat<T> from_rotation_matrix(mat3<T> m) {
  // a(r, c): row r, column c
  auto a = [&m](int r, int c) { return m[c][r]; };
  const T tw = T(1) + a(0, 0) + a(1, 1) + a(2, 2);
  const T tx = T(1) + a(0, 0) - a(1, 1) - a(2, 2);
  const T ty = T(1) - a(0, 0) + a(1, 1) - a(2, 2);
  const T tz = T(1) - a(0, 0) - a(1, 1) + a(2, 2);
  const bool use_w = less_equal(tx, tw) & less_equal(ty, tw) & less_equal(tz, tw);
  const bool use_x = !use_w & less_equal(ty, tx) & less_equal(tz, tx);
  const bool use_y = !use_w & !use_x & less_equal(tz, ty);
  const T dx = a(2, 1) - a(1, 2), dy = a(0, 2) - a(2, 0), dz = a(1, 0) - a(0, 1);  // 4w·(x, y, z)
  const T sxy = a(0, 1) + a(1, 0), sxz = a(0, 2) + a(2, 0), syz = a(1, 2) + a(2, 1);
  // 4c·q for c = w, x, y or z, in that order. (+ 0 makes a picked −0 +0, as the
  // weighted sum gave: a −0 in w would make nonnegative_w negate the whole quaternion,
  // a quarter of exact half turns with zeros of either sign.)
  auto pick = [&](T if_w, T if_x, T if_y, T if_z) {
    return select(use_w, if_w, select(use_x, if_x, select(use_y, if_y, if_z))) + T(0);
  };
  const quat<T> q = make_quat(pick(dx, tx, sxy, sxz), pick(dy, sxy, ty, syz), pick(dz, sxz, syz, tz), pick(tw, dx, dy, dz));
  // normalize rather than q / |q|: an infinite entry (not a rotation) gives NaN in
  // every component instead of in one.
  return nonnegative_w(normalize(q));
}

// Davenport's matrix of B: K = [[B + Bᵀ − σI, z], [zᵀ, σ]] with σ = tr B and
// z = (B₂₁ − B₁₂, B₀₂ − B₂₀, B₁₀ − B₀₁) (b[r][c]: row r, column c). For unit q and R its
// rotation, qᵀ K q = tr(Bᵀ R), so the top eigenvector of K is the rotation maximizing
// tr(Bᵀ R): Wahba's problem for B = Σ wᵢ aᵢ bᵢᵀ (align_vectors), and for B = M the
// rotation nearest M in the Frobenius norm, ‖M − R‖² = ‖M‖² + 3 − 2 tr(Mᵀ R)
// (Bar-Itzhack 2000; K is his matrix times 3 plus a multiple of I).
inline void davenport_matrix(const double b[3][3], double k[4][4]) {
  const double sigma = b[0][0] + b[1][1] + b[2][2];
  const double z[3] = {b[2][1] - b[1][2], b[0][2] - b[2][0], b[1][0] - b[0][1]};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) k[r][c] = b[r][c] + b[c][r] - (r == c ? sigma : 0);
    k[r][3] = k[3][r] = z[r];
  }
  k[3][3] = sigma;
}

// Unit quaternions (w >= 0) of the rotation nearest m in the Frobenius norm, for any m
// with det m > 0 (scaled, noisy, sheared); NaN with the "invalid" flag (0/0) for
// det m <= 0, where no rotation is nearest in that sense, and NaN without a flag for a
// NaN or infinite entry.
// Fast path: a matrix whose first two columns are unit and orthogonal and whose third
// is their cross product (det +1), each to within 16 ulp, takes Shoemake's method
// above, bit for bit, and lands within about that distance of the nearest rotation.
// Rotation matrices from any conversion, and products of a few, are within 8 ulp.
// The test is 3 dot products and a cross product (15 multiplies) and an integer max
// of magnitude bits. It is false for any entry above 2 (a column's norm or the cross
// product is then off by more than 1) or NaN, and its products overflow only there.
// (They underflow for entries below ~1e-154, 1e-19 in float, as Shoemake's
// normalization does.) Every other matrix: the top eigenvector of davenport_matrix(m)
// in double, on m scaled by a power of two (exact, and the nearest rotation of c m is
// that of m for c > 0).
template <class T> struct from_matrix_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static bool on_fast_path(mat3<T> m) {
    using U = typename float_bits<T>::uint;
    constexpr T tolerance = T(16) * std::numeric_limits<T>::epsilon();
    const vec3<T> off = glm::cross(m[0], m[1]) - m[2];  // 0 for a rotation (det +1)
    // The largest deviation, as an integer max of magnitude bits (no float compare).
    const auto larger = [](U a, U b) { return a > b ? a : b; };
    const U lengths = larger(magnitude_bits(glm::dot(m[0], m[0]) - T(1)), magnitude_bits(glm::dot(m[1], m[1]) - T(1)));
    const U worst = larger(larger(lengths, magnitude_bits(glm::dot(m[0], m[1]))), max_abs_bits(off));
    return worst <= magnitude_bits(tolerance);
  }
  static quat<T> fast(mat3<T> m) { return from_rotation_matrix(m); }
  static quat<T> apply(mat3<T> m) {
    typename float_bits<T>::uint bits = 0;
    for (int c = 0; c < 3; ++c) bits = bits > max_abs_bits(m[c]) ? bits : max_abs_bits(m[c]);
    if (bits >= magnitude_bits(std::numeric_limits<T>::infinity())) return nan_quat<T>();
    // The fast loop's test (so that a matrix's result does not depend on its
    // neighbours), not formed where it is false anyway and would overflow.
    if (bits <= magnitude_bits(T(2)) && on_fast_path(m)) return from_rotation_matrix(m);
    const double scale = unit_scale_of_bits<T>(bits);
    double b[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) b[r][c] = double(m[c][r]) * scale;
    const double det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
                       b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    if (!(det > 0)) {
      const T zero = T(det - det) * T(0);  // (det is finite) a 0 known at run time only: 0/0 raises "invalid"
      return nan_quat<T>() * (zero / zero);
    }
    double k[4][4];
    davenport_matrix(b, k);
    const glm::dvec4 e = top_eigenvector(k);
    quat<double> q = normalize(make_quat(e.x, e.y, e.z, e.w));
    // Jacobi's rotations leave q up to ~30 ulp off the optimum. One Newton step on
    // R = R₀ exp([δ]×) polishes it to a few ulp: with S = R₀ᵀ B, tr(Bᵀ R) ≈ tr S + g·δ
    // − δᵀ H δ / 2 for g = (S₂₁ − S₁₂, S₀₂ − S₂₀, S₁₀ − S₀₁) and H = (tr S) I −
    // (S + Sᵀ) / 2 (positive definite: its eigenvalues are sums of two singular values
    // of B), so δ = H⁻¹ g; q ⊗ [δ / 2, 1] is exp's quaternion to O(|δ|²).
    const mat3<double> r0 = to_matrix(q);  // r0[c][r]: column-major
    double sm[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) sm[i][j] = r0[i][0] * b[0][j] + r0[i][1] * b[1][j] + r0[i][2] * b[2][j];
    const double g[3] = {sm[2][1] - sm[1][2], sm[0][2] - sm[2][0], sm[1][0] - sm[0][1]};
    const double trace = sm[0][0] + sm[1][1] + sm[2][2];
    double h[3][3], delta[3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) h[i][j] = (i == j ? trace : 0) - 0.5 * (sm[i][j] + sm[j][i]);
    // (Kept only where it is a polish: where H is close to singular the optimum is
    // ill-conditioned and the step no refinement.)
    if (solve_positive_definite(h, g, 0, delta) && delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2] < 1e-12)
      q = normalize(q * make_quat(0.5 * delta[0], 0.5 * delta[1], 0.5 * delta[2], 1.0));
    q = nonnegative_w(q);
    return make_quat(T(q.x), T(q.y), T(q.z), T(q.w));
  }
};

// π/2 rounded to T, and the rest of it (π/2 − the first, also rounded to T): a
// reduction by a quarter turn subtracts the first and then adds the rest.
template <class T>
inline constexpr T half_pi_high = std::is_same_v<T, float> ? T(1.5707963705062866) : T(1.5707963267948966);
template <class T>
inline constexpr T half_pi_low = std::is_same_v<T, float> ? T(-4.3711390001862426e-08) : T(6.123233995736766e-17);

// The bound on the angle of the from_rotvec and from_axis_angle fast paths: short of a
// half turn by 2⁻¹⁰, so that w = cos(angle/2) > 4.8e-4 there (no sign to fix).
template <class T> inline constexpr T fast_path_max_angle = T(3.141592653589793 - 1.0 / 1024);

// Whether the exponent of a >= 0 is more than k below that of b, from their magnitude
// bits (no flag): then a < 2^-k b.
template <class T>
inline bool binades_below(typename float_bits<T>::uint a, typename float_bits<T>::uint b, typename float_bits<T>::uint k) {
  using B = float_bits<T>;
  return (a >> B::mantissa) + k < (b >> B::mantissa);
}

// Whether a >= 0 is below 2^-k b (k = 27 in double, 12 in float). The full kernels then
// leave a out of their squares: a² / b² < 2^-52 (2^-22) changes no sum with b², nor
// the atan polynomial of (a / 2b)² (atan_of_root_over_root), and squaring a might
// underflow. The fast paths skip the test: where a square does underflow there, the
// flag sends the block to the full kernel (recheck), whose result has the same bits.
template <class T> inline bool negligible_beside(typename float_bits<T>::uint a, typename float_bits<T>::uint b) {
  return binades_below<T>(a, b, std::is_same_v<T, float> ? 12 : 27);
}

// sin and cos of a half angle: on the range of from_axis_angle_kernel's fast path,
// reduced by one quadrant (past π/4, cos h = sin(π/2 − h), with π/2 in two parts, the
// first subtraction exact) and then as series in the square of the reduced angle, so
// that both components keep their relative accuracy up to the bound; both paths give
// the same bits there. glibc's (vector) sin and cos elsewhere.
template <class T> struct half_angle_sin_cos {
  static constexpr T max_half_angle = T(0.5) * fast_path_max_angle<T>;
  static std::pair<T, T> series(T h) {
    const T a = std::fabs(h);
    const bool past_eighth_turn = !magnitude_below(a, T(0.7853981633974483));
    const T d = select(past_eighth_turn, (half_pi_high<T> - a) + half_pi_low<T>, a);
    const T d2 = d * zero_unless(!magnitude_below(d, tiny_root<T>), d);  // 0 rather than an underflow
    const T sin_d = d * sinc_of_square<T, series::reach::eighth_turn>(d2);
    const T cos_d = cos_of_square<T, series::reach::eighth_turn>(d2);
    return {std::copysign(select(past_eighth_turn, cos_d, sin_d), h), select(past_eighth_turn, sin_d, cos_d)};
  }
  std::pair<T, T> operator()(T h) const {
    const bool short_angle = magnitude_below(h, max_half_angle);
    const auto [s, c] = series(zero_unless(short_angle, h));  // not on a huge h, which would overflow
    return {select(short_angle, s, math::sin(h)), select(short_angle, c, math::cos(h))};
  }
};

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
  const auto [sin_half, cos_half] = half_angle_sin_cos<T>{}(half);
  const T w = cos_half + (len - len);  // + NaN when there is no axis: NaN throughout
  return nonnegative_w(make_quat(b * (sin_half / (len + one_if_zero(len))), w));
}

// The ufunc's kernel: from_axis_angle, with a fast path for what nearly every call
// holds, |angle| < fast_path_max_angle and an axis of moderate length
// (loops/adapters.hpp): the series for sin and cos, and no rescaling of the axis.
// Power-of-two scaling of the axis is exact both ways, so both paths give the same bits.
template <class T> struct from_axis_angle_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static quat<T> apply(vec3<T> axis, T angle) { return from_axis_angle(axis, angle); }
  static bool on_fast_path(vec3<T> axis, T angle) {
    // A plain comparison: only the fast loop tests this, where the flag a NaN raises
    // costs at most a recheck of its block.
    const bool short_angle = std::fabs(angle) < fast_path_max_angle<T>;
    return short_angle & moderate_size<T>(max_abs_bits(axis));
  }
  static quat<T> fast(vec3<T> axis, T angle) {
    const auto [s, c] = half_angle_sin_cos<T>::series(T(0.5) * angle);
    return make_quat(axis * (s / std::sqrt(glm::dot(axis, axis))), c);
  }
};

// atan2(s, w) for s, w >= 0, without the vector atan2 and with one division: atan(z)
// of the quotient z = min / max in [0, 1], as z atan_of_root_over_root(z²), and
// π/2 − atan(w / s) where s > w (π/2 in two parts). No square root, so no |(s, w)|
// to overflow; s = w = 0 gives 0 (a patched divisor), as atan2 does. The comparison
// is on the bits (NaN, above every number, leaves NaN). guard_underflow: z² is not
// formed where the smaller is negligible beside the larger (negligible_beside), nor z
// where it could only underflow (below).
template <bool guard_underflow, class T> inline T half_angle(T s, T w) {
  const bool past_eighth_turn = magnitude_bits(s) > magnitude_bits(w);
  T smaller = select(past_eighth_turn, w, s);
  const T larger = select(past_eighth_turn, s, w);
  bool z_counts = true;  // in z²
  if constexpr (guard_underflow) {
    const auto smaller_bits = magnitude_bits(smaller), larger_bits = magnitude_bits(larger);
    z_counts = !negligible_beside<T>(smaller_bits, larger_bits);
    // Past an eighth turn, a quotient under a quarter ulp of π/2 gives the same bits as 0
    // and is not formed: it could underflow (w subnormal beside s) where the angle is π.
    const bool vanishes = binades_below<T>(smaller_bits, larger_bits, float_bits<T>::mantissa + 3);
    smaller = zero_unless(!(past_eighth_turn & vanishes), smaller);
  }
  const T z = smaller / patched(larger);
  const T z_part = zero_unless(z_counts, z);
  const T a = z * atan_of_root_over_root(z_part * z_part);
  return select(past_eighth_turn, (half_pi_high<T> - a) + half_pi_low<T>, a);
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
          T(2) * half_angle<true>(s, q.w)};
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
// With t as in half_angle, 2 atan2(s, w) / s = 4 atan(t) / s = 4 atan_of_root_over_root(t²)
// / (|q| + w), and t² = |v|² / (|q| + w)²: one square root and one division, no |v|.
// guard_underflow: see negligible_beside.
template <bool guard_underflow, class T> inline vec3<T> rotvec_of_nonnegative_w(quat<T> q) {
  const vec3<T> v = vector_part(q);
  vec3<T> v_part = v;  // as squared; as in half_angle
  T w_part = q.w;
  if constexpr (guard_underflow) {
    const auto v_bits = max_abs_bits(v), w_bits = magnitude_bits(q.w);
    v_part = v * zero_unless(!negligible_beside<T>(v_bits, w_bits), T(1));
    w_part = zero_unless(!negligible_beside<T>(w_bits, v_bits), q.w);
  }
  const T v2 = glm::dot(v_part, v_part);
  const T r = T(1) / patched(std::sqrt(v2 + w_part * w_part) + q.w);
  return v * (T(4) * atan_of_root_over_root(v2 * r * r) * r);
}
template <class T> inline vec3<T> to_rotvec(quat<T> q) {
  return rotvec_of_nonnegative_w<true>(nonnegative_w(safe_direction(q)));
}

// The ufunc's kernel: to_rotvec, with a fast path for a quaternion of moderate norm
// (loops/adapters.hpp) that skips the rescaling; exact both ways, so the same bits.
template <class T> struct to_rotvec_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static vec3<T> apply(quat<T> q) { return to_rotvec(q); }
  static bool on_fast_path(quat<T> q) { return moderate_size<T>(max_abs_bits(q)); }
  static vec3<T> fast(quat<T> q) { return rotvec_of_nonnegative_w<false>(nonnegative_w(q)); }
};

// The ufunc's kernel: to_axis_angle, with a fast path for a quaternion whose norm and
// vector part are both of moderate size, which skips both rescalings (exact, so the
// same bits) and the identity's special axis.
template <class T> struct to_axis_angle_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static std::tuple<vec3<T>, T> apply(quat<T> q) { return to_axis_angle(q); }
  static bool on_fast_path(quat<T> q) {
    return moderate_size<T>(max_abs_bits(vector_part(q))) & moderate_size<T>(max_abs_bits(q));
  }
  static std::tuple<vec3<T>, T> fast(quat<T> q) {
    q = nonnegative_w(q);
    const vec3<T> v = vector_part(q);
    const T s = std::sqrt(glm::dot(v, v));
    return {v * (T(1) / s), T(2) * half_angle<false>(s, q.w)};
  }
};

// The ufunc's kernel: from_rotvec, with a fast path for |r| < fast_path_max_angle, the
// principal range (loops/adapters.hpp): sin(θ/2)/θ and cos(θ/2) as series in (θ/2)² =
// |r|²/4, so no square root, division or range reduction. apply takes the same series
// there (on r = 0 elsewhere, so that it raises no flag), at |r|² without the squares
// kept_in_square drops, which would underflow: below 2^-800, they are under half an ulp of
// any |r|² whose (θ/2)² the series does not take as 0, so the sum is the same and so are
// the bits, wherever the fast loop's own test (on_fast_path) puts an element.
template <class T> struct from_rotvec_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static constexpr T max_square = fast_path_max_angle<T> * fast_path_max_angle<T>;
  // (A plain comparison, as in from_axis_angle_kernel: NaN costs at most a recheck.)
  static bool on_fast_path(vec3<T> r) { return glm::dot(r, r) < max_square; }
  // The series at |r|² = square.
  static quat<T> of_square(vec3<T> r, T square) {
    const T h2 = zero_below_rounding(T(0.25) * square);
    return make_quat(r * (T(0.5) * sinc_of_square(h2)), cos_of_square(h2));
  }
  static quat<T> fast(vec3<T> r) { return of_square(r, glm::dot(r, r)); }
  // The domain is tested without a flag (|r|² formed only for components below the bound):
  // it holds wherever on_fast_path does, since each r_i² <= |r|² and kept_square(r) <= |r|².
  static quat<T> apply(vec3<T> r) {
    const bool bounded = max_abs_bits(r) < magnitude_bits(fast_path_max_angle<T>);
    const vec3<T> inside = select(bounded, r, vec3<T>(T(0)));
    const T square = kept_square(inside);
    return select(bounded & (square < max_square), of_square(inside, square), from_rotvec(r));
  }
};

// Modified Rodrigues parameters p = u tan(θ/4) (Shuster, "A Survey of Attitude
// Representations", J. Astronaut. Sci. 41(4), 1993, §8): with t = |p|,
//   q = [2p, 1 − t²] / (1 + t²),
// the inverse of p = v / (1 + w) for unit q. p and its shadow −p / t² give q and −q:
// the formula is returned as it is, so t > 1 gives w < 0 (SciPy's from_mrp values);
// there is no w >= 0 rule here. Three ranges keep the squares finite and flag-free:
// where the largest |p_i| is below 2^-256 (float 2^-32), t² is below the rounding of 1
// and q = [2p, 1]; above 2^256 (2^32), 1 / t² is, and q = [2p / t², −1], p / t² formed
// as 2^k p / |2^k p|² times 2^k (k from safe_direction); between, the formula itself.
// An infinite or NaN component gives NaN throughout. One division, no square root.
template <class T> inline quat<T> from_mrp(vec3<T> p) {
  using U = typename float_bits<T>::uint;
  constexpr T edge = std::is_same_v<T, float> ? T(4294967296.0) : T(1.157920892373162e77);  // 2^32, 2^256
  const U bits = max_abs_bits(p);
  const bool big = bits >= magnitude_bits(edge);
  const bool tiny = bits < magnitude_bits(T(1) / edge);
  // between: the formula on p (zeroed elsewhere, so that no square over- or underflows)
  const vec3<T> pm = p * zero_unless(!big & !tiny, T(1));
  const T t2 = glm::dot(pm, pm);
  const T inverse = T(1) / (T(1) + t2);
  // big: p / t² = 2^k u / |u|² with u = 2^k p, |u| in [1, 4√3) (elsewhere u = (1, 1, 1),
  // so that |u|² neither underflows nor, through its reciprocal, overflows)
  const T k = select(big, direction_scale<T>(p), T(1));
  const vec3<T> u = select(big, p * k, vec3<T>(T(1)));
  const T u2 = glm::dot(u, u);
  const vec3<T> shadow = u * (k / patched(u2));
  const vec3<T> x = select(big, shadow, select(tiny, p, pm * inverse)) * T(2);
  const T w = select(big, T(-1) + (u2 - u2), select(tiny, T(1), (T(1) - t2) * inverse));
  return make_quat(x, w);
}

// The modified Rodrigues parameters of the rotation q / |q| with |p| <= 1, the
// shorter-rotation set: p = ±v / (|q| ± w), the sign that of w (SciPy's: −0 counts as
// positive), so the denominator |q| + |w| >= |q| never cancels. Exact at the identity
// (v = 0 gives p = 0), |p| = 1 at a half turn. q is first scaled by a power of two
// (safe_direction, exact). The zero quaternion gives 0, the identity's parameters; an
// infinite or NaN component NaN throughout. One square root and one division.
template <class T> inline vec3<T> to_mrp(quat<T> q) {
  q = safe_direction(q);
  const T length = std::sqrt(norm_of(q));
  const T sign = select(negative(q.w), T(-1), T(1));
  return vector_part(q) * (sign / patched(length + std::fabs(q.w)));
}

}  // namespace quatkit
