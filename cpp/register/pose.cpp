// The pose family's rows of the registration table (register/rows.hpp).
#include "register/rows.hpp"
#include "quatkit/pose.hpp"
#include "quatkit/pose_mean.hpp"
#include "quatkit/screw.hpp"

namespace quatkit::registry {

void add_pose_rows(table_t& rows) {
  rows.insert(rows.end(), {
      // pose.hpp: poses (q, t) act as rotate(q, x) + t
      QK_ANY_WIDTH_ROW(compose_poses, "q1, t1, q2, t2", "Pose 2, then pose 1: (q1 ⊗ q2, rotate(q1, t2) + t1)."),
      QK_ANY_WIDTH_ROW(invert_pose, "q, t", "Inverse poses (q⁻¹, −rotate(q⁻¹, t)), q⁻¹ of unit norm."),
      QK_KERNEL_ROW(inverse_transform, "q, t, v", "Points back through poses: rotate(q⁻¹, v − t)."),
      QK_ANY_WIDTH_ROW(pose_to_matrix, "q, t", "Homogeneous matrices (4, 4) [R t; 0 1] of poses."),
      QK_KERNEL_ROW(pose_from_matrix, "m", "Poses (w >= 0) of homogeneous matrices (4, 4); last row not read."),
      QK_ROW(to_dual_quaternion, "q, t", "Unit dual quaternions [q̂ | ½ [t, 0] ⊗ q̂] (8) of poses."),
      QK_ROW(from_dual_quaternion, "dq", "Poses (w >= 0) of dual quaternions (8), any non-zero real part."),
      QK_ROW(normalize_dual_quaternion, "dq", "Dual quaternions with a unit real part and a dual part orthogonal to it."),
      // screw.hpp: exponential coordinates [ω, ρ] (6), powers and screw interpolation of poses
      QK_ROW(pose_exp, "xi", "Poses (w >= 0) of exponential coordinates [rotation vector, V⁻¹ t] (6)."),
      QK_ROW(pose_log, "q, t", "Exponential coordinates [ω, ρ] (6) of poses, |ω| <= π."),
      QK_ROW(pose_power, "q, t, n", "Powers exp(n log(q, t)) of poses; n = 0, 1, -1 exact."),
      QK_KERNEL_ROW(sclerp, "q1, t1, q2, t2, s", "Screw linear interpolation between poses on the shorter arc."),
      QK_POSE_TRACK_ROW(sclerp, "times, q_keys, t_keys, t", "Sclerp keyframe track of poses (consistent keys) at t."),
      QK_POSE_TRACK_ROW(slerp_and_lerp, "times, q_keys, t_keys, t",
                        "Keyframe track of poses, rotations slerped and translations lerped, at t."),
      // pose_mean.hpp
      QK_SEQUENCE_ROW(mean_pose, "q, t, weights", "Mean of n poses: the chordal L2 mean rotation, the weighted mean translation."),
  });
}

}  // namespace quatkit::registry
