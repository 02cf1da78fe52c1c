// Motion: integrating angular velocity (the reference text's 2 dq = ω q dt), the
// inverse step, paths of many steps, shortest-arc and arcball rotations, swing-twist
// decomposition, and the statistics of many rotations (chordal mean, vector alignment).
//
// Constructors (from_two_vectors, mean, align_vectors) return the unit quaternion with
// w >= 0; operations on given quaternions (integrate, swing_twist, ...) keep signs.
#pragma once

#include <cstddef>
#include <limits>
#include <tuple>

#include "quatkit/algebra.hpp"
#include "quatkit/convert.hpp"
#include "quatkit/sequence_view.hpp"
#include "quatkit/solvers.hpp"

namespace quatkit {

// --------------------------------------------------------- angular velocity

// exp([h, 0]) = [h sin|h| / |h|, cos|h|], the unit quaternion turning by 2|h| about h;
// sinc keeps |h| → 0 free of 0/0.
template <class T> inline quat<T> exp_pure(vec3<T> h) {
  const T angle = safe_length(h);
  return select(std::isnan(angle), nan_quat<T>(), make_quat(h * sinc(angle), math::cos(angle)));
}

// One exact step of 2 dq = ω q dt for constant world-frame ω: q ← exp(ω dt / 2) ⊗ q.
// Exact for any step length (no truncation error); |q| is kept, not renormalized.
template <class T> inline quat<T> integrate(quat<T> q, vec3<T> omega, T dt) {
  return exp_pure(omega * (T(0.5) * dt)) * q;
}

// The same step for ω in the body frame (the moving axes): q ← q ⊗ exp(ω dt / 2).
template <class T> inline quat<T> integrate_body(quat<T> q, vec3<T> omega, T dt) {
  return q * exp_pure(omega * (T(0.5) * dt));
}

// The world-frame ω with integrate(p, ω, dt) = ±q: exp(ω dt / 2) = q ⊗ p⁻¹, so
// ω = rotvec(q ⊗ p*) / dt on the shorter arc (|ω dt| <= π). p* stands in for p⁻¹
// since rotvec ignores |·|; safe_direction keeps the product from overflowing.
template <class T> inline vec3<T> angular_velocity(quat<T> p, quat<T> q, T dt) {
  return to_rotvec(safe_direction(q) * conjugate(safe_direction(p))) / dt;
}

// The body-frame ω with integrate_body(p, ω, dt) = ±q: ω = rotvec(p* ⊗ q) / dt.
template <class T> inline vec3<T> angular_velocity_body(quat<T> p, quat<T> q, T dt) {
  return to_rotvec(conjugate(safe_direction(p)) * safe_direction(q)) / dt;
}

// The factor exp([h, 0]) of one step of a path, h = ω dt / 2 (integrate_path and its
// loop, loops/path.hpp): for |h| < π/4 the Taylor series of sin(h)/h and cos h in |h|²
// (elementary.hpp's eighth-turn reach and its bounds: no square root, division or call),
// elsewhere exp_pure. `apply` is the exact loop's formula; `mixed` gives the
// same bits without a branch (the vectorised loop's, where a block has steps of either
// kind), and `series` alone where every step of a block is short (`short_step`).
template <class T> struct path_factor {
  // (π/4)² = 0.61685027..., rounded down.
  static constexpr T max_square = T(0.6168502);
  // Components below this have squares under the smallest normal number: left out of
  // |h|², they cannot change it wherever the series see it (zero_below_rounding: |h|² of
  // 2^-53, 2^-24 in float, or more), and forming them would raise the underflow flag.
  static constexpr T negligible = T(std::is_same_v<T, float> ? 0x1p-63 : 0x1p-511);

  // |h|² where every |h_i| < 1 (0 elsewhere, NaN included): no flag on any h.
  static T square_of(vec3<T> h) {
    const bool bounded = max_abs_bits(h) < magnitude_bits(T(1));
    const auto part = [&](T c) { return zero_unless(bounded & !magnitude_below(c, negligible), c); };
    const vec3<T> kept(part(h.x), part(h.y), part(h.z));
    return zero_below_rounding(glm::dot(kept, kept));
  }
  // Whether h is short: |h_i| < 1 each and |h|² < max_square (compared as bits: no flag).
  static bool short_step(vec3<T> h, T h2) {
    return (max_abs_bits(h) < magnitude_bits(T(1))) & magnitude_below(h2, max_square);
  }
  static quat<T> series(vec3<T> h, T h2) {
    return make_quat(h * sinc_of_square<T, series::reach::eighth_turn>(h2), cos_of_square<T, series::reach::eighth_turn>(h2));
  }
  static quat<T> apply(vec3<T> h) {
    const T h2 = square_of(h);
    return short_step(h, h2) ? series(h, h2) : exp_pure(h);
  }
  // Both formulas on placeholders that raise no flag (0 for the one not taken), selected.
  static quat<T> mixed(vec3<T> h) {
    const T h2 = square_of(h);
    const bool on = short_step(h, h2);
    const vec3<T> off(zero_unless(!on, h.x), zero_unless(!on, h.y), zero_unless(!on, h.z));
    return select(on, series(h, zero_unless(on, h2)), exp_pure(off));
  }
};

// The n states after each of n exact steps from q0, world frame: the sequential
// recurrence states[i] = exp([h_i, 0]) ⊗ states[i − 1], h_i = omega[i] dt[i] / 2, with
// the factor of path_factor (integrate's step to rounding). loops/path.hpp computes
// many paths at once, each the same way bit for bit; this is its exact loop.
template <class T, bool body>
inline void integrate_path_in(quat<T> q0, sequence<vec3<T>> omega, sequence<T> dt, sequence_out<quat<T>> states) {
  quat<T> q = q0;
  for (std::ptrdiff_t i = 0; i < states.size(); ++i) {
    const quat<T> e = path_factor<T>::apply(omega[i] * (T(0.5) * dt[i]));
    q = body ? q * e : e * q;
    states.set(i, q);
  }
}

template <class T>
inline void integrate_path(quat<T> q0, sequence<vec3<T>> omega, sequence<T> dt, sequence_out<quat<T>> states) {
  integrate_path_in<T, false>(q0, omega, dt, states);
}

// The same in the body frame: states[i] = states[i − 1] ⊗ exp([h_i, 0]).
template <class T>
inline void integrate_path_body(quat<T> q0, sequence<vec3<T>> omega, sequence<T> dt, sequence_out<quat<T>> states) {
  integrate_path_in<T, true>(q0, omega, dt, states);
}

// ------------------------------------------------- rotations from directions

// A unit vector perpendicular to the unit vector a: a × e for the coordinate axis e
// least aligned with a, so |a × e| >= sqrt(2/3).
template <class T> inline vec3<T> any_perpendicular(vec3<T> a) {
  const vec3<T> m(std::fabs(a.x), std::fabs(a.y), std::fabs(a.z));
  // Quiet comparisons and selects (NaN raises no flag, the loop stays vectorised); the
  // patched length keeps a zero a (a result not used) from dividing by zero.
  const vec3<T> e = select(less_equal(m.x, m.y) & less_equal(m.x, m.z), vec3<T>(1, 0, 0),
                           select(less_equal(m.y, m.z), vec3<T>(0, 1, 0), vec3<T>(0, 0, 1)));
  const vec3<T> c = glm::cross(a, e);
  return c * (T(1) / std::sqrt(patched(glm::dot(c, c))));
}

// The shortest-arc rotation turning u's direction into v's, unit with w >= 0.
// With a, b the unit directions and h the unit bisector of the angle θ between them,
// q = h a⁻¹ = [a × h, a·h]: the turn by twice the angle from a to h, about a × h.
// Within 90° h = (a + b) / |a + b|. Beyond, a + b is short and its rounding matters, so
// h keeps only the part of a + b orthogonal to a − b (exactly orthogonal in exact
// arithmetic, as |a| = |b|).
// Within about sqrt(eps) of opposite (|a + b| < 2^-26, float32 2^-12) that part can be
// mostly rounding too: a + b is then chiefly the rounding of |a| − |b|, along a, and
// what is left after removing it is too short to be orthogonal to a − b to rounding.
// There the rotation comes from n = a × (a + b) = a × b instead, which does not see the
// part of a + b along a: with |n| = sin θ and |a − b| = 2 sin(θ/2),
//   [n |a − b|², 2 |n|²] = 8 sin²(θ/2) cos(θ/2) [n̂ sin(θ/2), cos(θ/2)],
// so w comes from the part of b perpendicular to a, not from |a + b|. The computed
// c = a × (a + b) rounds relative to |a + b|, which may be far longer than n, so
// n = c − a (a·c) makes it orthogonal to a to its own rounding; then R(q) a lands on b
// within a few eps however close to opposite (the axis errs by eps / sin θ within the
// plane orthogonal to a, which moves the image by eps). When n is 0 (opposite to
// rounding) the half turn is about any_perpendicular(a). A zero vector gives the
// identity. The case costs about 30 flops (a cross product, two dot products, a
// projection, the scaling) and two selects per pair, computed in every lane.
template <class T> inline quat<T> from_two_vectors(vec3<T> u, vec3<T> v) {
  constexpr T near_opposite = T(std::is_same_v<T, float> ? 0x1p-12 : 0x1p-26);
  // Every case is computed and the right one selected (branches would keep the loop
  // scalar on AVX2); divisors are patched where a case not taken would divide by zero.
  const bool nan = any_nan(u) | any_nan(v);
  const bool zero = (max_abs_bits(u) == 0) | (max_abs_bits(v) == 0);
  const vec3<T> a = unit_direction(u), b = unit_direction(v);
  const vec3<T> s = a + b, d = a - b;
  const T dd = glm::dot(d, d);
  const T ls = std::sqrt(glm::dot(s, s)), ld = std::sqrt(dd);
  const vec3<T> sp = s - d * (glm::dot(s, d) / patched(dd));
  const T lsp = std::sqrt(glm::dot(sp, sp));
  const vec3<T> perpendicular = any_perpendicular(a);
  const vec3<T> beyond = select(magnitude_bits(lsp) != 0, sp / patched(lsp), perpendicular);
  const vec3<T> h = select(less_equal(ld, ls), s / patched(ls), beyond);
  const vec3<T> c = glm::cross(a, s);
  const vec3<T> n = c - a * glm::dot(a, c);
  const quat<T> opposite = make_quat(select(max_abs_bits(n) != 0, n, perpendicular) * dd, T(2) * glm::dot(n, n));
  // (the identity stands in before normalizing when a vector is zero: a is 0 there)
  const quat<T> q = select(less(ls, near_opposite), opposite, make_quat(glm::cross(a, h), glm::dot(a, h)));
  return select(nan, nan_quat<T>(), nonnegative_w(normalize(select(zero, identity_quat<T>(), q))));
}

// The reference text's arcball rotation q = u2 u1⁻¹ = [u1 × u2, u1·u2] on the unit
// directions of u1 and u2: the turn by *twice* the arc from u1 to u2 (Shoemake's
// choice, so that dragging across the ball turns the object a full turn). Unit by
// construction (|u1 × u2|² + (u1·u2)² = 1); w is negative past a quarter circle. A
// zero vector gives the identity.
template <class T> inline quat<T> arcball(vec3<T> u1, vec3<T> u2) {
  const vec3<T> a = unit_direction(u1), b = unit_direction(u2);  // selects, not branches: see select
  return select((max_abs_bits(u1) == 0) | (max_abs_bits(u2) == 0), identity_quat<T>(),
                make_quat(glm::cross(a, b), glm::dot(a, b)));
}

// Shoemake's map of a point of the unit disk to the unit sphere's front hemisphere,
// (x, y, sqrt(1 − x² − y²)); points outside the disk go to the rim, (x, y, 0) / r.
// A coordinate beyond 1 is outside without squaring it (x² could overflow).
template <class T> inline vec3<T> arcball_point(vec2<T> xy) {
  // Both cases computed and one selected, comparisons on the bits (quiet, vectorised).
  // The rim's radius is the length of xy rescaled by a power of two (no overflow or
  // underflow), as safe_length; NaN stays inside the disk, as NaN in z.
  const auto bits_x = magnitude_bits(xy.x), bits_y = magnitude_bits(xy.y);
  const auto bits = bits_x > bits_y ? bits_x : bits_y;
  const bool far = (less(T(1), std::fabs(xy.x)) & !std::isnan(xy.x)) | (less(T(1), std::fabs(xy.y)) & !std::isnan(xy.y));
  const T near_x = select(far, T(0), xy.x), near_y = select(far, T(0), xy.y);  // squares that cannot overflow
  const T r2 = select(far, T(2), near_x * near_x + near_y * near_y);
  const bool outside = less(T(1), r2) & !std::isnan(r2);
  const T sx = xy.x * unit_scale_of_bits<T>(bits), sy = xy.y * unit_scale_of_bits<T>(bits);
  const T r = std::sqrt(sx * sx + sy * sy) * inverse_unit_scale_of_bits<T>(bits);
  const vec3<T> rim(xy.x / patched(r), xy.y / patched(r), T(0));
  return select(outside, rim, vec3<T>(xy.x, xy.y, std::sqrt(select(outside, T(0), T(1) - r2))));
}

// q = swing ⊗ twist with twist a rotation about `axis` and swing about an axis
// perpendicular to it (the constrained-joint case: a wheel's spin on its axle is the
// twist). For q = [v, w] normalized and n the unit axis, twist = [(v·n) n, w] / its
// length and swing = q ⊗ twist*; then swing has w = (w² + (v·n)²) / |raw| >= 0 and
// twist keeps q's sign. A zero axis is n = 0, raw = [0, w]: twist = [0, 0, 0, ±1]
// exactly, with the sign bit of q's w, and swing = ±q with w >= 0. When (v·n, w) = 0
// for a non-zero axis (a half turn about an axis perpendicular to n) there is no
// twist: twist = identity, swing = q (whose w is 0).
template <class T> inline std::tuple<quat<T>, quat<T>> swing_twist(quat<T> q, vec3<T> axis) {
  q = normalize(q);
  const vec3<T> n = unit_direction(axis);
  const quat<T> raw = make_quat(n * glm::dot(vector_part(q), n), q.w);
  // Selects, not early returns (a branch leaves the loop scalar on AVX2); the identity
  // stands in for a zero raw before normalizing, which would divide by zero.
  const bool no_axis = max_abs_bits(axis) == 0, zero_raw = max_abs_bits(raw) == 0;
  const bool none = !no_axis & zero_raw;
  // ±1 rather than normalize's w / |w| (within 3 ulp); NaN for a NaN q.
  const quat<T> sign_of_w = make_quat(T(0), T(0), T(0), std::copysign(T(1), q.w) + (q.w - q.w));
  // normalize, not raw / |raw|: near the half turn raw is tiny and its sum of squares
  // would underflow (a float32 twist off unit length by 1e-5).
  const quat<T> twist = select(no_axis, sign_of_w, normalize(select(zero_raw, identity_quat<T>(), raw)));
  return {select(none, q, q * conjugate(twist)), twist};
}

// The statistics of rotations below compute in double whatever T is: the sums over n
// items would lose float32 digits, and a 4×4 or 3×3 solve (solvers.hpp) is cheap next
// to the pass over the data. Their result is rounded to T once, here.
template <class T> inline quat<T> from_double(const quat<double>& q) {
  return make_quat(T(q.x), T(q.y), T(q.z), T(q.w));
}

// --------------------------------------------------- statistics of rotations

// The chordal L2 mean (Markley, Cheng, Crassidis & Oshman 2007, "Averaging
// Quaternions"): the unit eigenvector of the largest eigenvalue of M = Σ wᵢ q̂ᵢ q̂ᵢᵀ
// over the normalized qᵢ, which minimizes Σ wᵢ ‖R(q) − R(qᵢ)‖²_F. M is the same for
// ±qᵢ, so the mean is blind to each sign. Unit with w >= 0; zero weights skip their
// item; no items (or all weights zero) give NaN.
// The power of two that brings the largest |weight| into [1, 4): weights scaled by it
// (exactly) keep their ratios, and sums of products with them neither overflow nor
// underflow.
template <class T> inline double weight_scale_of(sequence<T> weights) {
  typename float_bits<T>::uint weight_bits = 0;
  for (std::ptrdiff_t i = 0; i < weights.size(); ++i) {
    const auto bits = magnitude_bits(weights[i]);
    weight_bits = bits > weight_bits ? bits : weight_bits;
  }
  return unit_scale_of_bits<T>(weight_bits);
}

template <class T> inline quat<T> mean(sequence<quat<T>> q, sequence<T> weights) {
  // The mean depends on the weights' ratios only: scaled, M's sums neither overflow
  // nor underflow.
  const double weight_scale = weight_scale_of(weights);
  double m[4][4] = {};
  for (std::ptrdiff_t i = 0; i < q.size(); ++i) {
    const double w = double(weights[i]) * weight_scale;
    if (w == 0) continue;
    const quat<T> qi = q[i];
    const quat<double> u = normalize(make_quat<double>(qi.x, qi.y, qi.z, qi.w));
    const double c[4] = {u.x, u.y, u.z, u.w};
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) m[r][k] += w * c[r] * c[k];
  }
  const double trace = m[0][0] + m[1][1] + m[2][2] + m[3][3];
  if (trace == 0 || !std::isfinite(trace)) return nan_quat<T>();
  const glm::dvec4 e = top_eigenvector(m);
  return from_double<T>(nonnegative_w(normalize(make_quat(e.x, e.y, e.z, e.w))));
}

