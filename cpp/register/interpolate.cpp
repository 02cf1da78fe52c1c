// The interpolate family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "quatkit/algebra.hpp"
#include "quatkit/interpolate.hpp"
#include "quatkit/spline.hpp"

namespace quatkit::registry {

void add_interpolate_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // interpolate.hpp
      QK_KERNEL_ROW(slerp, "p, q, t", "Slerp on the shorter arc between rotations p and q; unit result."),
      QK_ROW(slerp_spins, "p, q, t, spins", "Slerp plus `spins` extra full turns about the arc's axis."),
      QK_KERNEL_ROW(nlerp, "p, q, t", "Normalized lerp on the shorter arc between rotations p and q."),
      QK_KERNEL_ROW(squad, "q1, a1, b2, q2, t", "Shoemake's Squad with non-flipping inner slerps."),
      QK_ROW(squad_control, "prev, cur, next", "Shoemake's Squad control point of cur between prev and next."),
      QK_TRACK_ROW(slerp, false, "times, keys, t", "Slerp keyframe track (consistent keys) at times t."),
      QK_TRACK_ROW(nlerp, false, "times, keys, t", "Nlerp keyframe track (consistent keys) at times t."),
      QK_TRACK_ROW(squad, true, "times, keys, controls, t", "Squad keyframe track with its control points at t."),
      // spline.hpp
      QK_SEQUENCE_ROW(spline_coefficients, "times, keys",
                      "Cubic rotation spline coefficients per segment; returns its Newton steps (-1: no convergence)."),
      QK_SEQUENCE_ROW(track_cubic, "times, keys, c1, c2, c3, t", "Cubic rotation spline at times t."),
      QK_SEQUENCE_ROW(track_cubic_rate, "times, c1, c2, c3, t", "Body-frame angular rate of the cubic spline at t."),
      QK_SEQUENCE_ROW(track_cubic_acceleration, "times, c1, c2, c3, t",
                      "Body-frame angular acceleration of the cubic spline at t."),
      QK_SEQUENCE_ROW(track_slerp_rate, "times, keys, t", "Body-frame angular rate of the Slerp track at t."),
      QK_SEQUENCE_ROW(track_slerp_acceleration, "times, keys, t", "Angular acceleration of the Slerp track at t (zero)."),
      QK_SEQUENCE_ROW(track_nlerp_rate, "times, keys, t", "Body-frame angular rate of the Nlerp track at t."),
      QK_SEQUENCE_ROW(track_nlerp_acceleration, "times, keys, t",
                      "Body-frame angular acceleration of the Nlerp track at t."),
      QK_SEQUENCE_ROW(track_squad_rate, "times, keys, controls, t",
                      "Body-frame angular rate of the Squad track with its control points at t."),
  });
}

}  // namespace quatkit::registry
