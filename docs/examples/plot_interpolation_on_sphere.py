"""
Keyframe tracks on the sphere: slerp, squad and cubic
=====================================================

Five keyframe rotations at unevenly spaced times, interpolated three ways by
:func:`quatkit.interpolate`, and the path that each track draws with a rotated unit
vector. ``"slerp"`` runs along great circles at a constant speed between keys, so it
turns a corner at every key; ``"squad"`` (Shoemake's spherical quadrangle) rounds the
corners; ``"cubic"`` is a C² spline through the keys, whose angular velocity is
continuous too. The right panel shows each track's angular speed, from
:func:`quatkit.angular_velocity` between consecutive samples.
"""

import matplotlib.pyplot as plt
import numpy as np

import quatkit as qk

times = np.array([0.0, 1.0, 1.6, 3.0, 4.0])
keys = qk.from_euler(
    [[0, 0, 0], [70, 20, 0], [120, -30, 40], [200, 10, 80], [250, 50, 20]], "ZYX", degrees=True
)
t = np.linspace(times[0], times[-1], 801)
methods = ("slerp", "squad", "cubic")
tracks = {method: qk.interpolate(times, keys, t, method=method) for method in methods}
colours = {"slerp": "C0", "squad": "C1", "cubic": "C2"}
styles = {"slerp": "-", "squad": "--", "cubic": ":"}

pointer = np.array([1.0, 0.0, 0.0])  # the unit vector the rotations carry

fig = plt.figure(figsize=(12, 5.5))
grid = fig.add_gridspec(1, 2, width_ratios=(1.1, 1))
ax = fig.add_subplot(grid[0], projection="3d")
u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 37), np.linspace(0, np.pi, 19))
sphere = np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)
ax.plot_wireframe(*sphere, color="0.85", linewidth=0.5)
for method, track in tracks.items():
    path = qk.rotate(track, pointer)
    ax.plot(*path.T, color=colours[method], linewidth=2, label=method, linestyle=styles[method])
ends = qk.rotate(keys, pointer)
ax.scatter(*ends.T, color="k", s=30, depthshade=False, label="keys")
ax.set(xlim=(-1, 1), ylim=(-1, 1), zlim=(-1, 1))
ax.set_box_aspect((1, 1, 1), zoom=1.5)
ax.view_init(elev=20, azim=20)
ax.set_axis_off()
ax.legend(loc="upper left")
ax.set_title("the path of a rotated unit vector")

speed_axes = fig.add_subplot(grid[1])
mid = 0.5 * (t[1:] + t[:-1])
for method, track in tracks.items():
    omega = qk.angular_velocity(track[:-1], track[1:], np.diff(t))
    speed_axes.plot(mid, np.linalg.norm(omega, axis=-1), color=colours[method], label=method)
for key_time in times:
    speed_axes.axvline(key_time, color="0.8", linewidth=0.8, zorder=0)
speed_axes.set_xlabel("time (s)")
speed_axes.set_ylabel("angular speed (rad/s)")
speed_axes.set_title("angular speed; the grey lines are the key times")
speed_axes.legend()
fig.subplots_adjust(left=0.0, right=0.97, wspace=0.1)
plt.show()
