"""Benchmark cases of motion: integrating angular velocities along paths, signs made
continuous along a track, and the angular velocity of a sampled track.

The case sits beside its pure-NumPy baseline, written for clarity, the way a careful
NumPy user would write it from the formula (docs/conventions.md; 2 dq = ω q dt), not for
speed (layout and shared pieces: benchmarks/numpy_helpers.py).
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import multiply
from benchmarks.numpy_helpers import exp_pure
from benchmarks.suite import Case, Rotation, npq, npq_peer, scipy_peer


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


def make_continuous(q):
    """q with signs flipped so neighbours have q·p >= 0: the sign changes counted on the
    given neighbours, their parity accumulated along the track."""
    q = np.asarray(q)
    flips = np.einsum("...i,...i->...", q[1:], q[:-1]) < 0
    sign = np.where(np.logical_xor.accumulate(flips), -1, 1).astype(q.dtype)
    out = q.copy()
    out[1:] *= sign[:, None]
    return out


class MakeContinuous(Case):
    name = kernel = "make_continuous"
    baseline = staticmethod(make_continuous)
    peers = npq_peer(lambda q: npq.unflip_rotors(q, axis=-1))

    def inputs(self, s):
        """One track of N unit quaternions, either sign (about half the neighbours flip)."""
        return (s.quaternions(),)


def _log_shorter(q):
    """The rotation vectors of the shorter arcs of unit quaternions q."""
    q = np.where(q[..., 3:] < 0, -q, q)
    s = np.linalg.norm(q[..., :3], axis=-1, keepdims=True)
    angle = 2 * np.arctan2(s, q[..., 3:])
    return q[..., :3] * np.where(s > 0, angle / np.where(s > 0, s, 1), 2)


def angular_velocity_of_track(times, q):
    """World-frame ω at each sample: interval rates rₖ = log(qₖ₊₁ qₖ*) / hₖ, weighted
    (hᵢ rᵢ₋₁ + hᵢ₋₁ rᵢ) / (hᵢ₋₁ + hᵢ) inside, linearly extrapolated at the ends."""
    q = np.asarray(q) / np.linalg.norm(q, axis=-1, keepdims=True)
    h = np.diff(times)[:, None]
    r = _log_shorter(multiply(q[1:], q[:-1] * np.array([-1, -1, -1, 1], dtype=q.dtype))) / h
    span = h[:-1] + h[1:]
    omega = np.empty(q.shape[:-1] + (3,), dtype=q.dtype)
    omega[1:-1] = (h[1:] * r[:-1] + h[:-1] * r[1:]) / span
    omega[0] = r[0] - (r[1] - r[0]) * (h[0] / span[0])
    omega[-1] = r[-1] + (r[-1] - r[-2]) * (h[-1] / span[-1])
    return omega


class AngularVelocityOfTrack(Case):
    name = kernel = "angular_velocity_of_track"
    baseline = staticmethod(angular_velocity_of_track)

    def inputs(self, s):
        """One track of N samples at uneven times (steps in [25, 75] ms), turning at a
        steady 1 rad/s about a fixed axis from a random start, either sign at each sample."""
        steps = 0.05 * (0.5 + s.array("uniform", 0, lambda rng, n: rng.random(n)))
        times = np.cumsum(steps.astype(np.float64)).astype(s.dtype)
        angle = (times.astype(np.float64) - times[0])[:, None]
        turn = np.concatenate([np.sin(angle / 2) * [0.0, 0.6, 0.8], np.cos(angle / 2)], axis=-1)
        q = multiply(turn, s.quaternions()[:1].astype(np.float64))
        sign = np.where(s.quaternions(1)[:, :1] < 0, -1.0, 1.0)
        return times, (q * sign).astype(s.dtype)