// The scaling of a Wahba problem: a, b and the finite weights each scaled by one power
// of two, their largest component into [1, 4) (exact; the rotation depends on directions
// and ratios of weights only), so that sums over the pairs neither overflow nor underflow
// on any float; and the pair with an infinite weight, if there is one.
struct wahba_scales {
  double a, b, w;
  std::ptrdiff_t infinite_count = 0, infinite = -1;
};

template <class T>
inline wahba_scales wahba_scales_of(sequence<vec3<T>> a, sequence<vec3<T>> b, sequence<T> weights) {
  using U = typename float_bits<T>::uint;
  U a_bits = 0, b_bits = 0, w_bits = 0;
  const auto larger = [](U x, U y) { return x > y ? x : y; };
  wahba_scales s{};
  for (std::ptrdiff_t i = 0; i < a.size(); ++i) {
    a_bits = larger(a_bits, max_abs_bits(a[i]));
    b_bits = larger(b_bits, max_abs_bits(b[i]));
    const T w = weights[i];
    if (w == std::numeric_limits<T>::infinity()) {
      s.infinite = s.infinite_count++ ? s.infinite : i;
    } else {
      w_bits = larger(w_bits, magnitude_bits(w));
    }
  }
  s.a = unit_scale_of_bits<T>(a_bits), s.b = unit_scale_of_bits<T>(b_bits), s.w = unit_scale_of_bits<T>(w_bits);
  return s;
}

