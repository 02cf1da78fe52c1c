"""Benchmark cases of motion: integrating angular velocities along paths.

The case sits beside its pure-NumPy baseline, written for clarity, the way a careful
NumPy user would write it from the formula (docs/conventions.md; 2 dq = ω q dt), not for
speed (layout and shared pieces: benchmarks/numpy_helpers.py).
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import multiply
from benchmarks.numpy_helpers import exp_pure
from benchmarks.suite import Case, Rotation, scipy_peer


def _scipy_integrate_path(q0, omega, dt):
    """SciPy's rotation composition, one step at a time over all paths."""
    r = Rotation.from_quat(q0)
    dt = np.broadcast_to(np.asarray(dt, dtype=float), omega.shape[:-1])
    states = np.empty(omega.shape[:-1] + (4,))
    for i in range(omega.shape[-2]):
        r = Rotation.from_rotvec(omega[:, i] * dt[:, i, None]) * r
        states[:, i] = r.as_quat()
    return states


def integrate_path(q0, omega, dt, frame="world"):
    """The n states of q ← exp(ω dt / 2) ⊗ q (world) or q ⊗ exp(ω dt / 2) (body):
    a loop over the n steps, each one vectorised over the leading dimensions."""
    omega = np.asarray(omega)
    dt = np.broadcast_to(np.asarray(dt, dtype=float), omega.shape[:-1])
    q = np.asarray(q0, dtype=float)
    states = np.empty(np.broadcast_shapes(q.shape[:-1], omega.shape[:-2]) + omega.shape[-2:-1] + (4,))
    for i in range(omega.shape[-2]):
        step = exp_pure(omega[..., i, :] * dt[..., i, None] / 2)
        q = multiply(step, q) if frame == "world" else multiply(q, step)
        states[..., i, :] = q
    return states


class IntegratePath(Case):
    name = kernel = "integrate_path"
    rotation_valued = True
    baseline = staticmethod(integrate_path)
    peers = scipy_peer(_scipy_integrate_path)

    def inputs(self, s):
        """N steps as N // steps paths of steps = min(N, 1000) steps each, dt = 0.01."""
        steps = min(s.n, 1000)
        paths = s.n // steps
        omega = s.points()[: paths * steps].reshape(paths, steps, 3)
        return s.quaternions()[:paths], omega, np.full(steps, 0.01, dtype=s.dtype)
