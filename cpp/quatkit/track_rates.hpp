// Sampled attitude histories: sign continuity along a sequence of quaternions, and the
// angular velocity at each sample by finite differences of the logarithm.
//
#pragma once

#include <cstddef>
#include <limits>

#include "quatkit/motion.hpp"
#include "quatkit/sequence_view.hpp"

namespace quatkit {

// out[i] = s_i q[i] with s_0 = +1 and s_i = −s_{i−1} where q[i−1]·q[i] < 0, else
// s_i = s_{i−1}: every output has a non-negative dot product with the output before it,
// and the first keeps its sign. The sign changes are counted on the input neighbours
// (s_{i−1} q[i−1] · s_i q[i] = s_{i−1} s_i q[i−1]·q[i] >= 0). A zero dot product (two
// rotations half a turn apart) and a NaN one (a NaN neighbour) change nothing: the
// running sign carries on through them. Exact (only signs change). Element i is read
// before element i is written and earlier ones are kept in registers, so out may be q
// itself (numpy passes an exactly aliased out= through without a copy).
template <class T> inline void make_continuous(sequence<quat<T>> q, sequence_out<quat<T>> out) {
  const std::ptrdiff_t n = q.size();
  if (n == 0) return;
  quat<T> previous = q[0];
  out.set(0, previous);
  bool flipped = false;
  for (std::ptrdiff_t i = 1; i < n; ++i) {
    const quat<T> qi = q[i];
    // Quiet tests (a NaN dot product raises no flag and, whatever its sign bit, counts as
    // no change), and a select rather than a branch (the signs of sampled tracks are
    // often arbitrary, and a mispredicted branch per element costs more than the rest).
    const T d = glm::dot(previous, qi);
    flipped ^= less(d, T(0)) & !std::isnan(d);
    previous = qi;
    out.set(i, select(flipped, -qi, qi));
  }
}

// The angular velocity at each sample of the attitude history q[i] at times t[i]
// (strictly increasing), from the rates of its n − 1 intervals: r_k = Rate(q[k], q[k+1],
// h_k), h_k = t[k+1] − t[k], the constant rate turning q[k] into ±q[k+1] over the shorter
// arc (angular_velocity or angular_velocity_body, motion.hpp), so the signs of the q[i]
// do not matter. r_k is the mean rate over its interval to O(h²) (the first Magnus term;
// the commutator terms are O(h³)), so r_k = ω(t_k + h_k / 2) + O(h²), and
//   interior  ω_i = (h_i r_{i−1} + h_{i−1} r_i) / (h_{i−1} + h_i)
//             (the second-order central difference on unequal spacing),
//   first     ω_0 = r_0 − h_0 (r_1 − r_0) / (h_0 + h_1),
//   last      ω_{n−1} = r_{n−2} + h_{n−2} (r_{n−2} − r_{n−3}) / (h_{n−3} + h_{n−2})
//             (one-sided: the linear extrapolation of the two nearest interval rates),
// all second-order accurate, and exact (to rounding) for a constant rate, where every
// r_k is that rate. Two samples give r_0 at both; one sample has no rate, NaN; none, an
// empty result. The samples must be less than a half turn apart.
template <class T, vec3<T> (*Rate)(quat<T>, quat<T>, T)>
inline void track_rates(sequence<T> t, sequence<quat<T>> q, sequence_out<vec3<T>> omega) {
  const std::ptrdiff_t n = q.size();
  if (n == 0) return;
  if (n == 1) {
    omega.set(0, vec3<T>(std::numeric_limits<T>::quiet_NaN()));
    return;
  }
  T t0 = t[0], t1 = t[1];
  quat<T> q1 = q[1];
  T h_before = t1 - t0;
  vec3<T> r_before = Rate(q[0], q1, h_before);
  if (n == 2) {
    omega.set(0, r_before), omega.set(1, r_before);
    return;
  }
  // The interval rates are formed once each, as the samples are passed.
  for (std::ptrdiff_t i = 1; i + 1 < n; ++i) {
    const T t2 = t[i + 1];
    const quat<T> q2 = q[i + 1];
    const T h_after = t2 - t1;
    const vec3<T> r_after = Rate(q1, q2, h_after);
    const T span = h_before + h_after;
    if (i == 1) omega.set(0, r_before - (r_after - r_before) * (h_before / span));
    omega.set(i, r_before * (h_after / span) + r_after * (h_before / span));
    if (i + 2 == n) omega.set(n - 1, r_after + (r_after - r_before) * (h_after / span));
    t1 = t2, q1 = q2, h_before = h_after, r_before = r_after;
  }
}

// ω in the world frame (dq/dt = ½ ω ⊗ q) at each sample of the track.
template <class T>
inline void angular_velocity_of_track(sequence<T> t, sequence<quat<T>> q, sequence_out<vec3<T>> omega) {
  track_rates<T, &angular_velocity<T>>(t, q, omega);
}

// ω in the body frame (dq/dt = ½ q ⊗ ω) at each sample of the track.
template <class T>
inline void angular_velocity_of_track_body(sequence<T> t, sequence<quat<T>> q, sequence_out<vec3<T>> omega) {
  track_rates<T, &angular_velocity_body<T>>(t, q, omega);
}

}  // namespace quatkit
