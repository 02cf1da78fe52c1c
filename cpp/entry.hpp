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
#pragma once

#include <Python.h>
#if PY_VERSION_HEX < 0x030C0000
#include <structmember.h>  // T_PYSSIZET, READONLY (in Python.h from 3.12 as Py_T_PYSSIZET, Py_READONLY)
#endif

#include <cstddef>
#include <cstring>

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
};

inline PyObject* call(PyObject* self, PyObject* const* args, size_t nargsf, PyObject* kwnames) {
  auto* e = reinterpret_cast<object*>(self);
  if (PyVectorcall_NARGS(nargsf) == e->nin && (kwnames == nullptr || PyTuple_GET_SIZE(kwnames) == 0)) {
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
  return 0;
}

inline void dealloc(PyObject* self) {
  auto* e = reinterpret_cast<object*>(self);
  PyTypeObject* type = Py_TYPE(self);
  PyObject_GC_UnTrack(self);
  if (e->weak_references != nullptr) PyObject_ClearWeakRefs(self);
  Py_DECREF(e->function);
  Py_DECREF(e->ufunc);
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

// The type, made once at import (module.cpp).
inline PyObject* type() {
  static PyObject* const t = PyType_FromSpec(&spec);
  return t;
}

// An entry point for `function` that calls `ufunc` directly (see above); nullptr with
// a Python error set for anything but a ufunc.
inline PyObject* make(PyObject* function, PyObject* ufunc) {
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
  PyObject_GC_Track(e);
  return reinterpret_cast<PyObject*>(e);
}

}  // namespace quatkit::entry
