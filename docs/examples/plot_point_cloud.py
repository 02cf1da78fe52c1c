"""
A point cloud before and after a transform
==========================================

A pose ``(q, t)`` moves points by the rotation ``q``, then the translation ``t``:
``transform(q, t, x) = rotate(q, x) + t``, in one pass over the cloud
(:func:`quatkit.transform`). Here a cloud of 20 000 points on a torus knot is moved by
a pose built from Euler angles and a translation; :func:`quatkit.inverse_transform`
brings it back, and the 4 × 4 matrix of the same pose (:func:`quatkit.pose_to_matrix`)
moves homogeneous points the same way.
"""

import matplotlib.pyplot as plt
import numpy as np

import quatkit as qk

rng = np.random.default_rng(0)
s = rng.uniform(0.0, 2 * np.pi, 20_000)
tube = 2 + np.cos(3 * s)
knot = np.stack([tube * np.cos(2 * s), tube * np.sin(2 * s), np.sin(3 * s)], axis=-1)
cloud = knot + rng.normal(scale=0.12, size=knot.shape)

q = qk.from_euler([60.0, 35.0, 20.0], "ZYX", degrees=True)  # intrinsic yaw, pitch, roll
t = np.array([6.0, 2.0, 3.0])
moved = qk.transform(q, t, cloud)

assert np.allclose(qk.inverse_transform(q, t, moved), cloud)
homogeneous = np.concatenate([cloud, np.ones((len(cloud), 1))], axis=-1)
assert np.allclose((homogeneous @ qk.pose_to_matrix(q, t).T)[:, :3], moved)

fig = plt.figure(figsize=(9, 7))
ax = fig.add_subplot(projection="3d")
ax.scatter(*cloud.T, s=1, c="0.6", label="before")
ax.scatter(*moved.T, s=1, c=cloud[:, 2], cmap="viridis", alpha=0.5,
           label="after: transform(q, t, x)")

# the pose's frame: its axes are the columns of the rotation matrix, drawn at t
# (and the world's at the origin, which the pose carries onto it)
frame = qk.to_matrix(q)
for axis, column, colour in zip(np.eye(3), frame.T, ("C3", "C2", "C0"), strict=True):
    ax.quiver(0, 0, 0, *(4 * axis), color=colour, linewidth=1, alpha=0.5)
    ax.quiver(*t, *(4 * column), color=colour, linewidth=2.5)
ax.quiver(0, 0, 0, *t, color="k", linewidth=1, arrow_length_ratio=0.05)
ax.text(*(t / 2), "  t", color="k")
ax.set_box_aspect(np.ptp(np.concatenate([cloud, moved]), axis=0))
ax.set(xlabel="x", ylabel="y", zlabel="z")
ax.legend(loc="upper left", markerscale=8)
ax.set_title("a torus-knot cloud moved by one pose (coloured by its height before);\n"
             "the world's axes and the pose's frame in red, green, blue")
plt.show()
