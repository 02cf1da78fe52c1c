"""Benchmark cases of motion: integrating angular velocities along paths."""

from __future__ import annotations

import numpy as np

from benchmarks import motion_baseline as M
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


class IntegratePath(Case):
    name = kernel = "integrate_path"
    rotation_valued = True
    baseline = staticmethod(M.integrate_path)
    peers = scipy_peer(_scipy_integrate_path)

    def inputs(self, s):
        """N steps as N // steps paths of steps = min(N, 1000) steps each, dt = 0.01."""
        steps = min(s.n, 1000)
        paths = s.n // steps
        omega = s.points()[: paths * steps].reshape(paths, steps, 3)
        return s.quaternions()[:paths], omega, np.full(steps, 0.01, dtype=s.dtype)
