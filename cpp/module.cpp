// quatkit._core: registers every kernel as a numpy generalized ufunc.
//
// The registration table is the whole public surface of the extension: one row per
// ufunc, naming it, its kernel, its argument names and its docstring, a file of rows per
// family in register/ (register/rows.hpp). This file turns the rows into ufuncs.
#include <pybind11/pybind11.h>

#include <numpy/arrayobject.h>
#include <numpy/ufuncobject.h>

#include <cstdlib>
#include <string>

#include "entry.hpp"
#include "loops/pool.hpp"
#include "quatkit/davenport.hpp"
#include "register/rows.hpp"

namespace py = pybind11;

static_assert(std::is_same_v<npy_intp, quatkit::loops::index_t>, "numpy's npy_intp must be ptrdiff_t here");
// GLM trap, pinned at compile time: memory holds x, y, z, w (GLM_FORCE_QUAT_DATA_WXYZ
// would silently reorder it; we never cast memory to glm::qua, but keep the check).
static_assert(offsetof(glm::dquat, x) == 0 && offsetof(glm::dquat, w) == 3 * sizeof(double),
              "GLM must keep the default [x, y, z, w] quaternion layout");

// One declaration and one call per file of register/: the build generates
// register_families.inc, a line QK_FAMILY(<family>) for each (CMakeLists.txt).
namespace quatkit::registry {
#define QK_FAMILY(family) void add_##family##_rows(table_t&);
#include "register_families.inc"
#undef QK_FAMILY
}  // namespace quatkit::registry

