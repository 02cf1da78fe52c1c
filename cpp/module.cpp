// quatkit._core: registers every kernel as a numpy generalized ufunc.
//
// The table at the bottom is the whole public surface of the extension: one row per
// ufunc, naming it, its kernel, its argument names and its docstring. The loops,
// signatures and type lists are all derived from the kernel (loops/adapters.hpp).
#include <pybind11/pybind11.h>

#include <numpy/arrayobject.h>
#include <numpy/ufuncobject.h>

#include <deque>
#include <string>
#include <type_traits>
#include <vector>

#include "entry.hpp"
#include "loops/adapters.hpp"
#include "quatkit/algebra.hpp"
#include "quatkit/convert.hpp"
#include "quatkit/euler.hpp"
#include "quatkit/pose.hpp"
#include "quatkit/rotation.hpp"
#include "quatkit/screw.hpp"
// interpolation and motion: per-element kernels, and kernels over a core dimension n
#include "loops/sequence.hpp"
#include "loops/track.hpp"
#include "quatkit/interpolate.hpp"
#include "quatkit/motion.hpp"
#include "quatkit/pose_mean.hpp"
// skinning: a shared bone table indexed per vertex
#include "loops/bones.hpp"
#include "quatkit/skin.hpp"

namespace py = pybind11;

static_assert(std::is_same_v<npy_intp, quatkit::loops::index_t>, "numpy's npy_intp must be ptrdiff_t here");
// GLM trap, pinned at compile time: memory holds x, y, z, w (GLM_FORCE_QUAT_DATA_WXYZ
// would silently reorder it; we never cast memory to glm::qua, but keep the check).
static_assert(offsetof(glm::dquat, x) == 0 && offsetof(glm::dquat, w) == 3 * sizeof(double),
              "GLM must keep the default [x, y, z, w] quaternion layout");

