// The registration table's vocabulary: a row per ufunc, and the helpers that make one
// from a kernel. Each family's rows are in register/<family>.cpp, one translation unit
// each, as `void add_<family>_rows(table_t&)`; the build lists the files of register/
// (CMakeLists.txt) and module.cpp calls each. The loops, signatures and type lists are all
// derived from the kernel (loops/adapters.hpp).
#pragma once

#include <Python.h>
// Type numbers and the loop type only: no numpy C API call is made outside module.cpp.
#ifndef NO_IMPORT_UFUNC
#define NO_IMPORT_UFUNC
#endif
#include <numpy/ndarraytypes.h>
#include <numpy/ufuncobject.h>

#include <deque>
#include <string>
#include <type_traits>
#include <vector>

#include "loops/adapters.hpp"
#include "loops/bones.hpp"
#include "loops/sequence.hpp"
#include "loops/track.hpp"
#include "quatkit/algebra.hpp"

namespace quatkit::registry {

// One registered ufunc. numpy keeps pointers into funcs, data and types for the life
// of the ufunc, so rows live in a deque (stable addresses) for the life of the process.
struct ufunc_row {
  const char* name;
  const char* arguments;  // façade argument names, for error messages
  const char* doc;
  std::string signature;
  int nin, nout;
  PyUFuncGenericFunction funcs[2];
  void* data[2] = {nullptr, nullptr};
  std::vector<char> types;
};

// A row from the float32 and float64 instantiations of one loop (loops/adapters.hpp
// or loops/sequence.hpp). The float32 loop first, then float64: numpy's type
// resolution then picks float32 for float16/bool/small integers and float64 for wider
// ones, as it does for np.sin.
template <class F, class D> ufunc_row row_of(const char* name, const char* arguments, const char* doc) {
  static_assert(std::is_same_v<typename F::scalar, float> && std::is_same_v<typename D::scalar, double>);
  static_assert(F::nin == D::nin && F::nout == D::nout);
  ufunc_row r{name, arguments, doc, F::signature(), F::nin, F::nout, {}, {}, {}};
  r.funcs[0] = &F::loop;
  r.funcs[1] = &D::loop;
  r.types.assign(F::nargs, NPY_FLOAT);
  r.types.insert(r.types.end(), D::nargs, NPY_DOUBLE);
  return r;
}

template <class KernelF, class KernelD> ufunc_row row(const char* name, const char* arguments, const char* doc) {
  return row_of<quatkit::loops::gufunc<KernelF>, quatkit::loops::gufunc<KernelD>>(name, arguments, doc);
}

// A row for a kernel over a core dimension n (loops/sequence.hpp), e.g. "(n,4),(n)->(4)".
template <auto KernelF, auto KernelD>
ufunc_row sequence_row(const char* name, const char* arguments, const char* doc) {
  return row_of<quatkit::loops::sequence_gufunc<KernelF>, quatkit::loops::sequence_gufunc<KernelD>>(name, arguments,
                                                                                                    doc);
}

// A skinning row (loops/bones.hpp): float32 and float64 loops whose bone-index
// operand is npy_intp in both.
template <template <class> class Kernel>
ufunc_row bones_row(const char* name, const char* arguments, const char* doc) {
  using F = quatkit::loops::bones_gufunc<Kernel<float>, float>;
  using D = quatkit::loops::bones_gufunc<Kernel<double>, double>;
  ufunc_row r = row_of<F, D>(name, arguments, doc);
  r.types[F::index_operand] = NPY_INTP;
  r.types[F::nargs + D::index_operand] = NPY_INTP;
  return r;
}

#define QK_SEQUENCE_ROW(kernel, arguments, doc) \
  sequence_row<&quatkit::kernel<float>, &quatkit::kernel<double>>(#kernel, arguments, doc)

// A keyframe track "track_<segment>": times, keys (for squad also the control points)
// and a query time, evaluated a block of queries at a time through the segment
// kernel's vectorised loop (loops/track.hpp); a query held at an end of the track gives
// the normalized key it holds.
// The segment kernel is the segment ufunc's own (segment_kernel<T>, fast path and all),
// so that a query's result is that ufunc's for its keys and local time.
template <class SegmentF, class SegmentD, bool Squad>
ufunc_row track_row(const char* name, const char* arguments, const char* doc) {
  using quatkit::loops::track_gufunc;
  return row_of<track_gufunc<SegmentF, Squad, &quatkit::normalize<float>>,
                track_gufunc<SegmentD, Squad, &quatkit::normalize<double>>>(name, arguments, doc);
}

#define QK_TRACK_ROW(segment, squad, arguments, doc) \
  track_row<quatkit::segment##_kernel<float>, quatkit::segment##_kernel<double>, squad>("track_" #segment, arguments, doc)

// A keyframe track of poses "track_<segment>": times, rotation and translation keys and
// a query time to a pose, through a pose segment kernel (loops/track.hpp).
template <class SegmentF, class SegmentD>
ufunc_row pose_track_row(const char* name, const char* arguments, const char* doc) {
  using quatkit::loops::pose_track_gufunc;
  return row_of<pose_track_gufunc<SegmentF>, pose_track_gufunc<SegmentD>>(name, arguments, doc);
}

// The segment's kernel type quatkit::segment_kernel<T>.
#define QK_POSE_TRACK_ROW(segment, arguments, doc) \
  pose_track_row<quatkit::segment##_kernel<float>, quatkit::segment##_kernel<double>>("track_" #segment, arguments, doc)

// A row for a kernel function template quatkit::name<T>; any_width (loops/adapters.hpp):
// whether it is made of correctly rounded operations only, no vector math call.
#define QK_FUNCTION_ROW(kernel, any_width, arguments, doc)                              \
  row<quatkit::loops::function_kernel<&quatkit::kernel<float>, any_width>,             \
      quatkit::loops::function_kernel<&quatkit::kernel<double>, any_width>>(#kernel, arguments, doc)
#define QK_ROW(kernel, arguments, doc) QK_FUNCTION_ROW(kernel, false, arguments, doc)
#define QK_ANY_WIDTH_ROW(kernel, arguments, doc) QK_FUNCTION_ROW(kernel, true, arguments, doc)
// A row for a kernel type template quatkit::name_kernel<T> (a fast path, or a staged kernel).
#define QK_KERNEL_ROW(name, arguments, doc) \
  row<quatkit::name##_kernel<float>, quatkit::name##_kernel<double>>(#name, arguments, doc)

// A row for one instantiation of a kernel template, under a name of its own.
#define QK_NAMED_ROW(name, kernel_f, kernel_d, arguments, doc) \
  row<quatkit::loops::function_kernel<kernel_f>, quatkit::loops::function_kernel<kernel_d>>(name, arguments, doc)

// Rows live in a deque: numpy keeps pointers into them, and appending keeps them in place.
using table_t = std::deque<ufunc_row>;

}  // namespace quatkit::registry
