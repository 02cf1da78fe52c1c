// The façade's entry points (python/quatkit/_dispatch.py, `raw_first`): a callable
// that takes the place of a façade function which, given exactly its ufunc's inputs
// by position and no keyword, only calls that ufunc. Such a call goes to the ufunc
// from C; any other call (keywords, another number of arguments), and one the ufunc
// refuses, goes to the Python function, which names the argument at fault or routes
// dask arrays. On a small call (one quaternion, one point) the Python frame and its
// **kwargs dict cost more than the rest of the façade.
//
// It passes for the Python function wherever Python asks: its names, code, globals,
// annotations, __dict__ and other attributes are the function's, `__class__` included,
// so inspect (signatures, doctest collection, help), typing.get_type_hints and
// isinstance(f, types.FunctionType) see the function. Pickling is by reference (its
// module and qualified name), as for a function; it binds as a method, and takes weak
// references, as a function does. Only what a bare call runs differs: no Python frame,
// so profilers and coverage see none, and numpy's warnings point at the caller's line.
//
// A small bare call skips numpy's dispatch too (direct::run below): when the inputs are
// exact ndarrays (or Python lists and tuples, converted as numpy converts them, and
// scalars where the core has no dimensions, cast as numpy casts them) that select one of
// the ufunc's all-float32 or all-float64 loops without a cast of an array, the result
// is allocated here and the loop numpy would run is called on it, with the arguments
// numpy would give it. Any call it cannot take goes to the ufunc as above; for an entry
// point made `direct_only` (a function whose own call of the ufunc does more than numpy's
// dispatch would: the public function's name in numpy's warnings, a dask route numpy's
// lacks), and for one made `cores_only` (a function that is its ufunc on inputs without
// loop dimensions alone), to the function.
//
// A choosing entry point (make_choosing) stands for a function whose option argument, the
// one after the ufunc's inputs, picks one of several ufuncs (`from_euler(angles, seq)`).
// A bare call is then the inputs and that option, or the inputs alone where the option
// has a default; an option that is a str among the table's keys chooses the entry point
// whose direct path runs, and every other call, or one that path declines, goes to the
// function.
//
// Either kind may carry a condition on its inputs' values that the function checks with
// an error of its own (inputs_pass: from_davenport's axes, pose_from_matrix's last rows):
// the direct path declines a call whose inputs fail it, and the function raises.
#pragma once

#include <Python.h>
#if PY_VERSION_HEX < 0x030C0000
#include <structmember.h>  // T_PYSSIZET, READONLY (in Python.h from 3.12 as Py_T_PYSSIZET, Py_READONLY)
#endif

// The numpy C API of the including translation unit (module.cpp, which imports it).
#include <numpy/arrayobject.h>
#include <numpy/arrayscalars.h>
#include <numpy/ufuncobject.h>

#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "loops/fp_flags.hpp"

