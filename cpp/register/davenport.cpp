// The davenport family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "quatkit/davenport.hpp"

namespace quatkit::registry {

// One raw ufunc per direction and frame (davenport.hpp): from_davenport_<frame> and
// to_davenport_<frame>, the axes an operand (3, 3) of each element.
#define QK_DAVENPORT_KERNEL(kernel, T, fr) &quatkit::kernel<T, quatkit::frame::fr>
#define QK_DAVENPORT(fr)                                                                                           \
  QK_NAMED_ROW("from_davenport_" #fr, QK_DAVENPORT_KERNEL(from_davenport, float, fr),                             \
               QK_DAVENPORT_KERNEL(from_davenport, double, fr), "angles, axes",                                     \
               "Unit quaternions (w >= 0) of Davenport angles (radians, " #fr ") about the rows of axes."),          \
      QK_NAMED_ROW("to_davenport_" #fr, QK_DAVENPORT_KERNEL(to_davenport, float, fr),                             \
                   QK_DAVENPORT_KERNEL(to_davenport, double, fr), "q, axes",                                        \
                   "Davenport angles (radians, " #fr ") about the rows of axes of quaternions; third angle 0 at " \
                   "gimbal lock.")

void add_davenport_rows(table_t& rows) {
  rows.insert(rows.end(), {QK_DAVENPORT(extrinsic), QK_DAVENPORT(intrinsic)});
}

}  // namespace quatkit::registry
