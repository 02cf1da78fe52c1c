// The mean of n poses (SciPy's RigidTransform.mean): the chordal L2 mean of the
// rotations (motion.hpp's mean, its bits) and the weighted mean Σ wᵢ tᵢ / Σ wᵢ of the
// translations.
#pragma once

#include "quatkit/motion.hpp"
#include "quatkit/pose.hpp"
#include "quatkit/sequence_view.hpp"

namespace quatkit {

// The translation's sums are in double for either dtype, over the weights scaled as
// mean scales them (exactly, by a power of two); zero weights skip their item. No
// items, or all weights zero, give NaN, as mean does; a NaN in either part makes the
// whole pose NaN (whole_pose).
template <class T> inline pose<T> mean_pose(sequence<quat<T>> q, sequence<vec3<T>> t, sequence<T> weights) {
  const double weight_scale = weight_scale_of(weights);
  glm::dvec3 sum(0.0);
  double total = 0;
  for (std::ptrdiff_t i = 0; i < t.size(); ++i) {
    const double w = double(weights[i]) * weight_scale;
    if (w == 0) continue;
    sum += glm::dvec3(t[i]) * w;
    total += w;
  }
  const vec3<T> translation = total == 0 ? nan_vec3<T>() : vec3<T>(sum / total);  // no 0 / 0: no flag
  return whole_pose(mean(q, weights), translation);
}

}  // namespace quatkit
