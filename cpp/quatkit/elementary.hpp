// The polynomial and elementary-function toolkit of the kernels: sin(x)/x with its
// series, the Taylor series of sin(h)/h and cos(h) in h², polynomials by Horner's and
// Estrin's schemes, and atan(√x)/√x as a fitted polynomial. The quaternion exp and
// log (algebra.hpp) and the conversions' fast paths (convert.hpp) are built on them.
//
// Every function is branch-free (selects and blends), so that a batch vectorises, and
// forms no power that could only underflow and raise the flag.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>

#include "quatkit/common.hpp"

namespace quatkit {

// Below this magnitude x² is under the rounding of the series 1 − x²/6 + ... and
// 1 − x²/2 + ... (both round to 1 from |x| < 2^-13 in float, 2^-27 in double): sinc
// and the half-angle series (convert.hpp) do not form it, which gives the same bits
// and no underflow flag for a tiny x.
template <class T> inline constexpr T tiny_root = T(std::is_same_v<T, float> ? 0x1p-13 : 0x1p-27);

// |x| < bound for a bound >= 0, compared as magnitude bits: no flag, and NaN is never
// below (its bits are above every number's). Cheaper than order_key's comparison.
template <class T> inline bool magnitude_below(T x, T bound) { return magnitude_bits(x) < magnitude_bits(bound); }

// sin(θ)/θ; the Taylor series below 1e-3 (its first omitted term, θ⁶/5040, is under
// double's rounding there) avoids 0/0 at θ = 0.
template <class T> inline T sinc(T theta) {
  const bool small = less(std::fabs(theta), T(1e-3));
  // θ² formed only where the series is used, and not below its rounding (tiny_root):
  // the same bits, no underflow flag for a tiny θ, and a series that stays finite for
  // a huge one (whose θ⁴ would overflow, and inf times its weight 0 is NaN).
  const T t2 = theta * zero_unless(small & !magnitude_below(theta, tiny_root<T>), theta);
  // Multiplied by the rounded reciprocals rather than divided (two divisions would
  // cost more than the sin): below 1e-3 the terms after 1 are under 2e-7, so the
  // reciprocals' rounding moves the sum by less than 1e-22.
  const T series = T(1) + t2 * (T(1) / T(120) * t2 - T(1) / T(6));
  // The divisor patched by adding 1 where theta is exactly zero (that quotient is not
  // used): a select in the divisor would become a conditional division, which does
  // not vectorise.
  const T ratio = math::sin(theta) / (theta + one_if_zero(theta));
  // Blended by 0/1 weights, not selected: the compiler would move sin into the branch
  // that needs it, and a branch does not vectorise. Both terms are finite.
  const T w = select(small, T(1), T(0));
  return series * w + ratio * (T(1) - w);
}

// x >= 0, or 0 where a series 1 − c x + ... (c <= 1/2) rounds to 1 anyway: its powers,
// which would underflow and raise the flag, are then not formed. The same bits either way.
template <class T> inline T zero_below_rounding(T x) {
  return zero_unless(!magnitude_below(x, T(std::is_same_v<T, float> ? 0x1p-24 : 0x1p-53)), x);
}

// The Taylor series of sin(h)/h and cos(h) as polynomials in x = h², for |h| <= π/2
// (from_rotvec's fast path, convert.hpp: no square root, division or range reduction)
// or, with fewer terms, |h| <= π/4 (from_axis_angle's, after one quadrant's
// reduction). The series alternate with falling terms, so the first omitted one
// bounds the truncation: below 1e-18 in double and 3e-8 in float, half an ulp of 1.
// Against mpmath (3001 points of h², each step one multiply_add) the quarter-range
// sums are within 0.75 eps of sin(h)/h (relative) and 0.45 eps of cos (absolute:
// cos(π/2) is 0), in both types. Horner from the last term.
namespace series {
// 1 / n!, rounded once: n! is exact in double up to 22!, 23! is its one rounding.
constexpr double inverse_factorial(int n) {
  double f = 1;
  for (int k = 2; k <= n; ++k) f *= k;
  return 1 / f;
}
template <class T, int first, int terms> constexpr std::array<T, terms> coefficients() {
  std::array<T, terms> c{};
  for (int k = 0; k < terms; ++k) c[k] = T(inverse_factorial(2 * k + first));
  return c;
}
// Σ_k (−x)^k / (2k + first)! over k < terms (the coefficients fixed at compile time).
template <class T, int first, int terms> inline T alternating(T x) {
  static constexpr std::array<T, terms> c = coefficients<T, first, terms>();
  T sum = c[terms - 1];
#pragma GCC unroll 32
  for (int k = terms - 2; k >= 0; --k) sum = multiply_add(-x, sum, c[k]);
  return sum;
}
enum class reach { quarter_turn, eighth_turn };  // |h| <= π/2, |h| <= π/4
template <class T, reach r> inline constexpr int sin_terms =
    std::is_same_v<T, float> ? (r == reach::quarter_turn ? 7 : 5) : (r == reach::quarter_turn ? 11 : 9);
template <class T, reach r> inline constexpr int cos_terms =
    std::is_same_v<T, float> ? (r == reach::quarter_turn ? 7 : 6) : (r == reach::quarter_turn ? 12 : 9);
}  // namespace series

template <class T, series::reach r = series::reach::quarter_turn> inline T sinc_of_square(T h2) {
  return series::alternating<T, 1, series::sin_terms<T, r>>(h2);
}
template <class T, series::reach r = series::reach::quarter_turn> inline T cos_of_square(T h2) {
  return series::alternating<T, 0, series::cos_terms<T, r>>(h2);
}

// Σ c[lo + k] x^k over k < count by Estrin's scheme: the lower half plus x^half times
// the upper half, recursively (half the largest power of two below count), with
// powers[j] = x^(2^j). Its chain of dependent operations grows with log2(count)
// rather than count.
constexpr std::size_t power_of_two_below(std::size_t m) {  // the largest 2^j < m, for m >= 2
  std::size_t p = 1;
  while (2 * p < m) p *= 2;
  return p;
}
constexpr int log2_of(std::size_t power_of_two) { return power_of_two > 1 ? 1 + log2_of(power_of_two / 2) : 0; }

template <std::size_t lo, std::size_t count, class T, std::size_t n>
inline T estrin(const std::array<T, n>& c, const T* powers) {
  if constexpr (count == 1) {
    return c[lo];
  } else {
    constexpr std::size_t half = power_of_two_below(count);
    return multiply_add(powers[log2_of(half)], estrin<lo + half, count - half>(c, powers), estrin<lo, half>(c, powers));
  }
}

// Σ c[k] x^k for |x| <= 1: Horner's rule for the first three terms, whose rounding
// dominates the result's, and Estrin's scheme for the rest. A long polynomial in a
// vector loop is bound by its chain of dependent operations (each vector waits on
// its own); this one's is about a third of Horner's, for four more multiplies, and
// it is as accurate (scripts/fit_atan.py).
template <class T, std::size_t n> inline T polynomial(const std::array<T, n>& c, T x) {
  constexpr std::size_t head = 3, tail = n - head;
  static_assert(n > head + 1);
  constexpr int levels = log2_of(power_of_two_below(tail)) + 1;
  T powers[levels];
  powers[0] = x;
  for (int j = 1; j < levels; ++j) powers[j] = powers[j - 1] * powers[j - 1];
  T sum = estrin<head, tail>(c, powers);
#pragma GCC unroll 8
  for (int k = int(head) - 1; k >= 0; --k) sum = multiply_add(x, sum, c[k]);
  return sum;
}

// atan(√x)/√x for 0 <= x <= 1 (to_rotvec and to_axis_angle, convert.hpp): the
// polynomial interpolating it at Chebyshev nodes, of degree 20 in double and 9 in
// float, evaluated within 0.56 (double) and 0.61 (float) eps of it on a grid of 20001
// points (scripts/fit_atan.py derives and checks the coefficients).
template <class T> inline T atan_of_root_over_root(T x) {
  static constexpr std::array<double, 21> in_double = {
      1.0, -0.3333333333333286, 0.19999999999929946, -0.14285714281592693, 0.11111110982087126,
      -0.09090906605656898, 0.0769227555520563, -0.06666371187721098, 0.05880342002401543,
      -0.052527255573225747, 0.04719723992321112, -0.042125723963855326, 0.03651081352721035,
      -0.02970071773623423, 0.021740213830758134, -0.013674139288399478, 0.007038646202989813,
      -0.0028047655531701315, 0.0008033604181626027, -0.00014617088163625013, 1.2631178430477426e-05};
  static constexpr std::array<float, 10> in_float = {
      1.0f, -0.33333277702331543f, 0.1999807506799698f, -0.1426001638174057f, 0.1093234121799469f,
      -0.08349724858999252f, 0.05708955600857735f, -0.03035186417400837f, 0.010487649589776993f,
      -0.0017011701129376888f};
  x = zero_below_rounding(x);
  if constexpr (std::is_same_v<T, float>)
    return polynomial(in_float, x);
  else
    return polynomial(in_double, x);
}

}  // namespace quatkit