namespace {

using quatkit::registry::table_t;
using quatkit::registry::ufunc_row;

table_t& table() {
  static table_t rows = [] {
    table_t all;
#define QK_FAMILY(family) quatkit::registry::add_##family##_rows(all);
#include "register_families.inc"
#undef QK_FAMILY
    return all;
  }();
  return rows;
}

// Whether every Davenport axis set of input 1 (an array of the direct path: C-contiguous
// float32 or float64, (..., 3, 3)) passes the façade's check with `bound`, read as
// davenport_axes_fault reads it (in float64): no zero axis, no |cos| above the bound
// (NaN passes).
bool davenport_axes_pass(PyArrayObject* const* inputs, double bound) {
  PyArrayObject* axes = inputs[1];
  const npy_intp sets = PyArray_SIZE(axes) / 9;
  const bool single = PyArray_TYPE(axes) == NPY_FLOAT;
  for (npy_intp k = 0; k < sets; ++k) {
    double a[9];
    for (int c = 0; c < 9; ++c)
      a[c] = single ? double(static_cast<const float*>(PyArray_DATA(axes))[9 * k + c])
                    : static_cast<const double*>(PyArray_DATA(axes))[9 * k + c];
    const auto condition = quatkit::davenport_axes_condition_of(a);
    if (condition.zero_axis >= 0 || condition.first_middle > bound || condition.middle_last > bound) return false;
  }
  return true;
}

// Whether every matrix of input 0 (an array of the direct path: C-contiguous float32 or
// float64, (..., 4, 4)) has the last row pose_from_matrix's façade requires, exactly
// [0, 0, 0, 1] (-0 is 0; NaN fails). `bound` is unused.
bool homogeneous_last_rows_pass(PyArrayObject* const* inputs, double) {
  PyArrayObject* m = inputs[0];
  const npy_intp matrices = PyArray_SIZE(m) / 16;
  const auto exact = [matrices](const auto* data) {
    for (npy_intp k = 0; k < matrices; ++k) {
      const auto* row = data + 16 * k + 12;
      if (!(row[0] == 0 && row[1] == 0 && row[2] == 0 && row[3] == 1)) return false;
    }
    return true;
  };
  return PyArray_TYPE(m) == NPY_FLOAT ? exact(static_cast<const float*>(PyArray_DATA(m)))
                                      : exact(static_cast<const double*>(PyArray_DATA(m)));
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  if (_import_array() < 0 || _import_umath() < 0) throw py::error_already_set();
  // The pool object now, in one thread, under the GIL (its threads start on first use):
  // its fork handler is then registered before any call could be inside that
  // registration when some thread forks.
  quatkit::loops::pool();
  py::dict arguments;
  for (ufunc_row& r : table()) {
    PyObject* uf = PyUFunc_FromFuncAndDataAndSignature(r.funcs, r.data, r.types.data(), 2, r.nin, r.nout,
                                                       PyUFunc_None, r.name, r.doc, 0, r.signature.c_str());
    if (uf == nullptr) throw py::error_already_set();
    m.add_object(r.name, py::reinterpret_steal<py::object>(uf));
    py::list names;
    for (py::handle a : py::str(r.arguments).attr("split")(", ")) names.append(a);
    arguments[r.name] = py::tuple(names);
  }
  m.attr("ARGUMENTS") = arguments;

  // The bounds of set_num_threads and QUATKIT_NUM_THREADS (loops/pool.hpp): 1 to
  // max_thread_count(). An environment value outside them is ignored with a warning.
  const int max_threads = quatkit::loops::max_thread_count();
  const std::string bounds = "an integer from 1 to " + std::to_string(max_threads) +
                             " (4 × os.cpu_count(), at most 1024)";
  if (const char* env = std::getenv("QUATKIT_NUM_THREADS"); env && !quatkit::loops::thread_count_from_environment()) {
    const std::string message = "QUATKIT_NUM_THREADS must be " + bounds + ", got " + py::repr(py::str(env)).cast<std::string>() +
                                "; ignored: quatkit uses " + std::to_string(quatkit::loops::pool().threads()) + " threads";
    if (PyErr_WarnEx(PyExc_RuntimeWarning, message.c_str(), 1) < 0) throw py::error_already_set();
  }
  m.attr("MAX_NUM_THREADS") = max_threads;
  m.def(
      "set_num_threads",
      [max_threads, bounds](py::int_ n) {
        int overflow = 0;
        const long long count = PyLong_AsLongLongAndOverflow(n.ptr(), &overflow);
        if (overflow || count < 1 || count > max_threads)
          throw py::value_error("set_num_threads: `n` must be " + bounds + ", got " + py::str(n).cast<std::string>());
        py::gil_scoped_release release;  // waits for a call in another Python thread to finish
        quatkit::loops::pool().set_threads(static_cast<int>(count));
      },
      py::arg("n"), "Use n threads (the calling one included) for large batches; 1 <= n <= MAX_NUM_THREADS.");
  m.def(
      "get_num_threads", [] { return quatkit::loops::pool().threads(); },
      "The number of threads large batches are split over.");

  PyObject* entry_type = quatkit::entry::type();
  if (entry_type == nullptr) throw py::error_already_set();
  m.add_object("entry_point", py::reinterpret_borrow<py::object>(entry_type));
  m.def(
      "entry_point_for",
      [](py::object function, py::object ufunc, bool cores_only, bool direct_only, bool homogeneous) {
        if (!PyObject_TypeCheck(ufunc.ptr(), &PyUFunc_Type))
          throw py::type_error("entry_point_for: `ufunc` must be a numpy ufunc");
        if (!PyCallable_Check(function.ptr())) throw py::type_error("entry_point_for: `function` must be callable");
        PyObject* e = quatkit::entry::make(function.ptr(), ufunc.ptr(), cores_only, direct_only || homogeneous,
                                           homogeneous ? homogeneous_last_rows_pass : nullptr);
        if (e == nullptr) throw py::error_already_set();
        return py::reinterpret_steal<py::object>(e);
      },
      py::arg("function"), py::arg("ufunc"), py::kw_only(), py::arg("cores_only") = false,
      py::arg("direct_only") = false, py::arg("homogeneous") = false,
      "`function` as a callable that hands a call of exactly ufunc.nin positional arguments and no keyword "
      "straight to `ufunc`, and every other call, or one the ufunc refuses (ValueError, TypeError), to `function` "
      "(entry.hpp). With `direct_only`, the ufunc runs only on the direct path, and a bare call it declines goes "
      "to `function`; with `cores_only`, likewise, and only a call on inputs without loop dimensions is bare. "
      "With `homogeneous`, as with `direct_only`, and the path also declines a call whose first input holds a "
      "matrix (..., 4, 4) with a last row other than exactly [0, 0, 0, 1] (the function raises its error).");
  m.def(
      "entry_point_choosing",
      [](py::object function, py::dict table, py::object default_choice, py::object axes_bound) {
        if (!PyCallable_Check(function.ptr()))
          throw py::type_error("entry_point_choosing: `function` must be callable");
        for (auto [option, ufunc] : table) {
          if (!PyUnicode_CheckExact(option.ptr()))
            throw py::type_error("entry_point_choosing: the keys of `table` must be str");
          if (!PyObject_TypeCheck(ufunc.ptr(), &PyUFunc_Type))
            throw py::type_error("entry_point_choosing: the values of `table` must be numpy ufuncs");
        }
        if (!default_choice.is_none() && !table.contains(default_choice))
          throw py::value_error("entry_point_choosing: `default` must be None or a key of `table`");
        const bool checked = !axes_bound.is_none();
        PyObject* e = quatkit::entry::make_choosing(function.ptr(), table.ptr(),
                                                    default_choice.is_none() ? nullptr : default_choice.ptr(),
                                                    checked ? davenport_axes_pass : nullptr,
                                                    checked ? axes_bound.cast<double>() : 0.0);
        if (e == nullptr) throw py::error_already_set();
        return py::reinterpret_steal<py::object>(e);
      },
      py::arg("function"), py::arg("table"), py::kw_only(), py::arg("default") = py::none(),
      py::arg("axes_bound") = py::none(),
      "`function` as a callable whose bare call, the ufuncs' inputs by position and then an option (or the inputs "
      "alone where `default` is given), runs the ufunc `table[option]` on the direct path (entry.hpp); every "
      "other call, and one that path declines, goes to `function`. With `axes_bound`, the path also declines "
      "a call whose second input holds a Davenport axis set that fails davenport_axes_condition_of with that "
      "bound (the function raises its error).");
  m.def(
      "davenport_axes_fault",
      [](py::handle axes, double bound) -> py::object {
        PyObject* a = PyArray_FROMANY(axes.ptr(), NPY_DOUBLE, 2, 0, NPY_ARRAY_CARRAY_RO | NPY_ARRAY_FORCECAST);
        if (a == nullptr) throw py::error_already_set();
        const auto held = py::reinterpret_steal<py::object>(a);
        auto* array = reinterpret_cast<PyArrayObject*>(a);
        const int ndim = PyArray_NDIM(array);
        if (PyArray_DIM(array, ndim - 2) != 3 || PyArray_DIM(array, ndim - 1) != 3)
          throw py::value_error("davenport_axes_fault: `axes` must have shape (..., 3, 3)");
        const npy_intp sets = PyArray_SIZE(array) / 9;
        const double* data = static_cast<const double*>(PyArray_DATA(array));
        // The first set failing each condition; a zero axis, checked first, ends the search.
        npy_intp zero = -1, first_middle = -1, middle_last = -1;
        quatkit::davenport_axes_condition found[3] = {};
        {
          py::gil_scoped_release release;
          for (npy_intp k = 0; k < sets && zero < 0; ++k) {
            const auto c = quatkit::davenport_axes_condition_of(data + 9 * k);
            if (c.zero_axis >= 0) zero = k, found[0] = c;
            if (first_middle < 0 && c.first_middle > bound) first_middle = k, found[1] = c;
            if (middle_last < 0 && c.middle_last > bound) middle_last = k, found[2] = c;
          }
        }
        if (zero >= 0) return py::make_tuple("zero", zero, found[0].zero_axis);
        if (first_middle >= 0) return py::make_tuple("first and middle", first_middle, found[1].first_middle);
        if (middle_last >= 0) return py::make_tuple("middle and last", middle_last, found[2].middle_last);
        return py::none();
      },
      py::arg("axes"), py::arg("bound"),
      "The first failed condition of the Davenport axis sets `axes` (..., 3, 3), cast to float64 "
      "(davenport_axes_condition_of): (\"zero\", set, axis), (\"first and middle\", set, |cos|) or "
      "(\"middle and last\", set, |cos|) for a |cos| above `bound`, the set's index among them in C order; "
      "None when every set passes.");
  m.def(
      "direct_call",
      [](py::handle function, py::args args) -> py::object {
        if (Py_TYPE(function.ptr()) != reinterpret_cast<PyTypeObject*>(quatkit::entry::type()))
          throw py::type_error("direct_call: `function` must be an entry point");
        const auto* e = quatkit::entry::bare(reinterpret_cast<quatkit::entry::object*>(function.ptr()),
                                             &PyTuple_GET_ITEM(args.ptr(), 0), static_cast<Py_ssize_t>(args.size()));
        if (e == nullptr) throw py::type_error("direct_call: `args` must be a bare call's positional arguments");
        PyObject* result = quatkit::entry::direct::run(e, &PyTuple_GET_ITEM(args.ptr(), 0));
        if (result == nullptr && PyErr_Occurred()) throw py::error_already_set();
        return result ? py::reinterpret_steal<py::object>(result) : py::none();
      },
      py::arg("function"),
      "What the direct path (entry.hpp) makes of a bare call of the entry point `function` on `args`: its result, "
      "or None where the call goes to the ufunc instead.");
}
