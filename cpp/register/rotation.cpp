// The rotation family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "quatkit/convert.hpp"
#include "quatkit/rotation.hpp"

namespace quatkit::registry {

void add_rotation_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // rotation.hpp
      QK_KERNEL_ROW(rotate, "q, v", "Rotate 3-vectors v by quaternions q: q v q⁻¹."),
      QK_KERNEL_ROW(transform, "q, translation, v", "Rigid transforms rotate(q, v) + translation."),
      // convert.hpp
      QK_ANY_WIDTH_ROW(to_matrix, "q", "Rotation matrices (3, 3) of quaternions (robust to non-unit q)."),
      QK_KERNEL_ROW(from_matrix, "m", "Unit quaternions (w >= 0) of rotation matrices (3, 3)."),
      QK_KERNEL_ROW(from_axis_angle, "axis, angle", "Unit quaternions (w >= 0) rotating by angle about axis."),
      QK_KERNEL_ROW(to_axis_angle, "q", "Unit axis and angle in [0, π] of quaternions."),
      QK_KERNEL_ROW(from_rotvec, "r", "Unit quaternions (w >= 0) of rotation vectors."),
      QK_KERNEL_ROW(to_rotvec, "q", "Rotation vectors (|r| <= π) of quaternions."),
      QK_ANY_WIDTH_ROW(from_mrp, "p", "Quaternions [2p, 1 − |p|²] / (1 + |p|²) of modified Rodrigues parameters."),
      QK_ANY_WIDTH_ROW(to_mrp, "q", "Modified Rodrigues parameters (|p| <= 1) of quaternions."),
  });
}

}  // namespace quatkit::registry
