// The motion family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "loops/path.hpp"
#include "quatkit/motion.hpp"
#include "quatkit/track_rates.hpp"

namespace quatkit::registry {

void add_motion_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // motion.hpp
      QK_ROW(integrate, "q, omega, dt", "One exact step exp(ω dt / 2) ⊗ q, ω in the world frame."),
      QK_ROW(integrate_body, "q, omega, dt", "One exact step q ⊗ exp(ω dt / 2), ω in the body frame."),
      QK_ROW(angular_velocity, "p, q, dt", "World-frame ω taking p to ±q in time dt."),
      QK_ROW(angular_velocity_body, "p, q, dt", "Body-frame ω taking p to ±q in time dt."),
      // many paths at a time (loops/path.hpp), each as quatkit::integrate_path computes it
      row_of<loops::path_gufunc<float, false>, loops::path_gufunc<double, false>>(
          "integrate_path", "q0, omega, dt", "The n states after n exact world-frame steps from q0."),
      row_of<loops::path_gufunc<float, true>, loops::path_gufunc<double, true>>(
          "integrate_path_body", "q0, omega, dt", "The n states after n exact body-frame steps from q0."),
      QK_ROW(from_two_vectors, "u, v", "Shortest-arc unit quaternions (w >= 0) turning u's direction into v's."),
      QK_ROW(arcball, "u1, u2", "Arcball rotation [u1 × u2, u1 · u2] of the unit directions (twice the arc)."),
      QK_ROW(arcball_point, "xy", "Shoemake's map of disk points to the unit sphere (outside: the rim)."),
      QK_ROW(swing_twist, "q, axis", "Decomposition q = swing ⊗ twist, twist about axis."),
      QK_SEQUENCE_ROW(mean, "q, weights", "Chordal L2 mean (Markley 2007) of n rotations, w >= 0."),
      QK_SEQUENCE_ROW(align_vectors, "a, b, weights", "Rotation minimizing Σ w |a − rotate(q, b)|², w >= 0."),
      QK_SEQUENCE_ROW(align_vectors_sensitivity, "a, b, weights",
                      "align_vectors and its sensitivity matrix mean(w) H⁻¹ (Markley & Crassidis)."),
      // track_rates.hpp
      QK_SEQUENCE_ROW(make_continuous, "q", "Signs flipped along n so that neighbours have q·p >= 0."),
      QK_SEQUENCE_ROW(angular_velocity_of_track, "times, q", "World-frame ω at each sample of a sampled track."),
      QK_SEQUENCE_ROW(angular_velocity_of_track_body, "times, q", "Body-frame ω at each sample of a sampled track."),
  });
}

}  // namespace quatkit::registry