namespace {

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
template <auto SegmentF, auto SegmentD, bool Squad>
ufunc_row track_row(const char* name, const char* arguments, const char* doc) {
  using quatkit::loops::function_kernel;
  using quatkit::loops::track_gufunc;
  return row_of<track_gufunc<function_kernel<SegmentF>, Squad, &quatkit::normalize<float>>,
                track_gufunc<function_kernel<SegmentD>, Squad, &quatkit::normalize<double>>>(name, arguments, doc);
}

#define QK_TRACK_ROW(segment, squad, arguments, doc) \
  track_row<&quatkit::segment<float>, &quatkit::segment<double>, squad>("track_" #segment, arguments, doc)

// A keyframe track of poses "track_<segment>": times, rotation and translation keys and
// a query time to a pose, through a pose segment kernel (loops/track.hpp).
template <auto SegmentF, auto SegmentD>
ufunc_row pose_track_row(const char* name, const char* arguments, const char* doc) {
  using quatkit::loops::function_kernel;
  using quatkit::loops::pose_track_gufunc;
  return row_of<pose_track_gufunc<function_kernel<SegmentF>>, pose_track_gufunc<function_kernel<SegmentD>>>(name, arguments,
                                                                                                          doc);
}

#define QK_POSE_TRACK_ROW(segment, arguments, doc) \
  pose_track_row<&quatkit::segment<float>, &quatkit::segment<double>>("track_" #segment, arguments, doc)

// A row for a kernel function template quatkit::name<T>.
#define QK_ROW(kernel, arguments, doc)                                                 \
  row<quatkit::loops::function_kernel<&quatkit::kernel<float>>,                        \
      quatkit::loops::function_kernel<&quatkit::kernel<double>>>(#kernel, arguments, doc)
// A row for a kernel type template quatkit::name_kernel<T> (a staged kernel).
#define QK_KERNEL_ROW(name, arguments, doc) \
  row<quatkit::name##_kernel<float>, quatkit::name##_kernel<double>>(#name, arguments, doc)

// A row for one instantiation of a kernel template, under a name of its own.
#define QK_NAMED_ROW(name, kernel_f, kernel_d, arguments, doc) \
  row<quatkit::loops::function_kernel<kernel_f>, quatkit::loops::function_kernel<kernel_d>>(name, arguments, doc)

// Euler kernels are templates on the axis sequence and frame (euler.hpp): one raw ufunc
// per convention and direction, named from_euler_<axes>_<frame> / to_euler_<axes>_<frame>
// (from_euler_zyx_intrinsic is SciPy's "ZYX"). Separate ufuncs rather than one taking the
// sequence as an operand: an operand would be an array read and branched on per element,
// while a template parameter folds the axis permutation and its sign into each loop at
// compile time. QK_EULER(a, b, c, A, B, C) gives the four rows of sequence abc / ABC.
#define QK_EULER_KERNEL(kernel, T, a, b, c, fr) \
  &quatkit::kernel<T, quatkit::axis::a, quatkit::axis::b, quatkit::axis::c, quatkit::frame::fr>
#define QK_EULER_FRAME(a, b, c, fr, spelled)                                                                   \
  QK_NAMED_ROW("from_euler_" #a #b #c "_" #fr, QK_EULER_KERNEL(from_euler, float, a, b, c, fr),                \
               QK_EULER_KERNEL(from_euler, double, a, b, c, fr), "angles",                                     \
               "Unit quaternions (w >= 0) of Euler angles (radians) in sequence '" spelled "' (" #fr ")."),    \
      QK_NAMED_ROW("to_euler_" #a #b #c "_" #fr, QK_EULER_KERNEL(to_euler, float, a, b, c, fr),                \
                   QK_EULER_KERNEL(to_euler, double, a, b, c, fr), "q",                                        \
                   "Euler angles (radians) in sequence '" spelled "' (" #fr ") of quaternions; third angle 0 " \
                   "at gimbal lock.")
#define QK_EULER(a, b, c, A, B, C) \
  QK_EULER_FRAME(a, b, c, extrinsic, #a #b #c), QK_EULER_FRAME(a, b, c, intrinsic, #A #B #C)

std::deque<ufunc_row>& table() {
  static std::deque<ufunc_row> rows = {
      // algebra.hpp
      QK_ROW(multiply, "p, q", "Hamilton product p ⊗ q of quaternions [x, y, z, w] (q applied first)."),
      QK_ROW(conjugate, "q", "Conjugate [-v, w] of quaternions [x, y, z, w]."),
      QK_ROW(inverse, "q", "Inverse conjugate(q) / norm(q) of quaternions [x, y, z, w]."),
      QK_ROW(norm, "q", "Norm x² + y² + z² + w² (sum of squares) of quaternions."),
      QK_ROW(magnitude, "q", "Magnitude sqrt(norm(q)) of quaternions, without overflow."),
      QK_ROW(normalize, "q", "Unit quaternions q / |q|."),
      QK_ROW(dot, "p, q", "4-D dot product of quaternions."),
      QK_ROW(similarity, "p, q", "|p·q| / (|p| |q|) of quaternions."),
      QK_ROW(angular_distance, "p, q", "Angle in [0, π] of the rotation taking p to q."),
      QK_ROW(canonical, "q", "±q with the first non-zero of (w, x, y, z) positive."),
      QK_ROW(exp, "q", "Quaternion exponential."),
      QK_ROW(log, "q", "Quaternion logarithm (principal branch)."),
      QK_ROW(power, "q, t", "Quaternion power exp(t log q)."),
      // interpolate.hpp
      QK_ROW(slerp, "p, q, t", "Slerp on the shorter arc between rotations p and q; unit result."),
      QK_ROW(slerp_spins, "p, q, t, spins", "Slerp plus `spins` extra full turns about the arc's axis."),
      QK_ROW(nlerp, "p, q, t", "Normalized lerp on the shorter arc between rotations p and q."),
      QK_ROW(squad, "q1, a1, b2, q2, t", "Shoemake's Squad with non-flipping inner slerps."),
      QK_ROW(squad_control, "prev, cur, next", "Shoemake's Squad control point of cur between prev and next."),
      QK_TRACK_ROW(slerp, false, "times, keys, t", "Slerp keyframe track (consistent keys) at times t."),
      QK_TRACK_ROW(nlerp, false, "times, keys, t", "Nlerp keyframe track (consistent keys) at times t."),
      QK_TRACK_ROW(squad, true, "times, keys, controls, t", "Squad keyframe track with its control points at t."),
      // motion.hpp
      QK_ROW(integrate, "q, omega, dt", "One exact step exp(ω dt / 2) ⊗ q, ω in the world frame."),
      QK_ROW(integrate_body, "q, omega, dt", "One exact step q ⊗ exp(ω dt / 2), ω in the body frame."),
      QK_ROW(angular_velocity, "p, q, dt", "World-frame ω taking p to ±q in time dt."),
      QK_ROW(angular_velocity_body, "p, q, dt", "Body-frame ω taking p to ±q in time dt."),
      QK_SEQUENCE_ROW(integrate_path, "q0, omega, dt", "The n states after n exact world-frame steps from q0."),
      QK_SEQUENCE_ROW(integrate_path_body, "q0, omega, dt", "The n states after n exact body-frame steps from q0."),
      QK_ROW(from_two_vectors, "u, v", "Shortest-arc unit quaternions (w >= 0) turning u's direction into v's."),
      QK_ROW(arcball, "u1, u2", "Arcball rotation [u1 × u2, u1 · u2] of the unit directions (twice the arc)."),
      QK_ROW(arcball_point, "xy", "Shoemake's map of disk points to the unit sphere (outside: the rim)."),
      QK_ROW(swing_twist, "q, axis", "Decomposition q = swing ⊗ twist, twist about axis."),
      QK_SEQUENCE_ROW(mean, "q, weights", "Chordal L2 mean (Markley 2007) of n rotations, w >= 0."),
      QK_SEQUENCE_ROW(align_vectors, "a, b, weights", "Rotation minimizing Σ w |a − rotate(q, b)|², w >= 0."),
      // rotation.hpp
      QK_KERNEL_ROW(rotate, "q, v", "Rotate 3-vectors v by quaternions q: q v q⁻¹."),
      QK_KERNEL_ROW(transform, "q, translation, v", "Rigid transforms rotate(q, v) + translation."),
      // convert.hpp
      QK_ROW(to_matrix, "q", "Rotation matrices (3, 3) of quaternions (robust to non-unit q)."),
      QK_KERNEL_ROW(from_matrix, "m", "Unit quaternions (w >= 0) of rotation matrices (3, 3)."),
      QK_KERNEL_ROW(from_axis_angle, "axis, angle", "Unit quaternions (w >= 0) rotating by angle about axis."),
      QK_KERNEL_ROW(to_axis_angle, "q", "Unit axis and angle in [0, π] of quaternions."),
      QK_KERNEL_ROW(from_rotvec, "r", "Unit quaternions (w >= 0) of rotation vectors."),
      QK_KERNEL_ROW(to_rotvec, "q", "Rotation vectors (|r| <= π) of quaternions."),
      // pose.hpp: poses (q, t) act as rotate(q, x) + t
      QK_ROW(compose_poses, "q1, t1, q2, t2", "Pose 2, then pose 1: (q1 ⊗ q2, rotate(q1, t2) + t1)."),
      QK_ROW(invert_pose, "q, t", "Inverse poses (q⁻¹, −rotate(q⁻¹, t)), q⁻¹ of unit norm."),
      QK_KERNEL_ROW(inverse_transform, "q, t, v", "Points back through poses: rotate(q⁻¹, v − t)."),
      QK_ROW(pose_to_matrix, "q, t", "Homogeneous matrices (4, 4) [R t; 0 1] of poses."),
      QK_KERNEL_ROW(pose_from_matrix, "m", "Poses (w >= 0) of homogeneous matrices (4, 4); last row not read."),
      QK_ROW(to_dual_quaternion, "q, t", "Unit dual quaternions [q̂ | ½ [t, 0] ⊗ q̂] (8) of poses."),
      QK_ROW(from_dual_quaternion, "dq", "Poses (w >= 0) of dual quaternions (8), any non-zero real part."),
      QK_ROW(normalize_dual_quaternion, "dq", "Dual quaternions with a unit real part and a dual part orthogonal to it."),
      // screw.hpp: exponential coordinates [ω, ρ] (6), powers and screw interpolation of poses
      QK_ROW(pose_exp, "xi", "Poses (w >= 0) of exponential coordinates [rotation vector, V⁻¹ t] (6)."),
      QK_ROW(pose_log, "q, t", "Exponential coordinates [ω, ρ] (6) of poses, |ω| <= π."),
      QK_ROW(pose_power, "q, t, n", "Powers exp(n log(q, t)) of poses; n = 0, 1, -1 exact."),
      QK_ROW(sclerp, "q1, t1, q2, t2, s", "Screw linear interpolation between poses on the shorter arc."),
      QK_POSE_TRACK_ROW(sclerp, "times, q_keys, t_keys, t", "Sclerp keyframe track of poses (consistent keys) at t."),
      QK_POSE_TRACK_ROW(slerp_and_lerp, "times, q_keys, t_keys, t",
                        "Keyframe track of poses, rotations slerped and translations lerped, at t."),
      // pose_mean.hpp
      QK_SEQUENCE_ROW(mean_pose, "q, t, weights", "Mean of n poses: the chordal L2 mean rotation, the weighted mean translation."),
      // skin.hpp
      bones_row<quatkit::dual_quaternion_skin_kernel>("skin", "q, t, bones, weights, points",
                                                      "Dual-quaternion linear blending of bone poses at points."),
      bones_row<quatkit::linear_skin_kernel>("skin_linear", "q, t, bones, weights, points",
                                             "Linear blend skinning Σ w (rotate(q, p) + t) / Σ w at points."),
      // euler.hpp: 6 Tait–Bryan, then 6 proper sequences, each extrinsic and intrinsic
      QK_EULER(x, y, z, X, Y, Z), QK_EULER(x, z, y, X, Z, Y), QK_EULER(y, x, z, Y, X, Z),
      QK_EULER(y, z, x, Y, Z, X), QK_EULER(z, x, y, Z, X, Y), QK_EULER(z, y, x, Z, Y, X),
      QK_EULER(x, y, x, X, Y, X), QK_EULER(x, z, x, X, Z, X), QK_EULER(y, x, y, Y, X, Y),
      QK_EULER(y, z, y, Y, Z, Y), QK_EULER(z, x, z, Z, X, Z), QK_EULER(z, y, z, Z, Y, Z),
  };
  return rows;
}

#undef QK_SEQUENCE_ROW
#undef QK_TRACK_ROW
#undef QK_POSE_TRACK_ROW
#undef QK_ROW
#undef QK_KERNEL_ROW
#undef QK_EULER
#undef QK_EULER_FRAME
#undef QK_EULER_KERNEL
#undef QK_NAMED_ROW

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
      [](py::object function, py::object ufunc) {
        if (!PyObject_TypeCheck(ufunc.ptr(), &PyUFunc_Type))
          throw py::type_error("entry_point_for: `ufunc` must be a numpy ufunc");
        if (!PyCallable_Check(function.ptr())) throw py::type_error("entry_point_for: `function` must be callable");
        PyObject* e = quatkit::entry::make(function.ptr(), ufunc.ptr());
        if (e == nullptr) throw py::error_already_set();
        return py::reinterpret_steal<py::object>(e);
      },
      py::arg("function"), py::arg("ufunc"),
      "`function` as a callable that hands a call of exactly ufunc.nin positional arguments and no keyword "
      "straight to `ufunc`, and every other call, or one the ufunc refuses (ValueError, TypeError), to `function` "
      "(entry.hpp).");
}
