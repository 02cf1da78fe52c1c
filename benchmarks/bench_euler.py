"""Benchmark cases of the Euler angles: one of the 24 conventions, extrinsic xyz, stands
for all (one kernel template serves them)."""

from __future__ import annotations

from benchmarks import euler_baseline
from benchmarks.suite import Case, Rotation, scipy_peer


class FromEuler(Case):
    name, kernel = "from_euler (xyz)", "from_euler_xyz_extrinsic"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(euler_baseline.from_euler_xyz)
    peers = scipy_peer(lambda angles: Rotation.from_euler("xyz", angles).as_quat())

    def inputs(self, s):
        return (s.euler_angles(),)


class ToEuler(Case):
    name, kernel = "to_euler (xyz)", "to_euler_xyz_extrinsic"
    target = "transcendental"
    baseline = staticmethod(euler_baseline.to_euler_xyz)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).as_euler("xyz"))

    def inputs(self, s):
        return (s.quaternions(),)
