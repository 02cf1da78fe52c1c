// Keyframe tracks with derivatives: the cubic rotation spline (a cubic in rotation
// vectors per segment, continuous angular rate and acceleration at the keys, as SciPy's
// RotationSpline defines it), and the angular rate and acceleration of the Slerp, Nlerp
// and Squad tracks (quatkit/interpolate.hpp).
//
// Rates and accelerations are body-frame vectors: ω = 2 vec(q⁻¹ ⊗ dq/dt), and the
// acceleration is dω/dt of those body components.
//
// A segment i of the spline, τ = t − times[i] in [0, h], h = times[i + 1] − times[i]:
//   q(t) = key_i ⊗ exp(θ(τ) / 2),  θ(τ) = c1 τ + c2 τ² + c3 τ³  (a rotation vector),
// so θ(0) = 0 and θ(h) = r_i = rotvec(key_i⁻¹ ⊗ key_{i+1}) (the shorter arc). The body
// rate and acceleration of exp(θ / 2) are
//   ω = T(θ) θ',  α = T(θ) θ'' + N(θ, θ'),
//   T(θ) v = v − k1 θ × v + k2 θ × (θ × v),    k1 = (1 − cos x) / x², k2 = (x − sin x) / x³,
//   N(θ, v) = (θ·v)(n1 θ × v + n2 θ × (θ × v)) + k2 v × (θ × v),
//   n1 = (2(1 − cos x) − x sin x) / x⁴,  n2 = (3 sin x − x cos x − 2x) / x⁵,  x = |θ|,
// (N is the derivative of T(θ(t)) applied to θ': n1 = −k1'(x) / x, n2 = k2'(x) / x),
// and T's inverse is A(θ) v = v + θ × v / 2 + kA θ × (θ × v), kA = (1 − (x/2) cot(x/2)) / x².
//
// The spline's unknowns are the rates ω_j at the keys. Each segment is the cubic Hermite
// of θ(0) = 0, θ'(0) = ω_i, θ(h) = r_i, θ'(h) = A(r_i) ω_{i+1}, which makes the rotation and
// the rate continuous. The acceleration is continuous at an inner key j when the end of
// segment j − 1 (h, r: T(r) θ''(h) + N(r, θ'(h))) meets the start of segment j
// (h', r': θ''(0), as T(0) = I and N(0, ·) = 0). With θ''(h) = (−6r + 2hω_{j−1} + 4hA(r)ω_j) / h²,
// θ''(0) = (6r' − 4h'ω_j − 2h'A(r')ω_{j+1}) / h'² and T(r) r = r, that is
//   F_j = 2T(r) ω_{j−1} / h + 4(1/h + 1/h') ω_j + 2A(r') ω_{j+1} / h' + N(r, A(r) ω_j)
//         − 6r / h² − 6r' / h'² = 0,
// block tridiagonal in 3 × 3 blocks and nonlinear through N alone. The end rates are
// SciPy's: ω_0 = r_0 / h_0 and ω_{n−1} = r_{n−2} / h_{n−2}. Newton's method solves it from
// ω = 0 (its first step is the linear solution): N at key j depends on ω_j alone, so the
// Jacobian is the same block tridiagonal with ∂N/∂ω_j added to the diagonal, one block
// Thomas solve per step, O(n). It stops when a step changes no rate by more than a few
// rounding errors of the largest, or where the rounding floors the steps above that.
//
// Everything is computed in double and the results rounded to T.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/common.hpp>
#include <glm/matrix.hpp>

#include "quatkit/algebra.hpp"
#include "quatkit/convert.hpp"
#include "quatkit/sequence_view.hpp"
#include "quatkit/track_search.hpp"

