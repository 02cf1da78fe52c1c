"""slerp, nlerp, squad, squad_control and keyframe tracks (quatkit.interpolation).

References: SciPy's Slerp and Rotation, the reference text's closed forms written
in NumPy (motion_reference), and identities of the formulas themselves.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial.transform import Rotation, Slerp

import quatkit as qk
from motion_reference import (
    multiply,
    normalize,
    random_signs,
    rotation_angle_between,
    same_up_to_sign,
    slerp_textbook,
    squad_control_formula,
    squad_textbook,
    unit_quats,
)

DTYPES = (np.float32, np.float64)
# Absolute tolerance on unit quaternions: a few rounding errors of the dtype.
ATOL = {np.float32: 2e-6, np.float64: 2e-15}


@pytest.fixture
def rng():
    return np.random.default_rng(20240604)


@pytest.fixture(params=DTYPES, ids=lambda d: np.dtype(d).name)
def dtype(request):
    return request.param


def scipy_slerp_pairs(p, q, t):
    """Element-wise slerp from SciPy: p ⊗ exp(t log(p⁻¹ q)) on the shorter arc,
    through rotation vectors (accurate for tiny angles, unlike a closed form)."""
    rp, rq = Rotation.from_quat(p), Rotation.from_quat(q)
    return (rp * Rotation.from_rotvec((rp.inv() * rq).as_rotvec() * np.asarray(t)[..., None])).as_quat()


def assert_unit(q, dtype):
    np.testing.assert_allclose(np.linalg.norm(np.asarray(q, float), axis=-1), 1.0, atol=ATOL[dtype])


# ---------------------------------------------------------------------- slerp


def test_slerp_matches_scipys_slerp_class(rng):
    p, q = unit_quats(rng, 20), unit_quats(rng, 20)
    t = rng.uniform(0, 1, 20)
    ours = qk.slerp(p, q, t)
    for i in range(20):
        expected = Slerp([0.0, 1.0], Rotation.from_quat([p[i], q[i]]))(t[i]).as_quat()
        np.testing.assert_allclose(same_up_to_sign(ours[i], expected), expected, atol=1e-14)


def test_slerp_matches_the_closed_form_on_the_shorter_arc(rng, dtype):
    p, q = unit_quats(rng, 200) * 2.5, unit_quats(rng, 200) * 0.5  # not unit: normalized first
    t = rng.uniform(-0.5, 1.5, 200)  # extrapolation included
    ours = qk.slerp(p.astype(dtype), q.astype(dtype), t.astype(dtype))
    assert ours.dtype == dtype
    expected = slerp_textbook(p.astype(dtype), q.astype(dtype), t.astype(dtype))
    np.testing.assert_allclose(ours, expected, atol=10 * ATOL[dtype])  # signs too: the result starts at p
    assert_unit(ours, dtype)


def test_slerp_endpoints_are_the_inputs(rng, dtype):
    p, q = unit_quats(rng, 50).astype(dtype), unit_quats(rng, 50).astype(dtype)
    q_shorter = np.where(np.sum(p * q, -1, keepdims=True) < 0, -q, q)
    np.testing.assert_allclose(qk.slerp(p, q, 0.0), p, atol=ATOL[dtype])
    np.testing.assert_allclose(qk.slerp(p, q, 1.0), q_shorter, atol=ATOL[dtype])


@pytest.mark.parametrize("angle", [0.0, 1e-15, 1e-12, 1e-8, 1e-4])
@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["p~q", "p~-q"])
def test_slerp_accurate_when_p_is_nearly_plus_or_minus_q(rng, angle, sign):
    p = unit_quats(rng, 30)
    q = multiply(p, Rotation.from_rotvec(angle * np.array([1.0, 2, 2]) / 3).as_quat()) * sign
    t = rng.uniform(-1, 2, 30)
    ours = qk.slerp(p, q, t)
    assert np.all(np.isfinite(ours))
    expected = scipy_slerp_pairs(p, q, t)
    np.testing.assert_allclose(same_up_to_sign(ours, expected), expected, atol=4e-16)
    # on the arc from p: signs follow p, never a jump to the other hemisphere
    assert np.all(np.sum(ours * p, -1) > 0)


def test_slerp_float32_is_as_accurate_as_float32_allows(rng):
    p, q = unit_quats(rng, 1000), unit_quats(rng, 1000)
    t = rng.uniform(0, 1, 1000)
    p32, q32, t32 = p.astype(np.float32), q.astype(np.float32), t.astype(np.float32)
    expected = scipy_slerp_pairs(p32.astype(float), q32.astype(float), t32.astype(float))
    ours = qk.slerp(p32, q32, t32)
    error = rotation_angle_between(ours.astype(float), expected)
    assert error.max() < 8 * np.finfo(np.float32).eps


def test_slerp_broadcasts_and_writes_out(rng, dtype):
    p = unit_quats(rng, (3, 1)).astype(dtype)
    q = unit_quats(rng, (1, 4)).astype(dtype)
    t = np.linspace(0, 1, 4).astype(dtype)
    out = np.empty((3, 4, 4), dtype)
    result = qk.slerp(p, q, t, out=out)
    assert result is out
    np.testing.assert_allclose(out, slerp_textbook(*np.broadcast_arrays(p, q), t), atol=10 * ATOL[dtype])


def test_slerp_of_nan_is_nan():
    assert np.all(np.isnan(qk.slerp([np.nan, 0, 0, 1], [0, 0, 0, 1.0], 0.5)))


# ---------------------------------------------------------------------- spins


def test_one_spin_at_half_way_is_half_a_turn_more_than_slerp(rng):
    p, q = unit_quats(rng, 40), unit_quats(rng, 40)
    plain = qk.slerp(p, q, 0.5)
    spun = qk.slerp(p, q, 0.5, spins=1)
    np.testing.assert_allclose(rotation_angle_between(plain, spun), np.pi, atol=1e-7)  # sqrt(eps) at π
    # ... about the arc's own axis: the extra rotation commutes with the plain step
    extra = multiply(qk.conjugate(plain), spun)
    arc = multiply(qk.conjugate(p), plain)
    np.testing.assert_allclose(np.abs(np.sum(normalize(extra[:, :3]) * normalize(arc[:, :3]), -1)), 1.0, atol=1e-12)


@pytest.mark.parametrize("spins", [-2, -1, 1, 2, 3])
def test_spins_move_along_the_great_circle_at_constant_speed(rng, spins):
    p, q = unit_quats(rng, 25), unit_quats(rng, 25)
    q = np.where(np.sum(p * q, -1, keepdims=True) < 0, -q, q)
    omega = np.arccos(np.clip(np.sum(p * q, -1), -1, 1))
    for t in (0.0, 0.25, 0.5, 1.0, 1.5):
        r = qk.slerp(p, q, t, spins=spins)
        np.testing.assert_allclose(np.sum(r * p, -1), np.cos(t * (omega + spins * np.pi)), atol=1e-13)
        # in the plane of p and q: the same great circle as slerp
        off_p = np.sin(t * (omega + spins * np.pi)) ** 2 > 1e-8
        residual = normalize((r - np.sum(r * p, -1, keepdims=True) * p)[off_p])
        tangent = normalize((q - np.sum(q * p, -1, keepdims=True) * p)[off_p])
        np.testing.assert_allclose(np.abs(np.sum(residual * tangent, -1)), 1.0, atol=1e-9)
    # k full turns later the rotation is q again
    np.testing.assert_allclose(qk.slerp(p, q, 1.0, spins=spins), q * (-1.0) ** spins, atol=1e-14)


def test_zero_spins_is_slerp(rng):
    p, q, t = unit_quats(rng, 10), unit_quats(rng, 10), rng.uniform(0, 1, 10)
    # Equal up to the last ulps: the two kernels vectorise differently, and vector math
    # variants are within 4 ulp of the scalar ones (cpp/quatkit/vector_math.hpp).
    np.testing.assert_allclose(qk.slerp(p, q, t, spins=0), qk.slerp(p, q, t), rtol=0, atol=8 * np.finfo(float).eps)


def test_spins_between_equal_rotations_turn_about_a_defined_axis():
    p = qk.from_rotvec([0.3, 0.2, 0.1])
    r = qk.slerp(p, -p, 0.25, spins=1)  # a quarter of one full turn
    assert np.all(np.isfinite(r))
    np.testing.assert_allclose(rotation_angle_between(p, r), np.pi / 2, atol=1e-12)


# ------------------------------------------------------------------------ nlerp


def test_nlerp_is_the_normalized_lerp_on_the_shorter_arc(rng, dtype):
    p, q = unit_quats(rng, 100) * 3, unit_quats(rng, 100)
    t = rng.uniform(0, 1, 100)
    pn, qn = normalize(p), normalize(q)
    qn = np.where(np.sum(pn * qn, -1, keepdims=True) < 0, -qn, qn)
    expected = normalize(pn * (1 - t[:, None]) + qn * t[:, None])
    ours = qk.nlerp(p.astype(dtype), q.astype(dtype), t.astype(dtype))
    np.testing.assert_allclose(ours, expected, atol=10 * ATOL[dtype] + (1e-6 if dtype == np.float32 else 0))


# ------------------------------------------------------------------------ squad


def test_squad_with_keys_as_controls_is_slerp(rng, dtype):
    q1, q2 = unit_quats(rng, 100), unit_quats(rng, 100)
    q2 = np.where(np.sum(q1 * q2, -1, keepdims=True) < 0, -q2, q2)  # slerp* does not flip: same arc
    q1, q2 = q1.astype(dtype), q2.astype(dtype)
    t = rng.uniform(0, 1, 100).astype(dtype)
    np.testing.assert_allclose(qk.squad(q1, q1, q2, q2, t), qk.slerp(q1, q2, t), atol=10 * ATOL[dtype])


def test_squad_matches_the_reference_formula(rng):
    base = unit_quats(rng, 60)
    near = lambda: normalize(base + 0.3 * rng.standard_normal(base.shape))  # noqa: E731 (a sampler)
    q1, a1, b2, q2 = base, near(), near(), near()
    t = rng.uniform(0, 1, 60)
    np.testing.assert_allclose(qk.squad(q1, a1, b2, q2, t), squad_textbook(q1, a1, b2, q2, t), atol=1e-14)


def test_squad_endpoints_are_the_keys(rng, dtype):
    q1, a1, b2, q2 = (unit_quats(rng, 50).astype(dtype) for _ in range(4))
    np.testing.assert_allclose(qk.squad(q1, a1, b2, q2, 0.0), q1, atol=ATOL[dtype])
    np.testing.assert_allclose(qk.squad(q1, a1, b2, q2, 1.0), q2, atol=ATOL[dtype])


def test_squad_does_not_flip_hemispheres():
    # q2 = -q1 is the same rotation; slerp* keeps the long way: a full turn at t = 1/2 is half done
    q1 = qk.from_rotvec([0.0, 0.0, 0.4])
    r = qk.squad(q1, q1, -q1, -q1, 0.5)
    assert np.all(np.isfinite(r))
    np.testing.assert_allclose(np.dot(r, q1), 0.0, atol=1e-15)


def test_squad_control_matches_shoemakes_formula(rng, dtype):
    prev, cur, nxt = (unit_quats(rng, 80) for _ in range(3))
    prev = np.where(np.sum(prev * cur, -1, keepdims=True) < 0, -prev, prev)
    nxt = np.where(np.sum(nxt * cur, -1, keepdims=True) < 0, -nxt, nxt)
    ours = qk.squad_control(prev.astype(dtype), (2 * cur).astype(dtype), nxt.astype(dtype))
    np.testing.assert_allclose(ours, squad_control_formula(prev, cur, nxt), atol=20 * ATOL[dtype])


def test_squad_control_of_evenly_spaced_keys_is_the_key(rng):
    axis_step = rng.standard_normal(3) * 0.2
    keys = qk.from_rotvec(np.outer([0.0, 1.0, 2.0], axis_step))
    np.testing.assert_allclose(qk.squad_control(keys[0], keys[1], keys[2]), keys[1], atol=1e-15)


# ----------------------------------------------------------------------- tracks


def make_track(rng, k=12, uniform=False):
    times = np.arange(k, dtype=float) if uniform else np.cumsum(rng.uniform(0.2, 2.0, k))
    steps = Rotation.from_rotvec(rng.normal(scale=0.6, size=(k, 3)))
    return times, random_signs(rng, _walk(steps))


def _walk(steps):
    """Keys of a random walk of rotations (each key a moderate turn from the last)."""
    out = [steps[0]]
    for s in steps[1:]:
        out.append(s * out[-1])
    return Rotation.concatenate(out).as_quat()


def test_interpolate_slerp_matches_scipys_slerp(rng, dtype):
    times, keys = make_track(rng)
    t = rng.uniform(times[0], times[-1], 500)
    expected = Slerp(times, Rotation.from_quat(keys))(t).as_quat()
    ours = qk.interpolate(times.astype(dtype), keys.astype(dtype), t.astype(dtype))
    assert ours.dtype == dtype and ours.shape == (500, 4)
    tol = 1e-13 if dtype == np.float64 else 2e-5
    np.testing.assert_allclose(same_up_to_sign(ours, expected), expected, atol=tol)


@pytest.mark.parametrize("method", ["slerp", "nlerp", "squad"])
def test_tracks_pass_through_every_key_with_continuous_signs(rng, method):
    times, keys = make_track(rng)
    at_keys = qk.interpolate(times, keys, times, method=method)
    np.testing.assert_allclose(same_up_to_sign(at_keys, keys), keys, atol=1e-14)
    # consistent hemispheres: neighbouring samples never jump to -q
    dense = qk.interpolate(times, keys, np.linspace(times[0], times[-1], 2000), method=method)
    assert np.all(np.sum(dense[1:] * dense[:-1], -1) > 0.9)
    assert np.all(np.sum(at_keys[1:] * at_keys[:-1], -1) >= 0)


@pytest.mark.parametrize("method", ["slerp", "nlerp", "squad"])
def test_tracks_hold_the_end_keys_outside_their_times(rng, method):
    times, keys = make_track(rng)
    before = qk.interpolate(times, keys, [times[0] - 5, times[0] - 1e-9, times[0]], method=method)
    after = qk.interpolate(times, keys, [times[-1], times[-1] + 1e-9, 1e300], method=method)
    first = qk.interpolate(times, keys, times[0], method=method)
    last = qk.interpolate(times, keys, times[-1], method=method)
    np.testing.assert_allclose(before, np.broadcast_to(first, (3, 4)), atol=1e-15)
    np.testing.assert_allclose(after, np.broadcast_to(last, (3, 4)), atol=1e-15)


def test_interpolate_nlerp_and_squad_match_their_segment_formulas(rng):
    times, keys = make_track(rng, k=6)
    t = rng.uniform(times[0], times[-1], 300)
    flips = np.cumprod(np.where(np.sum(keys[1:] * keys[:-1], -1) < 0, -1.0, 1.0))
    consistent = normalize(keys * np.concatenate([[1.0], flips])[:, None])
    i = np.searchsorted(times, t, side="right") - 1
    u = (t - times[i]) / (times[i + 1] - times[i])
    lerp = normalize(consistent[i] * (1 - u[:, None]) + consistent[i + 1] * u[:, None])
    np.testing.assert_allclose(qk.interpolate(times, keys, t, method="nlerp"), lerp, atol=1e-14)
    controls = consistent.copy()
    controls[1:-1] = squad_control_formula(consistent[:-2], consistent[1:-1], consistent[2:])
    expected = squad_textbook(consistent[i], controls[i], controls[i + 1], consistent[i + 1], u)
    np.testing.assert_allclose(qk.interpolate(times, keys, t, method="squad"), expected, atol=1e-13)


def angular_velocity_left_and_right(times, keys, at, h, method):
    q = qk.interpolate(times, keys, np.stack([at - h, at, at + h], axis=-1), method=method)
    left = qk.angular_velocity(q[:, 0], q[:, 1], h)
    right = qk.angular_velocity(q[:, 1], q[:, 2], h)
    return left, right


def test_squad_track_is_c1_at_the_keys_for_uniform_times(rng):
    times, keys = make_track(rng, k=8, uniform=True)
    inner = times[1:-1]
    h = 1e-6
    left, right = angular_velocity_left_and_right(times, keys, inner, h, "squad")
    speed = np.linalg.norm(left, axis=-1)
    assert np.all(speed > 0.05)
    # one-sided differences are O(h) from the derivative: a C¹ curve agrees to O(h)
    np.testing.assert_allclose(right, left, atol=1e-4)
    # ... which the slerp track, only C⁰, does not: the check can tell them apart
    left_s, right_s = angular_velocity_left_and_right(times, keys, inner, h, "slerp")
    assert np.max(np.linalg.norm(right_s - left_s, axis=-1)) > 1e-2


def test_interpolate_shapes_and_dtypes(rng):
    times, keys = make_track(rng, k=5)
    assert qk.interpolate(times, keys, 1.0).shape == (4,)
    assert qk.interpolate(times, keys, np.zeros((2, 3))).shape == (2, 3, 4)
    assert qk.interpolate(times, keys, np.zeros(0)).shape == (0, 4)
    assert qk.interpolate(times.astype(np.float32), keys.astype(np.float32), np.float32(1)).dtype == np.float32
    out = np.empty((7, 4))
    assert qk.interpolate(times, keys, np.linspace(0, 9, 7), method="squad", out=out) is out


def test_interpolate_with_one_key_or_none():
    key = np.array([0.0, 0.0, 2.0, 0.0])
    np.testing.assert_array_equal(qk.interpolate([3.0], [key], [-1.0, 3.0, 7.0]), np.tile([0.0, 0, 1, 0], (3, 1)))
    for method in ("slerp", "nlerp", "squad"):
        assert np.all(np.isnan(qk.interpolate(np.zeros(0), np.zeros((0, 4)), [0.0, 1.0], method=method)))


def test_two_key_squad_track_is_slerp(rng):
    keys = unit_quats(rng, 2)
    t = np.linspace(0, 1, 11)
    expected = qk.interpolate([0.0, 1.0], keys, t)
    np.testing.assert_allclose(qk.interpolate([0.0, 1.0], keys, t, method="squad"), expected, atol=1e-15)


def test_a_large_track_is_one_fast_call():
    # 10⁵ keys and 10⁵ queries: O((K + M) log K), a few milliseconds (a full-size
    # run, 10⁶ queries, is in benchmarks/bench_interpolate.py)
    rng = np.random.default_rng(5)
    times = np.cumsum(rng.uniform(0.5, 1.5, 100_000))
    keys = unit_quats(rng, 100_000)
    t = rng.uniform(times[0], times[-1], 100_000)
    for method in ("slerp", "squad"):
        assert np.all(np.isfinite(qk.interpolate(times, keys, t, method=method)))


SPACINGS = {
    "uniform": lambda rng, k: np.arange(k, dtype=float),
    "irregular": lambda rng, k: np.cumsum(rng.uniform(0.5, 1.5, k)),
    "clustered": lambda rng, k: np.cumsum(np.where(rng.random(k) < 0.9, 1e-3, 10.0)),
    "geometric": lambda rng, k: np.geomspace(1.0, 1e6, k),
}


@pytest.mark.parametrize("spacing", SPACINGS)
@pytest.mark.parametrize("k", [2, 3, 17, 1000, 70_000])
def test_every_query_finds_its_segment(rng, spacing, k):
    # The search (a guess from even spacing, widened by doubling steps until it
    # brackets t, then bisection) against np.searchsorted: queries anywhere, on every
    # key, just either side of every key and outside the track, through the nlerp
    # track (whose formula a wrong segment cannot meet).
    from quatkit import ufuncs

    times = SPACINGS[spacing](rng, k)
    # Keys near the identity, so that neighbours never face apart (no sign to choose).
    keys = normalize(np.concatenate([rng.normal(scale=0.2, size=(k, 3)), np.ones((k, 1))], axis=1))
    t = np.concatenate([
        rng.uniform(times[0] - 1, times[-1] + 1, 20_000),
        times, np.nextafter(times, -np.inf), np.nextafter(times, np.inf),
        (times[1:] + times[:-1]) / 2,
    ])
    rng.shuffle(t)
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, k - 2)
    u = np.clip((t - times[i]) / (times[i + 1] - times[i]), 0, 1)[:, None]
    expected = normalize(keys[i] * (1 - u) + keys[i + 1] * u)
    np.testing.assert_allclose(ufuncs.track_nlerp(times, keys, t), expected, rtol=0, atol=1e-14)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("kernel", ["track_slerp", "track_nlerp", "track_squad"])
def test_a_batch_of_tracks_gives_each_query_what_it_gives_alone(rng, kernel, dtype):
    # The track ufuncs evaluate blocks of queries (locate and gather, then one
    # vectorised interpolation): each query of a batch, with a track of its own, must
    # come out bit for bit as when it is asked alone, whatever its neighbours are
    # (segments, ends, NaN), into a strided out= as well.
    from quatkit import ufuncs

    ufunc = getattr(ufuncs, kernel)
    batch, n = 600, 7
    times = np.cumsum(rng.uniform(0.5, 1.5, (batch, n)), axis=1).astype(dtype)
    keys = unit_quats(rng, batch * n).reshape(batch, n, 4).astype(dtype)
    controls = (unit_quats(rng, batch * n).reshape(batch, n, 4).astype(dtype),) if kernel == "track_squad" else ()
    t = (times[:, 0] + rng.uniform(-0.3, 1.3, batch) * (times[:, -1] - times[:, 0])).astype(dtype)
    t[::41] = np.nan
    t[5] = times[5, 0]
    t[6] = times[6, -1]
    together = ufunc(times, keys, *controls, t)
    alone = np.array([ufunc(times[b], keys[b], *(c[b] for c in controls), t[b : b + 1])[0] for b in range(batch)])
    assert together.dtype == dtype
    np.testing.assert_array_equal(together, alone)
    assert np.isnan(together[::41]).all() and np.isfinite(np.delete(together, np.s_[::41], axis=0)).all()
    strided = np.zeros((batch, 8), dtype)[:, ::2]
    ufunc(times, keys, *controls, t, out=strided)
    np.testing.assert_array_equal(strided, together)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("method", ["slerp", "nlerp", "squad"])
def test_a_shared_track_gives_the_segment_function_of_each_query(rng, method, dtype):
    # Each query of a track is the elementwise function on its segment's keys (and
    # control points) at its local time u = (t − times[i]) / (times[i + 1] − times[i]),
    # bit for bit, fast path or not: np.searchsorted finds the segment here.
    from quatkit import ufuncs

    k = 2000
    times = np.cumsum(rng.uniform(0.5, 1.5, k)).astype(dtype)
    keys = continuous(unit_quats(rng, k)).astype(dtype)
    controls = (continuous(unit_quats(rng, k)).astype(dtype),) if method == "squad" else ()
    t = (times[0] + rng.uniform(0, 1, 50_000) * (times[-1] - times[0])).astype(dtype)
    t = t[(t > times[0]) & (t < times[-1])]
    got = getattr(ufuncs, f"track_{method}")(times, keys, *controls, t)
    i = np.searchsorted(times, t, side="right") - 1
    u = (t - times[i]) / (times[i + 1] - times[i])
    if method == "squad":
        (c,) = controls
        expected = qk.squad(keys[i], c[i], c[i + 1], keys[i + 1], u)
    else:
        expected = getattr(qk, method)(keys[i], keys[i + 1], u)
    np.testing.assert_array_equal(got, expected)


# A track shared by many queries (its times broadcast over them, as interpolate calls
# the ufunc) is searched through a table of buckets built for the call
# (loops/track.hpp); a track given once per query (an outer stride) never is. These
# sizes take the table: at least 16 keys and 64 queries, and a query for every two keys.
SHARED_SPACINGS = {
    **SPACINGS,
    # so wide or so narrow that the bucket arithmetic (t - t0) * scale works far from 1
    "huge": lambda rng, k: np.cumsum(rng.uniform(0.5, 1.5, k)) * 1e30,
    "tiny": lambda rng, k: np.cumsum(rng.uniform(0.5, 1.5, k)) * 1e-30,
}


def shared_track(rng, spacing, k, dtype):
    """Times of one spacing, strictly increasing in dtype (roundings that collide are
    dropped), and unit keys near ±identity whose signs alternate: the nlerp kernel
    flips the later key of a segment to the earlier one's side, so a query on a key or
    a rounding either side of it comes out with one sign on the right segment and the
    other sign on its neighbour."""
    times = np.unique(SHARED_SPACINGS[spacing](rng, k).astype(dtype))
    k = len(times)
    keys = normalize(np.concatenate([rng.normal(scale=0.2, size=(k, 3)), np.ones((k, 1))], axis=1))
    keys[1::2] *= -1
    return times, keys.astype(dtype)


def queries_at_every_edge(rng, times, count=20_000):
    """On every key, one rounding either side of it, half way between keys, anywhere on
    the track and a little off it, its ends and NaN, shuffled."""
    span = times[-1] - times[0]
    t = np.concatenate([
        times, np.nextafter(times, -np.inf), np.nextafter(times, np.inf),
        times[:-1] + (times[1:] - times[:-1]) / 2,
        times[0] + rng.uniform(-0.1, 1.1, count).astype(times.dtype) * span,
        [times[0], times[-1], np.nan],
    ]).astype(times.dtype)
    rng.shuffle(t)
    return t


def nlerp_track_reference(times, keys, t):
    """track_nlerp in NumPy: the segment from np.searchsorted, its local time in the
    dtype as the loop computes it, then the kernel's formula in float64."""
    k = len(times)
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, k - 2)
    u = ((t - times[i]) / (times[i + 1] - times[i])).astype(float)[:, None]
    p, q = normalize(keys[i]), normalize(keys[i + 1])
    q = q * np.copysign(1.0, np.sum(p * q, axis=1))[:, None]
    result = normalize(p * (1 - u) + q * u)
    result[t <= times[0]] = normalize(keys[0])
    result[t >= times[-1]] = normalize(keys[-1])
    result[np.isnan(t)] = np.nan
    return result


