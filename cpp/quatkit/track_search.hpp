// Where a query falls on a keyframe track: the segment search of the track ufuncs
// (loops/track.hpp, which interpolates each segment through slerp, nlerp or squad).
//
// A track is times (n) strictly increasing and keys (n, 4), for squad also the
// control points (n, 4). The façade validates the times, makes the keys' hemispheres
// consistent and computes the control points once per call. A query inside the track
// falls on segment i with times[i] <= t < times[i + 1]; queries before the first time
// or after the last hold the end keys; a NaN query gives NaN, and so does an empty
// track. Comparisons are the quiet std::isless family: NaN raises no flag.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "quatkit/sequence_view.hpp"

namespace quatkit {

// The i with times[i] <= t < times[i + 1], given lo < hi with times[lo] <= t < times[hi].
template <class T>
inline std::ptrdiff_t bisect_segment(const sequence<T>& times, T t, std::ptrdiff_t lo, std::ptrdiff_t hi) {
  while (hi - lo > 1) {  // invariant: times[lo] <= t < times[hi]
    const std::ptrdiff_t mid = lo + (hi - lo) / 2;
    if (std::islessequal(times[mid], t))
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

// The i with times[i] <= t < times[i + 1], for times[0] < t < times[n − 1] (n >= 2).
// A binary search, started where t would fall if the keys were evenly spaced and
// widened from there by doubling steps until it brackets t (exponential search):
// evenly or smoothly spaced keys take O(1) steps, all of them near the first (a
// query into a large track misses the cache once or twice rather than at every
// level of a plain bisection), and any spacing at most about twice ⌈log2 n⌉.
template <class T> inline std::ptrdiff_t find_segment(const sequence<T>& times, T t) {
  const std::ptrdiff_t last = times.size() - 1;
  const T first_time = times[0], last_time = times[last];
  // In [0, 1], or 0 if the span overflows; NaN if t − times[0] is infinite too (a huge
  // span, or times[0] = −∞), whose conversion to an index is undefined: it guesses 0.
  const T fraction = (t - first_time) / (last_time - first_time);
  const std::ptrdiff_t guess =
      std::isgreater(fraction, T(0)) ? std::min<std::ptrdiff_t>(std::ptrdiff_t(fraction * T(last)), last - 1) : 0;
  std::ptrdiff_t lo, hi;  // invariant: times[lo] <= t < times[hi]
  if (std::islessequal(times[guess], t)) {
    lo = guess, hi = guess + 1;
    for (std::ptrdiff_t step = 1; std::islessequal(times[hi], t); step *= 2) lo = hi, hi = std::min(hi + step, last);
  } else {  // guess >= 1 here, as times[0] < t
    lo = guess - 1, hi = guess;
    for (std::ptrdiff_t step = 1; std::isgreater(times[lo], t); step *= 2) hi = lo, lo = std::max<std::ptrdiff_t>(lo - step, 0);
  }
  return bisect_segment(times, t, lo, hi);
}

// The same i when it is known to lie in [lo, hi], with hi <= n − 2 and
// times[hi + 1] > t (a bucket's bracket, loops/track.hpp). A short bracket, the usual
// one, is counted off without a branch: of times[lo + 1 .. lo + 3], those at indices
// up to i are <= t and the others are not, and an index past hi reads times[hi + 1]
// instead, which is > t, so the count stops at i and no read leaves the track. A
// longer bracket (keys clustered in time) is bisected.
template <class T>
inline std::ptrdiff_t find_segment_between(const sequence<T>& times, T t, std::ptrdiff_t lo, std::ptrdiff_t hi) {
  if (hi - lo > 3) return bisect_segment(times, t, lo, hi + 1);
  const std::ptrdiff_t past = hi + 1;
  std::ptrdiff_t i = lo;
  for (std::ptrdiff_t j = 1; j <= 3; ++j) i += std::islessequal(times[std::min(lo + j, past)], t);
  return i;
}

// Where a query falls on a track of n keys: on segment i at local time u in [0, 1),
// or holding the first or the last key (before the first time, after the last), or
// nowhere (a NaN query, an empty track).
enum class track_place { segment, first_key, last_key, none };
template <class T> struct track_position {
  track_place place;
  std::ptrdiff_t i;
  T u;
};

// find(t) gives the segment of a t strictly inside the track: find_segment, or the
// same i found faster by a caller that knows more (a table over a track shared by many
// queries, loops/track.hpp).
template <class T, class Find>
inline track_position<T> locate(const sequence<T>& times, std::ptrdiff_t n, T t, Find find) {
  if (n == 0 || std::isnan(t)) return {track_place::none, 0, T(0)};
  if (!std::isgreater(t, times[0])) return {track_place::first_key, 0, T(0)};
  if (!std::isless(t, times[n - 1])) return {track_place::last_key, n - 1, T(0)};
  const std::ptrdiff_t i = find(t);
  const T t0 = times[i];
  return {track_place::segment, i, (t - t0) / (times[i + 1] - t0)};
}

}  // namespace quatkit