namespace quatkit {

namespace spline_detail {

using dvec = vec3<double>;
using dquat = quat<double>;
using dmat = mat3<double>;

// Below this angle the coefficients come from their Taylor series (to x⁶; the next terms
// are below 1e-16 relative there), above it from the closed forms, whose cancellation
// costs at most eps / x⁴ relative there and is weighted by x² or x³ where it is used.
constexpr double series_below = 0.0625;

struct coefficients {
  double k1, k2, n1, n2;
};

// k1, k2 (T and the last term of N), n1, n2 (N) at x = |θ|.
inline coefficients rate_coefficients(double x) {
  const double x2 = x * x;
  if (std::isless(x, series_below)) {  // (quiet comparisons: NaN raises no flag)
    return {0.5 - x2 / 24 + x2 * x2 / 720 - x2 * x2 * x2 / 40320,
            1.0 / 6 - x2 / 120 + x2 * x2 / 5040 - x2 * x2 * x2 / 362880,
            1.0 / 12 - x2 / 180 + x2 * x2 / 6720 - x2 * x2 * x2 / 453600,
            -1.0 / 60 + x2 / 1260 - x2 * x2 / 60480 + x2 * x2 * x2 / 4989600};
  }
  const double s = std::sin(x), c = std::cos(x), x4 = x2 * x2;
  return {(1 - c) / x2, (x - s) / (x2 * x), (2 * (1 - c) - x * s) / x4, (3 * s - x * c - 2 * x) / (x4 * x)};
}

// kA of A(θ) = T(θ)⁻¹ at x = |θ| < 2π.
inline double inverse_coefficient(double x) {
  const double x2 = x * x;
  if (std::isless(x, series_below)) return 1.0 / 12 + x2 / 720 + x2 * x2 / 30240 + x2 * x2 * x2 / 1209600;
  return (1 - 0.5 * x / std::tan(0.5 * x)) / x2;
}

inline dvec rate_of(dvec theta, dvec v) {  // T(θ) v
  const coefficients k = rate_coefficients(glm::length(theta));
  const dvec c = glm::cross(theta, v);
  return v - k.k1 * c + k.k2 * glm::cross(theta, c);
}

inline dvec nonlinear_term(dvec theta, dvec v) {  // N(θ, v)
  const coefficients k = rate_coefficients(glm::length(theta));
  const dvec c = glm::cross(theta, v);
  return glm::dot(theta, v) * (k.n1 * c + k.n2 * glm::cross(theta, c)) + k.k2 * glm::cross(v, c);
}

// [v]×, the matrix of v × ·  (glm matrices are column-major: m[column][row]).
inline dmat skew(dvec v) { return dmat(0, v.z, -v.y, -v.z, 0, v.x, v.y, -v.x, 0); }

inline dmat rate_matrix(dvec theta) {  // T(θ)
  const coefficients k = rate_coefficients(glm::length(theta));
  const dmat s = skew(theta);
  return dmat(1.0) - k.k1 * s + k.k2 * (s * s);
}

inline dmat inverse_rate_matrix(dvec theta) {  // A(θ)
  const dmat s = skew(theta);
  return dmat(1.0) + 0.5 * s + inverse_coefficient(glm::length(theta)) * (s * s);
}

// ∂N(θ, v)/∂v: N = (θ·v) P v + k2 v × (θ × v) with P = n1 [θ]× + n2 [θ]×², so
// ∂N/∂v = (P v) θᵀ + (θ·v) P + k2 ([v]× [θ]× − [θ × v]×).
inline dmat nonlinear_jacobian(dvec theta, dvec v) {
  const coefficients k = rate_coefficients(glm::length(theta));
  const dmat s = skew(theta), p = k.n1 * s + k.n2 * (s * s);
  return glm::outerProduct(p * v, theta) + glm::dot(theta, v) * p + k.k2 * (skew(v) * s - skew(glm::cross(theta, v)));
}

// exp(θ / 2) = [θ̂ sin(x/2), cos(x/2)], with no sign change past x = 2π (an extrapolated
// cubic keeps turning continuously).
inline dquat half_exp(dvec theta) {
  const double x = glm::length(theta), x2 = x * x;
  const double s = std::isless(x, series_below) ? 0.5 - x2 / 48 + x2 * x2 / 3840 - x2 * x2 * x2 / 645120 : std::sin(0.5 * x) / x;
  return make_quat(theta * s, std::cos(0.5 * x));
}

template <class T> inline dquat unit_key(const sequence<quat<T>>& keys, std::ptrdiff_t i) {
  const quat<T> k = keys[i];
  return quatkit::normalize(make_quat<double>(k.x, k.y, k.z, k.w));  // (quiet on NaN, unlike glm's)
}

template <class T> inline vec3<T> rounded(dvec v) { return vec3<T>(T(v.x), T(v.y), T(v.z)); }
template <class T> inline quat<T> rounded(dquat q) { return make_quat<T>(T(q.x), T(q.y), T(q.z), T(q.w)); }

// The segment a spline query evaluates, for n >= 2: the i with times[i] <= t < times[i + 1],
// the first segment before the track and the last one from its last time on (the end
// cubics continue).
template <class T> inline std::ptrdiff_t spline_segment(const sequence<T>& times, T t) {
  const std::ptrdiff_t n = times.size();
  if (!std::isgreater(t, times[0])) return 0;
  if (!std::isless(t, times[n - 1])) return n - 2;
  return find_segment(times, t);
}

// The segment a held track's derivative takes at t, for n >= 2: the i with
// times[i] <= t < times[i + 1], or −1 outside [times[0], times[n − 1]) (the end keys hold:
// no motion). A query at a key time takes the segment that starts there, as the rotation's
// search does (track_search.hpp); the last key time holds.
template <class T> inline std::ptrdiff_t held_segment(const sequence<T>& times, T t) {
  const std::ptrdiff_t n = times.size();
  if (std::isless(t, times[0]) || !std::isless(t, times[n - 1])) return -1;
  if (!std::isgreater(t, times[0])) return 0;
  return find_segment(times, t);
}

// Where t falls on a held track (n >= 2, t not NaN): its segment i (held_segment, −1
// where an end key holds), the segment's length h and u = (t − times[i]) / h, in double.
struct held_point {
  std::ptrdiff_t i;
  double h, u;
};
template <class T> inline held_point held_point_of(const sequence<T>& times, T t) {
  const std::ptrdiff_t i = held_segment(times, t);
  if (i < 0) return {i, 0.0, 0.0};
  const double t0 = double(times[i]), h = double(times[i + 1]) - t0;
  return {i, h, (double(t) - t0) / h};
}

template <class T> inline vec3<T> nan_or_zero(bool nan) { return nan ? nan_vec3<T>() : vec3<T>(T(0)); }

// The unflipped logarithm of a unit quaternion: v̂ atan2(|v|, w), |·| in [0, π] (the arc
// from the identity to q as given, Shoemake's slerp*).
inline dvec log_unflipped(dquat q) {
  const dvec v = vector_part(q);
  const double s = glm::length(v);
  return std::isgreater(s, 0.0) ? v * (std::atan2(s, q.w) / s) : v / q.w;
}

}  // namespace spline_detail

namespace spline_detail {
template <class T>
inline void fill_rows(vec3<T> value, sequence_out<vec3<T>>& c1, sequence_out<vec3<T>>& c2, sequence_out<vec3<T>>& c3,
                      std::ptrdiff_t n) {
  for (std::ptrdiff_t i = 0; i < n; ++i) c1.set(i, value), c2.set(i, value), c3.set(i, value);
}
}  // namespace spline_detail

// The spline's cubic coefficients per segment (rows 0 .. n − 2; row n − 1 is zero) from
// times (strictly increasing, finite: the façade checks) and keys; returns the number of
// Newton steps taken, −1 (with NaN coefficients) when they did not converge within
// max_steps, NaN (with NaN coefficients) when a key is NaN or zero. n = 2 is a constant-rate segment; n < 2 gives
// zeros.
template <class T>
inline T spline_coefficients(sequence<T> times, sequence<quat<T>> keys, sequence_out<vec3<T>> c1,
                             sequence_out<vec3<T>> c2, sequence_out<vec3<T>> c3) {
  using namespace spline_detail;
  constexpr int max_steps = 64;
  constexpr double tolerance = 64 * std::numeric_limits<double>::epsilon(), floor = 1e-9;
  const std::ptrdiff_t n = times.size();
  if (n < 2) {
    fill_rows(vec3<T>(T(0)), c1, c2, c3, n);
    return T(0);
  }
  c1.set(n - 1, vec3<T>(T(0))), c2.set(n - 1, vec3<T>(T(0))), c3.set(n - 1, vec3<T>(T(0)));

  const std::ptrdiff_t segments = n - 1;
  std::vector<double> h(segments);
  std::vector<dvec> r(segments), omega(n, dvec(0.0));
  std::vector<dmat> t_of(segments), a_of(segments);
  bool nan = false;
  dquat previous = unit_key(keys, 0);
  for (std::ptrdiff_t i = 0; i < segments; ++i) {
    const dquat next = unit_key(keys, i + 1);
    h[i] = double(times[i + 1]) - double(times[i]);
    r[i] = to_rotvec(glm::conjugate(previous) * next);
    nan = nan || any_nan(r[i]) || any_nan(next);
    t_of[i] = rate_matrix(r[i]), a_of[i] = inverse_rate_matrix(r[i]);
    previous = next;
  }
  omega[0] = r[0] / h[0], omega[n - 1] = r[segments - 1] / h[segments - 1];

  int steps = 0;
  if (!nan && n >= 3) {
    // Unknowns ω_1 .. ω_{n−2}; the forward sweep keeps G_j = D'_j⁻¹ U_j and z_j = D'_j⁻¹ y_j
    // (D' the eliminated diagonal, U the block above it, y the eliminated residual).
    const std::ptrdiff_t m = n - 2;
    std::vector<dmat> g(m);
    std::vector<dvec> z(m), rhs(m);
    for (std::ptrdiff_t j = 1; j <= m; ++j) {
      const double hl = h[j - 1], hr = h[j];
      rhs[j - 1] = 6.0 * r[j - 1] / (hl * hl) + 6.0 * r[j] / (hr * hr);
    }
    bool converged = false;
    double previous_step = std::numeric_limits<double>::infinity();
    while (!converged && steps < max_steps) {
      ++steps;
      for (std::ptrdiff_t j = 1; j <= m; ++j) {
        const double hl = h[j - 1], hr = h[j];
        const dmat lower = (2.0 / hl) * t_of[j - 1], upper = (2.0 / hr) * a_of[j];
        const dvec end_dot = a_of[j - 1] * omega[j];  // θ'(h) of segment j − 1
        const dvec residual = lower * omega[j - 1] + (4.0 * (1.0 / hl + 1.0 / hr)) * omega[j] + upper * omega[j + 1] +
                              nonlinear_term(r[j - 1], end_dot) - rhs[j - 1];
        dmat diagonal = dmat(4.0 * (1.0 / hl + 1.0 / hr)) + nonlinear_jacobian(r[j - 1], end_dot) * a_of[j - 1];
        dvec y = residual;
        if (j > 1) diagonal -= lower * g[j - 2], y -= lower * z[j - 2];
        const dmat inverse = glm::inverse(diagonal);
        g[j - 1] = inverse * upper;
        z[j - 1] = inverse * y;
      }
      // Back substitution: δ_m = z_m, δ_j = z_j − G_j δ_{j+1}; ω_j −= δ_j.
      double largest_step = 0, largest_rate = 0;
      dvec delta(0.0);
      for (std::ptrdiff_t j = m; j >= 1; --j) {
        delta = j == m ? z[j - 1] : z[j - 1] - g[j - 1] * delta;
        omega[j] -= delta;
        const dvec step = glm::abs(delta), rate = glm::abs(omega[j]);
        largest_step = std::max({largest_step, step.x, step.y, step.z});
        largest_rate = std::max({largest_rate, rate.x, rate.y, rate.z});
      }
      if (std::isnan(largest_step) || std::isnan(largest_rate)) {
        nan = true;
        break;
      }
      // Converged when a step changes no rate by more than a few rounding errors of the
      // largest, or when the steps, already small, stop shrinking (Newton's steps shrink
      // quadratically until the rounding of the residual, amplified by the system's
      // condition, floors them).
      converged = largest_step <= tolerance * largest_rate ||
                  (largest_step <= floor * largest_rate && largest_step >= 0.5 * previous_step);
      previous_step = largest_step;
    }
    if (!nan && !converged) {
      fill_rows(nan_vec3<T>(), c1, c2, c3, n);
      return T(-1);
    }
  }
  if (nan) {
    fill_rows(nan_vec3<T>(), c1, c2, c3, n);
    return std::numeric_limits<T>::quiet_NaN();
  }
  for (std::ptrdiff_t i = 0; i < segments; ++i) {
    const double hi = h[i];
    const dvec m0 = omega[i], m1 = a_of[i] * omega[i + 1];
    c1.set(i, rounded<T>(m0));
    c2.set(i, rounded<T>((3.0 * r[i] - hi * (2.0 * m0 + m1)) / (hi * hi)));
    c3.set(i, rounded<T>((hi * (m0 + m1) - 2.0 * r[i]) / (hi * hi * hi)));
  }
  return T(steps);
}

// θ, θ' and θ'' of the spline segment of t (n >= 2), τ = t − times[i].
namespace spline_detail {
struct spline_state {
  std::ptrdiff_t i;
  dvec theta, dtheta, ddtheta;
};
template <class T>
inline spline_state spline_at(const sequence<T>& times, const sequence<vec3<T>>& c1, const sequence<vec3<T>>& c2,
                              const sequence<vec3<T>>& c3, T t) {
  const std::ptrdiff_t i = spline_segment(times, t);
  const double tau = double(t) - double(times[i]);
  const vec3<T> a1 = c1[i], a2 = c2[i], a3 = c3[i];
  const dvec b1(a1), b2(a2), b3(a3);
  return {i, ((b3 * tau + b2) * tau + b1) * tau, (3.0 * b3 * tau + 2.0 * b2) * tau + b1, 6.0 * b3 * tau + 2.0 * b2};
}
}  // namespace spline_detail

// The spline's rotation at t: key_i ⊗ exp(θ(τ) / 2) on the segment of t (the end cubics
// continue outside the track). One key holds; no key or a NaN or infinite t gives NaN
// (the rate and acceleration alike; one key gives zeros).
template <class T>
inline quat<T> track_cubic(sequence<T> times, sequence<quat<T>> keys, sequence<vec3<T>> c1, sequence<vec3<T>> c2,
                           sequence<vec3<T>> c3, T t) {
  using namespace spline_detail;
  const std::ptrdiff_t n = times.size();
  if (n == 0 || std::isnan(t)) return nan_quat<T>();
  if (n == 1) return rounded<T>(unit_key(keys, 0));
  if (std::isinf(t)) return nan_quat<T>();  // the end cubic has no limit
  const spline_state s = spline_at(times, c1, c2, c3, t);
  return rounded<T>(unit_key(keys, s.i) * half_exp(s.theta));
}

// The spline's body-frame angular rate T(θ) θ' at t.
template <class T>
inline vec3<T> track_cubic_rate(sequence<T> times, sequence<vec3<T>> c1, sequence<vec3<T>> c2, sequence<vec3<T>> c3, T t) {
  using namespace spline_detail;
  const std::ptrdiff_t n = times.size();
  if (n < 2 || !std::isfinite(t)) return nan_or_zero<T>(n == 0 || !std::isfinite(t));
  const spline_state s = spline_at(times, c1, c2, c3, t);
  return rounded<T>(rate_of(s.theta, s.dtheta));
}

// The spline's body-frame angular acceleration T(θ) θ'' + N(θ, θ') at t.
template <class T>
inline vec3<T> track_cubic_acceleration(sequence<T> times, sequence<vec3<T>> c1, sequence<vec3<T>> c2,
                                        sequence<vec3<T>> c3, T t) {
  using namespace spline_detail;
  const std::ptrdiff_t n = times.size();
  if (n < 2 || !std::isfinite(t)) return nan_or_zero<T>(n == 0 || !std::isfinite(t));
  const spline_state s = spline_at(times, c1, c2, c3, t);
  return rounded<T>(rate_of(s.theta, s.ddtheta) + nonlinear_term(s.theta, s.dtheta));
}

// The Slerp track's body-frame rate at t: on segment i (held_segment) the constant
// rotvec(key_i⁻¹ ⊗ key_{i+1}) / h_i of key_i ⊗ exp(u r / 2), the shorter arc (the façade
// makes the keys' hemispheres consistent); zero where an end key holds.
template <class T> inline vec3<T> track_slerp_rate(sequence<T> times, sequence<quat<T>> keys, T t) {
  using namespace spline_detail;
  const std::ptrdiff_t n = times.size();
  if (n < 2 || std::isnan(t)) return nan_or_zero<T>(n == 0 || std::isnan(t));
  const std::ptrdiff_t i = held_segment(times, t);
  if (i < 0) return vec3<T>(T(0));
  const double h = double(times[i + 1]) - double(times[i]);
  return rounded<T>(to_rotvec(glm::conjugate(unit_key(keys, i)) * unit_key(keys, i + 1)) / h);
}

// The Slerp track's acceleration: zero (the rate is constant on each segment), NaN where
// the rate is NaN.
template <class T> inline vec3<T> track_slerp_acceleration(sequence<T> times, sequence<quat<T>> keys, T t) {
  return track_slerp_rate(times, keys, t) * T(0);
}

// The Nlerp track on segment i: q(u) = ν / |ν|, ν = (1 − u) p + u q (q on p's side),
// u = (t − times[i]) / h. With μ = q − p = dν/du, the body rate is
// ω = 2 vec(ν* ⊗ μ) / (|ν|² h) (the radial part of dν/du adds only to the scalar part), and
// as vec(μ* ⊗ μ) = 0, α = dω/dt = −4 (ν·μ) vec(ν* ⊗ μ) / (|ν|⁴ h²). Zero where an end key holds.
template <class T, int Derivative> inline vec3<T> nlerp_derivative(sequence<T> times, sequence<quat<T>> keys, T t) {
  using namespace spline_detail;
  const std::ptrdiff_t n = times.size();
  if (n < 2 || std::isnan(t)) return nan_or_zero<T>(n == 0 || std::isnan(t));
  const auto [i, h, u] = held_point_of(times, t);
  if (i < 0) return vec3<T>(T(0));
  const dquat p = unit_key(keys, i), q0 = unit_key(keys, i + 1);
  const dquat q = q0 * std::copysign(1.0, glm::dot(p, q0));
  const dquat nu = p * (1 - u) + q * u, mu = q - p;
  const double nn = glm::dot(nu, nu);
  const dvec cross = vector_part(glm::conjugate(nu) * mu);
  if constexpr (Derivative == 1) return rounded<T>(2.0 * cross / (nn * h));
  return rounded<T>(-4.0 * glm::dot(nu, mu) * cross / (nn * nn * h * h));
}
template <class T> inline vec3<T> track_nlerp_rate(sequence<T> times, sequence<quat<T>> keys, T t) {
  return nlerp_derivative<T, 1>(times, keys, t);
}
template <class T> inline vec3<T> track_nlerp_acceleration(sequence<T> times, sequence<quat<T>> keys, T t) {
  return nlerp_derivative<T, 2>(times, keys, t);
}

// The Squad track's body rate on segment i, u = (t − times[i]) / h, keys q1 = key_i,
// q2 = key_{i+1} and controls a1, b2 (squad in interpolate.hpp):
//   S = P ⊗ exp(g W),  P = q1 ⊗ exp(u L1),  Q = a1 ⊗ exp(u L2),  W = log(P* ⊗ Q),  g = 2u(1 − u),
// L1 = log(q1* ⊗ q2), L2 = log(a1* ⊗ b2) (unflipped logarithms, half angles). For a pure
// X(u), vec(exp(−X) ⊗ d exp(X)/du) = T(2X) X'. With D = P* ⊗ Q, D* ⊗ D' = L2 − D* L1 D, so
// W' = A(2W) (L2 − D* L1 D), and
//   vec(S* ⊗ dS/du) = E* L1 E + T(2gW) (g' W + g W'),  E = exp(gW),  g' = 2 − 4u;
// ω is twice that over h. Zero where an end key holds.
template <class T>
inline vec3<T> track_squad_rate(sequence<T> times, sequence<quat<T>> keys, sequence<quat<T>> controls, T t) {
  using namespace spline_detail;
  const std::ptrdiff_t n = times.size();
  if (n < 2 || std::isnan(t)) return nan_or_zero<T>(n == 0 || std::isnan(t));
  const auto [i, h, u] = held_point_of(times, t);
  if (i < 0) return vec3<T>(T(0));
  const dquat q1 = unit_key(keys, i), q2 = unit_key(keys, i + 1);
  const dquat a1 = unit_key(controls, i), b2 = unit_key(controls, i + 1);
  const dvec l1 = log_unflipped(glm::conjugate(q1) * q2), l2 = log_unflipped(glm::conjugate(a1) * b2);
  const dquat p = q1 * half_exp(2.0 * u * l1), q = a1 * half_exp(2.0 * u * l2);
  const dquat d = glm::conjugate(p) * q;
  const dvec w = log_unflipped(d);
  const double g = 2 * u * (1 - u), dg = 2 - 4 * u;
  const dvec dw = inverse_rate_matrix(2.0 * w) * (l2 - glm::conjugate(d) * l1);
  const dquat e = half_exp(2.0 * g * w);
  const dvec body = glm::conjugate(e) * l1 + rate_of(2.0 * g * w, dg * w + g * dw);
  return rounded<T>(2.0 * body / h);
}

}  // namespace quatkit
