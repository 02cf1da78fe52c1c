// Mesh skinning: each vertex p moves with a weighted blend of K bone poses (q_k, t_k),
// chosen from a table of B bones by the vertex's bone indices. The bones act as poses do
// (pose.hpp): x' = rotate(q, x) + t, any non-zero q as q / |q|.
//
// A kernel is staged like transform_kernel: prepare(q, t) turns one bone pose into the
// form the blend reads (once per bone and call, however many vertices use it), and
// apply(k, influence, p) blends the k influences of one vertex, influence(j) giving the
// j-th bone's prepared form and its weight. Weights need not sum to 1: both blends are
// divided by Σ w (or, being homogeneous of degree 0, need no division), and a vertex
// whose weights sum to 0 (or that has no influences) is p itself.
#pragma once

#include <cstddef>

#include "quatkit/pose.hpp"

namespace quatkit {

// Linear blend skinning: Σ w_k (R_k p + t_k) / Σ w_k = (M p + u) / Σ w_k with the
// blended matrix M = Σ w_k R_k and translation u = Σ w_k t_k: 13 multiply-adds per
// influence, then one matrix-vector product and 3 divisions. A NaN anywhere in an
// influencing bone's pose makes the vertex NaN throughout (whole_pose).
template <class T> struct linear_skin_kernel {
  struct bone {
    mat3<T> r;
    vec3<T> t;
  };
  static bone prepare(quat<T> q, vec3<T> t) {
    const auto [rotation, translation] = whole_pose(q, t);
    return {to_matrix(rotation), translation};
  }
  template <class Influence> static vec3<T> apply(std::ptrdiff_t k, Influence influence, vec3<T> p) {
    mat3<T> m(T(0));
    vec3<T> u(T(0));
    T total(0);
    for (std::ptrdiff_t j = 0; j < k; ++j) {
      const auto [b, w] = influence(j);
      m += b.r * w;
      u += b.t * w;
      total += w;
    }
    return total == T(0) ? p : (m * p + u) / total;
  }
};

// Dual-quaternion linear blending (Kavan, Collins, Žára & O'Sullivan 2008, "Geometric
// Skinning with Approximate Dual Quaternion Blending"): b = Σ w_k s_k d_k / Σ w_k over the
// bones' unit dual quaternions d_k (to_dual_quaternion), s_k = −1 where d_k's real part
// is in the other hemisphere from the first influence's (their dot product below 0),
// else 1; then the pose of b, as from_dual_quaternion reads it, applied to p. For
// b = [b₀ | b_ε], v and w the vector and scalar parts of b₀, u and d_w those of b_ε and
// n = N(b₀): R(b₀ / |b₀|) p = p + (2 / n) (w v × p + v × (v × p)) and the translation is
// 2 (w u − d_w v + v × u) / n (translation_of), so in one step
//   p' = p + (2 / n) (v × (w p + v × p + u) + w u − d_w v):
// two cross products and 12 multiply-adds past the blend, one division, no square root. The
// division by Σ w_k (the blend is homogeneous of degree 0) keeps |b₀| <= 1, so n neither
// overflows nor, for bones within a quarter turn of each other, underflows. A zero b₀
// (bones that cancel, through the signs of non-positive weights) is the identity
// rotation, as for from_dual_quaternion. A NaN in an influencing bone, a weight or p
// makes the vertex NaN throughout.
template <class T> struct dual_quaternion_skin_kernel {
  using bone = dual_quat<T>;
  static bone prepare(quat<T> q, vec3<T> t) { return to_dual_quaternion(q, t); }
  template <class Influence> static vec3<T> apply(std::ptrdiff_t k, Influence influence, vec3<T> p) {
    if (k == 0) return p;
    const quat<T> first = influence(0).first.real;
    quat<T> real = make_quat<T>(0, 0, 0, 0), dual = real;
    T total(0);
    for (std::ptrdiff_t j = 0; j < k; ++j) {
      const auto [d, w] = influence(j);
      const T signed_w = dot(first, d.real) < T(0) ? -w : w;
      real += d.real * signed_w;
      dual += d.dual * signed_w;
      total += w;
    }
    if (total == T(0)) return p;
    const T scale = T(1) / total;
    const quat<T> b0 = real_or_identity(real * scale);
    const vec3<T> v = vector_part(b0), u = vector_part(dual) * scale;
    const T w = b0.w, dual_w = dual.w * scale;
    const vec3<T> e = w * p + glm::cross(v, p) + u;
    const vec3<T> g = glm::cross(v, e) + w * u - dual_w * v;
    const vec3<T> moved = p + g * (T(2) / norm_of(b0));
    return select(any_nan(p), nan_vec3<T>(), moved);
  }
};

}  // namespace quatkit
