// The façade's entry points (python/quatkit/_dispatch.py, `raw_first`): a callable
// that takes the place of a façade function which, given exactly its ufunc's inputs
// by position and no keyword, only calls that ufunc. Such a call goes to the ufunc
// from C; any other call (keywords, another number of arguments), and one the ufunc
// refuses, goes to the Python function, which names the argument at fault or routes
// dask arrays. On one quaternion and one point the Python frame and its **kwargs dict
// were a tenth of the call (about 0.07 µs; 0.13–0.18 on a loaded machine), more than
// the rest of the façade.
//
// It passes for the Python function wherever Python asks: every attribute but the
// few below is the function's, `__class__` included, so inspect (signatures, doctest
// collection, help), typing.get_type_hints and isinstance(f, types.FunctionType) see
// the function. Pickling is by reference (its module and qualified name), as for a
// function; it binds as a method as a function does.
#pragma once

#include <Python.h>
#include <structmember.h>

#include <cstddef>
#include <cstring>

namespace quatkit::entry {

struct object {
  PyObject_HEAD
  PyObject* function;  // the façade's Python function
  PyObject* ufunc;
  Py_ssize_t nin;
  vectorcallfunc vectorcall;
};

inline PyObject* call(PyObject* self, PyObject* const* args, size_t nargsf, PyObject* kwnames) {
  auto* e = reinterpret_cast<object*>(self);
  if (PyVectorcall_NARGS(nargsf) == e->nin && (kwnames == nullptr || PyTuple_GET_SIZE(kwnames) == 0)) {
    if (PyObject* result = PyObject_Vectorcall(e->ufunc, args, e->nin, nullptr)) return result;
    // As the function's own `except Exception` would: KeyboardInterrupt and kin pass.
    if (!PyErr_ExceptionMatches(PyExc_Exception)) return nullptr;
    PyErr_Clear();
  }
  return PyObject_Vectorcall(e->function, args, nargsf, kwnames);
}

// Names answered by this object rather than by the function: its own pickling (the
// function's would look itself up by name, find this object and refuse), calling
// and binding.
inline bool own_attribute(PyObject* name) {
  static const char* const own[] = {"__reduce__", "__reduce_ex__", "__call__", "__get__"};
  const char* s = PyUnicode_AsUTF8(name);
  if (s == nullptr) {
    PyErr_Clear();
    return true;
  }
  for (const char* o : own)
    if (std::strcmp(s, o) == 0) return true;
  return false;
}

inline PyObject* get_attribute(PyObject* self, PyObject* name) {
  if (own_attribute(name)) return PyObject_GenericGetAttr(self, name);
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

inline int clear(PyObject* self) {
  auto* e = reinterpret_cast<object*>(self);
  Py_CLEAR(e->function);
  Py_CLEAR(e->ufunc);
  return 0;
}

inline void dealloc(PyObject* self) {
  PyTypeObject* type = Py_TYPE(self);
  PyObject_GC_UnTrack(self);
  clear(self);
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

inline PyMemberDef members[] = {
    {"__vectorcalloffset__", T_PYSSIZET, offsetof(object, vectorcall), READONLY, nullptr},
    {nullptr, 0, 0, 0, nullptr},
};

inline PyType_Slot slots[] = {
    {Py_tp_call, reinterpret_cast<void*>(PyVectorcall_Call)},
    {Py_tp_getattro, reinterpret_cast<void*>(get_attribute)},
    {Py_tp_setattro, reinterpret_cast<void*>(set_attribute)},
    {Py_tp_repr, reinterpret_cast<void*>(repr)},
    {Py_tp_descr_get, reinterpret_cast<void*>(bind)},
    {Py_tp_traverse, reinterpret_cast<void*>(traverse)},
    {Py_tp_clear, reinterpret_cast<void*>(clear)},
    {Py_tp_dealloc, reinterpret_cast<void*>(dealloc)},
    {Py_tp_methods, methods},
    {Py_tp_members, members},
    {Py_tp_getset, getset},
    {0, nullptr},
};

inline PyType_Spec spec = {
    "quatkit._core.entry_point", sizeof(object), 0,
    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC | Py_TPFLAGS_HAVE_VECTORCALL | Py_TPFLAGS_DISALLOW_INSTANTIATION,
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
  PyObject_GC_Track(e);
  return reinterpret_cast<PyObject*>(e);
}

}  // namespace quatkit::entry