// Wahba's problem with pair p a constraint (its weight infinite): the shortest arc q₀
// turning b_p onto a_p exactly (from_two_vectors), then the turn φ about â_p that best
// aligns the other pairs: with cᵢ = R(q₀) bᵢ, the loss restricted to turns about â_p is
// least at φ = atan2(Σ wᵢ (cᵢ × aᵢ)·â_p, Σ wᵢ (cᵢ·aᵢ − (cᵢ·â_p)(aᵢ·â_p))) (the plane
// normal to â_p, where the turn is a 2-D rotation); q = exp(φ â_p / 2) ⊗ q₀. For one
// secondary pair this is the "align-constrain" solution. A zero primary vector has no
// direction to hold: NaN. In double, as align_vectors_double.
template <class T>
inline quat<double> align_vectors_constrained(sequence<vec3<T>> a, sequence<vec3<T>> b, sequence<T> weights,
                                              const wahba_scales& s) {
  using dvec3 = vec3<double>;
  const auto widen = [](vec3<T> v, double scale) { return dvec3(v.x, v.y, v.z) * scale; };
  const std::ptrdiff_t p = s.infinite;
  const dvec3 ap = widen(a[p], s.a), bp = widen(b[p], s.b);
  if (max_abs_bits(ap) == 0 || max_abs_bits(bp) == 0) return nan_quat<double>();
  const quat<double> q0 = from_two_vectors(bp, ap);
  const mat3<double> r = to_matrix(q0);
  const dvec3 u = unit_direction(ap);
  double sin_sum = 0, cos_sum = 0;
  for (std::ptrdiff_t i = 0; i < a.size(); ++i) {
    if (i == p) continue;
    const double w = double(weights[i]) * s.w;
    if (w == 0) continue;
    const dvec3 ai = widen(a[i], s.a), ci = r * widen(b[i], s.b);
    sin_sum += w * glm::dot(glm::cross(ci, ai), u);
    cos_sum += w * (glm::dot(ci, ai) - glm::dot(ci, u) * glm::dot(ai, u));
  }
  return normalize(exp_pure(u * (0.5 * std::atan2(sin_sum, cos_sum))) * q0);
}

