// How a kernel sees a core dimension of variable length n: a keyframe track, a path
// of angular velocities, a set of quaternions to average.
//
// A kernel takes such an operand as a sequence<V> (read: size(), operator[](i) -> V)
// and writes one as a sequence_out<V> (size(), set(i, v)), for V one of T, vec3<T>
// and quat<T>; a kernel's result may also be a mat3<T>. Both are views of numpy's
// strided memory: n elements `step` bytes apart, each element's own scalars `inner`
// strides apart. The kernel only indexes;
// the loop adapter (loops/sequence.hpp) builds the views from the ufunc's arguments,
// and a kernel's C++ signature says its gufunc signature.
#pragma once

#include <cstddef>
#include <cstring>
#include <type_traits>

#include "quatkit/common.hpp"

namespace quatkit {

// One element of a sequence operand, read or written through its element strides
// (cs: one stride per core dimension of the element); core_ndim and shape are its
// core dimensions in the gufunc signature. make_quat keeps the [x, y, z, w] order.
template <class V> struct strided {
  static_assert(std::is_floating_point_v<V>, "sequence elements are T, vec3 or quat");
  using scalar = V;
  static constexpr int core_ndim = 0;
  static constexpr const char* shape = "";
  static V load(const char* p, const std::ptrdiff_t* = nullptr) {
    V v;
    std::memcpy(&v, p, sizeof(V));
    return v;
  }
  static void store(char* p, const std::ptrdiff_t*, V v) { std::memcpy(p, &v, sizeof(V)); }
};

template <class T> struct strided<vec3<T>> {
  using scalar = T;
  static constexpr int core_ndim = 1;
  static constexpr const char* shape = "3";
  static vec3<T> load(const char* p, const std::ptrdiff_t* cs) {
    return vec3<T>(strided<T>::load(p), strided<T>::load(p + cs[0]), strided<T>::load(p + 2 * cs[0]));
  }
  static void store(char* p, const std::ptrdiff_t* cs, vec3<T> v) {
    strided<T>::store(p, cs, v.x), strided<T>::store(p + cs[0], cs, v.y), strided<T>::store(p + 2 * cs[0], cs, v.z);
  }
};

template <class T> struct strided<quat<T>> {
  using scalar = T;
  static constexpr int core_ndim = 1;
  static constexpr const char* shape = "4";
  static quat<T> load(const char* p, const std::ptrdiff_t* cs) {
    return make_quat(strided<T>::load(p), strided<T>::load(p + cs[0]), strided<T>::load(p + 2 * cs[0]),
                     strided<T>::load(p + 3 * cs[0]));
  }
  static void store(char* p, const std::ptrdiff_t* cs, quat<T> q) {
    strided<T>::store(p, cs, q.x), strided<T>::store(p + cs[0], cs, q.y), strided<T>::store(p + 2 * cs[0], cs, q.z),
        strided<T>::store(p + 3 * cs[0], cs, q.w);
  }
};

// A (3, 3) matrix: rows then columns (numpy's m[..., r, c]), cs[0] the row stride and
// cs[1] the column stride; GLM keeps columns, m[c][r].
template <class T> struct strided<mat3<T>> {
  using scalar = T;
  static constexpr int core_ndim = 2;
  static constexpr const char* shape = "3,3";
  static mat3<T> load(const char* p, const std::ptrdiff_t* cs) {
    mat3<T> m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m[c][r] = strided<T>::load(p + r * cs[0] + c * cs[1]);
    return m;
  }
  static void store(char* p, const std::ptrdiff_t* cs, const mat3<T>& m) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) strided<T>::store(p + r * cs[0] + c * cs[1], cs, m[c][r]);
  }
};

// n elements starting at base, step bytes apart; inner are the element's own strides.
template <class V> class sequence {
 public:
  using index_t = std::ptrdiff_t;
  sequence(const char* base, index_t n, index_t step, const index_t* inner)
      : base_(base), n_(n), step_(step), inner_(inner) {}
  index_t size() const { return n_; }
  V operator[](index_t i) const { return strided<V>::load(base_ + i * step_, inner_); }
  // Where element i starts (for a prefetch, or a copy of a packed row).
  const char* address(index_t i) const { return base_ + i * step_; }

 private:
  const char* base_;
  index_t n_, step_;
  const index_t* inner_;
};

template <class V> class sequence_out {
 public:
  using index_t = std::ptrdiff_t;
  sequence_out(char* base, index_t n, index_t step, const index_t* inner)
      : base_(base), n_(n), step_(step), inner_(inner) {}
  index_t size() const { return n_; }
  void set(index_t i, V v) const { strided<V>::store(base_ + i * step_, inner_, v); }

 private:
  char* base_;
  index_t n_, step_;
  const index_t* inner_;
};

}  // namespace quatkit