def with_a_track_each(ufunc, track, t, budget=2**24):
    """ufunc(*track, t) with the track's arrays repeated once per query (copies, a few
    queries at a time): the times operand then has an outer stride, so every query
    searches alone (find_segment)."""
    per_query = sum(a.nbytes for a in track)
    chunk = max(1, budget // per_query)
    out = []
    for start in range(0, len(t), chunk):
        part = t[start : start + chunk]
        each = [np.broadcast_to(a, (len(part),) + a.shape).copy() for a in track]
        assert each[0].strides[0] == track[0].nbytes  # not broadcast: no table
        out.append(ufunc(*each, part))
    return np.concatenate(out)


@pytest.mark.parametrize("spacing", SHARED_SPACINGS)
@pytest.mark.parametrize("k", [2, 3, 16, 17, 1000, 70_000])
def test_a_shared_track_finds_every_segment(rng, spacing, k, dtype):
    # Through the table: every query's segment against np.searchsorted (a wrong one
    # flips the sign at a key, or lands far off between keys). Clustered and geometric
    # times put many keys in one bucket, where the bracket is bisected; 2 and 3 keys are
    # below the table's size and search alone.
    from quatkit import ufuncs

    times, keys = shared_track(rng, spacing, k, dtype)
    t = queries_at_every_edge(rng, times)
    expected = nlerp_track_reference(times, keys, t)
    np.testing.assert_allclose(ufuncs.track_nlerp(times, keys, t), expected, rtol=0, atol=20 * ATOL[dtype])


TRACK_KERNELS = ["track_slerp", "track_nlerp", "track_squad"]


@pytest.mark.parametrize("kernel", TRACK_KERNELS)
@pytest.mark.parametrize(
    "spacing, k",
    [("irregular", 16), ("irregular", 300), ("clustered", 300), ("geometric", 300), ("huge", 40), ("tiny", 40)],
)
def test_a_shared_track_gives_what_a_track_of_its_own_gives(rng, kernel, spacing, k, dtype):
    # The table only finds segments faster: each query's result must be, bit for bit,
    # what it is when the query searches alone.
    from quatkit import ufuncs

    ufunc = getattr(ufuncs, kernel)
    times, keys = shared_track(rng, spacing, k, dtype)
    controls = (unit_quats(rng, len(times)).astype(dtype),) if kernel == "track_squad" else ()
    track = (times, keys, *controls)
    t = queries_at_every_edge(rng, times, count=600)
    shared = ufunc(*track, t)
    np.testing.assert_array_equal(shared, with_a_track_each(ufunc, track, t))
    assert np.isnan(shared[np.isnan(t)]).all() and np.isfinite(shared[~np.isnan(t)]).all()


def float_track(dtype):
    """Times of any order and kind (NaN, infinities, repeats, subnormals, both ends of
    the range), half of them sorted and made distinct: a track, or garbage."""
    width = np.finfo(dtype).bits
    values = st.lists(st.floats(width=width), min_size=16, max_size=48)
    return st.tuples(values, st.booleans()).map(
        lambda vs: np.unique(np.array(vs[0], dtype)) if vs[1] else np.array(vs[0], dtype)
    )


@settings(max_examples=40)
@given(data=st.data(), dtype=st.sampled_from(DTYPES), kernel=st.sampled_from(TRACK_KERNELS))
def test_a_shared_track_behaves_as_alone_on_any_times(data, dtype, kernel):
    # Any times the raw ufunc may be given: a table is built over a real track only,
    # and either way every result, and every floating-point error numpy would report
    # (underflow aside, which the bucket arithmetic may raise), is the query's alone.
    # (Here a first time of -inf turned out to send the one-query search's first guess
    # out of the track: a NaN converted to an index.)
    from quatkit import ufuncs

    times = data.draw(float_track(dtype))
    k = len(times)
    if k < 2:
        return
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    keys = unit_quats(rng, k).astype(dtype)
    controls = (unit_quats(rng, k).astype(dtype),) if kernel == "track_squad" else ()
    track = (times, keys, *controls)
    finite = times[np.isfinite(times)]
    lo, hi = (finite.min(), finite.max()) if len(finite) else (dtype(0), dtype(1))
    anywhere = data.draw(hnp.arrays(dtype, 8, elements=st.floats(width=np.finfo(dtype).bits)))
    with np.errstate(all="ignore"):  # a span that overflows
        t = np.concatenate([
            times, np.nextafter(times, -np.inf), np.nextafter(times, np.inf),
            np.linspace(lo, hi, 64, dtype=dtype), anywhere,
        ]).astype(dtype)
    ufunc = getattr(ufuncs, kernel)

    def outcome(call):
        with np.errstate(all="raise", under="ignore"):
            try:
                return call()
            except FloatingPointError as error:
                return str(error)

    shared = outcome(lambda: ufunc(*track, t))
    alone = outcome(lambda: with_a_track_each(ufunc, track, t))
    if isinstance(shared, str) or isinstance(alone, str):
        assert shared == alone
    else:
        np.testing.assert_array_equal(shared, alone)


@pytest.mark.parametrize(
    "times, message",
    [
        ([0.0, 1.0, 1.0], "strictly increasing"),
        ([0.0, 2.0, 1.0], "strictly increasing"),
        ([0.0, np.nan, 2.0], "strictly increasing"),
        ([[0.0, 1.0, 2.0]], r"`times` must have shape \(K,\), got \(1, 3\)"),
    ],
)
def test_interpolate_rejects_bad_times(times, message):
    with pytest.raises(ValueError, match=rf"^interpolate: .*{message}"):
        qk.interpolate(times, np.tile([0.0, 0, 0, 1], (3, 1)), 0.5)


def test_interpolate_rejects_bad_keys_and_methods():
    with pytest.raises(ValueError, match=r"interpolate: `keys` must have shape \(K, 4\) with K = 3 as in `times`, got \(3, 3\)"):
        qk.interpolate([0.0, 1, 2], np.zeros((3, 3)), 0.5)
    with pytest.raises(ValueError, match=r"interpolate: `method` must be 'slerp', 'nlerp', 'squad' or 'cubic', got 'bspline'"):
        qk.interpolate([0.0, 1], np.tile([0.0, 0, 0, 1], (2, 1)), 0.5, method="bspline")
    with pytest.raises(TypeError, match="interpolate: `keys` must be a real number array"):
        qk.interpolate([0.0, 1], np.ones((2, 4), complex), 0.5)


def test_errors_name_the_argument():
    with pytest.raises(ValueError, match=r"^slerp: `q` must have shape \(\.\.\., 4\), got \(3,\)"):
        qk.slerp([0.0, 0, 0, 1], [0.0, 0, 1], 0.5)
    with pytest.raises(ValueError, match=r"^nlerp: cannot broadcast `p` with shape \(2, 4\) against `q` with shape \(3, 4\)"):
        qk.nlerp(np.ones((2, 4)), np.ones((3, 4)), 0.5)


def test_errors_of_a_variant_name_the_function_called():
    with pytest.raises(TypeError, match=r"^slerp: `spins` must be a real number array"):
        qk.slerp([0.0, 0, 0, 1], [0.0, 0, 0, 1], 0.5, spins="one")
    with pytest.raises(TypeError, match=r"^interpolate: `t` must be a real number array"):
        qk.interpolate([0.0, 1], np.tile([0.0, 0, 0, 1], (2, 1)), np.ones(3, complex))


# ------------------------------------------------------ outputs over inputs


def test_a_track_written_over_its_own_keys_reads_them_first():
    times = np.arange(4.0)
    keys = qk.from_rotvec([[0, 0, 0.0], [0, 0, 1.0], [0, 0, 2.0], [0, 0, 3.0]])
    t = np.array([2.5, 1.5, 0.5, 0.0])
    assert qk.interpolate(times, keys, t, out=keys) is keys
    # slerp between turns about z: the turn at time t is t (closed form)
    np.testing.assert_allclose(qk.to_rotvec(keys), np.stack([0 * t, 0 * t, t], axis=-1), atol=1e-15)


def continuous(keys):
    """``keys`` with signs flipped so that neighbours have non-negative dot products."""
    flips = np.einsum("ij,ij->i", keys[1:], keys[:-1]) < 0
    return keys * np.concatenate([[1.0], np.where(np.cumsum(flips) % 2, -1.0, 1.0)])[:, None]


@pytest.mark.parametrize("method", ["slerp", "nlerp", "squad"])
@pytest.mark.parametrize("argument, offset", [("times", 0), ("times", 5), ("keys", 0), ("keys", 5), ("keys itself", 0)])
@pytest.mark.parametrize("signs", ["continuous", "random"])
def test_an_out_over_times_or_keys_gives_the_result_without_it(rng, method, offset, argument, signs):
    times, keys = make_track(rng, k=300)
    keys = continuous(keys) if signs == "continuous" else keys  # continuous: the track reads `keys` itself
    # descending, over more than one block of queries (256) and past both ends: the
    # first queries write over the keys that the last ones read
    t = np.sort(rng.uniform(times[0] - 1, times[-1] + 1, 300))[::-1]
    t[[0, -1]] = times[-1] + 1, times[0] - 1
    expected = qk.interpolate(times.copy(), keys.copy(), t, method=method)
    given = times if argument == "times" else keys
    buffer = np.zeros(offset + expected.size + given.size)
    shared = buffer[: given.size].reshape(given.shape)
    shared[...] = given
    # "keys itself": out is the keys array (numpy copies an overlapping input, but
    # takes the very same array as safe for elementwise work)
    out = shared if argument == "keys itself" else buffer[offset : offset + expected.size].reshape(expected.shape)
    arguments = {"times": times, "keys": keys, argument.split()[0]: shared}
    assert qk.interpolate(arguments["times"], arguments["keys"], t, method=method, out=out) is out
    np.testing.assert_array_equal(out, expected)


# ---------------------------------------------- times as the kernel sees them

NANOSECONDS = np.int64(1_700_000_000_000_000_000)  # 2023 as int64 ns since 1970; float64 spacing there: 256


def test_int64_times_equal_in_float64_are_refused():
    times = NANOSECONDS + np.array([0, 100, 200], dtype=np.int64)  # distinct as int64, [x, x, x + 256] as float64
    keys = qk.from_rotvec([[0, 0, 0.0], [0, 0, 1.0], [0, 0, 2.0]])
    message = (
        "interpolate: `times` must be strictly increasing in float64, the loop's precision; "
        "times[0] == times[1] after conversion from int64"
    )
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.interpolate(times, keys, times[1])


def test_int64_times_distinct_in_float64_are_interpolated():
    times = NANOSECONDS + np.array([0, 1024, 2048], dtype=np.int64)  # multiples of 256: exact in float64
    keys = qk.from_rotvec([[0, 0, 0.0], [0, 0, 1.0], [0, 0, 2.0]])
    t = NANOSECONDS + np.array([256, 1024 + 512], dtype=np.int64)
    np.testing.assert_allclose(qk.to_rotvec(qk.interpolate(times, keys, t))[:, 2], [0.25, 1.5], atol=1e-15)


def test_times_equal_in_float32_are_refused_under_dtype_float32():
    times = 1.0 + np.array([0.0, 1e-9, 1.0])  # distinct in float64, times[0] == times[1] in float32
    keys = np.tile([0.0, 0, 0, 1], (3, 1))
    qk.interpolate(times, keys, 0.5)  # float64: fine
    message = (
        "interpolate: `times` must be strictly increasing in float32, the loop's precision; "
        "times[0] == times[1] after conversion from float64"
    )
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.interpolate(times, keys, 0.5, dtype=np.float32)
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.interpolate(times, keys.astype(np.float32), np.float32(0.5), casting="same_kind", dtype=np.float32)


def test_unsorted_times_name_the_pair():
    message = "interpolate: `times` must be strictly increasing, got times[1] = 2.0, times[2] = 1.0"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.interpolate([0.0, 2.0, 1.0], np.tile([0.0, 0, 0, 1], (3, 1)), 0.5)


@pytest.mark.parametrize(
    "times, message",
    [
        ([-np.inf, 0.0, 1.0], "times[0] = -inf"),
        ([0.0, 1.0, np.inf], "times[2] = inf"),
        ([-np.inf], "times[0] = -inf"),
    ],
)
@pytest.mark.parametrize("method", ["slerp", "nlerp", "squad"])
def test_infinite_times_are_refused(times, message, method):
    keys = np.tile([0.0, 0, 0, 1], (len(times), 1))
    with pytest.raises(ValueError, match="^" + re.escape(f"interpolate: `times` must be finite, got {message}") + "$"):
        qk.interpolate(times, keys, -5.0, method=method)


def test_times_beyond_float32_are_refused_under_dtype_float32():
    keys = np.tile([0.0, 0, 0, 1], (3, 1))
    message = "interpolate: `times` must be finite, got times[2] = inf after conversion from float64"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        qk.interpolate([0.0, 1e30, 1e39], keys, 0.5, dtype=np.float32)


@pytest.mark.parametrize("method", ["slerp", "nlerp", "squad"])
def test_nan_query_times_give_nan_and_infinite_ones_the_end_keys(rng, method, dtype):
    times, keys = make_track(rng, k=6)
    times, keys = times.astype(dtype), keys.astype(dtype)
    result = qk.interpolate(times, keys, np.array([np.nan, -np.inf, np.inf], dtype), method=method)  # no warning
    assert result.dtype == dtype
    assert np.isnan(result[0]).all()
    for got, key in ((result[1], keys[0]), (result[2], keys[-1])):
        expected = normalize(np.asarray(key, float))
        np.testing.assert_allclose(same_up_to_sign(got, expected), expected, atol=ATOL[dtype])