// The rotation q minimizing Σ wᵢ |aᵢ − rotate(q, bᵢ)|² (Wahba's problem), unit with
// w >= 0. One pair is from_two_vectors(b, a); no pairs, or no weight, give NaN. One
// infinite weight makes its pair a constraint (align_vectors_constrained); more than
// one gives NaN.
//
// Two stages, both in double:
// 1. Davenport's q-method: the top eigenvector of K = [[S − σI, z], [zᵀ, σ]] built
//    from B = Σ wᵢ aᵢ bᵢᵀ (S = B + Bᵀ, σ = tr B, z = Σ wᵢ bᵢ × aᵢ), the global optimum
//    up to rounding. Rounding in B is relative to the largest weight, so with weights
//    spanning 10¹⁰ the turn about a heavily weighted direction, fixed by the light
//    pairs alone, is off by up to ~1e-4 rad (an SVD of B, SciPy's method, loses the
//    same digits).
// 2. Newton steps on the rotation, R ← exp([δ]×) R, on the unit directions with
//    weights wᵢ|aᵢ||bᵢ|: gradient τ = Σ w b̂'ᵢ × (âᵢ − b̂'ᵢ) with b̂' = R b̂, Hessian
//    H = Σ w ((â·b̂') I − (â b̂'ᵀ + b̂' âᵀ) / 2), δ = H⁻¹ τ. Each term of τ is formed
//    from the small difference â − b̂', so a heavy pair that is already aligned
//    contributes no rounding to the light pairs' turn: the result is accurate to
//    ~1e-15 rad (quadratic convergence: 1–2 passes over the pairs, up to 5 with
//    weights spanning 10¹⁰). Degenerate problems (all pairs parallel: H singular)
//    keep stage 1's answer, one of the equally good rotations.
// align_vectors_double is the solution in double, before its sign is chosen, for the
// problem scaled by s (wahba_scales_of); align_vectors rounds it to T.
template <class T>
inline quat<double> align_vectors_double(sequence<vec3<T>> a, sequence<vec3<T>> b, sequence<T> weights,
                                         const wahba_scales& s) {
  const std::ptrdiff_t n = a.size();
  if (n == 0 || s.infinite_count > 1) return nan_quat<double>();
  if (n == 1) {
    const quat<T> q = from_two_vectors(b[0], a[0]);
    return make_quat<double>(q.x, q.y, q.z, q.w);
  }
  if (s.infinite_count == 1) return align_vectors_constrained(a, b, weights, s);
  using dvec3 = vec3<double>;
  const double a_scale = s.a, b_scale = s.b, w_scale = s.w;
  auto weight = [&](std::ptrdiff_t i) { return double(weights[i]) * w_scale; };
  auto widen_a = [&](std::ptrdiff_t i) { const vec3<T> v = a[i]; return dvec3(v.x, v.y, v.z) * a_scale; };
  auto widen_b = [&](std::ptrdiff_t i) { const vec3<T> v = b[i]; return dvec3(v.x, v.y, v.z) * b_scale; };

  double bm[3][3] = {}, scale = 0;  // B = Σ w a bᵀ, and Σ w |a| |b| for thresholds
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double w = weight(i);
    if (w == 0) continue;
    const dvec3 ai = widen_a(i), bi = widen_b(i);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) bm[r][c] += w * ai[r] * bi[c];
    scale += w * safe_length(ai) * safe_length(bi);
  }
  if (scale == 0 || !std::isfinite(scale)) return nan_quat<double>();

  double k[4][4];
  davenport_matrix(bm, k);
  const glm::dvec4 e = top_eigenvector(k);
  quat<double> q = normalize(make_quat(e.x, e.y, e.z, e.w));

  for (int step = 0; step < 12; ++step) {
    const mat3<double> r = to_matrix(q);
    double tau[3] = {0, 0, 0}, h[3][3] = {};
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const dvec3 ai = widen_a(i), bi = widen_b(i);
      const double la = safe_length(ai), lb = safe_length(bi);
      const double w = weight(i) * la * lb;
      if (w == 0) continue;
      const dvec3 ah = unit_direction(ai), bh = r * unit_direction(bi);
      const dvec3 g = glm::cross(bh, ah - bh) * w;
      const double c = glm::dot(ah, bh);
      for (int j = 0; j < 3; ++j) {
        tau[j] += g[j];
        for (int l = 0; l < 3; ++l) h[j][l] += w * ((j == l ? c : 0) - 0.5 * (ah[j] * bh[l] + bh[j] * ah[l]));
      }
    }
    double delta[3];
    if (!solve_positive_definite(h, tau, 1e-14 * scale, delta)) break;
    const dvec3 d(delta[0], delta[1], delta[2]);
    const double size = std::sqrt(glm::dot(d, d));
    // Stage 1 is within ~1e-4 rad of the optimum; a larger step is not a refinement.
    if (!(size < 0.1)) break;
    q = normalize(exp_pure(d * 0.5) * q);
    // What remains after a step of size s is ~s² (Newton), or ~1e-3 s where rounding in
    // H slows the heavy-weight cases: below 1e-12 rad another pass gains nothing.
    if (size < 1e-12) break;
  }
  return q;
}

