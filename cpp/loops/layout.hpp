// How each kernel value type sits in a numpy operand: its core shape, and how to read
// and write one element, packed (the fast path) or through the ufunc's core strides.
//
// The mapping is by type, so a kernel's C++ signature alone says its gufunc signature:
//   T -> ()    vec2 -> (2)    vec3 -> (3)    quat -> (4)    twist -> (6)    dual_quat -> (8)
//   mat3 -> (3,3)    mat4 -> (4,4)
#pragma once

#include <array>
#include <cstddef>
#include <cstring>
#include <type_traits>

#include "quatkit/common.hpp"

// numpy's npy_intp is Py_ssize_t; this header stays free of Python and numpy includes.
namespace quatkit::loops {

using index_t = std::ptrdiff_t;

template <class T> inline T get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <class T> inline void set(char* p, T v) { std::memcpy(p, &v, sizeof(T)); }

// Each layout gives: scalar, size (scalars per element), core shape, signature, and
// load/store of one packed element (scalars contiguous in C order: [x, y, z, w], or
// row-major for matrices). Strided access goes through gather/scatter below.
template <class V> struct layout {
  static_assert(std::is_floating_point_v<V>, "kernel arguments are T, vec2, vec3, quat, twist, dual_quat, mat3 or mat4");
  using scalar = V;
  static constexpr std::array<int, 0> shape{};
  static constexpr const char* signature = "()";
  static V load(const V* p) { return *p; }
  static void store(V* p, V v) { *p = v; }
};

template <class T> struct layout<quatkit::quat<T>> {
  using scalar = T;
  static constexpr std::array<int, 1> shape{4};
  static constexpr const char* signature = "(4)";
  // Component by component: never a cast of array memory to glm::qua, whose member
  // order a GLM configuration macro can change.
  static quatkit::quat<T> load(const T* p) { return quatkit::make_quat(p[0], p[1], p[2], p[3]); }
  static void store(T* p, quatkit::quat<T> q) { p[0] = q.x, p[1] = q.y, p[2] = q.z, p[3] = q.w; }
};

template <class T> struct layout<quatkit::vec3<T>> {
  using scalar = T;
  static constexpr std::array<int, 1> shape{3};
  static constexpr const char* signature = "(3)";
  static quatkit::vec3<T> load(const T* p) { return quatkit::vec3<T>(p[0], p[1], p[2]); }
  static void store(T* p, quatkit::vec3<T> v) { p[0] = v.x, p[1] = v.y, p[2] = v.z; }
};

template <class T> struct layout<quatkit::vec2<T>> {
  using scalar = T;
  static constexpr std::array<int, 1> shape{2};
  static constexpr const char* signature = "(2)";
  static quatkit::vec2<T> load(const T* p) { return quatkit::vec2<T>(p[0], p[1]); }
  static void store(T* p, quatkit::vec2<T> v) { p[0] = v.x, p[1] = v.y; }
};

// A square matrix core, (3, 3) or (4, 4), is rows then columns (numpy's m[..., r, c]);
// GLM keeps columns, m[c][r].
template <glm::length_t N, class T> struct layout<glm::mat<N, N, T, glm::defaultp>> {
  static_assert(N == 3 || N == 4, "matrix arguments are mat3 or mat4");
  using M = glm::mat<N, N, T, glm::defaultp>;
  using scalar = T;
  static constexpr std::array<int, 2> shape{N, N};
  static constexpr const char* signature = N == 3 ? "(3,3)" : "(4,4)";
  static M load(const T* p) {
    M m;
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) m[c][r] = p[N * r + c];
    return m;
  }
  static void store(T* p, const M& m) {
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) p[N * r + c] = m[c][r];
  }
};

// A dual quaternion core is (8): the real part's [x, y, z, w], then the dual part's.
template <class T> struct layout<quatkit::dual_quat<T>> {
  using Q = layout<quatkit::quat<T>>;
  using scalar = T;
  static constexpr std::array<int, 1> shape{8};
  static constexpr const char* signature = "(8)";
  static quatkit::dual_quat<T> load(const T* p) { return {Q::load(p), Q::load(p + 4)}; }
  static void store(T* p, const quatkit::dual_quat<T>& d) { Q::store(p, d.real), Q::store(p + 4, d.dual); }
};

// Exponential coordinates are (6): the rotation vector's [x, y, z], then the translational part's.
template <class T> struct layout<quatkit::twist<T>> {
  using V = layout<quatkit::vec3<T>>;
  using scalar = T;
  static constexpr std::array<int, 1> shape{6};
  static constexpr const char* signature = "(6)";
  static quatkit::twist<T> load(const T* p) { return {V::load(p), V::load(p + 3)}; }
  static void store(T* p, const quatkit::twist<T>& x) { V::store(p, x.rotation), V::store(p + 3, x.translation); }
};

template <class V> struct element {
  using L = layout<V>;
  using scalar = typename L::scalar;
  static constexpr int core_ndim = static_cast<int>(L::shape.size());
  static constexpr int size = [] {
    int s = 1;
    for (int d : L::shape) s *= d;
    return s;
  }();
  static constexpr index_t bytes = size * static_cast<index_t>(sizeof(scalar));

  // True when the core strides are those of a packed element (scalars adjacent).
  static bool core_packed(const index_t* cs) {
    index_t expect = sizeof(scalar);
    for (int d = core_ndim - 1; d >= 0; --d) {
      if (cs[d] != expect && L::shape[d] > 1) return false;
      expect *= L::shape[d];
    }
    return true;
  }

  // Copy one element between strided numpy memory and a packed buffer (C order).
  static void gather(scalar* dst, const char* src, const index_t* cs) {
    if constexpr (core_ndim == 0) {
      dst[0] = get<scalar>(src);
    } else if constexpr (core_ndim == 1) {
      for (int i = 0; i < L::shape[0]; ++i) dst[i] = get<scalar>(src + i * cs[0]);
    } else {
      for (int i = 0; i < L::shape[0]; ++i)
        for (int j = 0; j < L::shape[1]; ++j) dst[i * L::shape[1] + j] = get<scalar>(src + i * cs[0] + j * cs[1]);
    }
  }
  static void scatter(char* dst, const scalar* src, const index_t* cs) {
    if constexpr (core_ndim == 0) {
      set(dst, src[0]);
    } else if constexpr (core_ndim == 1) {
      for (int i = 0; i < L::shape[0]; ++i) set(dst + i * cs[0], src[i]);
    } else {
      for (int i = 0; i < L::shape[0]; ++i)
        for (int j = 0; j < L::shape[1]; ++j) set(dst + i * cs[0] + j * cs[1], src[i * L::shape[1] + j]);
    }
  }
};

}  // namespace quatkit::loops
