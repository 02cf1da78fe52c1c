// Rotating points: p' = q p q⁻¹ (reference text), for any non-zero q, and rigid
// transforms (a rotation then a translation).
#pragma once

#include "quatkit/convert.hpp"

namespace quatkit {

// q v q⁻¹ through the reference text's robust matrix (to_matrix): 21 multiplies to
// build it, then 9 multiplies and 6 adds per point. The matrix form is staged: a
// quaternion broadcast over a point cloud is converted once per call, and every
// point, broadcast or not, meets the same arithmetic, so the results agree to the
// bit. Zero q gives the identity matrix (the text's s = 0) and leaves v unchanged.
// (Applying q twice as products costs 2 × 16 multiplies per point, the cross-product
// form ~18 plus a division; neither can be hoisted out of the loop.)
template <class T> struct rotate_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static mat3<T> prepare(quat<T> q) { return to_matrix(q); }
  static vec3<T> finish(const mat3<T>& m, vec3<T> v) { return m * v; }
  static vec3<T> apply(quat<T> q, vec3<T> v) { return finish(prepare(q), v); }
};

// The pose (q, translation) applied to points: rotate(q, v) + translation, one pass.
template <class T> struct transform_kernel {
  static constexpr bool any_width = true;  // no vector math call (loops/adapters.hpp)
  static mat3<T> prepare(quat<T> q) { return to_matrix(q); }
  static vec3<T> finish(const mat3<T>& m, vec3<T> translation, vec3<T> v) { return m * v + translation; }
  static vec3<T> apply(quat<T> q, vec3<T> translation, vec3<T> v) { return finish(prepare(q), translation, v); }
};

}  // namespace quatkit