template <class T> inline quat<T> align_vectors(sequence<vec3<T>> a, sequence<vec3<T>> b, sequence<T> weights) {
  const quat<double> q = align_vectors_double(a, b, weights, wahba_scales_of(a, b, weights));
  // (n = 1: from_two_vectors's own result, w >= 0 already, widened and rounded back exactly)
  return from_double<T>(nonnegative_w(q));
}

// The inverse of a symmetric 3×3 matrix by its cofactors (h symmetric: the adjugate is
// too); all +inf for a singular h (no division by zero, no flag), NaN for a NaN one.
inline mat3<double> inverse_symmetric(const double h[3][3]) {
  const double c00 = h[1][1] * h[2][2] - h[1][2] * h[2][1], c01 = h[1][2] * h[2][0] - h[1][0] * h[2][2],
               c02 = h[1][0] * h[2][1] - h[1][1] * h[2][0];
  const double c11 = h[0][0] * h[2][2] - h[0][2] * h[2][0], c12 = h[0][2] * h[1][0] - h[0][0] * h[1][2],
               c22 = h[0][0] * h[1][1] - h[0][1] * h[1][0];
  const double det = h[0][0] * c00 + h[0][1] * c01 + h[0][2] * c02;
  const glm::dvec3 inf(std::numeric_limits<double>::infinity());
  if (det == 0) return mat3<double>(inf, inf, inf);
  return mat3<double>(c00, c01, c02, c01, c11, c12, c02, c12, c22) * (1 / det);
}

