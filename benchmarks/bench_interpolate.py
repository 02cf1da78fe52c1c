"""Benchmark cases of interpolation: elementwise slerp and squad, and keyframe tracks
(N queries into K = N/10 keys, through the raw track ufuncs)."""

from __future__ import annotations

import numpy as np

from benchmarks import baseline as B
from benchmarks import motion_baseline as M
from benchmarks.suite import Case, Rotation, npq_peer, scipy_peer


def _scipy_slerp(p, q, t):
    # SciPy's Slerp class interpolates one keyframe sequence, not N pairs; elementwise
    # slerp is this composition, p (p⁻¹ q)^t, on the shorter arc as SciPy's rotations are.
    rp = Rotation.from_quat(p)
    step = Rotation.from_rotvec((rp.inv() * Rotation.from_quat(q)).as_rotvec() * t[..., None])
    return (rp * step).as_quat()


def _scipy_slerp_along(times, keys, t):
    """SciPy's Slerp class over the same track (building it is part of the call)."""
    from scipy.spatial.transform import Slerp

    return Slerp(times, Rotation.from_quat(keys))(t).as_quat()


def _track(s):
    """(times, keys, query times) of one track of K = max(2, N/10) keys with consistent
    hemispheres, as the façade's interpolate hands it to the raw ufuncs (preparing the
    track is O(K) and outside the timing); np.resize repeats the draws where N < 20."""
    k = max(2, s.n // 10)
    times = np.cumsum(np.resize(s.uniform(0.5, 1.5), k)).astype(s.dtype)
    keys = M.consistent_hemispheres(np.resize(s.quaternions(1), (k, 4)).astype(float)).astype(s.dtype)
    t = (times[0] + s.uniform(0, 1) * (times[-1] - times[0])).astype(s.dtype)
    return times, keys, t


class ElementwiseSlerp(Case):
    name = kernel = "slerp"
    target = "transcendental"
    baseline = staticmethod(B.slerp)
    peers = (scipy_peer(_scipy_slerp)
             + npq_peer(lambda p, q, t: np.slerp_vectorized(p, q, t), quaternion_args=(0, 1)))

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1), s.uniform(0, 1)


class ElementwiseSquad(Case):
    # squad(q1, a1, b2, q2, t), (4),(4),(4),(4),()->(4) as docs/conventions.md writes it,
    # on the keys of a built track (one hemisphere): there numpy-quaternion's hemisphere
    # choices and Shoemake's slerp* (no flips) agree.
    name = kernel = "squad"
    target = "transcendental"
    baseline = staticmethod(B.squad)
    peers = npq_peer(lambda q1, a1, b2, q2, t: np.squad_vectorized(t, q1, a1, b2, q2), quaternion_args=(0, 1, 2, 3))

    def inputs(self, s):
        return s.keyframes(0), s.keyframes(1), s.keyframes(2), s.keyframes(3), s.uniform(0, 1)


class SlerpTrack(Case):
    name, kernel = "track_slerp (K = N/10)", "track_slerp"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(M.slerp_along)
    peers = scipy_peer(_scipy_slerp_along)

    def inputs(self, s):
        return _track(s)


class SquadTrack(Case):
    name, kernel = "track_squad (K = N/10)", "track_squad"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(M.squad_along)

    def inputs(self, s):
        times, keys, t = _track(s)
        return times, keys, M.squad_controls(keys.astype(float)).astype(s.dtype), t
