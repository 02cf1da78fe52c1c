// The algebra family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "quatkit/algebra.hpp"
#include "quatkit/power.hpp"

namespace quatkit::registry {

void add_algebra_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // algebra.hpp
      QK_ANY_WIDTH_ROW(multiply, "p, q", "Hamilton product p ⊗ q of quaternions [x, y, z, w] (q applied first)."),
      QK_KERNEL_ROW(conjugate, "q", "Conjugate [-v, w] of quaternions [x, y, z, w]."),
      QK_KERNEL_ROW(inverse, "q", "Inverse conjugate(q) / norm(q) of quaternions [x, y, z, w]."),
      QK_ANY_WIDTH_ROW(norm, "q", "Norm x² + y² + z² + w² (sum of squares) of quaternions."),
      QK_KERNEL_ROW(magnitude, "q", "Magnitude sqrt(norm(q)) of quaternions, without overflow."),
      QK_ANY_WIDTH_ROW(normalize, "q", "Unit quaternions q / |q|."),
      QK_ANY_WIDTH_ROW(dot, "p, q", "4-D dot product of quaternions."),
      QK_ROW(similarity, "p, q", "|p·q| / (|p| |q|) of quaternions."),
      QK_ROW(angular_distance, "p, q", "Angle in [0, π] of the rotation taking p to q."),
      QK_ANY_WIDTH_ROW(canonical, "q", "±q with the first non-zero of (w, x, y, z) positive."),
      QK_KERNEL_ROW(exp, "q", "Quaternion exponential."),
      QK_KERNEL_ROW(log, "q", "Quaternion logarithm (principal branch)."),
      QK_KERNEL_ROW(power, "q, t", "Quaternion power exp(t log q)."),
  });
}

}  // namespace quatkit::registry