// align_vectors and its sensitivity matrix (Markley & Crassidis, "Fundamentals of
// Spacecraft Attitude Determination and Control", 2014, §5.5: the covariance of the
// attitude error for measurement errors small against the vectors, up to the variance
// factor): mean(w) H⁻¹ with H = Σ wᵢ ((aᵢ·R bᵢ) I − sym(aᵢ (R bᵢ)ᵀ)) at the optimum, the
// Hessian of the loss in a rotation vector of frame A. With B Rᵀ = U S Uᵀ (S the singular
// values of B = Σ w a bᵀ, the last signed by det) it is mean(w) U diag(1 / (s₂ + s₃),
// 1 / (s₃ + s₁), 1 / (s₁ + s₂)) Uᵀ, SciPy's (κ I + B Bᵀ) mean(w) / ζ. Formed on the scaled
// problem and scaled back. NaN where it has no meaning (an infinite weight, no pairs or
// no weight, a NaN input); all +inf where H is singular (one pair, all pairs parallel).
template <class T>
inline std::tuple<quat<T>, mat3<T>> align_vectors_sensitivity(sequence<vec3<T>> a, sequence<vec3<T>> b,
                                                              sequence<T> weights) {
  using dvec3 = vec3<double>;
  const wahba_scales s = wahba_scales_of(a, b, weights);
  const quat<double> q = align_vectors_double(a, b, weights, s);
  const std::ptrdiff_t n = a.size();
  if (n == 0 || s.infinite_count > 0 || any_nan(q)) {
    const vec3<T> nan(std::numeric_limits<T>::quiet_NaN());
    return {from_double<T>(nonnegative_w(q)), mat3<T>(nan, nan, nan)};
  }
  const mat3<double> r = to_matrix(q);
  double h[3][3] = {}, weight_sum = 0;
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double w = double(weights[i]) * s.w;
    weight_sum += w;
    if (w == 0) continue;
    const vec3<T> av = a[i], bv = b[i];
    const dvec3 ai = dvec3(av.x, av.y, av.z) * s.a, ci = r * (dvec3(bv.x, bv.y, bv.z) * s.b);
    const double c = glm::dot(ai, ci);
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) h[j][l] += w * ((j == l ? c : 0) - 0.5 * (ai[j] * ci[l] + ci[j] * ai[l]));
  }
  const mat3<double> sensitivity = inverse_symmetric(h) * ((weight_sum / double(n)) * s.a * s.b);
  return {from_double<T>(nonnegative_w(q)), mat3<T>(sensitivity)};
}

}  // namespace quatkit
