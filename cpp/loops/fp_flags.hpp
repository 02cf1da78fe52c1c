// The floating-point exception flags numpy reports as warnings: read, cleared and
// raised around the loops (adapters.hpp checks them after each block, pool.hpp carries
// a worker's flags back to the caller, track.hpp leaves none behind from its table).
//
// On x86-64 they go through the SSE control register (MXCSR) alone: the kernels compute
// in SSE/AVX registers only (x86-64 uses no x87 for float or double), while <cfenv> also
// stores and reloads the x87 environment (fnstenv, fldenv) on every call. numpy reads
// the flags back with fetestexcept, which includes MXCSR's bits. Elsewhere <cfenv>.
#pragma once

#include <cfenv>

#if defined(__SSE2__) && defined(__x86_64__)
#include <emmintrin.h>
#endif

namespace quatkit::loops {

// The floating-point exceptions numpy reports as warnings.
inline constexpr int reported_fp_flags = FE_DIVBYZERO | FE_INVALID | FE_OVERFLOW | FE_UNDERFLOW;

#if defined(__SSE2__) && defined(__x86_64__)
// glibc's FE_* bits are MXCSR's status bits.
static_assert(FE_INVALID == 0x01 && FE_DIVBYZERO == 0x04 && FE_OVERFLOW == 0x08 && FE_UNDERFLOW == 0x10,
              "FE_* are MXCSR's status bits");
inline int fp_flags_raised() { return static_cast<int>(_mm_getcsr()) & reported_fp_flags; }
inline void fp_flags_clear() { _mm_setcsr(_mm_getcsr() & ~static_cast<unsigned>(reported_fp_flags)); }
inline void fp_flags_raise(int flags) { _mm_setcsr(_mm_getcsr() | static_cast<unsigned>(flags & reported_fp_flags)); }
#else
inline int fp_flags_raised() { return std::fetestexcept(reported_fp_flags); }
inline void fp_flags_clear() { std::feclearexcept(reported_fp_flags); }
inline void fp_flags_raise(int flags) { std::feraiseexcept(flags & reported_fp_flags); }
#endif

}  // namespace quatkit::loops
