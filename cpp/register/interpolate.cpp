// The interpolate family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "quatkit/algebra.hpp"
#include "quatkit/interpolate.hpp"

namespace quatkit::registry {

void add_interpolate_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // interpolate.hpp
      QK_KERNEL_ROW(slerp, "p, q, t", "Slerp on the shorter arc between rotations p and q; unit result."),
      QK_ROW(slerp_spins, "p, q, t, spins", "Slerp plus `spins` extra full turns about the arc's axis."),
      QK_ROW(nlerp, "p, q, t", "Normalized lerp on the shorter arc between rotations p and q."),
      QK_ROW(squad, "q1, a1, b2, q2, t", "Shoemake's Squad with non-flipping inner slerps."),
      QK_ROW(squad_control, "prev, cur, next", "Shoemake's Squad control point of cur between prev and next."),
      QK_TRACK_ROW(slerp, false, "times, keys, t", "Slerp keyframe track (consistent keys) at times t."),
      QK_TRACK_ROW(nlerp, false, "times, keys, t", "Nlerp keyframe track (consistent keys) at times t."),
      QK_TRACK_ROW(squad, true, "times, keys, controls, t", "Squad keyframe track with its control points at t."),
  });
}

}  // namespace quatkit::registry
