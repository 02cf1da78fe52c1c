// The euler family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "quatkit/euler.hpp"

namespace quatkit::registry {

// Euler kernels are templates on the axis sequence and frame (euler.hpp): one raw ufunc
// per convention and direction, named from_euler_<axes>_<frame> / to_euler_<axes>_<frame>
// (from_euler_zyx_intrinsic is SciPy's "ZYX"). Separate ufuncs rather than one taking the
// sequence as an operand: an operand would be an array read and branched on per element,
// while a template parameter folds the axis permutation and its sign into each loop at
// compile time. QK_EULER(a, b, c, A, B, C) gives the four rows of sequence abc / ABC.
#define QK_EULER_KERNEL(kernel, T, a, b, c, fr) \
  &quatkit::kernel<T, quatkit::axis::a, quatkit::axis::b, quatkit::axis::c, quatkit::frame::fr>
// from_euler's rows take its kernel type (with the fast path of euler.hpp).
#define QK_FROM_EULER_KERNEL(T, a, b, c, fr) \
  quatkit::from_euler_kernel<T, quatkit::axis::a, quatkit::axis::b, quatkit::axis::c, quatkit::frame::fr>
#define QK_EULER_FRAME(a, b, c, fr, spelled)                                                                   \
  row<QK_FROM_EULER_KERNEL(float, a, b, c, fr), QK_FROM_EULER_KERNEL(double, a, b, c, fr)>(                    \
      "from_euler_" #a #b #c "_" #fr, "angles",                                                                \
      "Unit quaternions (w >= 0) of Euler angles (radians) in sequence '" spelled "' (" #fr ")."),           \
      QK_NAMED_ROW("to_euler_" #a #b #c "_" #fr, QK_EULER_KERNEL(to_euler, float, a, b, c, fr),                \
                   QK_EULER_KERNEL(to_euler, double, a, b, c, fr), "q",                                        \
                   "Euler angles (radians) in sequence '" spelled "' (" #fr ") of quaternions; third angle 0 " \
                   "at gimbal lock.")
#define QK_EULER(a, b, c, A, B, C) \
  QK_EULER_FRAME(a, b, c, extrinsic, #a #b #c), QK_EULER_FRAME(a, b, c, intrinsic, #A #B #C)

void add_euler_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // euler.hpp: 6 Tait–Bryan, then 6 proper sequences, each extrinsic and intrinsic
      QK_EULER(x, y, z, X, Y, Z), QK_EULER(x, z, y, X, Z, Y), QK_EULER(y, x, z, Y, X, Z),
      QK_EULER(y, z, x, Y, Z, X), QK_EULER(z, x, y, Z, X, Y), QK_EULER(z, y, x, Z, Y, X),
      QK_EULER(x, y, x, X, Y, X), QK_EULER(x, z, x, X, Z, X), QK_EULER(y, x, y, Y, X, Y),
      QK_EULER(y, z, y, Y, Z, Y), QK_EULER(z, x, z, Z, X, Z), QK_EULER(z, y, z, Z, Y, Z),
  });
}

}  // namespace quatkit::registry
