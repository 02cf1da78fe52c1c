// The polynomial and elementary-function toolkit of the kernels: sin(x)/x with its
// series, the Taylor series of sin(h)/h and cos(h) in h², polynomials by Horner's and
// Estrin's schemes, atan(√x)/√x, e^r and ln x as fitted polynomials. The quaternion exp and
// log (algebra.hpp) and the conversions' fast paths (convert.hpp) are built on them.
//
// Every function is branch-free (selects and blends), so that a batch vectorises, and
// forms no power that could only underflow and raise the flag.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <type_traits>
#include <utility>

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

// 1.5 × 2^52 (float 2^23): added to a number below 2^51 (2^22) in magnitude, it leaves
// that number rounded to an integer k in the low bits of the sum, which reads as
// integer_shifter + k. Integers and floats of one width pass each other this way, with no
// conversion instruction: AVX-512F has none between int64 and double, and one through
// int32 would make a float64 loop's vectors 16 lanes wide (and leave an 8-lane group
// scalar, with the C library's scalar functions in it).
template <class T> inline constexpr T integer_shifter = std::is_same_v<T, float> ? T(0x1.8p23) : T(0x1.8p52);

// The integer k as T, for |k| < 2^51 (float 2^22), exactly (through integer_shifter).
template <class T> inline T integer_value(typename float_bits<T>::uint k) {
  const typename float_bits<T>::uint bits = k + magnitude_bits(integer_shifter<T>);
  T shifted;
  std::memcpy(&shifted, &bits, sizeof(T));
  return shifted - integer_shifter<T>;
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

// Σ c[k] x^k for |x| <= 1 (or a little beyond where the terms fall fast: sinc_cos_of_square,
// checked by its script): Horner's rule for the first three terms, whose rounding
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

// The largest θ² of sinc_cos_of_square, just below (2π)².
template <class T> inline constexpr T sinc_cos_reach = T(39);

// sin(h)/h and cos(h) for y = h² in [0, (π/2)²], with no square root, division or call:
// polynomials in y interpolating them at Chebyshev nodes (9 terms each in double, 5 and 6
// in float), evaluated by polynomial() (Estrin's scheme: a short chain of dependent
// operations, which a vector loop is bound by), within 0.69 (float 0.70) eps of sin(h)/h
// (relative) and 0.60 (0.62) of cos(h) (absolute) over a grid of 20001 points (scripts/fit_sincos.py
// derives and checks them). y below zero_below_rounding's bound gives exactly 1 and 1,
// as the polynomials would, without forming their powers.
template <class T> inline std::pair<T, T> half_turn_sinc_cos(T y) {
  static constexpr std::array<double, 9> sinc_in_double = {
      1.0, -0.16666666666666666, 0.008333333333333186, -0.00019841269841208676, 2.7557319211229606e-06,
      -2.505210689056952e-08, 1.605894087848656e-10, -7.643026557971632e-13, 2.7215749422983443e-15};
  static constexpr std::array<double, 9> cos_in_double = {
      1.0, -0.4999999999999997, 0.04166666666666388, -0.001388888888877299, 2.4801587277414926e-05,
      -2.755731639102575e-07, 2.0876561839933163e-09, -1.1462901901757276e-11, 4.608977003001797e-14};
  static constexpr std::array<float, 5> sinc_in_float = {
      1.0f, -0.16666658222675323f, 0.008333049714565277f, -0.0001980901724891737f, 2.6051077384181553e-06f};
  static constexpr std::array<float, 6> cos_in_float = {
      1.0f, -0.5f, 0.04166663438081741f, -0.0013888360699638724f, 2.4760109226917848e-05f, -2.6050656742881984e-07f};
  y = zero_below_rounding(y);
  if constexpr (std::is_same_v<T, float>)
    return {polynomial(sinc_in_float, y), polynomial(cos_in_float, y)};
  else
    return {polynomial(sinc_in_double, y), polynomial(cos_in_double, y)};
}

// sin θ / θ and cos θ for θ² = x in [0, sinc_cos_reach] (θ < 2π), with no square root,
// division or call: half_turn_sinc_cos's S and C at h = θ/2 where x < 9.86 (θ < π), else
// at h = θ/4, then one or two double-angle steps, with y = h²: sin 2h / 2h = S C and
// cos 2h = C² − y S²; then sin 4h / 4h = (S C) cos 2h and cos 4h = cos² 2h − 4y (S C)².
// θ sin θ / θ and cos θ are within 2.61 and 3.52 eps (float 2.61 and 3.43) of sin θ and
// cos θ over a grid of 20001 θ (scripts/fit_sincos.py).
template <class T> inline std::pair<T, T> sinc_cos_of_square(T x) {
  x = zero_below_rounding(x);
  const bool quarter = !magnitude_below(x, T(9.86));
  const T y = x * select(quarter, T(0.0625), T(0.25));
  const auto [s, c] = half_turn_sinc_cos(y);
  const T sinc_2h = s * c, cos_2h = multiply_add(-(y * s), s, c * c);
  const T sinc_4h = sinc_2h * cos_2h, cos_4h = multiply_add(-(T(4) * y * sinc_2h), sinc_2h, cos_2h * cos_2h);
  return {select(quarter, sinc_4h, sinc_2h), select(quarter, cos_4h, cos_2h)};
}

// ln 2 in two parts (fdlibm's): the high part has its low bits zero, so k ln2_high is
// exact for |k| < 2^20 (float: the 16 bits of 0x3f317200, |k| < 2^8).
template <class T> inline constexpr T ln2_high = std::is_same_v<T, float> ? T(0.693145751953125) : T(6.93147180369123816490e-01);
template <class T> inline constexpr T ln2_low = std::is_same_v<T, float> ? T(1.428606765330187e-06) : T(1.90821492927058770002e-10);

// The largest |w| of exp_of_moderate: e^w and 2^k stay normal, far from overflow.
template <class T> inline constexpr T exp_reach = std::is_same_v<T, float> ? T(32) : T(512);

// e^w for |w| <= exp_reach, with no call: k = w / ln 2 rounded to the nearest integer
// (by adding and subtracting 1.5 · 2^52, float 2^23, whose bits then hold k), r =
// (w − k ln2_high) − k ln2_low in [−0.347, 0.347], and e^w = P(r) 2^k, 2^k built from
// its bits (exact). P interpolates e^r at Chebyshev nodes, 12 terms in double and 7 in
// float; the whole evaluated within 0.60 (double) and 0.67 (float) eps of e^w over a
// grid of 20001 points of |w| <= exp_reach (scripts/fit_exp.py derives and checks it).
template <class T> inline T exp_of_moderate(T w) {
  using B = float_bits<T>;
  using U = typename B::uint;
  static constexpr std::array<double, 12> in_double = {
      1.0, 1.0, 0.5000000000000019, 0.1666666666666668, 0.0416666666664881, 0.008333333333319601,
      0.0013888888952314775, 0.00019841269890047113, 2.4801485482328494e-05, 2.755724091857897e-06,
      2.763263963904103e-07, 2.5110037605963777e-08};
  static constexpr std::array<float, 7> in_float = {
      1.0f, 1.0f, 0.5f, 0.16666415333747864f, 0.04166635125875473f, 0.00837512593716383f, 0.0013941108481958508f};
  const T shifted = w * T(1.4426950408889634) + integer_shifter<T>;
  const T k = shifted - integer_shifter<T>;
  const T r = (w - k * ln2_high<T>) - k * ln2_low<T>;
  const U scale_bits = (magnitude_bits(shifted) - magnitude_bits(integer_shifter<T>) + (B::exponent_mask >> 1)) << B::mantissa;
  T scale;
  std::memcpy(&scale, &scale_bits, sizeof(T));
  if constexpr (std::is_same_v<T, float>)
    return polynomial(in_float, r) * scale;
  else
    return polynomial(in_double, r) * scale;
}

// ln x for a positive normal x, with no call: x = 2^k m with m in [√2/2, √2) from the
// bits (m's from x's low bits and those of √2/2, k from the rest, through an integer
// addition that keeps it positive for the logical shift AVX2 has), f = m − 1 (exact),
// s = f / (2 + f), and ln x = k ln2_high + (k ln2_low + s A(s²)), A(z) = 2 atanh(√z)/√z
// interpolated at Chebyshev nodes on [0, ((√2 − 1)/(√2 + 1))²], 8 terms in double and 5
// in float. k to floating point through the bits of 1.5 · 2^52 + k (float 2^23), as in
// exp_of_moderate. Within 1.76 (double) and 1.73 (float) eps of ln m, relative, over a
// grid of 20001 points of m, and 4.5 eps, absolute, of ln x for x in [2^-20, 2^20]
// (scripts/fit_log.py derives and checks it).
template <class T> inline T log_of_normal(T x) {
  using B = float_bits<T>;
  using U = typename B::uint;
  using Unsigned = std::make_unsigned_t<U>;
  static constexpr std::array<double, 8> in_double = {
      2.0, 0.6666666666666765, 0.3999999999930234, 0.2857142876064168, 0.22222197056726048,
      0.18183631680229329, 0.1531252814836419, 0.14809710360655276};
  static constexpr std::array<float, 5> in_float = {
      2.0f, 0.6666666269302368f, 0.4000038504600525f, 0.285350501537323f, 0.23616358637809753f};
  constexpr U bias = B::exponent_mask >> 1, low_bits = (U(1) << B::mantissa) - 1;
  const U root_half = magnitude_bits(T(0.70710678118654752440));
  const U offset = magnitude_bits(x) - root_half;  // (k << mantissa) + m's bits − root_half's
  const U m_bits = (offset & low_bits) + root_half;
  const U k_biased = U(Unsigned(offset + (bias << B::mantissa)) >> B::mantissa);  // k + bias > 0
  T m;
  std::memcpy(&m, &m_bits, sizeof(T));
  const T k = integer_value<T>(k_biased - bias);
  const T f = m - T(1);
  const T s = f / (T(2) + f);
  T a;
  if constexpr (std::is_same_v<T, float>)
    a = polynomial(in_float, s * s);
  else
    a = polynomial(in_double, s * s);
  return k * ln2_high<T> + (k * ln2_low<T> + s * a);
}

}  // namespace quatkit
