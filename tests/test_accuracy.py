"""Rounding errors against mpmath at 50 digits, measured and bounded per function.

The float inputs are taken as exact (``mpf(float)`` is exact), the true result of the
contract's formula is computed at 50 digits, and the error of each result is measured
normwise: ``max_i |got_i − true_i| / max(‖true‖∞, floor)`` over the components of one
output, the maximum over outputs and samples. ``floor`` is 1 for results whose error
is naturally absolute (unit quaternions, matrices, angles: their small components
carry the error of the large ones) and 0 for the scale-free ones (a product, a
magnitude, a rotation vector near zero keep relative accuracy). A result whose
conditioning depends on its input (nearly opposite vectors, an eigenvector's gap, a
path's length) is measured in units of that condition, so its bound is a growth law.
Errors are in units of the dtype's eps (2^-52, 2^-23); the bounds are stated per
function in ACCURACY and, for what is measured otherwise, in BEYOND.
docs/accuracy.md publishes them with the measured figures (``python
tests/test_accuracy.py`` prints its tables) and a test checks that it states the
bounds asserted here.

Each function is measured on a few thousand random inputs plus the edge cases of the
literature: tiny and huge scales, rotations near the identity and near half turns,
nearly equal and nearly opposite pairs, half-turn matrices and matrices off
orthogonality, rotation vectors near 0 and π, Euler angles at and near gimbal lock.

A new function is one row of ACCURACY: how to call it, how to sample its inputs and
edge cases, its exact formula in mpmath, and its bounds.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Callable, NamedTuple

import mpmath
import numpy as np
import pytest

import quatkit as qk
from conftest import davenport_axes, near_half_turns, quats, unit_quats, unit_vectors, vectors
from reference import conjugate as np_conjugate
from reference import from_rotvec as np_from_rotvec
from reference import multiply as np_multiply
from reference import rotate as np_rotate

mp = mpmath.mp
DIGITS = 50
N_RANDOM = 2400  # random inputs per function and dtype, besides the edge cases (~100-400)
DTYPES = [np.float64, np.float32]

mpf = mpmath.mpf
ZERO, ONE, TWO = mpf(0), mpf(1), mpf(2)


@pytest.fixture(autouse=True)
def fifty_digits():
    with mpmath.workdps(DIGITS):
        yield


# ----------------------------------------------------------- exact formulas
# Plain mpmath, written from the contract (docs/conventions.md) and the reference text,
# sharing nothing with the kernels. Quaternions are [x, y, z, w].


def mp_multiply(p, q):
    x2, y2, z2, w2 = p
    x1, y1, z1, w1 = q
    return [
        (y2 * z1 - z2 * y1) + w2 * x1 + w1 * x2,
        (z2 * x1 - x2 * z1) + w2 * y1 + w1 * y2,
        (x2 * y1 - y2 * x1) + w2 * z1 + w1 * z2,
        w2 * w1 - (x2 * x1 + y2 * y1 + z2 * z1),
    ]


def mp_conjugate(q):
    return [-q[0], -q[1], -q[2], q[3]]


def mp_norm(q):
    return sum(c * c for c in q)


def mp_magnitude(q):
    return mpmath.sqrt(mp_norm(q))


def mp_normalize(q):
    m = mp_magnitude(q)
    return [c / m for c in q]


def mp_inverse(q):
    n = mp_norm(q)
    return [c / n for c in mp_conjugate(q)]


def mp_dot(p, q):
    return sum(a * b for a, b in zip(p, q))


def mp_similarity(p, q):
    return abs(mp_dot(p, q)) / (mp_magnitude(p) * mp_magnitude(q))


def mp_angular_distance(p, q):
    """2 atan2(|r.v|, |r.w|) for r = p* ⊗ q (the scale cancels in atan2)."""
    r = mp_multiply(mp_conjugate(p), q)
    return 2 * mpmath.atan2(mpmath.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2), abs(r[3]))


def mp_canonical(q):
    lead = next((c for c in (q[3], q[0], q[1], q[2]) if c != 0), ZERO)
    return [-c for c in q] if lead < 0 else list(q)


def mp_exp(q):
    x, y, z, w = q
    t = mpmath.sqrt(x * x + y * y + z * z)
    k = mpmath.exp(w) * (mpmath.sin(t) / t if t != 0 else ONE)
    return [x * k, y * k, z * k, mpmath.exp(w) * mpmath.cos(t)]


def mp_log(q):
    x, y, z, w = q
    s = mpmath.sqrt(x * x + y * y + z * z)
    if s == 0:
        return [mpmath.pi if w < 0 else ZERO, ZERO, ZERO, mpmath.log(abs(w))]
    k = mpmath.atan2(s, w) / s
    return [x * k, y * k, z * k, mpmath.log(mp_norm(q)) / 2]


def mp_power(q, t):
    return mp_exp([c * t for c in mp_log(q)])


def mp_slerp(p, q, t):
    """Slerp of p / |p| and q / |q| on the shorter arc (q negated when p·q < 0)."""
    p = [c / mpmath.sqrt(mp_norm(p)) for c in p]
    q = [c / mpmath.sqrt(mp_norm(q)) for c in q]
    return mp_slerp_unflipped(p, mp_beside(p, q), t)


def slerp_edges(rng, dtype):
    """Nearly equal and nearly opposite pairs (the literature's hard cases), and pairs of
    any scale; not pairs a half turn apart, where the shorter arc is a coin toss."""
    pairs = [close_pairs(rng, 64), close_pairs(rng, 64, opposite=True)]
    scaled = scaled_quats(rng, dtype, 8)
    pairs.append((scaled, quats(rng, len(scaled))))
    p, q = np.concatenate([a for a, _ in pairs]), np.concatenate([b for _, b in pairs])
    return [p, q, rng.uniform(-0.5, 1.5, len(p))]


def mp_rotate(q, v):
    """q [v, 0] q* / N(q): the rotation by q / |q|, exactly."""
    n = mp_norm(q)
    r = mp_multiply(mp_multiply(q, list(v) + [ZERO]), mp_conjugate(q))
    return [c / n for c in r[:3]]


def mp_transform(q, t, v):
    return [a + b for a, b in zip(mp_rotate(q, v), t)]


def mp_to_matrix(q):
    x, y, z, w = q
    s = 2 / mp_norm(q)
    return [
        1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y),
        s * (x * y + w * z), 1 - s * (x * x + z * z), s * (y * z - w * x),
        s * (x * z - w * y), s * (y * z + w * x), 1 - s * (x * x + y * y),
    ]  # fmt: skip


def nonnegative_w(q):
    return [-c for c in q] if q[3] < 0 else list(q)


def mp_from_matrix(m):
    """Shoemake's largest-component method at 50 digits: for a matrix a rounding away
    from orthogonal, the branches agree to that rounding."""
    a = [m[0:3], m[3:6], m[6:9]]
    t = [
        1 + a[0][0] - a[1][1] - a[2][2],
        1 - a[0][0] + a[1][1] - a[2][2],
        1 - a[0][0] - a[1][1] + a[2][2],
        1 + a[0][0] + a[1][1] + a[2][2],
    ]
    k = max(range(4), key=lambda i: t[i])
    s = mpmath.sqrt(t[k])
    h = 1 / (2 * s)
    dx, dy, dz = (a[2][1] - a[1][2]) * h, (a[0][2] - a[2][0]) * h, (a[1][0] - a[0][1]) * h
    sxy, sxz, syz = (a[0][1] + a[1][0]) * h, (a[0][2] + a[2][0]) * h, (a[1][2] + a[2][1]) * h
    q = [
        [s / 2, sxy, sxz, dx],
        [sxy, s / 2, syz, dy],
        [sxz, syz, s / 2, dz],
        [dx, dy, dz, s / 2],
    ][k]
    return nonnegative_w(mp_normalize(q))


def mp_from_axis_angle(axis, angle):
    length = mpmath.sqrt(sum(c * c for c in axis))
    if length == 0:
        return [ZERO, ZERO, ZERO, ONE]
    s = mpmath.sin(angle / 2) / length
    return nonnegative_w([c * s for c in axis] + [mpmath.cos(angle / 2)])


def mp_to_axis_angle(q):
    q = nonnegative_w(q)
    s = mpmath.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2)
    if s == 0:
        return [ZERO, ZERO, ONE], [ZERO]
    return [c / s for c in q[:3]], [2 * mpmath.atan2(s, q[3])]


def mp_from_rotvec(r):
    return mp_from_axis_angle(r, mpmath.sqrt(sum(c * c for c in r)))


def mp_to_rotvec(q):
    axis, (angle,) = mp_to_axis_angle(q)
    return [c * angle for c in axis]


AXIS = {"x": 0, "y": 1, "z": 2}
SEQUENCES = ["".join(a) for a in itertools.product("xyz", repeat=3) if a[0] != a[1] and a[1] != a[2]]
SEQUENCES += [s.upper() for s in SEQUENCES]  # 12 extrinsic, then 12 intrinsic


def mp_elemental(axis, angle):
    q = [ZERO, ZERO, ZERO, mpmath.cos(angle / 2)]
    q[axis] = mpmath.sin(angle / 2)
    return q


def mp_from_euler(angles, seq):
    e1, e2, e3 = (mp_elemental(AXIS[c.lower()], a) for c, a in zip(seq, angles))
    q = mp_multiply(e3, mp_multiply(e2, e1)) if seq.islower() else mp_multiply(e1, mp_multiply(e2, e3))
    return nonnegative_w(q)


def wrap(angle):
    """The angle in (−π, π]."""
    angle = mpmath.fmod(angle, 2 * mpmath.pi)
    if angle > mpmath.pi:
        angle -= 2 * mpmath.pi
    elif angle <= -mpmath.pi:
        angle += 2 * mpmath.pi
    return angle


def mp_to_euler(q, seq):
    """Bernardes & Viollet's half-angle formulas (as in SciPy), for the extrinsic axes
    (i, j, k); an intrinsic sequence is the extrinsic one reversed, angles reversed."""
    if seq.isupper():
        return mp_to_euler(q, seq[::-1].lower())[::-1]
    i, j, k = (AXIS[c] for c in seq)
    proper = i == k
    k3 = 3 - i - j if proper else k
    eps = 1 if (j - i) % 3 == 1 else -1
    x = [q[0], q[1], q[2]]
    w = q[3]
    if proper:
        a, b, c, d = w, x[i], x[j], eps * x[k3]
    else:
        a, b, c, d = w - x[j], x[i] + eps * x[k3], x[j] + w, eps * x[k3] - x[i]
    middle = 2 * mpmath.atan2(mpmath.hypot(c, d), mpmath.hypot(a, b))
    plus, minus = mpmath.atan2(b, a), mpmath.atan2(d, c)
    first, third = wrap(plus - minus), wrap(plus + minus)
    if not proper:
        third, middle = wrap(eps * third), middle - mpmath.pi / 2
    return [first, middle, third]


def mp_from_mrp(p):
    """[2p, 1 − |p|²] / (1 + |p|²), the quaternion as it is (w < 0 where |p| > 1)."""
    t2 = sum(c * c for c in p)
    return [2 * c / (1 + t2) for c in p] + [(1 - t2) / (1 + t2)]


def mp_to_mrp(q):
    """±v / (|q| ± w) on the sign of w (−0 counts as positive): |p| <= 1."""
    s = -1 if q[3] < 0 else 1
    d = mpmath.sqrt(sum(c * c for c in q)) + abs(q[3])
    return [s * c / d for c in q[:3]]


def mp_unit_rows(axes):
    rows = [list(axes[3 * i : 3 * i + 3]) for i in range(3)]
    return [[c / mpmath.sqrt(sum(x * x for x in r)) for c in r] for r in rows]


def mp_from_davenport(angles, axes, order):
    """e3 e2 e1 (extrinsic) or e1 e2 e3 (intrinsic) about the normalized rows of axes."""
    e = [[c * mpmath.sin(a / 2) for c in n] + [mpmath.cos(a / 2)] for n, a in zip(mp_unit_rows(axes), angles)]
    q = mp_multiply(e[2], mp_multiply(e[1], e[0])) if order == "extrinsic" else mp_multiply(e[0], mp_multiply(e[1], e[2]))
    return nonnegative_w(q)


def mp_davenport_middle(q, axes, order):
    """The middle Davenport angle of q / |q|: φ' + θ, cos θ = s n3ᵀ R(q) n1, with φ the
    angle about n2 from n1 to n3, s = −1 and φ' = φ − π where φ > 0, s = 1 and φ' = φ
    otherwise (θ in [0, π]); the first and last axes swapped for an intrinsic order."""
    n1, n2, n3 = mp_unit_rows(axes)
    if order == "intrinsic":
        n1, n3 = n3, n1
    c = sum(a * b for a, b in zip(n1, n3))
    s = sum(a * b for a, b in zip(mp_cross(n1, n3), n2))
    sign = -1 if s > 0 or (s == 0 and c < 0) else 1
    cosine = sign * sum(a * b for a, b in zip(n3, mp_rotate(q, n1)))
    return mpmath.atan2(sign * s, sign * c) + mpmath.acos(max(-ONE, min(ONE, cosine)))


# Interpolation (docs/conventions.md, "Interpolation"): inputs normalized first.


def mp_slerp_unflipped(p, q, t):
    """Shoemake's slerp* of unit p and q as given (no hemisphere flip)."""
    d = mpmath.sqrt(sum((a - b) ** 2 for a, b in zip(p, q)))
    s = mpmath.sqrt(sum((a + b) ** 2 for a, b in zip(p, q)))
    omega = 2 * mpmath.atan2(d, s)
    if omega == 0:
        return list(p)
    return [(a * mpmath.sin((1 - t) * omega) + b * mpmath.sin(t * omega)) / mpmath.sin(omega) for a, b in zip(p, q)]


def mp_beside(p, q):
    """q on p's side of the sphere (negated when p·q < 0)."""
    return [-c for c in q] if mp_dot(p, q) < 0 else list(q)


def mp_nlerp(p, q, t):
    p, q = mp_normalize(p), mp_normalize(q)
    return mp_normalize([(1 - t) * a + t * b for a, b in zip(p, mp_beside(p, q))])


def mp_squad(q1, a1, b2, q2, t):
    outer = mp_slerp_unflipped(mp_normalize(q1), mp_normalize(q2), t)
    inner = mp_slerp_unflipped(mp_normalize(a1), mp_normalize(b2), t)
    return mp_slerp_unflipped(outer, inner, 2 * t * (1 - t))


def mp_squad_control(prev, cur, nxt):
    """cur ⊗ exp(−(log(cur⁻¹ ⊗ next) + log(cur⁻¹ ⊗ prev)) / 4) on the normalized keys."""
    cur = mp_normalize(cur)
    inv = mp_conjugate(cur)
    a = mp_log(mp_multiply(inv, mp_normalize(nxt)))
    b = mp_log(mp_multiply(inv, mp_normalize(prev)))
    return mp_normalize(mp_multiply(cur, mp_exp([-(x + y) / 4 for x, y in zip(a[:3], b[:3])] + [ZERO])))


def mp_track(method):
    """The keyframe track through K keys (flattened): hemispheres made consistent from
    the first key, the end keys held outside the times, segment i where
    times[i] <= t < times[i + 1] at local time (t − times[i]) / (times[i + 1] − times[i])."""

    def truth(times, flat_keys, t):
        (t,) = t
        keys = [flat_keys[k : k + 4] for k in range(0, len(flat_keys), 4)]
        for k in range(1, len(keys)):
            keys[k] = mp_beside(keys[k - 1], keys[k])
        if t <= times[0] or t >= times[-1]:
            return [mp_normalize(keys[0 if t <= times[0] else -1])]
        i = max(j for j in range(len(times) - 1) if times[j] <= t)
        u = (t - times[i]) / (times[i + 1] - times[i])
        if method == "slerp":
            return [mp_slerp(keys[i], keys[i + 1], u)]
        if method == "nlerp":
            return [mp_nlerp(keys[i], keys[i + 1], u)]

        def control(j):  # the end keys are their own control points
            return keys[j] if j in (0, len(keys) - 1) else mp_squad_control(keys[j - 1], keys[j], keys[j + 1])

        return [mp_squad(keys[i], control(i), control(i + 1), keys[i + 1], u)]

    return truth



def mp_pose_track(method):
    """mp_track's rules for a track of poses: the rotation keys made consistent, the end
    keys held (unit rotation, translation), and per segment mp_sclerp or slerp with the
    translation t1 (1 − u) + t2 u; the translation in units of |t_i| + |t_(i+1)| (of the
    held key's |t|)."""

    def truth(times, flat_q, flat_t, t):
        (t,) = t
        keys = [flat_q[k : k + 4] for k in range(0, len(flat_q), 4)]
        translations = [flat_t[k : k + 3] for k in range(0, len(flat_t), 3)]
        for k in range(1, len(keys)):
            keys[k] = mp_beside(keys[k - 1], keys[k])
        if t <= times[0] or t >= times[-1]:
            k = 0 if t <= times[0] else -1
            return [mp_normalize(keys[k]) + [ONE], list(translations[k]) + [mp_length(translations[k]) or ONE]]
        i = max(j for j in range(len(times) - 1) if times[j] <= t)
        u = (t - times[i]) / (times[i + 1] - times[i])
        t1, t2 = translations[i], translations[i + 1]
        scale = (mp_length(t1) + mp_length(t2)) or ONE
        if method == "sclerp":
            q, tr = mp_sclerp(keys[i], t1, keys[i + 1], t2, [u])
            return [q, tr[:-1] + [scale]]
        return [mp_slerp(keys[i], keys[i + 1], u) + [ONE], [a * (1 - u) + b * u for a, b in zip(t1, t2)] + [scale]]

    return truth


def pose_track_args(args, rng):
    """track_args' tracks with translation keys of size ~3 after the rotation keys."""
    times, keys, t = args
    return [times, keys, 3 * vectors(rng, keys.shape[:2]), t]


def by_pose_track(method):
    def call(args):
        times, q_keys, t_keys, t = args
        results = [qk.interpolate_poses(a, q, k, s, method=method) for a, q, k, s in zip(times, q_keys, t_keys, t)]
        return np.array([r[0] for r in results]), np.array([r[1] for r in results])

    return call

# Motion (docs/conventions.md, "Motion"): 2 dq = ω q dt, one exact step exp(ω dt / 2) ⊗ q.

FRAMES = ["world", "body"]


def mp_half_step(omega, dt):
    """(exp([ω dt / 2, 0]), |ω dt / 2|)."""
    h = [c * dt / 2 for c in omega]
    return mp_exp(h + [ZERO]), mpmath.sqrt(sum(c * c for c in h))


def mp_integrate(q, omega, dt, frame):
    """One step, in units of |q| max(1, |ω dt| / 2): the rounding of ω dt / 2 itself is
    |ω dt| / 2 eps of the angle."""
    e, half = mp_half_step(omega, dt[0])
    step = mp_multiply(e, q) if FRAMES[int(frame[0])] == "world" else mp_multiply(q, e)
    return [step + [mp_magnitude(q) * max(ONE, half)]]


def mp_angular_velocity(p, q, dt, frame):
    """rotvec(q ⊗ p*) / dt (world) or rotvec(p* ⊗ q) / dt (body) on the shorter arc, in
    units of 1 / |dt|: the error of the angle |ω dt| is absolute."""
    r = mp_multiply(q, mp_conjugate(p)) if FRAMES[int(frame[0])] == "world" else mp_multiply(mp_conjugate(p), q)
    return [[c / dt[0] for c in mp_to_rotvec(r)] + [1 / abs(dt[0])]]


def mp_integrate_path(q0, omega, dt, frame):
    """The states after each step, state k (from 1) in units of k |q0| max(1, max |ω dt| / 2):
    the error after k steps over k is the error per step."""
    states, q, half = [], list(q0), ZERO
    for k in range(len(dt)):
        e, h = mp_half_step(omega[3 * k : 3 * k + 3], dt[k])
        half = max(half, h)
        q = mp_multiply(e, q) if FRAMES[int(frame[0])] == "world" else mp_multiply(q, e)
        states.append(q)
    return [s + [(k + 1) * mp_magnitude(q0) * max(ONE, half)] for k, s in enumerate(states)]


def mp_unit3(v):
    length = mpmath.sqrt(sum(c * c for c in v))
    return [c / length for c in v]


def mp_cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def mp_from_two_vectors(u, v):
    """[â × b̂, 1 + â·b̂] normalized (the half-angle form of the shortest arc), in units of
    1 / cos(θ/2) = sqrt(2 / (1 + â·b̂)): the axis of nearly opposite vectors is the
    direction of â + b̂, of length 2 cos(θ/2), which the rounding of â and b̂ turns by
    eps / cos(θ/2)."""
    a, b = mp_unit3(u), mp_unit3(v)
    c = sum(x * y for x, y in zip(a, b))
    return [nonnegative_w(mp_normalize(mp_cross(a, b) + [1 + c])) + [mpmath.sqrt(2 / (1 + c))]]


def mp_arcball(u1, u2):
    if not any(u1) or not any(u2):
        return [[ZERO, ZERO, ZERO, ONE]]
    a, b = mp_unit3(u1), mp_unit3(u2)
    return [mp_cross(a, b) + [sum(x * y for x, y in zip(a, b))]]


def mp_arcball_point(xy):
    """(x, y, sqrt(1 − x² − y²)) inside the disk, (x, y, 0) / r outside, in units of
    max(1, 1 / z): the rounding of x² + y² moves z by eps / (2z) near the rim."""
    x, y = xy
    r2 = x * x + y * y
    if r2 > 1:
        r = mpmath.sqrt(r2)
        return [[x / r, y / r, ZERO, ONE]]
    z = mpmath.sqrt(1 - r2)
    return [[x, y, z, max(ONE, 1 / z) if z else ONE]]  # z = 0: r² = 1 exactly, no rounding


def mp_swing_twist(q, axis):
    """twist = [(v·n) n, w] normalized, swing = q̂ ⊗ twist*, each in units of
    max(1, 1 / |(v·n, w)|): near a half turn perpendicular to the axis the twist is
    the direction of a short vector."""
    q, n = mp_normalize(q), mp_unit3(axis)
    vn = sum(a * b for a, b in zip(q[:3], n))
    raw = [vn * c for c in n] + [q[3]]
    length = mpmath.sqrt(vn * vn + q[3] * q[3])
    twist = [c / length for c in raw]
    scale = max(ONE, 1 / length)
    return [mp_multiply(q, mp_conjugate(twist)) + [scale], twist + [scale]]


def mp_top_eigenvector(m):
    """(unit eigenvector of the largest eigenvalue, w >= 0, and its condition
    κ = λ₁ / (λ₁ − λ₂)) of a symmetric 4×4 matrix (rows of mpf).

    Rayleigh quotient iteration at 50 digits from numpy's float64 eigh (cubic: two
    steps take 1e-13 past 50 digits), checked by its residual, so the vector is an
    eigenvector to 50 digits; it is the top one as its eigenvalue is float64's top one
    (the gaps measured here are far above float64's rounding). κ from float64's
    eigenvalues: it only scales the measured error."""
    values, vectors = np.linalg.eigh(np.array([[float(c) for c in row] for row in m]))
    kappa = values[-1] / (values[-1] - values[-2]) if values[-1] > values[-2] else np.inf
    a = mpmath.matrix(m)
    x = mpmath.matrix([mpf(float(c)) for c in vectors[:, -1]])
    for _ in range(3):
        x = x / mpmath.norm(x)
        mu = (x.T * a * x)[0]
        residual = mpmath.norm(a * x - mu * x)
        if residual <= mpf(10) ** (5 - DIGITS) * mpmath.mnorm(a, 1):
            break
        x = mpmath.lu_solve(a - mu * mpmath.eye(4), x)
    else:
        raise AssertionError(f"no eigenvector to {DIGITS} digits: residual {residual}")
    return nonnegative_w(mp_normalize([x[r] for r in range(4)])), mpf(kappa)


def mp_mean(flat_q, weights):
    """The top eigenvector of Σ wᵢ q̂ᵢ q̂ᵢᵀ, in units of its condition κ."""
    m = [[ZERO] * 4 for _ in range(4)]
    for i, w in enumerate(weights):
        u = mp_normalize(flat_q[4 * i : 4 * i + 4])
        for r in range(4):
            for c in range(4):
                m[r][c] += w * u[r] * u[c]
    q, kappa = mp_top_eigenvector(m)
    return [q + [kappa]]


def rotation_forms():
    """The 4×4 symmetric matrices Mᵣ꜀ of the quadratic forms N(q) R(q / |q|)ᵣ꜀ = qᵀ Mᵣ꜀ q,
    read off mp_to_matrix by polarization (exact small integers), as, per entry (j, l)
    of the 4×4, the list of ((r, c), Mᵣ꜀[j, l]) that are not zero."""
    basis = [[ONE if r == k else ZERO for r in range(4)] for k in range(4)]

    def homogeneous(q):
        return [mp_norm(q) * c for c in mp_to_matrix(q)]

    diagonal = [homogeneous(e) for e in basis]
    forms = [[[] for _ in range(4)] for _ in range(4)]
    for j in range(4):
        for l in range(4):
            both = homogeneous([x + y for x, y in zip(basis[j], basis[l])]) if j != l else None
            for k in range(9):
                value = diagonal[j][k] if j == l else (both[k] - diagonal[j][k] - diagonal[l][k]) / 2
                if value:
                    forms[j][l].append(((k // 3, k % 3), int(value)))
    return forms


with mpmath.workdps(DIGITS):
    ROTATION_FORMS = rotation_forms()


def mp_align_vectors(flat_a, flat_b, weights):
    """argmax over unit q of Σ wᵢ aᵢ·R(q) bᵢ = qᵀ K q, in units of K's condition κ.

    K = Σ Bᵣ꜀ Mᵣ꜀ (rotation_forms) with B = Σ wᵢ aᵢ bᵢᵀ: no formula for Davenport's
    matrix is shared with the kernel. In terms of B's singular values
    (det B > 0) κ = (s₁ + s₂ + s₃) / (2 (s₂ + s₃)): large for nearly collinear pairs,
    whose turn about their common direction rests on the small spread."""
    b_matrix = [[ZERO] * 3 for _ in range(3)]
    for i, w in enumerate(weights):
        for r in range(3):
            for c in range(3):
                b_matrix[r][c] += w * flat_a[3 * i + r] * flat_b[3 * i + c]
    k_matrix = [[sum(b_matrix[r][c] * form for (r, c), form in ROTATION_FORMS[j][l]) for l in range(4)] for j in range(4)]
    q, kappa = mp_top_eigenvector(k_matrix)
    return [q + [kappa]]


# Poses (docs/conventions.md, "Poses"): (q, t) acts as rotate(q, x) + t; a dual
# quaternion is [real | dual], the dual part ½ [t, 0] ⊗ q̂.


def mp_length(v):
    return mpmath.sqrt(sum(c * c for c in v))


def mp_compose_poses(q1, t1, q2, t2):
    """(q1 ⊗ q2, rotate(q1, t2) + t1), in units of |q1| |q2| and |t1| + |t2|."""
    return [
        mp_multiply(q1, q2) + [mp_magnitude(q1) * mp_magnitude(q2)],
        mp_transform(q1, t1, t2) + [mp_length(t1) + mp_length(t2)],
    ]


def mp_invert_pose(q, t):
    """(q̂*, −rotate(q*, t)), in units of 1 and |t|."""
    return [mp_conjugate(mp_normalize(q)) + [ONE], [-c for c in mp_rotate(mp_conjugate(q), t)] + [mp_length(t)]]


def mp_inverse_transform(q, t, v):
    """rotate(q*, v − t), in units of |v| + |t|."""
    return [mp_rotate(mp_conjugate(q), [a - b for a, b in zip(v, t)]) + [mp_length(v) + mp_length(t)]]


def mp_skin(flat_q, flat_t, weights, p, method):
    """One vertex blended from its own K bones (flat_q: K quaternions, flat_t: K
    translations), in units of |p| + max |t_k|. "linear": Σ w_k (rotate(q_k, p) + t_k) /
    Σ w_k. "dual_quaternion": Σ w_k s_k [q̂_k | ½ [t_k, 0] ⊗ q̂_k], s_k the sign of
    q̂_0 · q̂_k, then rotate(b_0, p) + 2 vec(b_ε ⊗ b_0*) / N(b_0)."""
    k = len(weights)
    qs = [flat_q[4 * j : 4 * j + 4] for j in range(k)]
    ts = [flat_t[3 * j : 3 * j + 3] for j in range(k)]
    scale = mp_length(p) + max(mp_length(t) for t in ts)
    total = sum(weights)
    if total == 0:
        return [list(p) + [scale]]
    if method == "linear":
        moved = [mp_transform(q, t, p) for q, t in zip(qs, ts)]
        return [[sum(w * m[i] for w, m in zip(weights, moved)) / total for i in range(3)] + [scale]]
    units = [mp_normalize(q) for q in qs]
    real, dual = [ZERO] * 4, [ZERO] * 4
    for w, r, t in zip(weights, units, ts):
        signed = -w if mp_dot(units[0], r) < 0 else w
        real = [a + signed * c for a, c in zip(real, r)]
        dual = [a + signed * c for a, c in zip(dual, mp_dual_part(r, t))]
    translation = [2 * c / mp_norm(real) for c in mp_multiply(dual, mp_conjugate(real))[:3]]
    return [mp_transform(real, translation, p) + [scale]]


def mp_mean_pose(flat_q, flat_t, weights):
    """mean's rotation (in units of its condition κ) and Σ wᵢ tᵢ / Σ wᵢ, in units of max |tᵢ|."""
    ts = [flat_t[3 * i : 3 * i + 3] for i in range(len(weights))]
    total = sum(weights)
    translation = [sum(w * t[c] for w, t in zip(weights, ts)) / total for c in range(3)]
    return mp_mean(flat_q, weights) + [translation + [max(mp_length(t) for t in ts)]]


def mp_pose_to_matrix(q, t):
    """The blocks of [R t; 0 1]: R, t and the last row."""
    return [mp_to_matrix(q), list(t), [ZERO, ZERO, ZERO, ONE]]


def mp_pose_from_matrix(m):
    """from_matrix of the rotation block (rows of four), and the last column."""
    return [mp_from_matrix(m[0:3] + m[4:7] + m[8:11]), [m[3], m[7], m[11]]]


def mp_dual_part(r, t):
    return [c / 2 for c in mp_multiply(list(t) + [ZERO], r)]


def mp_to_dual_quaternion(q, t):
    """[q̂ | ½ [t, 0] ⊗ q̂], the halves in units of 1 and |t|."""
    r = mp_normalize(q)
    return [r + [ONE], mp_dual_part(r, t) + [mp_length(t)]]


def mp_normalized_dual(dq):
    """SciPy's normalization: r = a / |a|, d = b / |a| − (r · b / |a|) r, and the scale
    |b| / |a| of d."""
    a, b = dq[:4], dq[4:]
    length = mp_magnitude(a)
    r, d = [c / length for c in a], [c / length for c in b]
    along = mp_dot(r, d)
    return r, [x - along * y for x, y in zip(d, r)], mp_magnitude(b) / length


def mp_from_dual_quaternion(dq):
    """The rotation ±r with w >= 0 and t = 2 vec(d ⊗ r*) of the normalized [r | d], in
    units of 1 and 2 |b| / |a| (the bound on |t|: the condition of t in the dual part)."""
    r, d, scale = mp_normalized_dual(dq)
    return [nonnegative_w(r) + [ONE], [2 * c for c in mp_multiply(d, mp_conjugate(r))[:3]] + [2 * scale]]


def mp_normalize_dual_quaternion(dq):
    """[r | d] of mp_normalized_dual, the halves in units of 1 and |b| / |a|."""
    r, d, scale = mp_normalized_dual(dq)
    return [r + [ONE], d + [scale]]



# Screw motions (docs/conventions.md, "Exponential coordinates"): exp [ω, ρ] is
# (exp ω, V ρ), V = I + a W + b W², W x = ω × x; log its inverse, |ω| <= π.


def mp_screw_apply(w, x, a, b):
    """x + a ω × x + b ω × (ω × x)."""
    wx = mp_cross(w, x)
    wwx = mp_cross(w, wx)
    return [xi + a * p + b * r for xi, p, r in zip(x, wx, wwx)]


def mp_exp_pose(xi):
    w, rho = xi[:3], xi[3:]
    theta = mp_length(w)
    if theta == 0:
        return [ZERO, ZERO, ZERO, ONE], list(rho)
    a, b = (1 - mpmath.cos(theta)) / theta**2, (theta - mpmath.sin(theta)) / theta**3
    return mp_from_rotvec(w), mp_screw_apply(w, rho, a, b)


def mp_log_pose(q, t):
    """[ω, V⁻¹ t], V⁻¹ = I − ½ W + c W², c = (1 − (θ/2) cot(θ/2)) / θ² (1/12 at θ = 0)."""
    w = mp_to_rotvec(q)
    theta = mp_length(w)
    c = ONE / 12 if theta == 0 else (1 - theta / 2 * mpmath.cot(theta / 2)) / theta**2
    return w, mp_screw_apply(w, t, -ONE / 2, c)


def mp_pose_exp(xi):
    """In units of max(1, |ω|/2) (from_rotvec's) and |ρ| max(1, |ω|)."""
    q, t = mp_exp_pose(xi)
    return [q + [max(ONE, mp_length(xi[:3]) / 2)], t + [(mp_length(xi[3:]) or ONE) * max(ONE, mp_length(xi[:3]))]]


def mp_pose_log(q, t):
    """ω and ρ, in units of |ω| and |t| (1 where zero)."""
    w, rho = mp_log_pose(q, t)
    return [w + [mp_length(w) or ONE], rho + [mp_length(t) or ONE]]


def mp_power_pose(q, t, n):
    """exp(n log(q, t)), and the three exact cases of the contract."""
    if n == 0:
        return [ZERO, ZERO, ZERO, ONE], [ZERO, ZERO, ZERO]
    if n == 1:
        return list(q), list(t)
    if n == -1:
        return mp_conjugate(mp_normalize(q)), [-c for c in mp_rotate(mp_conjugate(q), t)]
    w, rho = mp_log_pose(q, t)
    return mp_exp_pose([c * n for c in w + rho])


def mp_pose_power(q, t, n):
    """In units of 1 (|q| for n = 1) and |t| max(1, |n|)."""
    (n,) = n
    p, s = mp_power_pose(q, t, n)
    return [p + [mp_magnitude(q) if n == 1 else ONE], s + [(mp_length(t) or ONE) * max(ONE, abs(n))]]


def mp_sclerp(q1, t1, q2, t2, s):
    """q̂1 ∘ (q̂1⁻¹ ∘ ±q̂2)^s, q̂2 flipped to q̂1's hemisphere, in units of 1 and
    (|t1| + |t2|) max(1, |s|)."""
    (s,) = s
    p, r = mp_normalize(q1), mp_normalize(q2)
    r = [-c for c in r] if mp_dot(p, r) < 0 else r
    pi = mp_conjugate(p)
    qm, tm = mp_multiply(pi, r), [a + b for a, b in zip(mp_rotate(pi, t2), mp_rotate(pi, [-c for c in t1]))]
    qs, ts = mp_power_pose(qm, tm, s)
    return [mp_multiply(p, qs) + [ONE], mp_transform(p, t1, ts) + [(mp_length(t1) + mp_length(t2) or ONE) * max(ONE, abs(s))]]



# -------------------------------------------------------------- samplers


def as_dtype(arrays, dtype):
    return [np.asarray(a, dtype) for a in arrays]


def scales(dtype, fraction=1.0):
    """Powers of two from nearly the smallest to nearly the largest safe scale."""
    e = int((np.finfo(dtype).maxexp - 8) * fraction)
    return [2.0**-e, 2.0 ** -(e // 2), 2.0 ** (e // 2), 2.0**e]


def scaled_quats(rng, dtype, per_scale=16, fraction=1.0):
    return np.concatenate([quats(rng, per_scale) * s for s in scales(dtype, fraction)])


def near_identity(rng, n):
    """Unit quaternions of rotations by 1e-12 .. 1e-2 rad, both signs."""
    angle = 10.0 ** rng.uniform(-12, -2, n)
    q = np.concatenate([unit_vectors(rng, n) * np.sin(angle / 2)[:, None], np.cos(angle / 2)[:, None]], axis=-1)
    return q * rng.choice([-1.0, 1.0], (n, 1))


def close_pairs(rng, n, opposite=False):
    """Pairs (p, q) of unit quaternions a tiny rotation apart (1e-12 .. 1e-3 rad), q
    also negated (the same rotation on the other sheet) for ``opposite``."""
    p = unit_quats(rng, n)
    angle = 10.0 ** rng.uniform(-12, -3, n)
    d = np.concatenate([unit_vectors(rng, n) * np.sin(angle / 2)[:, None], np.cos(angle / 2)[:, None]], axis=-1)
    q = np.array([[float(c) for c in mp_multiply(mp_args(a), mp_args(b))] for a, b in zip(p, d)])
    return p, -q if opposite else q


def half_turn_apart(rng, n):
    """Pairs a half turn (± 1e-7 rad) apart: p and p ⊗ [u sin, cos] near [u, 0]."""
    p = unit_quats(rng, n)
    h = near_half_turns(rng, n)
    return p, np.array([[float(c) for c in mp_multiply(mp_args(a), mp_args(b))] for a, b in zip(p, h)])


def rounded_matrices(q):
    """Rotation matrices of unit quaternions, rounded from 50 digits (1 ulp from orthogonal)."""
    return np.array([[float(c) for c in mp_to_matrix(mp_args(a))] for a in q]).reshape(-1, 3, 3)


def matrix_edges(rng):
    axes = np.eye(3)
    exact = [np.eye(3), np.diag([1.0, -1, -1]), np.diag([-1.0, 1, -1]), np.diag([-1.0, -1, 1])]
    exact += [np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]), np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])]
    half = np.concatenate([unit_vectors(rng, 64), np.zeros((64, 1))], axis=-1)  # exact half turns
    ties = np.concatenate([axes, np.ones((3, 1))], axis=-1) / np.sqrt(2)  # quarter turns: w = x, y or z
    return np.concatenate(
        [np.array(exact), rounded_matrices(half), rounded_matrices(near_half_turns(rng, 96)),
         rounded_matrices(near_identity(rng, 64)), rounded_matrices(ties)]
    )  # fmt: skip


def rotvec_edges(rng):
    out = []
    for length in [1e-300, 1e-150, 1e-12, 1e-8, 1e-4, 1e-2, np.pi - 1e-6, np.pi, np.pi + 1e-6, 2 * np.pi - 1e-6, 10.0, 100.0]:
        out.append(unit_vectors(rng, 8) * length)
    return np.concatenate(out)


def euler_angles(rng, n, locked=False, margin=0.0, wrap_edges=False):
    """Angles and sequence indices: the middle angle at least ``margin`` from gimbal
    lock, or at it or within 1e-12 .. 1e-3 of it when ``locked``; the first and third
    angles next to ±π (where they wrap) for ``wrap_edges``."""
    seq = rng.integers(0, len(SEQUENCES), n)
    angles = rng.uniform(-np.pi, np.pi, (n, 3))
    proper = np.array([SEQUENCES[s][0].lower() == SEQUENCES[s][2].lower() for s in seq])
    if locked:
        lock = np.where(proper, rng.choice([0.0, np.pi], n), rng.choice([-np.pi / 2, np.pi / 2], n))
        offset = np.where(rng.random(n) < 0.25, 0.0, 10.0 ** rng.uniform(-12, -3, n) * rng.choice([-1, 1], n))
        angles[:, 1] = lock + offset
    else:
        lo = np.where(proper, 0.0, -np.pi / 2)
        angles[:, 1] = lo + rng.uniform(margin, np.pi - margin, n)
    if wrap_edges:
        for k in (0, 2):
            angles[:, k] = rng.choice([-np.pi, np.pi], n) - np.sign(angles[:, k]) * 10.0 ** rng.uniform(-12, -3, n)
    return angles, seq


def euler_quats(rng, n, locked=False, margin=0.0, wrap_edges=False):
    angles, seq = euler_angles(rng, n, locked, margin, wrap_edges)
    q = np.array([[float(c) for c in mp_from_euler(mp_args(a), SEQUENCES[s])] for a, s in zip(angles, seq)])
    return q * rng.uniform(0.5, 2.0, (n, 1)), seq


def turned(rng, q, angle):
    """q ⊗ [u sin(θ/2), cos(θ/2)] for random axes u: q turned by θ (float64 products;
    the rounded result is the input, taken as exact)."""
    d = np.concatenate([unit_vectors(rng, len(angle)) * np.sin(angle / 2)[:, None], np.cos(angle / 2)[:, None]], axis=-1)
    return np_multiply(q, d)


def tiny_angles(rng, n):
    return 10.0 ** rng.uniform(-12, -3, n)


def norms(rng, shape):
    """Random scales for quaternions that act as rotations (any norm)."""
    return rng.uniform(0.5, 2.0, tuple(shape) + (1,))


def squad_args(rng, n, step=lambda rng, n: rng.uniform(0, 2.5, n), t=None):
    """Keys q1, q2 up to 2.5 rad apart and control points within 0.5 rad of them, on
    consistent hemispheres (the arcs of slerp* are the short ones), any norms."""
    q1 = unit_quats(rng, n)
    q2 = turned(rng, q1, step(rng, n))
    a1, b2 = turned(rng, q1, rng.uniform(0, 0.5, n)), turned(rng, q2, rng.uniform(0, 0.5, n))
    t = rng.uniform(0, 1, n) if t is None else t
    return [q1 * norms(rng, [n]), a1 * norms(rng, [n]), b2 * norms(rng, [n]), q2 * norms(rng, [n]), t]


def squad_edges(rng, dtype):
    near = squad_args(rng, 64, step=lambda rng, n: tiny_angles(rng, n))
    ends = squad_args(rng, 96, t=np.repeat([0.0, 0.5, 1.0], 32))
    slerp_like = squad_args(rng, 64)
    slerp_like[1], slerp_like[2] = slerp_like[0], slerp_like[3]  # squad(q1, q1, q2, q2) is slerp
    return [np.concatenate(a) for a in zip(near, ends, slerp_like)]


def control_args(rng, n, step=lambda rng, n: rng.uniform(0, 1.5, n)):
    cur = unit_quats(rng, n)
    prev, nxt = turned(rng, cur, step(rng, n)), turned(rng, cur, step(rng, n))
    return [prev * norms(rng, [n]), cur * norms(rng, [n]), nxt * norms(rng, [n])]


def control_edges(rng, dtype):
    cur = unit_quats(rng, 64)
    even = turned(rng, cur, rng.uniform(0, 1.5, 64))
    evenly = [np_multiply(cur, np_multiply(np_conjugate(cur), even) * [-1, -1, -1, 1]), cur, even]  # prev = cur ⊗ d*
    same = [cur, cur * 2, cur]
    tiny = control_args(rng, 64, lambda rng, n: tiny_angles(rng, n))
    large = control_args(rng, 64, lambda rng, n: rng.uniform(2.4, 2.9, n))
    groups = [tiny, large, evenly, same]
    return [np.concatenate(a) for a in zip(*groups)]


TRACK_KEYS = 5


def track_args(rng, n, step=lambda rng, n: rng.uniform(0, 2.0, n), start=10.0, spacing=(0.05, 2.0), at_keys=False):
    """n tracks of TRACK_KEYS keys, a random walk of ``step`` rad per key with any signs
    and norms, times starting within ±``start`` with increments in ``spacing``, and one
    query per track from before the first time to after the last (or at a key time)."""
    keys = [unit_quats(rng, n)]
    for _ in range(TRACK_KEYS - 1):
        keys.append(turned(rng, keys[-1], step(rng, n)))
    keys = np.stack(keys, axis=1) * rng.choice([-1.0, 1.0], (n, TRACK_KEYS, 1)) * norms(rng, [n, TRACK_KEYS])
    times = rng.uniform(-start, start, (n, 1)) + np.cumsum(rng.uniform(*spacing, (n, TRACK_KEYS)), axis=1)
    if at_keys:
        t = times[np.arange(n), rng.integers(0, TRACK_KEYS, n)]
    else:
        t = rng.uniform(times[:, 0] - 0.3, times[:, -1] + 0.3)
    return [times, keys, t]


def track_edges(rng, dtype):
    groups = [
        track_args(rng, 64, lambda rng, n: tiny_angles(rng, n)),
        track_args(rng, 64, lambda rng, n: rng.uniform(2.4, 2.9, n)),
        track_args(rng, 64, at_keys=True),
        track_args(rng, 64, start=1e4, spacing=(0.01, 0.1)),  # late times: t − times[i] cancels
    ]
    return [np.concatenate(a) for a in zip(*groups)]


def by_track(method):
    def call(args):
        times, keys, t = args
        return (np.array([qk.interpolate(a, k, s, method=method) for a, k, s in zip(times, keys, t)]),)

    return call


def by_frame(function):
    """Call a motion function once per frame in a batch of mixed frames (the last argument)."""

    def call(args):
        *data, frame = args
        outs = {f: function(*(a[frame == f] for a in data), frame=FRAMES[f]) for f in np.unique(frame)}
        out = np.empty((len(frame),) + next(iter(outs.values())).shape[1:], data[0].dtype)
        for f, o in outs.items():
            out[frame == f] = o
        return (out,)

    return call


def frames(rng, n):
    return rng.integers(0, len(FRAMES), n)


def step_lengths(rng, n, lengths):
    """Vectors ω and steps dt with |ω dt| / 2 = each of ``lengths`` (dt of either sign)."""
    m = len(lengths)
    dt = rng.uniform(0.1, 2, m) * rng.choice([-1.0, 1.0], m)
    return unit_vectors(rng, m) * (2 * np.asarray(lengths) / np.abs(dt))[:, None], dt


def integrate_edges(rng, dtype):
    tiny = [1e-30, 1e-12, 1e-6, 1e-3] * 16  # float32-safe
    large = [np.pi / 2, np.pi, 3.2, 10.0, 100.0, 1e4] * 8
    omega, dt = step_lengths(rng, len(tiny) + len(large), tiny + large)
    omega, dt = np.concatenate([omega, vectors(rng, 16)]), np.concatenate([dt, np.zeros(16)])  # and dt = 0
    return [scaled_quats(rng, dtype, len(dt) // 4, 0.5), omega, dt, frames(rng, len(dt))]


def velocity_args(rng, n):
    p = quats(rng, n, 0.5, 2.0)
    q = turned(rng, p, rng.uniform(0, 2 * np.pi, n)) * rng.choice([-1.0, 1.0], (n, 1))
    return [p, q * norms(rng, [n]), rng.uniform(0.1, 2, n) * rng.choice([-1.0, 1.0], n), frames(rng, n)]


def velocity_edges(rng, dtype):
    p, q = [np.concatenate(a) for a in zip(close_pairs(rng, 64), close_pairs(rng, 64, opposite=True))]
    around = rng.choice([np.pi - 1e-3, np.pi + 1e-3], 64)  # past a half turn the shorter arc turns back
    p = np.concatenate([p, unit_quats(rng, 64)])
    q = np.concatenate([q, turned(rng, p[-64:], around)])
    dt = 10.0 ** rng.uniform(-6, 6, 192)
    return [p * norms(rng, [192]), q * norms(rng, [192]), dt, frames(rng, 192)]


PATH_STEPS = 50


def path_args(rng, n, spin=2.0):
    omega, dt = vectors(rng, (n, PATH_STEPS)) * spin, rng.uniform(0.01, 0.2, (n, PATH_STEPS))
    return [quats(rng, n, 0.5, 2.0), omega, dt, frames(rng, n)]


def path_call(args):
    (states,) = by_frame(qk.integrate_path)(args)
    return tuple(np.moveaxis(states, -2, 0))


def antiparallel_pairs(rng, n, low=1e-12, high=1e-3):
    """(u, v) with v within ``low`` .. ``high`` rad of −u's direction, any lengths."""
    u = vectors(rng, n)
    angle = 10.0 ** rng.uniform(np.log10(low), np.log10(high), n)
    v = -np_rotate(np_from_rotvec(unit_vectors(rng, n) * angle[:, None]), u)
    return u, v * rng.uniform(0.3, 3, (n, 1))


def two_vector_edges(rng, dtype):
    u = np.concatenate([vectors(rng, 32) * s for s in scales(dtype)])
    v = np.concatenate([vectors(rng, 32) * s for s in scales(dtype)[::-1]])
    parallel = vectors(rng, 64)
    near = np_rotate(np_from_rotvec(unit_vectors(rng, 64) * tiny_angles(rng, 64)[:, None]), parallel)
    anti_u, anti_v = antiparallel_pairs(rng, 64)
    perpendicular = np.cross(parallel, vectors(rng, 64))
    u = np.concatenate([u, parallel, parallel, anti_u, parallel])
    v = np.concatenate([v, near, parallel * 3, anti_v, perpendicular])
    return [u, v]


def arcball_edges(rng, dtype):
    u, v = two_vector_edges(rng, dtype)
    w = vectors(rng, 16)
    return [np.concatenate([u, w, -w * 2, np.zeros((8, 3)), w[:8]]), np.concatenate([v, w, w, w[:8], np.zeros((8, 3))])]


def disk_points(rng, radius):
    angle = rng.uniform(0, 2 * np.pi, len(radius))
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1) * np.asarray(radius)[:, None]


def disk_edges(rng, dtype):
    rim = 1 - 10.0 ** rng.uniform(-16, -1, 128)
    out = 1 + 10.0 ** rng.uniform(-16, 0, 32)
    far = np.repeat(scales(dtype), 8)
    exact = np.array([[1.0, 0], [0, -1.0], [-1.0, 0], [0, 0], [0.6, 0.8], [0.0, 1.0 - 2.0**-52]])
    return [np.concatenate([disk_points(rng, np.concatenate([rim, out, far])), exact])]


def twist_edges(rng, dtype):
    """Near a half turn perpendicular to the axis (the twist is then the direction of a
    short vector), pure twists and pure swings, any scales."""
    axis = vectors(rng, 64)
    n = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    across = np.cross(n, vectors(rng, 64))
    across /= np.linalg.norm(across, axis=-1, keepdims=True)
    small = tiny_angles(rng, 64)[:, None]
    along, w = small * rng.uniform(-1, 1, (64, 1)), small * rng.uniform(-1, 1, (64, 1))
    near_half = np.concatenate([across + n * along, w], axis=-1)
    twists = np.concatenate([n * np.sin(rng.uniform(-3, 3, (64, 1))), rng.uniform(-1, 1, (64, 1))], axis=-1)
    swings = np.concatenate([across * rng.uniform(0.1, 1, (64, 1)), rng.uniform(-1, 1, (64, 1))], axis=-1)
    scaled = scaled_quats(rng, dtype, 16, 0.5)
    q = np.concatenate([near_half, twists, swings, scaled])
    axes = np.concatenate([axis, axis, axis, np.concatenate([vectors(rng, 16) * s for s in scales(dtype, 0.5)])])
    return [q, axes]


MEAN_ITEMS = 6


def cluster(rng, n, spread):
    """n sets of MEAN_ITEMS rotations spread by ~``spread`` rad about a centre, any signs and norms."""
    centre = unit_quats(rng, n)
    q = np.stack([turned(rng, centre, spread * np.abs(rng.standard_normal(n))) for _ in range(MEAN_ITEMS)], axis=1)
    return q * rng.choice([-1.0, 1.0], (n, MEAN_ITEMS, 1)) * norms(rng, [n, MEAN_ITEMS])


def two_modes(rng, n):
    """Half of the rotations within 1e-3 rad of a centre, half of the centre turned by a
    half turn (q·q' = 0), weighted 1 and 1 + 10⁻ᵏ (k from 1 to 6): the top eigenvalue is
    nearly double, κ ≈ 10ᵏ."""
    centre = unit_quats(rng, n)
    other = turned(rng, centre, np.full(n, np.pi))
    half = MEAN_ITEMS // 2
    q = np.stack([turned(rng, c, rng.uniform(0, 1e-3, n)) for c in [centre] * half + [other] * half], axis=1)
    weights = np.ones((n, MEAN_ITEMS))
    weights[:, half:] += 10.0 ** -rng.uniform(1, 6, (n, 1))
    return q * norms(rng, [n, MEAN_ITEMS]), weights


def mean_edges(rng, dtype):
    tight = cluster(rng, 64, 10.0 ** rng.uniform(-12, -6, 64))
    same = cluster(rng, 16, np.zeros(16))
    spanning = cluster(rng, 64, rng.uniform(0.1, 1, 64))
    weights = rng.uniform(0.1, 1, (144, MEAN_ITEMS))
    weights[80:] = 10.0 ** rng.uniform(-6, 6, (64, MEAN_ITEMS))
    weights[::5, 0] = 0.0
    modes, mode_weights = two_modes(rng, 64)
    return [np.concatenate([tight, same, spanning, modes]), np.concatenate([weights, mode_weights])]


def wahba(rng, n, noise, spread=None):
    """Pairs (a, b) with a = R b + noise: b Gaussian of lengths spread over 0.1 .. 10, or
    within ``spread`` of one direction (nearly collinear: ill-conditioned)."""
    q = unit_quats(rng, n)
    b = vectors(rng, (n, MEAN_ITEMS))
    if spread is not None:
        b = unit_vectors(rng, n)[:, None, :] + spread[:, None, None] * b
    b = b * 10.0 ** rng.uniform(-1, 1, (n, MEAN_ITEMS, 1))
    a = np_rotate(q[:, None, :], b) + noise * np.linalg.norm(b, axis=-1, keepdims=True) * vectors(rng, (n, MEAN_ITEMS))
    return a, b


def wahba_edges(rng, dtype):
    exact = wahba(rng, 64, 0.0)
    collinear = wahba(rng, 64, 1e-3, 10.0 ** rng.uniform(-4, -1, 64))
    spanning = wahba(rng, 64, 0.1)
    weights = rng.uniform(0.1, 1, (192, MEAN_ITEMS))
    weights[128:] = 10.0 ** rng.uniform(-5, 5, (64, MEAN_ITEMS))
    groups = (exact, collinear, spanning)
    return [np.concatenate([a for a, _ in groups]), np.concatenate([b for _, b in groups]), weights]


def homogeneous(blocks, t):
    """Homogeneous matrices [R t; 0 1] of 3 x 3 blocks and translations."""
    m = np.zeros(blocks.shape[:-2] + (4, 4))
    m[..., :3, :3], m[..., :3, 3], m[..., 3, 3] = blocks, t, 1.0
    return m


def scaled_vectors(rng, dtype, per_scale=16, fraction=0.5):
    return np.concatenate([vectors(rng, per_scale) * s for s in scales(dtype, fraction)])


def homogeneous_edges(rng, dtype):
    """from_matrix's edge cases (matrix_edges) as the blocks, translations of extreme scales."""
    blocks = matrix_edges(rng)
    return [homogeneous(blocks, scaled_vectors(rng, dtype, len(blocks) // 4 + 1)[: len(blocks)])]


def pose_edges(rng, dtype):
    """Rotations of extreme scales, near the identity and near half turns, with
    translations of extreme scales."""
    (q,) = quats_and_edges()(rng, dtype)
    t = scaled_vectors(rng, dtype, len(q) // 4 + 1)[: len(q)]
    return [q, rng.permutation(t)]


SKIN_INFLUENCES = 4


def skin_call(method):
    """skin of n vertices, each with its own K bones: one table of n K bones, vertex i
    indexing bones K i .. K i + K − 1."""

    def call(args):
        q, t, weights, points = args
        n, k = weights.shape
        bones = np.arange(n * k).reshape(n, k)
        return (qk.skin(q.reshape(-1, 4), t.reshape(-1, 3), bones, weights, points, method=method),)

    return call


def skin_sample(rng, n, dtype):
    """K bones per vertex turned by up to 1 rad from a common pose, any signs and norms;
    weights in [0, 1), points and translations Gaussian."""
    q = cluster(rng, n, np.ones(n))[:, :SKIN_INFLUENCES]
    return [q, vectors(rng, (n, SKIN_INFLUENCES)), rng.uniform(0.0, 1.0, (n, SKIN_INFLUENCES)), vectors(rng, n)]


def skin_edges(rng, dtype):
    """Bones twisted nearly half a turn apart (the candy wrapper; at exactly half a turn the
    hemisphere of the second bone is rounding's choice), q with −q beside it, a single
    weight, weights of extreme and zero sums, points far from the bones' origins."""
    n = 16
    q, t, w, p = skin_sample(rng, 5 * n, dtype)
    q[:n, 1] = turned(rng, q[:n, 0], np.full(n, np.pi * (1 - 1e-6)))
    q[n : 2 * n, 1] = -q[n : 2 * n, 0] * 1.5
    w[2 * n : 3 * n, 1:] = 0.0
    w[3 * n : 4 * n] *= 10.0 ** rng.uniform(-30, 30, (n, 1))
    w[3 * n :: 4] = 0.0
    p[4 * n :] *= 1e3
    return [q, t, w, p]


def mean_pose_sample(rng, n, dtype):
    return [cluster(rng, n, 10.0 ** rng.uniform(-3, 0.5, n)), vectors(rng, (n, MEAN_ITEMS)),
            rng.uniform(0.1, 1, (n, MEAN_ITEMS))]


def mean_pose_edges(rng, dtype):
    q, w = mean_edges(rng, dtype)
    return [q, vectors(rng, (len(q), MEAN_ITEMS)) * 10.0 ** rng.uniform(-3, 3, (len(q), 1, 1)), w]


def compose_edges(rng, dtype):
    q, t = pose_edges(rng, dtype)
    n = len(q)
    q2 = np.concatenate([near_half_turns(rng, n // 2), quats(rng, n - n // 2)])
    return [q, t, rng.permutation(q2), rng.permutation(t)]


def inverse_transform_edges(rng, dtype):
    """pose_edges, with points next to the pose's origin (v − t small) and ordinary ones."""
    q, t = pose_edges(rng, dtype)
    n = len(q) // 2
    return [q, t, np.concatenate([t[:n] * (1 + 1e-6 * rng.standard_normal((n, 3))), vectors(rng, len(q) - n)])]


def pure(v):
    """The quaternions [v, 0]."""
    return np.concatenate([v, np.zeros(v.shape[:-1] + (1,))], axis=-1)


def dual_quaternions(rng, n):
    """[a | b] for poses of non-unit a: b = ½ [t, 0] ⊗ a plus a part λa along a and
    noise, as a dual quaternion off unit norm (blended, rounded) would be."""
    a, t = quats(rng, n, 0.5, 2.0), vectors(rng, n)
    b = np_multiply(pure(t), a) / 2
    b += rng.uniform(-1, 1, (n, 1)) * a + 0.1 * rng.standard_normal((n, 4))
    return np.concatenate([a, b], axis=-1)


def dual_edges(rng, dtype):
    """Real parts of extreme scales with dual parts to scale (moderate t) and not (t
    from tiny to huge), real parts near half turns (w ≈ 0 but not 0), dual parts mostly
    along the real part (t small beside |b| / |a|) and pure translations."""
    base = dual_quaternions(rng, 64)
    k = np.array(scales(dtype, 0.5))[rng.integers(0, 4, 64)][:, None]
    to_scale = base * k
    unscaled = np.concatenate([base[:, :4] * k, base[:, 4:]], axis=-1)
    half = near_half_turns(rng, 64)
    half = half[half[:, 3] != 0]
    near_half = np.concatenate([half, pure(vectors(rng, len(half)))], axis=-1)
    along = dual_quaternions(rng, 64)
    along[:, 4:] = along[:, :4] * rng.uniform(-10, 10, (64, 1)) + 1e-6 * rng.standard_normal((64, 4))
    translations = np.concatenate([np.tile([0.0, 0, 0, 2], (32, 1)), pure(vectors(rng, 32))], axis=-1)
    return [np.concatenate([to_scale, unscaled, near_half, along, translations])]


def exp_coordinate_edges(rng, dtype):
    """Rotation vectors near 0, π, 2π and beyond (rotvec_edges) with translational parts
    of extreme scales."""
    w = rotvec_edges(rng)
    return [np.concatenate([w, rng.permutation(scaled_vectors(rng, dtype, len(w) // 4 + 1)[: len(w)])], axis=-1)]


def exp_coordinates_sampled(rng, n):
    return np.concatenate([unit_vectors(rng, n) * rng.uniform(0, np.pi, (n, 1)), 3 * vectors(rng, n)], axis=-1)


def power_edges(rng, dtype):
    """pose_edges with the exact exponents, tiny and large ones."""
    q, t = pose_edges(rng, dtype)
    return [q, t, rng.choice([0.0, 1.0, -1.0, 0.5, -0.5, 1e-9, 1 - 1e-9, 3.0, 10.0], len(q))]


def sclerp_edges(rng, dtype):
    """compose_edges' poses (extreme scales, half turns), s at and next to 0 and 1."""
    q1, t1, q2, t2 = compose_edges(rng, dtype)
    return [q1, t1, q2, t2, rng.choice([0.0, 1.0, 0.5, 1e-9, 1 - 1e-9, -0.5, 1.5], len(q1))]


# ------------------------------------------------------------- the table


def mp_args(a):
    return [mpf(float(x)) for x in np.ravel(a)]


def mrp_edges(rng, dtype):
    """Parameters of half turns and rotations within 1e-7 rad of one (|p| = 1 ± 1e-7),
    both sides, and of tiny and huge length."""
    near = unit_vectors(rng, 128) * (1 + rng.uniform(-1e-7, 1e-7, (128, 1)))
    near[:32] = unit_vectors(rng, 32)
    return np.concatenate([near] + [unit_vectors(rng, 16) * s for s in scales(dtype)])


class Row(NamedTuple):
    """One function's accuracy measurement.

    call(args) -> tuple of outputs, sample(rng, n, dtype) and edges(rng, dtype) -> args
    (lists of arrays, a sequence index array for Euler), truth(*per-sample values) ->
    list of outputs (lists of mpf). floor: see the module docstring. bounds: float64
    and float32 errors in units of the dtype's eps. sign_free: outputs that are
    quaternions compared up to sign (where w ≈ 0 leaves the constructor's sign rule to
    rounding). periodic: angles compared modulo 2π (−π and π are one angle).
    """

    call: Callable
    sample: Callable
    edges: Callable
    truth: Callable
    bounds: tuple[float, float]
    floor: float = 0.0
    sign_free: bool = False
    periodic: bool = False  # angles compared modulo 2π
    n_random: int = N_RANDOM  # fewer for references that cost milliseconds (an eigen-solve, a path)


def by_sequence(function):
    """Call an Euler function once per sequence in a batch of mixed sequences."""

    def call(args):
        data, seq = args
        out = np.empty(data.shape[:-1] + (4 if function is qk.from_euler else 3,), data.dtype)
        for s in np.unique(seq):
            out[seq == s] = function(data[seq == s], SEQUENCES[s])
        return (out,)

    return call


def one(truth):
    """A reference returning one output, as the list of outputs Row.truth gives."""
    return lambda *a: [truth(*a)]


def scalar(truth):
    return lambda *a: [[truth(*a)]]


def euler_truth_forward(q, s):
    return [mp_to_euler(q, SEQUENCES[int(s[0])])]


def quats_and_edges(extra=lambda rng, dtype: []):
    def edges(rng, dtype):
        return [np.concatenate([scaled_quats(rng, dtype), near_identity(rng, 64), near_half_turns(rng, 64)] + extra(rng, dtype))]

    return edges


def pair_edges(rng, dtype):
    pairs = [close_pairs(rng, 64), close_pairs(rng, 64, opposite=True), half_turn_apart(rng, 64)]
    scaled = scaled_quats(rng, dtype, 8)
    pairs.append((scaled, quats(rng, len(scaled))))
    return [np.concatenate([p for p, _ in pairs]), np.concatenate([q for _, q in pairs])]


def exp_domain(rng, n):
    q = quats(rng, n, 0.3, 2.0)
    q[:, :3] *= 1.4  # |v| up to ~2.8 < π
    return q


ACCURACY = {
    "multiply": Row(
        lambda a: (qk.multiply(*a),),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), quats(rng, n, 0.5, 2.0)],
        lambda rng, d: [scaled_quats(rng, d, 16, 0.5), quats(rng, 64)],
        one(mp_multiply),
        (4, 4),
    ),
    "conjugate": Row(
        lambda a: (qk.conjugate(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), one(mp_conjugate), (0, 0)
    ),
    "inverse": Row(
        lambda a: (qk.inverse(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), one(mp_inverse), (4, 4)
    ),
    "norm": Row(
        lambda a: (qk.norm(*a),),
        lambda rng, n, d: [quats(rng, n)],
        lambda rng, d: [np.concatenate([scaled_quats(rng, d, 16, 0.5), near_identity(rng, 64)])],
        scalar(mp_norm),
        (4, 4),
    ),
    "magnitude": Row(
        lambda a: (qk.magnitude(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), scalar(mp_magnitude), (4, 4)
    ),
    "normalize": Row(
        lambda a: (qk.normalize(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), one(mp_normalize), (4, 4), 1.0
    ),
    "dot": Row(
        lambda a: (qk.dot(*a),),
        lambda rng, n, d: [quats(rng, n), quats(rng, n)],
        pair_edges,
        lambda p, q: [[mp_dot(p, q), mp_magnitude(p) * mp_magnitude(q)]],  # scaled by |p||q|, below
        (4, 4),
    ),
    "similarity": Row(
        lambda a: (qk.similarity(*a),),
        lambda rng, n, d: [quats(rng, n), quats(rng, n)],
        pair_edges,
        scalar(mp_similarity),
        (4, 4),
        1.0,
    ),
    "angular_distance": Row(
        lambda a: (qk.angular_distance(*a),),
        lambda rng, n, d: [quats(rng, n), quats(rng, n)],
        pair_edges,
        scalar(mp_angular_distance),
        (4, 4),
        1.0,
    ),
    "canonical": Row(
        lambda a: (qk.canonical(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), one(mp_canonical), (0, 0)
    ),
    "exp": Row(
        lambda a: (qk.exp(*a),),
        lambda rng, n, d: [exp_domain(rng, n)],
        lambda rng, d: [np.concatenate([near_identity(rng, 64) * 3, np.concatenate([unit_vectors(rng, 32) * 3.1, rng.uniform(-20, 20, (32, 1))], axis=-1)])],
        one(mp_exp),
        (6, 6),  # e^w and sin, cos of |v| (libmvec's, 4 ulp each, or the fast path's polynomials) meet in every component
    ),
    "log": Row(
        lambda a: (qk.log(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), one(mp_log), (4, 4), 1.0
    ),
    "power": Row(
        lambda a: (qk.power(*a),),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), rng.uniform(-2, 2, n)],
        lambda rng, d: [np.concatenate([near_identity(rng, 64), near_half_turns(rng, 64)]), rng.uniform(-3, 3, 128)],
        one(lambda q, t: mp_power(q, t[0])),
        (12, 12),  # q^t carries |t| times the rounding of log q: up to ~3π |t| ulps
    ),
    "slerp": Row(
        lambda a: (qk.slerp(*a),),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), quats(rng, n, 0.5, 2.0), rng.uniform(-0.5, 1.5, n)],
        slerp_edges,
        one(lambda p, q, t: mp_slerp(p, q, t[0])),
        (8, 8),
    ),
    "rotate": Row(
        lambda a: (qk.rotate(*a),),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), vectors(rng, n)],
        lambda rng, d: [np.concatenate([scaled_quats(rng, d), near_identity(rng, 64), near_half_turns(rng, 64)]), vectors(rng, 192)],
        lambda q, v: [mp_rotate(q, v) + [mpmath.sqrt(sum(c * c for c in v))]],  # scaled by |v|
        (5, 5),
    ),
    "transform": Row(
        lambda a: (qk.transform(*a),),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), vectors(rng, n), vectors(rng, n)],
        lambda rng, d: [near_half_turns(rng, 64), vectors(rng, 64), vectors(rng, 64)],
        lambda q, t, v: [mp_transform(q, t, v) + [mpmath.sqrt(sum(c * c for c in t)) + mpmath.sqrt(sum(c * c for c in v))]],
        (5, 5),
    ),
    "to_matrix": Row(
        lambda a: (qk.to_matrix(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), one(mp_to_matrix), (5, 5), 1.0
    ),
    "from_matrix": Row(
        lambda a: (qk.from_matrix(*a),),
        lambda rng, n, d: [rounded_matrices(unit_quats(rng, n))],
        lambda rng, d: [matrix_edges(rng)],
        one(mp_from_matrix),
        (4, 4),
        1.0,
        True,
    ),
    "from_axis_angle": Row(
        lambda a: (qk.from_axis_angle(*a),),
        lambda rng, n, d: [vectors(rng, n) * rng.uniform(0.3, 3, (n, 1)), rng.uniform(-2 * np.pi, 2 * np.pi, n)],
        lambda rng, d: [
            np.concatenate([vectors(rng, 64) * s for s in scales(d)] + [vectors(rng, 64)]),
            np.concatenate([rng.uniform(-4, 4, 256), [np.pi, -np.pi, 2 * np.pi, 1e-300] * 16]),
        ],
        one(lambda axis, angle: mp_from_axis_angle(axis, angle[0])),
        (4, 4),
        1.0,
        True,
    ),
    "to_axis_angle": Row(
        lambda a: qk.to_axis_angle(*a),
        lambda rng, n, d: [quats(rng, n)],
        quats_and_edges(),
        lambda q: list(mp_to_axis_angle(q)),
        (4, 4),
        1.0,
    ),
    "from_rotvec": Row(
        lambda a: (qk.from_rotvec(*a),),
        lambda rng, n, d: [vectors(rng, n) * 1.5],
        lambda rng, d: [rotvec_edges(rng)],
        # in units of max(1, |r|/2): |r|'s own rounding turns into |r|/2 ulps of the angle
        lambda r: [mp_from_rotvec(r) + [max(ONE, mpmath.sqrt(sum(c * c for c in r)) / 2)]],
        (4, 4),
        1.0,
        True,
    ),
    "to_rotvec": Row(
        lambda a: (qk.to_rotvec(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), one(mp_to_rotvec), (4, 4)
    ),
    "from_euler": Row(
        by_sequence(qk.from_euler),
        lambda rng, n, d: list(euler_angles(rng, n)),
        lambda rng, d: list(euler_angles(rng, 256, locked=True)),
        lambda a, s: [mp_from_euler(a, SEQUENCES[int(s[0])])],
        (4, 4),
        1.0,
        True,
    ),
    # Away from gimbal lock (middle angle at least ~0.03 rad from it, where the first
    # and third angles are conditioned within 30x); at the lock: test_to_euler_near_gimbal_lock.
    "to_euler": Row(
        by_sequence(qk.to_euler),
        lambda rng, n, d: list(euler_quats(rng, n, margin=0.03)),
        lambda rng, d: list(euler_quats(rng, 256, margin=0.03, wrap_edges=True)),
        euler_truth_forward,
        (4, 4),
        1.0,
        periodic=True,
    ),
    "from_davenport": Row(
        lambda a: (qk.from_davenport(a[0], a[1].reshape(-1, 3, 3)),),
        lambda rng, n, d: [rng.uniform(-4, 4, (n, 3)), np.stack([davenport_axes(rng) for _ in range(n)]).reshape(n, 9)],
        lambda rng, d: [rng.uniform(-4, 4, (64, 3)), np.tile(np.eye(3)[[2, 1, 0]].reshape(9), (64, 1))],
        lambda angles, axes: [mp_from_davenport(angles, axes, "extrinsic")],
        (4, 4),
        1.0,
        True,
        n_random=800,
    ),
    "from_mrp": Row(
        lambda a: (qk.from_mrp(*a),),
        lambda rng, n, d: [unit_vectors(rng, n) * rng.uniform(0, 3, (n, 1))],
        lambda rng, d: [mrp_edges(rng, d)],
        one(mp_from_mrp),
        (4, 4),
        1.0,
    ),
    "to_mrp": Row(lambda a: (qk.to_mrp(*a),), lambda rng, n, d: [quats(rng, n)], quats_and_edges(), one(mp_to_mrp), (4, 4)),
    # ---- interpolation
    "nlerp": Row(
        lambda a: (qk.nlerp(*a),),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), quats(rng, n, 0.5, 2.0), rng.uniform(-0.5, 1.5, n)],
        slerp_edges,
        one(lambda p, q, t: mp_nlerp(p, q, t[0])),
        (4, 4),
        1.0,
        n_random=1200,
    ),
    "squad": Row(
        lambda a: (qk.squad(*a),),
        lambda rng, n, d: squad_args(rng, n),
        squad_edges,
        one(lambda q1, a1, b2, q2, t: mp_squad(q1, a1, b2, q2, t[0])),
        (4, 4),
        1.0,
        n_random=600,
    ),
    "squad_control": Row(
        lambda a: (qk.squad_control(*a),),
        lambda rng, n, d: control_args(rng, n),
        control_edges,
        one(mp_squad_control),
        (4, 4),
        1.0,
        n_random=600,
    ),
    **{
        f"interpolate ({method})": Row(
            by_track(method),
            lambda rng, n, d: track_args(rng, n),
            track_edges,
            mp_track(method),
            (4, 4),
            1.0,
            n_random=400 if method == "squad" else 600,
        )
        for method in ("slerp", "nlerp", "squad")
    },
    **{
        f"interpolate_poses ({method})": Row(
            by_pose_track(method),
            lambda rng, n, d: pose_track_args(track_args(rng, n), rng),
            lambda rng, d: pose_track_args(track_edges(rng, d), rng),
            mp_pose_track(method),
            (4, 4),
            n_random=300,
        )
        for method in ("sclerp", "slerp")
    },
    # ---- motion
    "integrate": Row(
        by_frame(qk.integrate),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), vectors(rng, n) * 2, rng.uniform(-1, 1, n), frames(rng, n)],
        integrate_edges,
        mp_integrate,
        (4, 4),
        n_random=1200,
    ),
    "angular_velocity": Row(
        by_frame(qk.angular_velocity),
        lambda rng, n, d: velocity_args(rng, n),
        velocity_edges,
        mp_angular_velocity,
        (8, 8),  # to_rotvec's 4 of the angle, after the product q ⊗ p*
        n_random=1200,
    ),
    # The error after k steps over k (each state in units of k): linear growth, the
    # law of a recurrence whose every step rounds; a long path: test_integrate_path_over_long_paths.
    "integrate_path (per step)": Row(
        path_call,
        lambda rng, n, d: path_args(rng, n),
        lambda rng, d: path_args(rng, 24, spin=20.0),
        mp_integrate_path,
        (4, 4),  # the bound of one step (integrate)
        n_random=60,
    ),
    # Forward error in units of 1 / cos(θ/2) (nearly opposite vectors: the axis is
    # ill-conditioned); exactly and nearly opposite ones backwards:
    # test_from_two_vectors_lands_on_v_however_close_to_opposite.
    "from_two_vectors": Row(
        lambda a: (qk.from_two_vectors(*a),),
        lambda rng, n, d: [vectors(rng, n) * 10.0 ** rng.uniform(-1, 1, (n, 1)), vectors(rng, n)],
        two_vector_edges,
        mp_from_two_vectors,
        (4, 4),
        1.0,
        True,
        n_random=1200,
    ),
    "arcball": Row(
        lambda a: (qk.arcball(*a),),
        lambda rng, n, d: [vectors(rng, n), vectors(rng, n)],
        arcball_edges,
        mp_arcball,
        (4, 4),
        1.0,
        n_random=1200,
    ),
    # In units of max(1, 1 / z): next to the rim z = sqrt(1 − r²) inherits r²'s rounding over 2z.
    "arcball_point": Row(
        lambda a: (qk.arcball_point(*a),),
        lambda rng, n, d: [rng.uniform(-1.2, 1.2, (n, 2))],
        disk_edges,
        mp_arcball_point,
        (4, 4),
        1.0,
    ),
    # Both outputs in units of max(1, 1 / |(v·n, w)|) (the twist of a near half turn across the axis).
    "swing_twist": Row(
        lambda a: qk.swing_twist(*a),
        lambda rng, n, d: [quats(rng, n), vectors(rng, n) * rng.uniform(0.5, 2, (n, 1))],
        twist_edges,
        mp_swing_twist,
        (4, 4),
        1.0,
        n_random=1200,
    ),
    # ---- statistics of rotations, in units of the condition κ = λ₁ / (λ₁ − λ₂) of the
    # eigenproblem (ordinary scales; the extreme ones: test_motion).
    "mean": Row(
        lambda a: (qk.mean(*a),),
        lambda rng, n, d: [cluster(rng, n, 10.0 ** rng.uniform(-3, 0.5, n)), rng.uniform(0.1, 1, (n, MEAN_ITEMS))],
        mean_edges,
        mp_mean,
        (4, 4),
        1.0,
        True,
        n_random=200,
    ),
    "align_vectors": Row(
        lambda a: (qk.align_vectors(*a),),
        lambda rng, n, d: [*wahba(rng, n, 0.05), rng.uniform(0.1, 1, (n, MEAN_ITEMS))],
        wahba_edges,
        mp_align_vectors,
        (4, 4),
        1.0,
        True,
        n_random=200,
    ),
    # ---- poses: each output in its own units (the references say which)
    "compose_poses": Row(
        lambda a: qk.compose_poses(*a),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), vectors(rng, n), quats(rng, n, 0.5, 2.0), vectors(rng, n)],
        compose_edges,
        mp_compose_poses,
        (5, 5),
    ),
    "invert_pose": Row(
        lambda a: qk.invert_pose(*a),
        lambda rng, n, d: [quats(rng, n), vectors(rng, n)],
        pose_edges,
        mp_invert_pose,
        (5, 5),
    ),
    "inverse_transform": Row(
        lambda a: (qk.inverse_transform(*a),),
        lambda rng, n, d: [quats(rng, n, 0.5, 2.0), vectors(rng, n), vectors(rng, n)],
        inverse_transform_edges,
        mp_inverse_transform,
        (5, 5),
    ),
    "pose_to_matrix": Row(
        lambda a: (lambda m: (m[..., :3, :3], m[..., :3, 3], m[..., 3, :]))(qk.pose_to_matrix(*a)),
        lambda rng, n, d: [quats(rng, n), vectors(rng, n)],
        pose_edges,
        mp_pose_to_matrix,
        (5, 5),
        1.0,
    ),
    "pose_from_matrix": Row(
        lambda a: qk.pose_from_matrix(*a),
        lambda rng, n, d: [homogeneous(rounded_matrices(unit_quats(rng, n)), vectors(rng, n))],
        homogeneous_edges,
        mp_pose_from_matrix,
        (4, 4),
        1.0,
        True,
    ),
    "to_dual_quaternion": Row(
        lambda a: tuple(np.split(qk.to_dual_quaternion(*a), 2, axis=-1)),
        lambda rng, n, d: [quats(rng, n), vectors(rng, n)],
        pose_edges,
        mp_to_dual_quaternion,
        (4, 4),
    ),
    "from_dual_quaternion": Row(
        lambda a: qk.from_dual_quaternion(*a),
        lambda rng, n, d: [dual_quaternions(rng, n)],
        dual_edges,
        mp_from_dual_quaternion,
        (4, 4),
    ),
    "normalize_dual_quaternion": Row(
        lambda a: tuple(np.split(qk.normalize_dual_quaternion(*a), 2, axis=-1)),
        lambda rng, n, d: [dual_quaternions(rng, n)],
        dual_edges,
        mp_normalize_dual_quaternion,
        (4, 4),
    ),
    # ---- screw motions: each output in its own units (the references say which)
    "pose_exp": Row(
        lambda a: qk.pose_exp(*a),
        lambda rng, n, d: [exp_coordinates_sampled(rng, n)],
        exp_coordinate_edges,
        mp_pose_exp,
        (4, 4),
        0.0,
        True,  # q up to sign: at |ω| = π the rounding of |ω| decides the sign of w, as in from_rotvec
    ),
    "pose_log": Row(
        lambda a: tuple(np.split(qk.pose_log(*a), 2, axis=-1)),
        lambda rng, n, d: [quats(rng, n), 3 * vectors(rng, n)],
        pose_edges,
        mp_pose_log,
        (4, 4),
    ),
    "pose_power": Row(
        lambda a: qk.pose_power(*a),
        lambda rng, n, d: [quats(rng, n), 3 * vectors(rng, n), rng.uniform(-3, 3, n)],
        power_edges,
        mp_pose_power,
        (16, 16),
        0.0,
        True,  # q up to sign: n θ next to an odd multiple of π leaves w's sign to rounding
        n_random=1200,
    ),
    "sclerp": Row(
        lambda a: qk.sclerp(*a),
        lambda rng, n, d: [quats(rng, n), 3 * vectors(rng, n), quats(rng, n), 3 * vectors(rng, n), rng.uniform(-0.5, 1.5, n)],
        sclerp_edges,
        mp_sclerp,
        (8, 8),
        n_random=1200,
    ),
    "mean_pose": Row(
        lambda a: qk.mean_pose(*a, axis=-1),
        mean_pose_sample,
        mean_pose_edges,
        mp_mean_pose,
        (4, 4),
        1.0,
        True,
        n_random=200,
    ),
    # ---- skinning: each vertex's own K = 4 bones, in units of |p| + max |t|
    "skin": Row(
        skin_call("dual_quaternion"),
        skin_sample,
        skin_edges,
        lambda q, t, w, p: mp_skin(q, t, w, p, "dual_quaternion"),
        (4, 4),
    ),
    "skin (linear)": Row(
        skin_call("linear"),
        skin_sample,
        skin_edges,
        lambda q, t, w, p: mp_skin(q, t, w, p, "linear"),
        (3, 3),
    ),
}

#: Rows whose reference output carries its own scale as an extra, last component
#: (dot: |p||q|, the condition of a sum of products; rotate: |v|; transform: |t| + |v|;
#: from_rotvec: max(1, |r|/2); the motion, statistics and pose rows: see their references).
SCALED_BY_LAST = {"dot", "rotate", "transform", "from_rotvec"} | {
    "integrate", "angular_velocity", "integrate_path (per step)", "from_two_vectors", "arcball_point", "swing_twist",
    "mean", "align_vectors", "compose_poses", "invert_pose", "inverse_transform", "to_dual_quaternion",
    "from_dual_quaternion", "normalize_dual_quaternion", "pose_exp", "pose_log", "pose_power", "sclerp",
    "interpolate_poses (sclerp)", "interpolate_poses (slerp)",
    "mean_pose", "skin", "skin (linear)",
}  # fmt: skip


# ------------------------------------------------------------- measuring


def exact_parts(values):
    """Each mpf as a float64 pair hi + lo (hi = the rounded value): errors of float32 and
    float64 results then come out of plain float64 arithmetic, exactly enough."""
    hi = np.array([float(v) for v in values])
    lo = np.array([float(v - mpf(h)) for v, h in zip(values, hi)])
    return hi, lo


with mpmath.workdps(DIGITS):
    TWO_PI_HI = float(2 * mpmath.pi)
    TWO_PI_LO = float(2 * mpmath.pi - TWO_PI_HI)


def measure(name, dtype, rng):
    """(max error in units of the dtype's eps, per-sample errors) of ``name`` on random
    inputs and edge cases."""
    with mpmath.workdps(DIGITS):
        return _measure(name, dtype, rng)


def _measure(name, dtype, rng):
    row = ACCURACY[name]
    args = [np.concatenate([a, e]) for a, e in zip(row.sample(rng, row.n_random, dtype), row.edges(rng, dtype))]
    args = [a if a.dtype.kind in "iu" else a.astype(dtype) for a in args]
    outputs = [np.asarray(o) for o in row.call(args)]
    n = len(args[0])
    truths = [row.truth(*(mp_args(a[k]) if a.dtype.kind == "f" else [int(a[k])] for a in args)) for k in range(n)]
    errors = np.zeros(n)
    for o, output in enumerate(outputs):
        got = output.reshape(n, -1).astype(np.float64)
        flat = [t[o] for t in truths]
        if name in SCALED_BY_LAST:
            scale = np.array([float(t[-1]) for t in flat])
            flat = [t[:-1] for t in flat]
        else:
            scale = None
        hi, lo = exact_parts([c for t in flat for c in t])
        hi, lo = hi.reshape(n, -1), lo.reshape(n, -1)
        if scale is None:
            scale = np.maximum(np.max(np.abs(hi), axis=-1), row.floor)
        diff = (got - hi) - lo
        if row.periodic:  # −π and π: the same angle
            turn = np.sign(diff) * (np.abs(diff) > np.pi)
            diff = (got - hi - turn * TWO_PI_HI) - (lo + turn * TWO_PI_LO)
        err = np.max(np.abs(diff), axis=-1)
        if row.sign_free:
            err = np.minimum(err, np.max(np.abs((got + hi) + lo), axis=-1))
        errors = np.maximum(errors, err / scale)
    return float(np.max(errors)) / float(np.finfo(dtype).eps), errors


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
@pytest.mark.parametrize("name", list(ACCURACY))
def test_error_bound(name, dtype):
    rng = np.random.default_rng(sum(map(ord, name)))
    worst, _ = measure(name, dtype, rng)
    bound = ACCURACY[name].bounds[DTYPES.index(dtype)]
    assert worst <= bound, f"{name} {np.dtype(dtype).name}: {worst:.2f} eps > {bound}"


# ------------------------------------------------------ beyond the table


def test_from_matrix_of_matrices_off_orthogonality():
    # A rotation matrix perturbed by 1e-8 (as accumulated products leave it): the result
    # is unit to rounding, w >= 0, and within the perturbation of the rotation.
    rng = np.random.default_rng(211)
    q = unit_quats(rng, 2000)
    q[:500] = near_half_turns(rng, 500)  # where Shoemake's method changes branch
    m = rounded_matrices(q) + rng.uniform(-1e-8, 1e-8, (2000, 3, 3))
    got = qk.from_matrix(m)
    assert (got[:, 3] >= 0).all()
    np.testing.assert_allclose(np.linalg.norm(got, axis=-1), 1.0, rtol=0, atol=4e-16)
    err = np.minimum(np.abs(got - q).max(-1), np.abs(got + q).max(-1))
    assert err.max() <= 4e-8, err.max()


def test_from_matrix_of_exact_half_turns_has_w_zero():
    rng = np.random.default_rng(212)
    u = unit_vectors(rng, 500)
    m = 2 * u[:, :, None] * u[:, None, :] - np.eye(3)  # R = 2uuᵀ − I, a half turn about u
    got = qk.from_matrix(m)
    assert (got[:, 3] >= 0).all() and (got[:, 3] < 1e-15).all()
    err = np.minimum(np.abs(got[:, :3] - u).max(-1), np.abs(got[:, :3] + u).max(-1))
    assert err.max() <= 4e-16, err.max()


def gimbal_lock_errors(dtype):
    """(backward error, middle angle error) of to_euler at and near gimbal lock, in
    units of the dtype's eps: the rotation of the returned angles at 50 digits against
    ±q/|q|, and the middle angle against its exact value."""
    rng = np.random.default_rng(213)
    q, seq = euler_quats(rng, 1200, locked=True)
    q = q.astype(dtype)
    (angles,) = by_sequence(qk.to_euler)([q, seq])
    eps = float(np.finfo(dtype).eps)
    worst_back = worst_middle = 0.0
    with mpmath.workdps(DIGITS):
        for a, qq, s in zip(angles, q, seq):
            back = mp_from_euler(mp_args(a), SEQUENCES[s])
            unit = mp_normalize(mp_args(qq))
            err = min(max(abs(b - u) for b, u in zip(back, unit)), max(abs(b + u) for b, u in zip(back, unit)))
            worst_back = max(worst_back, float(err) / eps)
            middle = mp_to_euler(mp_args(qq), SEQUENCES[s])[1]
            worst_middle = max(worst_middle, float(abs(mpf(float(a[1])) - middle)) / eps)
    return worst_back, worst_middle


GIMBAL_LOCK_BOUND = 8


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_to_euler_near_gimbal_lock(dtype):
    # At and within 1e-12 .. 1e-3 rad of the lock the first and third angles are
    # ill-conditioned (only their sum or difference is defined), so their error is
    # measured backwards; the middle angle itself stays accurate.
    worst_back, worst_middle = gimbal_lock_errors(dtype)
    assert worst_back <= GIMBAL_LOCK_BOUND, worst_back
    assert worst_middle <= GIMBAL_LOCK_BOUND, worst_middle


def two_vectors_backward_error(dtype, u=None, v=None):
    """from_two_vectors on exactly opposite pairs, pairs opposite up to the rounding of
    v = −s u, pairs eps/100 .. 1000 eps and 100 eps .. 1e-3 rad from opposite, and random
    ones (or on the pairs ``u``, ``v`` given): the largest of |R(q / |q|) û − v̂| and
    ||q| − 1| at 50 digits, in units of the dtype's eps."""
    if u is None:
        rng = np.random.default_rng(214)
        eps = float(np.finfo(dtype).eps)
        near_u, near_v = antiparallel_pairs(rng, 300, low=100 * eps)
        exact = vectors(rng, 100)
        closest_u, closest_v = antiparallel_pairs(rng, 300, low=eps / 100, high=1000 * eps)
        rounded = vectors(rng, 100)
        u = np.concatenate([near_u, exact, vectors(rng, 100), closest_u, rounded])
        v = np.concatenate([near_v, -exact * rng.choice([0.5, 1.0, 8.0], (100, 1)), vectors(rng, 100), closest_v,
                            -rounded * rng.uniform(0.3, 3, (100, 1))])
    u, v = u.astype(dtype), v.astype(dtype)
    worst = mpf(0)
    with mpmath.workdps(DIGITS):
        for q, a, b in zip(qk.from_two_vectors(u, v), u, v):
            q = mp_args(q)
            landed, target = mp_rotate(q, mp_unit3(mp_args(a))), mp_unit3(mp_args(b))
            worst = max(worst, abs(mp_magnitude(q) - 1), *(abs(x - y) for x, y in zip(landed, target)))
    return float(worst) / float(np.finfo(dtype).eps)


LONG_PATH = 100_000


def long_path_error(dtype):
    """integrate_path over LONG_PATH steps of constant ω (both frames): the largest
    (error after k steps) / k over checkpoints k = 1, 3, 10, ..., LONG_PATH, against the
    closed form exp(k ω dt / 2) ⊗ q0 (world) or q0 ⊗ exp(k ω dt / 2) (body) at 50
    digits, in units of the dtype's eps. A constant ω is the worst case: every step
    rounds the same way, so the errors add up instead of partly cancelling."""
    rng = np.random.default_rng(215)
    q0, omega = unit_quats(rng, 4).astype(dtype), (vectors(rng, 4) * 3).astype(dtype)
    dt = dtype(0.01)
    checkpoints = sorted({int(round(10 ** (e / 2))) for e in range(0, 11)})
    worst = 0.0
    with mpmath.workdps(DIGITS):
        for f, frame in enumerate(FRAMES):
            states = qk.integrate_path(q0, np.broadcast_to(omega[:, None, :], (4, LONG_PATH, 3)), dt, frame=frame)
            for p in range(4):
                start, w = mp_args(q0[p]), mp_args(omega[p])
                for k in checkpoints:
                    e, _ = mp_half_step([c * k for c in w], mpf(float(dt)))
                    true = mp_multiply(e, start) if frame == "world" else mp_multiply(start, e)
                    err = max(abs(mpf(float(g)) - t) for g, t in zip(states[p, k - 1], true))
                    worst = max(worst, float(err) / k)
    return worst / float(np.finfo(dtype).eps)


def track_rate_error(dtype):
    """angular_velocity_of_track on tracks turning at a constant ω (both frames, uneven
    times): q(tₖ) = exp(ω (tₖ − t₀) / 2) ⊗ q₀ (world) or q₀ ⊗ exp(...) (body) at 50
    digits, rounded to the dtype as the input, against ω itself. In units of eps / h,
    h the shortest step: the error of an angle over a step (the inputs' own rounding
    included, so the row measures the exactness for constant rates end to end)."""
    rng = np.random.default_rng(219)
    worst = 0.0
    with mpmath.workdps(DIGITS):
        for trial in range(16):
            n = 12
            times = np.cumsum(rng.uniform(0.3, 1.7, n) * 0.05).astype(dtype)
            omega = (unit_vectors(rng, 1)[0] * rng.uniform(0.5, 8.0)).astype(dtype)
            q0 = unit_quats(rng, 1)[0].astype(dtype)
            frame = FRAMES[trial % 2]
            start, w = mp_args(q0), mp_args(omega)
            q = np.empty((n, 4), dtype)
            for k in range(n):
                e, _ = mp_half_step(w, mpf(float(times[k])) - mpf(float(times[0])))
                q[k] = [float(c) for c in (mp_multiply(e, start) if frame == "world" else mp_multiply(start, e))]
            got = qk.angular_velocity_of_track(times, q, frame=frame)
            h = float(np.min(np.diff(times.astype(np.float64))))
            err = max(abs(mpf(float(g)) - t) for row in got for g, t in zip(row, w))
            worst = max(worst, float(err) * h)
    return worst / float(np.finfo(dtype).eps)


def random_unit_error(dtype):
    """||q| − 1| of random rotations at 50 digits, in units of the dtype's eps."""
    q = qk.random(4000, rng=216, dtype=dtype)
    with mpmath.workdps(DIGITS):
        worst = max(abs(mp_magnitude(mp_args(r)) - 1) for r in q)
    return float(worst) / float(np.finfo(dtype).eps)


def _cofactors(x):
    """The cofactor matrix of 3 x 3 matrices (any float dtype, long double included)."""
    c = np.empty_like(x)
    for i in range(3):
        for j in range(3):
            r, s = [k for k in range(3) if k != i], [k for k in range(3) if k != j]
            c[..., i, j] = (-1) ** (i + j) * (x[..., r[0], s[0]] * x[..., r[1], s[1]] - x[..., r[0], s[1]] * x[..., r[1], s[0]])
    return c


def nearest_rotations(m):
    """The rotation nearest each m (det > 0) in the Frobenius norm, the polar factor, in
    long double: Newton's iteration X <- (X + X⁻ᵀ) / 2 with X⁻ᵀ = cof(X) / det(X), which
    converges quadratically from m."""
    x = m.astype(np.longdouble)
    for _ in range(40):
        cof = _cofactors(x)
        det = np.einsum("...j,...j->...", x[..., 0, :], cof[..., 0, :])
        x = (x + cof / det[..., None, None]) / 2
    return x


def matrices_off_rotation(rng, n):
    """Rotation matrices (SciPy's) scaled, with noise, sheared and with axes scaled,
    all of det > 0, and the rotations themselves."""
    from scipy.spatial.transform import Rotation

    r = Rotation.random(5 * n, random_state=rng.integers(2**31)).as_matrix().reshape(5, n, 3, 3)
    shear = np.triu(rng.uniform(-0.1, 0.1, (n, 3, 3)), 1) + np.eye(3)
    return np.concatenate([
        r[0] * rng.uniform(1e-3, 1e3, (n, 1, 1)),
        r[1] + rng.uniform(-1e-3, 1e-3, (n, 3, 3)),
        r[2] + rng.uniform(-1e-8, 1e-8, (n, 3, 3)),
        r[3] @ shear,
        r[4] * rng.uniform(0.5, 2.0, (n, 1, 3)),  # each axis (column) scaled
        r[0],
    ])  # fmt: skip


def nearest_rotation_error(dtype):
    """The angle between from_matrix(m)'s rotation and the rotation nearest m, over
    matrices far from orthogonal (matrices_off_rotation), in eps of the dtype."""
    m = matrices_off_rotation(np.random.default_rng(219), 1000).astype(dtype)
    q = qk.from_matrix(m).astype(np.longdouble)
    q /= np.sqrt((q * q).sum(-1))[..., None]
    x, y, z, w = np.moveaxis(q, -1, 0)
    got = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)  # fmt: skip
    # |R₁ − R₂|_F = 2√2 |sin(θ/2)|, θ to first order
    angle = np.sqrt(((got - nearest_rotations(m)) ** 2).sum((-1, -2))) / np.sqrt(2)
    return float(angle.max()) / float(np.finfo(dtype).eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_from_matrix_returns_the_nearest_rotation_of_any_matrix_with_positive_determinant(dtype):
    worst = nearest_rotation_error(dtype)
    assert worst <= BEYOND["from_matrix (nearest rotation, angle)"][DTYPES.index(dtype)], worst


def davenport_lock_errors(dtype):
    """(backward error, middle angle error) of to_davenport within 1e-8 rad of gimbal
    lock (a quarter exactly at it), both orders, about the coordinate axes zyx and zxz
    and about random valid sets, in units of the dtype's eps: the rotation of the
    returned angles at 50 digits against ±q/|q|, and the middle angle against its exact
    value (mp_davenport_middle)."""
    rng = np.random.default_rng(215)
    sets = [np.eye(3)[[2, 1, 0]], np.eye(3)[[2, 0, 2]]] + [davenport_axes(rng) for _ in range(6)]
    eps = float(np.finfo(dtype).eps)
    worst_back = worst_middle = 0.0
    for axes, order in itertools.product(sets, ("extrinsic", "intrinsic")):
        axes = axes.astype(dtype)
        n = axes.astype(np.float64) / np.linalg.norm(axes.astype(np.float64), axis=-1, keepdims=True)
        lam = np.arccos(np.clip(n[0] @ n[2], -1, 1))
        ends = np.where(rng.random(40) < 0.5, -lam, np.pi - lam)
        middle = ends + np.sign(np.pi / 2 - lam - ends) * rng.uniform(0, 1e-8, 40)
        middle[:10] = ends[:10]
        angles = np.stack([rng.uniform(-3, 3, 40), middle, rng.uniform(-3, 3, 40)], axis=-1)
        q = qk.from_davenport(angles, axes.astype(np.float64), order).astype(dtype)
        got = qk.to_davenport(q, axes, order)
        with mpmath.workdps(DIGITS):
            flat = mp_args(axes.reshape(9))
            for a, qq in zip(got, q):
                back = mp_from_davenport(mp_args(a), flat, order)
                unit = mp_normalize(mp_args(qq))
                err = min(max(abs(b - u) for b, u in zip(back, unit)), max(abs(b + u) for b, u in zip(back, unit)))
                worst_back = max(worst_back, float(err) / eps)
                truth = mp_davenport_middle(mp_args(qq), flat, order)
                worst_middle = max(worst_middle, float(abs(mpf(float(a[1])) - truth)) / eps)
    return worst_back, worst_middle


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_to_davenport_near_gimbal_lock(dtype):
    # Within 1e-8 rad of the lock the first and third angles are ill-conditioned, so
    # their error is measured backwards; the middle angle forwards.
    worst_back, worst_middle = davenport_lock_errors(dtype)
    bounds = BEYOND["to_davenport (within 1e-8 rad of lock, backward)"], BEYOND["to_davenport (within 1e-8 rad of lock, middle angle)"]
    assert worst_back <= bounds[0][DTYPES.index(dtype)], worst_back
    assert worst_middle <= bounds[1][DTYPES.index(dtype)], worst_middle


#: Bounds measured outside ACCURACY's per-element scheme, each by a function above and
#: a test below: float64 and float32, in units of the dtype's eps.
def spline_walk(rng, k, step):
    """A track of k keys ``step`` rad apart (a random walk, any signs) at random unequal
    times."""
    keys = [unit_quats(rng, 1)[0]]
    for _ in range(k - 1):
        keys.append(turned(rng, keys[-1][None], np.array([step]))[0])
    times = np.cumsum(rng.uniform(0.3, 1.7, k))
    return times, np.array(keys) * rng.choice([-1.0, 1.0], (k, 1))


def spline_scipy_error(dtype):
    """interpolate(method="cubic") against SciPy's RotationSpline on keys 0.05 to 0.5 rad
    apart (where SciPy's ten sweeps have converged), from before the first time to after
    the last: the largest difference of rotations (up to sign), rates and accelerations,
    each relative to the largest of its kind, in units of the dtype's eps. SciPy runs on
    the inputs rounded to the dtype, so the measure is quatkit's own rounding."""
    from scipy.spatial.transform import Rotation, RotationSpline

    rng = np.random.default_rng(1224)
    worst = 0.0
    for step in (0.05, 0.2, 0.5):
        times, keys = spline_walk(rng, 30, step)
        t = rng.uniform(times[0] - 1.0, times[-1] + 1.0, 400)
        times, keys, t = (np.asarray(a, dtype) for a in (times, keys, t))
        spline = RotationSpline(times.astype(float), Rotation.from_quat(keys.astype(float)))
        t64 = t.astype(float)
        q, expected = qk.interpolate(times, keys, t, method="cubic").astype(float), spline(t64).as_quat()
        worst = max(worst, np.minimum(np.abs(q - expected).max(-1), np.abs(q + expected).max(-1)).max())
        for order in (1, 2):
            got, expected = qk.interpolate(times, keys, t, method="cubic", derivative=order), spline(t64, order)
            worst = max(worst, np.abs(got - expected).max() / np.abs(expected).max())
    return float(worst) / float(np.finfo(dtype).eps)


def spline_jump_error(dtype):
    """The cubic spline's jumps in angular rate and acceleration at the inner keys (the
    value at a key less the value one ulp before it), keys 1, 2.5 and 3 rad apart, each
    relative to the largest acceleration (rate) of the track, in units of the dtype's
    eps. SciPy's jump in acceleration there is about 4e-4 (2.5 rad) and 0.1 (3 rad), on
    accelerations of about 20."""
    rng = np.random.default_rng(2512)
    worst = 0.0
    for step in (1.0, 2.5, 3.0):
        times, keys = (np.asarray(a, dtype) for a in spline_walk(rng, 40, step))
        inner = times[1:-1]
        for order in (1, 2):
            at = qk.interpolate(times, keys, inner, method="cubic", derivative=order)
            before = qk.interpolate(times, keys, np.nextafter(inner, dtype(-np.inf)), method="cubic", derivative=order)
            worst = max(worst, np.abs(at - before).max() / np.abs(at).max())
    return float(worst) / float(np.finfo(dtype).eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_cubic_spline_agrees_with_scipy_and_is_continuous_at_the_keys(dtype):
    # 1e-10 relative against SciPy in float64 (SciPy's own convergence); continuous to
    # rounding at the keys however far apart they are.
    for name, measure_of in (("interpolate (cubic, against SciPy)", spline_scipy_error),
                             ("interpolate (cubic, rate and acceleration jumps at keys)", spline_jump_error)):
        assert measure_of(dtype) <= BEYOND[name][DTYPES.index(dtype)], name


BEYOND = {
    "from_matrix (nearest rotation, angle)": (6, 6),
    "to_euler (at gimbal lock, backward)": (GIMBAL_LOCK_BOUND, GIMBAL_LOCK_BOUND),
    "to_davenport (within 1e-8 rad of lock, backward)": (GIMBAL_LOCK_BOUND, GIMBAL_LOCK_BOUND),
    "to_davenport (within 1e-8 rad of lock, middle angle)": (GIMBAL_LOCK_BOUND, GIMBAL_LOCK_BOUND),
    "from_two_vectors (opposite, backward)": (4, 4),
    "integrate_path (10⁵ steps at constant ω, per step)": (2, 2),
    "random (distance from unit length)": (4, 4),
    "interpolate (cubic, against SciPy)": (450000, 16),
    "interpolate (cubic, rate and acceleration jumps at keys)": (512, 512),
    "angular_velocity_of_track (constant ω, in eps / h)": (4, 4),
}
MEASURE_BEYOND = {
    "from_matrix (nearest rotation, angle)": nearest_rotation_error,
    "to_euler (at gimbal lock, backward)": lambda dtype: gimbal_lock_errors(dtype)[0],
    "to_davenport (within 1e-8 rad of lock, backward)": lambda dtype: davenport_lock_errors(dtype)[0],
    "to_davenport (within 1e-8 rad of lock, middle angle)": lambda dtype: davenport_lock_errors(dtype)[1],
    "from_two_vectors (opposite, backward)": two_vectors_backward_error,
    "integrate_path (10⁵ steps at constant ω, per step)": long_path_error,
    "random (distance from unit length)": random_unit_error,
    "interpolate (cubic, against SciPy)": spline_scipy_error,
    "interpolate (cubic, rate and acceleration jumps at keys)": spline_jump_error,
    "angular_velocity_of_track (constant ω, in eps / h)": track_rate_error,
}


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_angular_velocity_of_track_is_exact_for_constant_rates(dtype):
    worst = track_rate_error(dtype)
    assert worst <= BEYOND["angular_velocity_of_track (constant ω, in eps / h)"][DTYPES.index(dtype)], worst


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_from_two_vectors_lands_on_v_however_close_to_opposite(dtype):
    # The axis of nearly opposite vectors is ill-conditioned (the forward error grows as
    # 1 / cos(θ/2), ACCURACY), but the rotation must still turn û onto v̂ to rounding.
    worst = two_vectors_backward_error(dtype)
    assert worst <= BEYOND["from_two_vectors (opposite, backward)"][DTYPES.index(dtype)], worst


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_from_two_vectors_lands_on_v_when_opposite_to_rounding(dtype):
    rng = np.random.default_rng(218)
    u = vectors(rng, 400).astype(dtype)
    v = (-u * rng.uniform(0.3, 3, (400, 1)).astype(dtype)).astype(dtype)  # opposite up to the product's rounding
    worst = two_vectors_backward_error(dtype, u, v)
    assert worst <= BEYOND["from_two_vectors (opposite, backward)"][DTYPES.index(dtype)], worst


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_integrate_path_error_grows_at_most_linearly_over_long_paths(dtype):
    worst = long_path_error(dtype)
    assert worst <= BEYOND["integrate_path (10⁵ steps at constant ω, per step)"][DTYPES.index(dtype)], worst


RANDOM_DRAWS = 200_000


def random_statistics(dtype):
    """Kolmogorov–Smirnov p-values of RANDOM_DRAWS random rotations (seeded) against
    uniformity on SO(3): the rotation angle θ = 2 atan2(|v|, |w|), whose distribution
    function is (θ − sin θ) / π on [0, π], and the axis' z component, uniform on
    [−1, 1] (Archimedes); and the largest |mean| of the components of R eⱼ (the
    rotated coordinate axes, q ⊗ eⱼ ⊗ q* through the NumPy reference), which is 0 with
    a standard deviation of 1 / sqrt(3 RANDOM_DRAWS) per component, in those units."""
    from scipy import stats

    q = qk.random(RANDOM_DRAWS, rng=217, dtype=dtype).astype(np.float64)
    s = np.linalg.norm(q[:, :3], axis=-1)
    angle = 2 * np.arctan2(s, np.abs(q[:, 3]))
    angle_p = stats.kstest(angle, lambda x: (x - np.sin(x)) / np.pi).pvalue
    axis_p = stats.kstest(q[:, 2] / s, stats.uniform(-1, 2).cdf).pvalue
    axes = np_rotate(q[:, None, :], np.eye(3))
    mean_sigmas = float(np.max(np.abs(axes.mean(axis=0)))) * np.sqrt(3 * RANDOM_DRAWS)
    return angle_p, axis_p, mean_sigmas


#: At a fixed seed the statistics are fixed numbers, so the test cannot flake. (A
#: sampler that favours w, scaling it by 1.01 before normalizing, gives p = 5e-5 for
#: the angle.)
RANDOM_P_VALUE, RANDOM_MEAN_SIGMAS = 1e-3, 5.0


@pytest.mark.parametrize("dtype", DTYPES, ids=["float64", "float32"])
def test_random_is_uniform_on_so3_and_unit(dtype):
    angle_p, axis_p, mean_sigmas = random_statistics(dtype)
    assert angle_p > RANDOM_P_VALUE and axis_p > RANDOM_P_VALUE, (angle_p, axis_p)
    assert mean_sigmas < RANDOM_MEAN_SIGMAS, mean_sigmas
    worst = random_unit_error(dtype)
    assert worst <= BEYOND["random (distance from unit length)"][DTYPES.index(dtype)], worst


@pytest.mark.parametrize("theta", [1e-9, 1e-6, 1e-3])
def test_angular_distance_tiny_angles_between_random_quaternions(theta):
    # q = p ⊗ δ rounded to float64: the true angle between the two float quaternions
    # (mpmath) is ~θ, and atan2 must recover it to a relative 1e-6 (acos would not).
    rng = np.random.default_rng(108)
    p = unit_quats(rng, 50)
    axis = unit_vectors(rng, 50)
    delta = np.concatenate([axis * np.sin(theta / 2), np.full((50, 1), np.cos(theta / 2))], axis=-1)
    q = np.array([[float(c) for c in mp_multiply(mp_args(a), mp_args(b))] for a, b in zip(p, delta)])
    q = q * rng.choice([-1.0, 1.0], size=(50, 1))  # and sign-blind
    got = qk.angular_distance(p, q)
    for g, a, b in zip(got, p, q):
        true = mp_angular_distance(mp_args(a), mp_args(b))
        assert abs(mpf(float(g)) - true) <= 1e-6 * true


@pytest.mark.parametrize("angle", [1e-10, 1e-6, 1e-2, 1.0, 3.0])
def test_rotvec_relative_accuracy(angle):
    # Near zero a naive sin(θ/2)/θ or acos(w) loses all digits; here both directions
    # keep relative accuracy component by component (true values at 50 digits).
    rng = np.random.default_rng(110)
    r = unit_vectors(rng, 40) * angle
    q = qk.from_rotvec(r)
    for got, rv in zip(q, r):
        rv = mp_args(rv)
        t = mpmath.sqrt(sum(c * c for c in rv))
        k = mpmath.sin(t / 2) / t
        # vector part: relative accuracy (sin(θ/2)/θ is well conditioned); w = cos(θ/2)
        # absolutely (it cancels near θ = π, where |r|'s own rounding dominates).
        for g, c in zip(got[:3], rv):
            e = c * k
            assert abs(mpf(float(g)) - e) <= 4 * 2.0**-52 * abs(e) + 1e-300
        assert abs(mpf(float(got[3])) - mpmath.cos(t / 2)) <= 4 * 2.0**-52
    back = qk.to_rotvec(q)
    for got, qq in zip(back, q):
        x, y, z, w = mp_args(qq)
        s = mpmath.sqrt(x * x + y * y + z * z)
        k = 2 * mpmath.atan2(s, w) / s
        for g, e in zip(got, (x * k, y * k, z * k)):
            assert abs(mpf(float(g)) - e) <= 8 * 2.0**-52 * abs(e) + 1e-300


# ------------------------------------------------------------ the page

#: The tables of docs/accuracy.md, in its order.
SECTIONS = {
    "Algebra": ["multiply", "conjugate", "inverse", "norm", "magnitude", "normalize", "dot", "similarity",
                "angular_distance", "canonical", "exp", "log", "power"],
    "Rotation": ["rotate", "transform"],
    "Conversions": ["to_matrix", "from_matrix", "from_matrix (nearest rotation, angle)", "from_axis_angle", "to_axis_angle", "from_rotvec", "to_rotvec", "from_mrp", "to_mrp"],
    "Euler angles": ["from_euler", "to_euler", "to_euler (at gimbal lock, backward)", "from_davenport",
                     "to_davenport (within 1e-8 rad of lock, backward)",
                     "to_davenport (within 1e-8 rad of lock, middle angle)"],
    "Interpolation": ["slerp", "nlerp", "squad", "squad_control", "interpolate (slerp)", "interpolate (nlerp)",
                      "interpolate (squad)", "interpolate (cubic, against SciPy)",
                      "interpolate (cubic, rate and acceleration jumps at keys)"],
    "Motion": ["integrate", "angular_velocity", "integrate_path (per step)",
               "integrate_path (10⁵ steps at constant ω, per step)", "from_two_vectors",
               "from_two_vectors (opposite, backward)", "arcball", "arcball_point", "swing_twist",
               "angular_velocity_of_track (constant ω, in eps / h)"],
    "Statistics of rotations": ["mean", "align_vectors", "random (distance from unit length)", "mean_pose"],
    "Poses": ["compose_poses", "invert_pose", "inverse_transform", "pose_to_matrix", "pose_from_matrix",
              "to_dual_quaternion", "from_dual_quaternion", "normalize_dual_quaternion"],
    "Screw motions": ["pose_exp", "pose_log", "pose_power", "sclerp", "interpolate_poses (sclerp)",
                      "interpolate_poses (slerp)"],
    "Skinning": ["skin", "skin (linear)"],
}  # fmt: skip

PAGE = Path(__file__).resolve().parents[1] / "docs" / "accuracy.md"
HEADER = "| function | float64: max error (eps) | bound | float32: max error (eps) | bound |"


def label(name: str) -> str:
    """A row's first cell: the function in backticks, then what the row measures."""
    function, _, detail = name.partition(" ")
    return f"`{function}` {detail}".rstrip()


def bounds_of(name: str) -> tuple[float, float]:
    return ACCURACY[name].bounds if name in ACCURACY else BEYOND[name]


def worsts_of(name: str) -> list[float]:
    if name in ACCURACY:
        return [measure(name, d, np.random.default_rng(sum(map(ord, name))))[0] for d in DTYPES]
    return [MEASURE_BEYOND[name](d) for d in DTYPES]


def table() -> str:
    """The page's tables, measured now, and the statistics of random."""
    lines = []
    for section, names in SECTIONS.items():
        lines += ["", f"### {section}", "", HEADER, "|---|---|---|---|---|"]
        for name in names:
            cells = [f"{w:.2f} | {b:g}" for w, b in zip(worsts_of(name), bounds_of(name))]
            lines.append(f"| {label(name)} | {cells[0]} | {cells[1]} |")
    lines += ["", "random: KS p-values of the angle and the axis, the largest |mean| of R eⱼ in σ"]
    for d in DTYPES:
        angle_p, axis_p, sigmas = random_statistics(d)
        lines.append(f"{np.dtype(d).name}: {angle_p:.2f}, {axis_p:.2f}, {sigmas:.2f}")
    return "\n".join(lines)


def page_rows() -> dict[str, tuple[float, float, float, float]]:
    """{first cell: (float64 measured, bound, float32 measured, bound)} of every row of
    the page's tables."""
    rows = {}
    for line in PAGE.read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| `") and len(cells) == 5:
            rows[cells[0]] = tuple(float(c) for c in cells[1:])
    return rows


def test_accuracy_page_states_the_bounds_the_tests_assert():
    rows = page_rows()
    names = [name for names in SECTIONS.values() for name in names]
    assert sorted(names) == sorted([*ACCURACY, *BEYOND])  # every bound has its place on the page
    for name in names:
        assert label(name) in rows, name
        measured64, bound64, measured32, bound32 = rows[label(name)]
        assert (bound64, bound32) == tuple(map(float, bounds_of(name))), name
        assert measured64 <= bound64 and measured32 <= bound32, name


if __name__ == "__main__":
    print(table())
