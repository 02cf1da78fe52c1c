"""
Skinning a twisted limb: linear blending against dual quaternions
=================================================================

A limb is a cylinder of vertices with two bones: the first holds the upper half, the
second the lower half, and around the joint each vertex is bound to both with weights
that fade from one bone to the other. Twisting the second bone by 170° about the
limb's axis shows the difference between the two blends of :func:`quatkit.skin`:

- ``method="linear"`` (linear blend skinning) averages the bones' moved positions.
  Halfway between a rest pose and a near half turn, the two positions of a vertex sit
  on opposite sides of the axis, and their average falls onto it: the joint collapses
  to a thin neck, the *candy-wrapper* effect.
- ``method="dual_quaternion"`` (dual-quaternion linear blending) averages the bones'
  rigid motions instead, so every vertex is moved by a rigid motion and the limb keeps
  its radius through the twist.

The right panel measures it: the distance of the vertices from the axis along the limb.
"""

import matplotlib.pyplot as plt
import numpy as np

import quatkit as qk

# A cylinder of radius 0.3 along x, from 0 to 4; the joint is at x = 2.
length, radius, joint = 4.0, 0.3, np.array([2.0, 0.0, 0.0])
x, angle = np.meshgrid(np.linspace(0.0, length, 81), np.linspace(0.0, 2 * np.pi, 49), indexing="ij")
rest = np.stack([x, radius * np.cos(angle), radius * np.sin(angle)], axis=-1)  # (81, 49, 3)

# Bone 0 stays; bone 1 twists by 170 degrees about the limb's axis through the joint:
# the pose x -> rotate(q, x - joint) + joint.
twist = qk.from_axis_angle([1.0, 0.0, 0.0], np.deg2rad(170.0))
q = np.stack([qk.identity(), twist])
t = np.stack([np.zeros(3), joint - qk.rotate(twist, joint)])

# Every vertex is bound to both bones; bone 1's weight rises smoothly from 0 to 1
# over x in [1, 3].
s = np.clip((x - 1.0) / 2.0, 0.0, 1.0)
w1 = s * s * (3 - 2 * s)
bones = np.broadcast_to([0, 1], x.shape + (2,))
weights = np.stack([1 - w1, w1], axis=-1)

methods = ("linear", "dual_quaternion")
skinned = {method: qk.skin(q, t, bones, weights, rest, method=method) for method in methods}

# The surface is coloured by each vertex's angle around the limb at rest, so the twist shows.
stripes = plt.cm.twilight(angle / (2 * np.pi))

fig = plt.figure(figsize=(14, 4.8))
grid = fig.add_gridspec(1, 3, width_ratios=(1, 1, 0.8))
for panel, (method, points) in enumerate(skinned.items()):
    ax = fig.add_subplot(grid[panel], projection="3d")
    ax.plot_surface(*np.moveaxis(points, -1, 0), facecolors=stripes, rstride=1, cstride=1,
                    linewidth=0.2, edgecolor="k", shade=False)
    ax.set(xlim=(0, length), ylim=(-1.0, 1.0), zlim=(-1.0, 1.0))
    ax.set_box_aspect((length, 2.0, 2.0), zoom=1.2)
    ax.view_init(elev=18, azim=-60)
    ax.set_axis_off()
    ax.set_title(f'method="{method}"')

profile = fig.add_subplot(grid[2])
for method, points in skinned.items():
    distance = np.linalg.norm(points[..., 1:], axis=-1)  # from the x axis
    profile.plot(x[:, 0], distance.mean(axis=1), label=method)
profile.axhline(radius, color="0.6", linestyle=":", label="rest radius")
profile.set(xlabel="x along the limb", ylabel="distance from the axis", ylim=(0, 0.35))
profile.legend(loc="lower left")
profile.set_title("the radius through the twisted joint")
fig.subplots_adjust(left=0.0, right=0.98, wspace=0.05)
plt.show()