namespace quatkit::entry {

// No tp_clear: function and ufunc are never NULL. A cycle through the function's
// globals (its module's dict holds this object) is broken by clearing that dict.
struct object {
  PyObject_HEAD
  PyObject* function;  // the façade's Python function
  PyObject* ufunc;
  Py_ssize_t nin;
  vectorcallfunc vectorcall;
  PyObject* weak_references;
  int loops[2];  // the ufunc's loop over float32 and over float64 operands alone; -1: none
  // The function is the ufunc only on bare cores (each array input of its core's
  // dimensions alone, no loop dimension): make_continuous, whose sequence axis is the
  // first. Another bare call goes to the function, never to the ufunc.
  bool cores_only;
  // A bare call the direct path declines goes to the function, never to the ufunc (set
  // with cores_only, and for every choosing entry point and its choices).
  bool direct_only;
  // A choosing entry point's table, option value (an exact str) -> the direct_only entry
  // point of its ufunc, and the option's default (nullptr: none); both nullptr otherwise.
  // `ufunc`, `nin` and `loops` are then those of one of the choices: every choice's ufunc
  // takes `nin` inputs.
  PyObject* choices;
  PyObject* default_choice;
  // A condition on the inputs' values that the function checks with an error of its own
  // (from_davenport's axes, pose_from_matrix's last rows), tested on the direct path's
  // arrays once they are of the loop's type: a bare call whose inputs fail it goes to the
  // function (the entry point is direct_only). nullptr: none; `check_bound` is its parameter.
  bool (*inputs_pass)(PyArrayObject* const* inputs, double bound);
  double check_bound;
};

namespace direct {

// A bare call runs directly while its operands total at most this many bytes. Larger
// calls go through numpy, which releases the GIL around the loop; this path holds it.
inline constexpr npy_intp most_bytes = npy_intp(64) << 10;
inline constexpr int most_operands = 8;
inline constexpr int most_core_dims = 16;  // over all operands

// The index of the ufunc's loop whose operands are all of type `type`, or -1.
inline int loop_of(const PyUFuncObject* u, char type) {
  for (int k = 0; k < u->ntypes; ++k) {
    bool all = true;
    for (int a = 0; a < u->nargs; ++a) all = all && u->types[k * u->nargs + a] == type;
    if (all) return k;
  }
  return -1;
}

// numpy's choice between the two float loops for an input array of type `type`, as its
// type resolution makes it (the first loop every input casts to safely): 0 for float32,
// 1 for float64, -1 for a type this path leaves to numpy.
inline int precision_of(int type) {
  if (type == NPY_FLOAT) return 0;
  if (type == NPY_DOUBLE) return 1;
  if (!PyTypeNum_ISBOOL(type) && !PyTypeNum_ISINTEGER(type)) return -1;
  return PyArray_CanCastSafely(type, NPY_FLOAT) ? 0 : PyArray_CanCastSafely(type, NPY_DOUBLE) ? 1 : -1;
}

// numpy's descriptors of the builtin float types (one per process; references held for
// good), indexed by precision: 0 float32, 1 float64. Set at import (descriptors()).
inline PyArray_Descr* floats[2] = {nullptr, nullptr};
// Whether the running numpy promotes by value (numpy 1: legacy casting) rather than by
// NEP 50's rules (numpy 2), which this path follows. Set at import (descriptors()).
inline bool value_based_casting = false;
inline bool descriptors() {
  value_based_casting = PyArray_GetNDArrayCFeatureVersion() < NPY_2_0_API_VERSION;
  floats[0] = PyArray_DescrFromType(NPY_FLOAT);
  floats[1] = PyArray_DescrFromType(NPY_DOUBLE);
  return floats[0] != nullptr && floats[1] != nullptr;
}

// A scalar input: a numpy float64 or float32 scalar (strong: its type counts as a 0-d
// array's does), or a Python float or int (weak, NEP 50: cast to the type of the float
// operands beside it).
enum class scalar_kind : unsigned char { none, float64, float32, weak_float, weak_int };

// The kind of `a` and its value in `slot`: a float64's, a Python float's and a Python
// int's (of at most 53 bits: exact) as a double; a float32's as its own bits, in the
// slot's first bytes (a conversion would quiet a signalling NaN). none for anything else
// (bool, a larger integer, another numpy scalar).
inline scalar_kind scalar_of(PyObject* a, double& slot) {
  if (PyFloat_CheckExact(a)) {
    slot = PyFloat_AS_DOUBLE(a);
    return scalar_kind::weak_float;
  }
  if (PyLong_CheckExact(a)) {
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(a, &overflow);
    constexpr long long exact = 1LL << 53;
    if (overflow != 0 || v < -exact || v > exact) return scalar_kind::none;  // (never -1 with an error: a Python int)
    slot = static_cast<double>(v);
    return scalar_kind::weak_int;
  }
  if (Py_IS_TYPE(a, &PyDoubleArrType_Type)) {
    slot = PyArrayScalar_VAL(a, Double);
    return scalar_kind::float64;
  }
  if (Py_IS_TYPE(a, &PyFloatArrType_Type)) {
    std::memcpy(&slot, &PyArrayScalar_VAL(a, Float), sizeof(float));
    return scalar_kind::float32;
  }
  return scalar_kind::none;
}

// A scalar's slot rewritten as the loop of `precision` reads it (0 float32, 1 float64),
// the cast numpy makes; false where numpy's cast would raise a flag or round an integer,
// which the call leaves to numpy: a float32 signalling NaN widened to float64, a Python
// float beyond float32's normal range (not 0, infinite or NaN), a Python int of more than
// 24 bits into float32. Under value-based casting numpy 1 chooses the float32 loop for a
// Python scalar beside float32 arrays only where its value's smallest type allows it: an
// int in [-2^15, 2^16) and a float below 3.4e38 in magnitude (or infinite or NaN); any
// other goes to numpy, whose float64 loop it selects.
inline bool cast_scalar(scalar_kind kind, double& slot, int precision) {
  if (kind == scalar_kind::float32) {
    if (precision == 0) return true;  // its own bits
    float f;
    std::memcpy(&f, &slot, sizeof f);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    if (std::isnan(f) && (bits & 0x00400000u) == 0) return false;  // the quiet bit clear
    slot = static_cast<double>(f);
    return true;
  }
  if (precision == 1) return true;  // float64 values as read
  const double m = std::fabs(slot);
  const bool fits = kind == scalar_kind::weak_int
                        ? (value_based_casting ? slot >= -32768.0 && slot < 65536.0 : m <= 16777216.0)
                        : m == 0 || !std::isfinite(m) ||
                              (m >= double(FLT_MIN) && (value_based_casting ? m < 3.4e38 : m <= double(FLT_MAX)));
  if (!fits) return false;
  const float f = static_cast<float>(slot);
  std::memcpy(&slot, &f, sizeof f);
  return true;
}

// A flat list or tuple of at most 16 exact Python floats and ints (of at most 53 bits:
// exact) as the float64 array numpy's conversion gives it, or the int64 array's values
// cast to float64 where all are ints (the loop numpy picks for int64 is float64's, and
// the cast is exact); `any_float` says whether a float was among them (numpy's array is
// then float64, and of a float type: a weak scalar beside it takes its type). nullptr
// with no error set for anything else (numpy converts it), with one set when no memory.
inline PyObject* flat_numbers(PyObject* a, bool& any_float) {
  const Py_ssize_t n = PySequence_Fast_GET_SIZE(a);
  if (n == 0 || n > 16) return nullptr;
  PyObject** items = PySequence_Fast_ITEMS(a);
  double values[16];
  for (Py_ssize_t k = 0; k < n; ++k) {
    PyObject* x = items[k];
    if (PyFloat_CheckExact(x)) {
      values[k] = PyFloat_AS_DOUBLE(x);
      any_float = true;
    } else if (PyLong_CheckExact(x)) {
      int overflow = 0;
      const long long v = PyLong_AsLongLongAndOverflow(x, &overflow);
      constexpr long long exact = 1LL << 53;
      if (overflow != 0 || v < -exact || v > exact) return nullptr;
      values[k] = static_cast<double>(v);
    } else {
      return nullptr;
    }
  }
  npy_intp shape[1] = {n};
  Py_INCREF(floats[1]);  // the reference PyArray_NewFromDescr takes
  PyObject* r = PyArray_NewFromDescr(&PyArray_Type, floats[1], 1, shape, nullptr, nullptr, 0, nullptr);
  if (r != nullptr) std::memcpy(PyArray_DATA(reinterpret_cast<PyArrayObject*>(r)), values, sizeof(double) * n);
  return r;
}

// The operands of one call: references owned here (converted lists and tuples, and the
// outputs), released when the call is done.
struct operands {
  PyObject* owned[most_operands] = {};
  ~operands() {
    for (PyObject* o : owned) Py_XDECREF(o);
  }
};

// The ufunc's result for `args` (e->nin positional inputs), computed directly; nullptr
// with no error set when numpy is to take the call (an operand this path leaves to it,
// or floating-point flags raised: numpy's error state then decides what they mean), and
// nullptr with an error set when an allocation failed.
//
// Taken: inputs that are exact ndarrays (no subclass, no __array_ufunc__ of their own),
// aligned, C-contiguous, in native byte order, all float32 or all float64 (the ufunc's
// loop of that type); Python lists and tuples, converted by numpy's own conversion, of a
// float type or an integer or bool type that numpy casts safely to the loop's (the float32
// loop for bool and 8- and 16-bit integers, as numpy picks it); for an input without core
// dimensions (an interpolation's t, an exponent), a numpy float32 or float64 scalar (of
// that type, as a 0-d array is), or a Python float or int beside an operand of a float
// type (numpy's weak scalars, cast to the loop's type where cast_scalar takes the cast);
// core dimensions that fit the
// signature; loop dimensions where each input has all of them or a single element; no
// empty operand.
inline PyObject* run(const object* e, PyObject* const* args) {
  const auto* u = reinterpret_cast<const PyUFuncObject*>(e->ufunc);
  const int nin = u->nin, nout = u->nout, nargs = u->nargs;
  if (nargs > most_operands || !u->core_enabled || u->core_offsets[nargs - 1] + u->core_num_dims[nargs - 1] > most_core_dims)
    return nullptr;

  operands held;
  PyArrayObject* in[most_operands] = {};
  double value[most_operands];  // the scalar inputs (scalar_of), then as the loop reads them
  scalar_kind kind[most_operands] = {};
  int precision = -1;       // the loop: 0 float32, 1 float64
  bool float_typed = false;  // an input of a float type (array, list or numpy scalar) chose it
  bool any_weak = false;
  // For numpy 1's value-based casting, which reads 0-d operands by their value:
  bool double_zero_d = false;       // a numpy float64 scalar or 0-d float64 array
  bool single_array = false;        // a float32 array (exact or converted)
  bool float_dimensioned = false;   // an operand of a float type with one dimension or more
  for (int i = 0; i < nin; ++i) {
    PyObject* a = args[i];
    int p;
    if (PyArray_CheckExact(a)) {
      auto* arr = reinterpret_cast<PyArrayObject*>(a);
      const PyArray_Descr* d = PyArray_DESCR(arr);
      // The builtin descriptor itself: a swapped byte order or metadata make another one.
      if (d == floats[0])
        p = 0;
      else if (d == floats[1])
        p = 1;
      else
        return nullptr;
      if (!PyArray_ISCARRAY_RO(arr)) return nullptr;
      in[i] = arr;
      single_array = single_array || p == 0;
      if (PyArray_NDIM(arr) == 0)
        double_zero_d = double_zero_d || p == 1;
      else
        float_dimensioned = true;
    } else if (PyList_CheckExact(a) || PyTuple_CheckExact(a)) {
      bool any_float = false;
      PyObject* converted = flat_numbers(a, any_float);
      if (converted == nullptr) {
        if (PyErr_Occurred()) return nullptr;  // no memory
        converted = PyArray_FromAny(a, nullptr, 0, 0, 0, nullptr);
        if (converted == nullptr) {
          PyErr_Clear();  // a ragged or otherwise refused list: numpy says so
          return nullptr;
        }
        any_float = PyArray_ISFLOAT(reinterpret_cast<PyArrayObject*>(converted));
      }
      held.owned[i] = converted;
      in[i] = reinterpret_cast<PyArrayObject*>(converted);
      p = precision_of(PyArray_TYPE(in[i]));
      if (p < 0 || !PyArray_ISNBO(PyArray_DESCR(in[i])->byteorder) || !PyArray_ISCARRAY_RO(in[i])) return nullptr;
      if (any_float) float_typed = true;
      single_array = single_array || PyArray_TYPE(in[i]) == NPY_FLOAT;
      float_dimensioned = float_dimensioned || any_float;  // a list or tuple has one dimension or more
      precision = precision < p ? p : precision;
      continue;
    } else {
      if (u->core_num_dims[i] != 0) return nullptr;
      kind[i] = scalar_of(a, value[i]);
      if (kind[i] == scalar_kind::none) return nullptr;
      if (kind[i] == scalar_kind::weak_float || kind[i] == scalar_kind::weak_int) {
        any_weak = true;  // of the type the others choose
        continue;
      }
      p = kind[i] == scalar_kind::float64 ? 1 : 0;
      double_zero_d = double_zero_d || p == 1;
    }
    if (in[i] == nullptr || PyArray_ISFLOAT(in[i])) float_typed = true;
    precision = precision < p ? p : precision;
  }
  // A weak scalar beside integer or bool operands alone makes numpy choose by the value's
  // kind (a Python float makes float64 of them): numpy's.
  if (any_weak && !float_typed) return nullptr;
  // numpy 1's value-based casting reads a 0-d float64 operand beside float32 arrays by
  // its value (the float32 loop unless it overflows float32), and a Python scalar by its
  // type (a Python float as float64) where no operand with dimensions is of a float type:
  // numpy's.
  if (value_based_casting && ((double_zero_d && single_array) || (any_weak && !float_dimensioned))) return nullptr;
  const int loop = e->loops[precision];
  if (loop < 0) return nullptr;
  const int type = precision ? NPY_DOUBLE : NPY_FLOAT;
  const npy_intp itemsize = precision ? npy_intp(sizeof(double)) : npy_intp(sizeof(float));
  for (int i = 0; i < nin; ++i) {
    if (kind[i] != scalar_kind::none) {
      if (!cast_scalar(kind[i], value[i], precision)) return nullptr;
      continue;
    }
    if (PyArray_TYPE(in[i]) == type) continue;
    if (held.owned[i] == nullptr) return nullptr;  // an exact array of the other float type: numpy casts it
    // A converted list of an integer or bool type, or of the other float type, cast as
    // numpy casts it into the loop (safely: the loop is the first that takes it).
    if (!PyArray_CanCastSafely(PyArray_TYPE(in[i]), type)) return nullptr;
    PyObject* cast = PyArray_FromArray(in[i], PyArray_DescrFromType(type), NPY_ARRAY_CARRAY_RO);
    if (cast == nullptr) {
      PyErr_Clear();
      return nullptr;
    }
    Py_SETREF(held.owned[i], cast);
    in[i] = reinterpret_cast<PyArrayObject*>(cast);
  }

  // Core dimensions: the signature's fixed sizes, and the sizes of its named ones as the
  // inputs give them (the same wherever a name recurs).
  npy_intp dims[1 + most_core_dims];  // the loop's count, then each distinct core dimension's size
  for (int ix = 0; ix < u->core_num_dim_ix; ++ix) dims[1 + ix] = u->core_dim_sizes[ix];
  for (int ix = 0; ix < u->core_num_dim_ix; ++ix)
    if (u->core_dim_flags[ix] & ~npy_uint32(UFUNC_CORE_DIM_SIZE_INFERRED)) return nullptr;  // "?" dimensions
  npy_intp loop_shape[NPY_MAXDIMS];
  npy_intp elements[most_operands];  // each input's loop elements: the product of its loop dimensions
  int loop_ndim = 0;
  for (int i = 0; i < nin; ++i) {
    if (in[i] == nullptr) continue;
    const int ndim = PyArray_NDIM(in[i]), core = u->core_num_dims[i];
    const npy_intp* shape = PyArray_DIMS(in[i]);
    if (ndim < core || (e->cores_only && ndim != core)) return nullptr;
    for (int c = 0; c < core; ++c) {
      const int ix = u->core_dim_ixs[u->core_offsets[i] + c];
      const npy_intp size = shape[ndim - core + c];
      if (dims[1 + ix] < 0) dims[1 + ix] = size;
      if (dims[1 + ix] != size) return nullptr;
    }
    // Loop dimensions broadcast as numpy does them (aligned at the right).
    const int lead = ndim - core;
    if (lead > loop_ndim) {
      for (int k = loop_ndim - 1; k >= 0; --k) loop_shape[k + lead - loop_ndim] = loop_shape[k];
      for (int k = 0; k < lead - loop_ndim; ++k) loop_shape[k] = 1;
      loop_ndim = lead;
    }
    npy_intp count = 1;
    for (int k = 0; k < lead; ++k) {
      npy_intp& have = loop_shape[loop_ndim - lead + k];
      const npy_intp size = shape[k];
      if (size != have && size != 1 && have != 1) return nullptr;
      if (have == 1) have = size;
      count *= size;
    }
    elements[i] = count;
  }
  npy_intp n = 1;
  for (int k = 0; k < loop_ndim; ++k) n *= loop_shape[k];
  if (n == 0) return nullptr;

  // The operands: pointers, outer strides (the core's bytes, or 0 for an input of one
  // element against several), core strides (C order).
  char* data[most_operands];
  npy_intp steps[most_operands + most_core_dims];
  npy_intp bytes = 0;
  auto core_strides = [&](int a) {
    npy_intp stride = itemsize;
    const int core = u->core_num_dims[a];
    for (int c = core - 1; c >= 0; --c) {
      steps[nargs + u->core_offsets[a] + c] = stride;
      stride *= dims[1 + u->core_dim_ixs[u->core_offsets[a] + c]];
    }
    return stride;  // the bytes of one element's core
  };
  for (int i = 0; i < nin; ++i) {
    const npy_intp core = core_strides(i);
    if (in[i] == nullptr) {
      data[i] = reinterpret_cast<char*>(&value[i]);
      steps[i] = 0;
      continue;
    }
    if (core == 0) return nullptr;  // an empty core
    if (elements[i] != n && elements[i] != 1) return nullptr;
    steps[i] = elements[i] == n ? core : 0;
    data[i] = PyArray_BYTES(in[i]);
    bytes += elements[i] * core;
  }
  npy_intp shapes[most_operands][NPY_MAXDIMS];  // the outputs'
  for (int o = 0; o < nout; ++o) {
    const int a = nin + o, core = u->core_num_dims[a];
    if (loop_ndim + core > NPY_MAXDIMS) return nullptr;
    for (int k = 0; k < loop_ndim; ++k) shapes[o][k] = loop_shape[k];
    for (int c = 0; c < core; ++c) {
      const npy_intp size = dims[1 + u->core_dim_ixs[u->core_offsets[a] + c]];
      if (size <= 0) return nullptr;  // a name no input gives, or an empty output
      shapes[o][loop_ndim + c] = size;
    }
    steps[a] = core_strides(a);
    bytes += n * steps[a];
  }
  if (bytes > most_bytes) return nullptr;
  if (e->inputs_pass != nullptr && !e->inputs_pass(in, e->check_bound)) return nullptr;
  // A 0-d output (no loop and no core dimension) is computed here and made numpy's
  // scalar of it, as PyArray_Return makes one of a 0-d array: no array in between.
  double scalars[most_operands];  // room for one float32 or float64 each
  for (int o = 0; o < nout; ++o) {
    const int a = nin + o;
    if (loop_ndim + u->core_num_dims[a] == 0) {
      data[a] = reinterpret_cast<char*>(&scalars[o]);
      continue;
    }
    PyArray_Descr* descr = floats[precision];
    Py_INCREF(descr);  // the reference PyArray_NewFromDescr takes
    PyObject* r = PyArray_NewFromDescr(&PyArray_Type, descr, loop_ndim + u->core_num_dims[a], shapes[o], nullptr,
                                       nullptr, 0, nullptr);
    if (r == nullptr) return nullptr;  // with numpy's MemoryError
    held.owned[a] = r;
    data[a] = PyArray_BYTES(reinterpret_cast<PyArrayObject*>(r));
  }

  // The loop, as numpy runs it: flags cleared first (written only where one is up: the
  // register write costs more than the read), read after. Any raised one is for numpy's
  // error state to handle (ignore, warn, raise, call, log), so numpy runs it.
  dims[0] = n;
  if (quatkit::loops::fp_flags_raised()) quatkit::loops::fp_flags_clear();
  u->functions[loop](data, dims, steps, u->data[loop]);
  if (quatkit::loops::fp_flags_raised()) {
    quatkit::loops::fp_flags_clear();
    return nullptr;
  }

  // numpy's result: a numpy scalar for a 0-d output, a tuple for several.
  auto result_of = [&](int o) {
    PyObject* r = held.owned[nin + o];
    if (r == nullptr) return PyArray_Scalar(data[nin + o], floats[precision], nullptr);
    held.owned[nin + o] = nullptr;
    return r;  // an array of one dimension or more, which PyArray_Return returns as it is
  };
  if (nout == 1) return result_of(0);
  PyObject* results = PyTuple_New(nout);
  if (results == nullptr) return nullptr;
  for (int o = 0; o < nout; ++o) {
    PyObject* r = result_of(o);
    if (r == nullptr) {
      Py_DECREF(results);
      return nullptr;
    }
    PyTuple_SET_ITEM(results, o, r);
  }
  return results;
}

}  // namespace direct

// The entry point whose direct path takes a bare call of `nargs` positional arguments:
// `e` itself for `e->nin` of them, or for a choosing entry point the choice its option
// names (given after the inputs, or its default); nullptr for a call that is not bare
// (the function's to run).
inline const object* bare(const object* e, PyObject* const* args, Py_ssize_t nargs) {
  if (e->choices == nullptr) return nargs == e->nin ? e : nullptr;
  PyObject* option = nargs == e->nin + 1 ? args[e->nin] : nargs == e->nin ? e->default_choice : nullptr;
  // An exact str hashes and compares without running Python code, and so without an error.
  if (option == nullptr || !PyUnicode_CheckExact(option)) return nullptr;
  return reinterpret_cast<const object*>(PyDict_GetItemWithError(e->choices, option));
}

inline PyObject* call(PyObject* self, PyObject* const* args, size_t nargsf, PyObject* kwnames) {
  auto* e = reinterpret_cast<object*>(self);
  const bool keywords = kwnames != nullptr && PyTuple_GET_SIZE(kwnames) != 0;
  if (const object* chosen = keywords ? nullptr : bare(e, args, PyVectorcall_NARGS(nargsf))) {
    if (PyObject* result = direct::run(chosen, args)) return result;
    if (PyErr_Occurred()) return nullptr;
    if (chosen->direct_only) return PyObject_Vectorcall(e->function, args, nargsf, kwnames);
    if (PyObject* result = PyObject_Vectorcall(e->ufunc, args, e->nin, nullptr)) return result;
    // The function is asked again only where it has something to add: the argument
    // to name (ValueError, TypeError: numpy's refusals), or a dask array, which
    // numpy hands to dask and dask refuses with a ValueError. Any other error (a
    // FloatingPointError under np.errstate, a warning raised as an error, MemoryError)
    // comes from the one run, not from a second.
    if (!PyErr_ExceptionMatches(PyExc_ValueError) && !PyErr_ExceptionMatches(PyExc_TypeError)) return nullptr;
    PyErr_Clear();
  }
  return PyObject_Vectorcall(e->function, args, nargsf, kwnames);
}

// Names answered by the function: every one outside the double-underscore protocol
// names, and of those the function's data. The others (hashing, comparison, pickling,
// calling, binding, ...) are this object's own, so that they agree with its slots.
inline bool functions_attribute(PyObject* name) {
  static const char* const data[] = {"__name__",     "__qualname__", "__module__",     "__doc__",     "__code__",
                                     "__globals__",  "__defaults__", "__kwdefaults__", "__annotations__",
                                     "__dict__",     "__closure__",  "__builtins__",   "__type_params__",
                                     "__wrapped__",  "__signature__", "__class__"};
  Py_ssize_t size = 0;
  const char* s = PyUnicode_AsUTF8AndSize(name, &size);
  if (s == nullptr) {
    PyErr_Clear();
    return false;
  }
  if (size < 4 || std::strncmp(s, "__", 2) != 0 || std::strcmp(s + size - 2, "__") != 0) return true;
  for (const char* d : data)
    if (std::strcmp(s, d) == 0) return true;
  return false;
}

inline PyObject* get_attribute(PyObject* self, PyObject* name) {
  if (!functions_attribute(name)) return PyObject_GenericGetAttr(self, name);
  PyObject* value = PyObject_GetAttr(reinterpret_cast<object*>(self)->function, name);
  if (value != nullptr || !PyErr_ExceptionMatches(PyExc_AttributeError)) return value;
  PyErr_Clear();
  return PyObject_GenericGetAttr(self, name);
}

inline int set_attribute(PyObject* self, PyObject* name, PyObject* value) {
  return PyObject_SetAttr(reinterpret_cast<object*>(self)->function, name, value);
}

inline PyObject* repr(PyObject* self) { return PyObject_Repr(reinterpret_cast<object*>(self)->function); }

inline PyObject* bind(PyObject* self, PyObject* instance, PyObject*) {
  if (instance == nullptr || instance == Py_None) return Py_NewRef(self);
  return PyMethod_New(self, instance);
}

// pickle saves a string from __reduce__ as a global: the module's attribute of that
// qualified name, which is this object.
inline PyObject* reduce(PyObject* self, PyObject*) {
  return PyObject_GetAttrString(reinterpret_cast<object*>(self)->function, "__qualname__");
}

inline int traverse(PyObject* self, visitproc visit, void* arg) {
  auto* e = reinterpret_cast<object*>(self);
  Py_VISIT(Py_TYPE(self));
  Py_VISIT(e->function);
  Py_VISIT(e->ufunc);
  Py_VISIT(e->choices);
  Py_VISIT(e->default_choice);
  return 0;
}

inline void dealloc(PyObject* self) {
  auto* e = reinterpret_cast<object*>(self);
  PyTypeObject* type = Py_TYPE(self);
  PyObject_GC_UnTrack(self);
  if (e->weak_references != nullptr) PyObject_ClearWeakRefs(self);
  Py_DECREF(e->function);
  Py_DECREF(e->ufunc);
  Py_XDECREF(e->choices);
  Py_XDECREF(e->default_choice);
  type->tp_free(self);
  Py_DECREF(type);
}

// __doc__ as a data descriptor of the type as well: pydoc reads it through
// object.__getattribute__, past get_attribute, and would find the type's None.
inline PyObject* get_doc(PyObject* self, void*) {
  return PyObject_GetAttrString(reinterpret_cast<object*>(self)->function, "__doc__");
}
inline int set_doc(PyObject* self, PyObject* value, void*) {
  return PyObject_SetAttrString(reinterpret_cast<object*>(self)->function, "__doc__", value);
}
inline PyGetSetDef getset[] = {
    {"__doc__", get_doc, set_doc, nullptr, nullptr},
    {nullptr, nullptr, nullptr, nullptr, nullptr},
};

inline PyMethodDef methods[] = {
    {"__reduce__", reduce, METH_NOARGS, "By reference, as a function is pickled."},
    {nullptr, nullptr, 0, nullptr},
};

#if PY_VERSION_HEX >= 0x030C0000
#define QUATKIT_MEMBER_SSIZE Py_T_PYSSIZET
#define QUATKIT_MEMBER_READONLY Py_READONLY
#else
#define QUATKIT_MEMBER_SSIZE T_PYSSIZET
#define QUATKIT_MEMBER_READONLY READONLY
#endif
inline PyMemberDef members[] = {
    {"__vectorcalloffset__", QUATKIT_MEMBER_SSIZE, offsetof(object, vectorcall), QUATKIT_MEMBER_READONLY, nullptr},
    {"__weaklistoffset__", QUATKIT_MEMBER_SSIZE, offsetof(object, weak_references), QUATKIT_MEMBER_READONLY, nullptr},
    {nullptr, 0, 0, 0, nullptr},
};
#undef QUATKIT_MEMBER_SSIZE
#undef QUATKIT_MEMBER_READONLY

inline PyType_Slot slots[] = {
    {Py_tp_call, reinterpret_cast<void*>(PyVectorcall_Call)},
    {Py_tp_getattro, reinterpret_cast<void*>(get_attribute)},
    {Py_tp_setattro, reinterpret_cast<void*>(set_attribute)},
    {Py_tp_repr, reinterpret_cast<void*>(repr)},
    {Py_tp_descr_get, reinterpret_cast<void*>(bind)},
    {Py_tp_traverse, reinterpret_cast<void*>(traverse)},
    {Py_tp_dealloc, reinterpret_cast<void*>(dealloc)},
    {Py_tp_methods, methods},
    {Py_tp_members, members},
    {Py_tp_getset, getset},
    {0, nullptr},
};

inline PyType_Spec spec = {
    "quatkit._core.entry_point", sizeof(object), 0,
    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC | Py_TPFLAGS_HAVE_VECTORCALL | Py_TPFLAGS_DISALLOW_INSTANTIATION |
        Py_TPFLAGS_IMMUTABLETYPE,
    slots,
};

// The type, made once at import (module.cpp), with the descriptors the direct path compares.
inline PyObject* type() {
  static PyObject* const t = direct::descriptors() ? PyType_FromSpec(&spec) : nullptr;
  return t;
}

// An entry point for `function` that calls `ufunc` directly (see above; `cores_only`:
// on bare cores alone, see object; `direct_only`: a call the direct path declines runs
// the function; `inputs_pass` and `check_bound`: the inputs' condition, see object, or
// nullptr); nullptr with a Python error set for anything but a ufunc.
inline PyObject* make(PyObject* function, PyObject* ufunc, bool cores_only = false, bool direct_only = false,
                      bool (*inputs_pass)(PyArrayObject* const*, double) = nullptr, double check_bound = 0) {
  PyObject* nin = PyObject_GetAttrString(ufunc, "nin");
  if (nin == nullptr) return nullptr;
  const Py_ssize_t n = PyLong_AsSsize_t(nin);
  Py_DECREF(nin);
  if (n < 0) return nullptr;
  PyTypeObject* t = reinterpret_cast<PyTypeObject*>(type());
  if (t == nullptr) return nullptr;
  auto* e = PyObject_GC_New(object, t);
  if (e == nullptr) return nullptr;
  e->function = Py_NewRef(function);
  e->ufunc = Py_NewRef(ufunc);
  e->nin = n;
  e->vectorcall = call;
  e->weak_references = nullptr;
  const auto* u = reinterpret_cast<const PyUFuncObject*>(ufunc);
  e->loops[0] = direct::loop_of(u, NPY_FLOAT);
  e->loops[1] = direct::loop_of(u, NPY_DOUBLE);
  e->cores_only = cores_only;
  e->direct_only = cores_only || direct_only;
  e->choices = nullptr;
  e->default_choice = nullptr;
  e->inputs_pass = inputs_pass;
  e->check_bound = check_bound;
  PyObject_GC_Track(e);
  return reinterpret_cast<PyObject*>(e);
}

// A choosing entry point for `function` (see above): `table` is a dict of exact str
// option values to ufuncs, all of one number of inputs; `default_choice` one of its
// keys or nullptr; `inputs_pass` and `check_bound` the inputs' condition (object) of
// every choice (the direct path runs only a choice), or nullptr. The caller checks the types; nullptr with a Python error
// set on failure.
inline PyObject* make_choosing(PyObject* function, PyObject* table, PyObject* default_choice,
                               bool (*inputs_pass)(PyArrayObject* const*, double) = nullptr, double check_bound = 0) {
  PyObject* choices = PyDict_New();
  if (choices == nullptr) return nullptr;
  PyObject* first = nullptr;  // a choice, borrowed from `choices`
  Py_ssize_t at = 0;
  PyObject *option, *ufunc;
  while (PyDict_Next(table, &at, &option, &ufunc)) {
    PyObject* choice = make(function, ufunc, false, true, inputs_pass, check_bound);
    if (choice == nullptr || PyDict_SetItem(choices, option, choice) < 0) {
      Py_XDECREF(choice);
      Py_DECREF(choices);
      return nullptr;
    }
    Py_DECREF(choice);  // held by `choices`
    if (first == nullptr) first = choice;
    if (reinterpret_cast<object*>(choice)->nin != reinterpret_cast<object*>(first)->nin) {
      Py_DECREF(choices);
      PyErr_SetString(PyExc_ValueError, "entry_point_choosing: every ufunc of `table` must take as many inputs");
      return nullptr;
    }
  }
  if (first == nullptr) {
    Py_DECREF(choices);
    PyErr_SetString(PyExc_ValueError, "entry_point_choosing: `table` must not be empty");
    return nullptr;
  }
  auto* one = reinterpret_cast<object*>(first);
  PyObject* made = make(function, one->ufunc, false, true);
  if (made == nullptr) {
    Py_DECREF(choices);
    return nullptr;
  }
  auto* e = reinterpret_cast<object*>(made);
  e->choices = choices;
  e->default_choice = Py_XNewRef(default_choice);
  return made;
}

}  // namespace quatkit::entry
