"""Benchmark cases of interpolation: elementwise slerp, nlerp and squad, and keyframe tracks
(N queries into K = N/10 keys, through the raw track ufuncs).

Each case sits beside its pure-NumPy baseline, written for clarity, the way a careful
NumPy user would write it from the formulas (docs/conventions.md; the reference text's
Slerp and Squad), not for speed (layout and shared pieces: benchmarks/numpy_helpers.py).
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import conjugate, multiply, normalize
from benchmarks.bench_convert import from_rotvec
from benchmarks.numpy_helpers import exp_pure, log_unit, vdot
from benchmarks.suite import Case, Peer, Rotation, npq_peer, scipy_peer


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


# --------------------------------------------------------------------------- elementwise


def slerp_no_flip(p, q, t):
    """Shoemake's Slerp(p, q; t) = p sin((1−t)Ω)/sin Ω + q sin(tΩ)/sin Ω, cos Ω = p·q, on
    the arc as given (no hemisphere flip); normalized lerp where sin Ω is too small."""
    t = np.asarray(t)[..., None]
    cos_omega = np.clip(vdot(p, q), -1, 1)
    omega = np.arccos(cos_omega)
    sin_omega = np.sin(omega)
    tiny = sin_omega < 1e-6
    safe = np.where(tiny, 1, sin_omega)
    arc = (np.sin((1 - t) * omega) * p + np.sin(t * omega) * q) / safe
    return np.where(tiny, normalize((1 - t) * p + t * q), arc)


def slerp(p, q, t):
    """Slerp on the shorter arc: inputs normalized, q negated where p·q < 0."""
    p, q = normalize(p), normalize(q)
    q = np.where(vdot(p, q) < 0, -q, q)
    return slerp_no_flip(p, q, t)


def slerp_unit_arc(p, q, t):
    """For unit p, q as given: Ω = arccos(p·q), (sin((1 − t)Ω) p + sin(tΩ) q) / sin Ω."""
    t = np.asarray(t)[..., None]
    omega = np.arccos(np.sum(p * q, axis=-1, keepdims=True))
    return (np.sin((1 - t) * omega) * p + np.sin(t * omega) * q) / np.sin(omega)


def slerp_lean(p, q, t):
    """Slerp for unit p and q: q negated where p·q < 0, then arccos and three sines."""
    q = q * np.sign(np.sum(p * q, axis=-1, keepdims=True))
    return slerp_unit_arc(p, q, t)


class ElementwiseSlerp(Case):
    name = kernel = "slerp"
    target = "transcendental"
    baseline = staticmethod(slerp)
    unit_baseline = staticmethod(slerp_lean)
    peers = (scipy_peer(_scipy_slerp)
             + npq_peer(lambda p, q, t: np.slerp_vectorized(p, q, t), quaternion_args=(0, 1)))

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1), s.uniform(0, 1)


def nlerp(p, q, t):
    """Normalized lerp on the shorter arc: inputs normalized, q negated where p·q < 0,
    then normalize((1 − t) p + t q)."""
    p, q = normalize(p), normalize(q)
    q = np.where(vdot(p, q) < 0, -q, q)
    t = np.asarray(t)[..., None]
    return normalize((1 - t) * p + t * q)


def nlerp_lean(p, q, t):
    """Nlerp for unit p and q: q negated where p·q < 0, the lerp divided by its length."""
    q = q * np.sign(np.sum(p * q, axis=-1, keepdims=True))
    t = np.asarray(t)[..., None]
    r = (1 - t) * p + t * q
    return r / np.sqrt(np.sum(r * r, axis=-1, keepdims=True))


class ElementwiseNlerp(Case):
    # Neither SciPy nor numpy-quaternion has a normalized lerp: no peers.
    name = kernel = "nlerp"
    target = "transcendental"
    baseline = staticmethod(nlerp)
    unit_baseline = staticmethod(nlerp_lean)

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1), s.uniform(0, 1)


def squad(q1, a1, b2, q2, t):
    """Squad(q1, a1, b2, q2; t) = Slerp*(Slerp*(q1, q2; t), Slerp*(a1, b2; t); 2t(1−t)),
    Slerp* never flipping hemispheres (Shoemake's definition)."""
    q1, a1, b2, q2 = (normalize(x) for x in (q1, a1, b2, q2))
    t = np.asarray(t)
    return slerp_no_flip(slerp_no_flip(q1, q2, t), slerp_no_flip(a1, b2, t), 2 * t * (1 - t))


def _keyframes(s, k):
    """Key k of N smooth tracks: key 0 is a random unit quaternion, key k a random
    rotation of about 0.35 rad after key k − 1, so that the keys of a track share a
    hemisphere, as they do once a track is built (docs/conventions.md, squad)."""
    return s.array("track keys", k, lambda rng, n: _keyframes64(s, k, rng, n))


def _keyframes64(s, k, rng, n):
    if k == 0:
        return normalize(rng.standard_normal((n, 4)))
    previous = s.array64("track keys", k - 1, lambda r, m: _keyframes64(s, k - 1, r, m))[:n]
    return multiply(previous, from_rotvec(rng.normal(0, 0.2, (n, 3))))


def squad_lean(q1, a1, b2, q2, t):
    """Squad for unit keys: three of slerp_unit_arc's slerps, none flipping."""
    t = np.asarray(t)
    return slerp_unit_arc(slerp_unit_arc(q1, q2, t), slerp_unit_arc(a1, b2, t), 2 * t * (1 - t))


class ElementwiseSquad(Case):
    # squad(q1, a1, b2, q2, t), (4),(4),(4),(4),()->(4) as docs/conventions.md writes it,
    # on the keys of a built track (one hemisphere): there numpy-quaternion's hemisphere
    # choices and Shoemake's slerp* (no flips) agree.
    name = kernel = "squad"
    target = "transcendental"
    baseline = staticmethod(squad)
    unit_baseline = staticmethod(squad_lean)
    peers = npq_peer(lambda q1, a1, b2, q2, t: np.squad_vectorized(t, q1, a1, b2, q2), quaternion_args=(0, 1, 2, 3))

    def inputs(self, s):
        return _keyframes(s, 0), _keyframes(s, 1), _keyframes(s, 2), _keyframes(s, 3), s.uniform(0, 1)


# --------------------------------------------------------------------------- tracks


def squad_control(prev, cur, nxt):
    """a = cur exp(−(log(cur⁻¹ next) + log(cur⁻¹ prev)) / 4) on unit keys."""
    prev, cur, nxt = normalize(prev), normalize(cur), normalize(nxt)
    inv = conjugate(cur)
    return normalize(multiply(cur, exp_pure(-(log_unit(multiply(inv, nxt)) + log_unit(multiply(inv, prev))) / 4)))


def consistent_hemispheres(keys):
    """Each key negated where needed so that neighbours have non-negative dot products."""
    flips = np.sum(keys[1:] * keys[:-1], axis=-1) < 0
    return keys * np.concatenate([[1.0], np.where(np.logical_xor.accumulate(flips), -1.0, 1.0)])[:, None]


def squad_controls(keys):
    """Control points of a track with consistent keys; the end keys are their own."""
    controls = keys.copy()
    controls[1:-1] = squad_control(keys[:-2], keys[1:-1], keys[2:])
    return controls


def _segments(times, t):
    """Each query's segment i (times[i] <= t < times[i + 1], clamped to the ends) and
    its local time u in [0, 1], by np.searchsorted."""
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    return i, np.clip((t - times[i]) / (times[i + 1] - times[i]), 0, 1)


def _track(s):
    """(times, keys, query times) of one track of K = max(2, N/10) keys with consistent
    hemispheres, as the façade's interpolate hands it to the raw ufuncs (preparing the
    track is O(K) and outside the timing); np.resize repeats the draws where N < 20."""
    k = max(2, s.n // 10)
    times = np.cumsum(np.resize(s.uniform(0.5, 1.5), k)).astype(s.dtype)
    keys = consistent_hemispheres(np.resize(s.quaternions(1), (k, 4)).astype(float)).astype(s.dtype)
    t = (times[0] + s.uniform(0, 1) * (times[-1] - times[0])).astype(s.dtype)
    return times, keys, t


def slerp_along(times, keys, t):
    """Slerp between the bracketing keys of a track (consistent keys); ends held.
    The arguments of quatkit.ufuncs.track_slerp."""
    i, u = _segments(np.asarray(times), np.asarray(t))
    return slerp_no_flip(keys[i], keys[i + 1], u)


class SlerpTrack(Case):
    name, kernel = "track_slerp (K = N/10)", "track_slerp"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(slerp_along)
    peers = scipy_peer(_scipy_slerp_along)

    def inputs(self, s):
        return _track(s)


def squad_along(times, keys, controls, t):
    """Squad on the segment: squad(keys[i], controls[i], controls[i + 1], keys[i + 1]; u).
    The arguments of quatkit.ufuncs.track_squad."""
    i, u = _segments(np.asarray(times), np.asarray(t))
    return squad(keys[i], controls[i], controls[i + 1], keys[i + 1], u)


class SquadTrack(Case):
    name, kernel = "track_squad (K = N/10)", "track_squad"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(squad_along)

    def inputs(self, s):
        times, keys, t = _track(s)
        return times, keys, squad_controls(keys.astype(float)).astype(s.dtype), t


def _cubic_track(s):
    """_track's times and queries, keys of a smooth walk (rotation vectors changing by at
    most 0.26 rad per key, where SciPy's ten sweeps converge and the two agree), and the
    cubic spline's coefficients (built by quatkit's spline_coefficients, outside the
    timing, as the control points are)."""
    from quatkit import ufuncs

    times, _, t = _track(s)
    walk = np.cumsum(np.resize(s.uniform(-0.15, 0.15), (len(times), 3)).astype(float), axis=0)
    keys = consistent_hemispheres(from_rotvec(walk)).astype(s.dtype)
    c1, c2, c3, _ = ufuncs.spline_coefficients(times, keys)
    return times, keys, c1, c2, c3, t


def cubic_along(times, keys, c1, c2, c3, t):
    """The spline on each query's segment, keys[i] ⊗ exp(θ / 2) with
    θ = ((c3 τ + c2) τ + c1) τ and τ = t − times[i], the end segments continued.
    The arguments of quatkit.ufuncs.track_cubic."""
    times, t = np.asarray(times), np.asarray(t)
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    tau = (t - times[i])[..., None]
    return multiply(normalize(keys[i]), from_rotvec(((c3[i] * tau + c2[i]) * tau + c1[i]) * tau))


def _scipy_spline(times, keys, c1, c2, c3, t):
    """SciPy's RotationSpline over the same track, built untimed (quatkit's coefficients
    are too): the evaluation alone is timed."""
    from scipy.spatial.transform import RotationSpline

    return RotationSpline(np.asarray(times, float), Rotation.from_quat(np.asarray(keys, float))), np.asarray(t, float)


class CubicTrack(Case):
    name, kernel = "track_cubic (K = N/10)", "track_cubic"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(cubic_along)
    peers = [Peer("scipy", lambda spline, t: spline(t).as_quat(), _scipy_spline)] if Rotation is not None else []

    def inputs(self, s):
        return _cubic_track(s)
