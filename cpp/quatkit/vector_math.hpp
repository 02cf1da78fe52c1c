// The scalar math functions the kernels call: quatkit::math::sin and kin, which
// vectorise where the C library has vector variants.
//
// glibc's libmvec (part of libc on x86-64 Linux) implements sin, cos, exp, log, pow and,
// since glibc 2.35, atan2 for 2, 4 and 8 lanes (SSE, AVX2, AVX-512), documented to
// within 4 ulp. GCC emits calls to them for a loop when the scalar function is
// declared `simd` and `const`, which glibc's own headers do only under -ffast-math;
// we declare them here instead and keep every other IEEE guarantee. Two details make
// it work: the build passes -fno-builtin-sin/-cos (and float forms), since GCC would
// otherwise fuse sin(x) and cos(x) into one sincos call that has no vector form; and
// the forwarding functions below call the C names directly (math::sin(float) goes
// through __builtin_sinf, which those flags do not reach). Elsewhere (other C
// libraries, other architectures) the same functions are plain libm calls.
#pragma once

#include <cmath>

#if defined(__x86_64__) && defined(__GLIBC__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(QUATKIT_NO_LIBMVEC) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
#define QUATKIT_LIBMVEC 1
#define QUATKIT_VECTOR_VARIANT __attribute__((simd("notinbranch"), const))
extern "C" {
QUATKIT_VECTOR_VARIANT double sin(double) noexcept;
QUATKIT_VECTOR_VARIANT double cos(double) noexcept;
QUATKIT_VECTOR_VARIANT double exp(double) noexcept;
QUATKIT_VECTOR_VARIANT double log(double) noexcept;
QUATKIT_VECTOR_VARIANT double atan2(double, double) noexcept;
QUATKIT_VECTOR_VARIANT double pow(double, double) noexcept;
QUATKIT_VECTOR_VARIANT float sinf(float) noexcept;
QUATKIT_VECTOR_VARIANT float cosf(float) noexcept;
QUATKIT_VECTOR_VARIANT float expf(float) noexcept;
QUATKIT_VECTOR_VARIANT float logf(float) noexcept;
QUATKIT_VECTOR_VARIANT float atan2f(float, float) noexcept;
QUATKIT_VECTOR_VARIANT float powf(float, float) noexcept;
}
#undef QUATKIT_VECTOR_VARIANT
#endif

namespace quatkit::math {

#define QUATKIT_FORWARD(name)                                                            \
  inline __attribute__((always_inline)) double name(double x) { return ::name(x); }     \
  inline __attribute__((always_inline)) float name(float x) { return ::name##f(x); }
QUATKIT_FORWARD(sin)
QUATKIT_FORWARD(cos)
QUATKIT_FORWARD(exp)
QUATKIT_FORWARD(log)
#undef QUATKIT_FORWARD

inline __attribute__((always_inline)) double atan2(double y, double x) { return ::atan2(y, x); }
inline __attribute__((always_inline)) float atan2(float y, float x) { return ::atan2f(y, x); }
inline __attribute__((always_inline)) double pow(double x, double y) { return ::pow(x, y); }
inline __attribute__((always_inline)) float pow(float x, float y) { return ::powf(x, y); }

}  // namespace quatkit::math
