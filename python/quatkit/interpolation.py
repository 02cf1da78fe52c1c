"""Interpolating rotations: Slerp, normalized lerp, Squad and keyframe tracks.

Inputs are rotations: every function normalizes its quaternions first and returns
unit quaternions ``[x, y, z, w]``. Signs follow the inputs and are never
canonicalized, so a sequence of results stays continuous.
"""

from __future__ import annotations

import functools
import numbers
from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np

from numpy.typing import ArrayLike

from . import _core
from ._dispatch import call, chosen_first, dtype_problem, holds_dask, loop_dtypes, raw_first, variants
from ._sequence import apart_from_out
from ._tracks import consistent_hemispheres, increasing_times, track_arrays, track_lazily

if TYPE_CHECKING:
    from numpy.typing import NDArray
    from typing_extensions import Unpack

    from ._typing import FloatArray, FloatT, KeepDtype, UFuncKeywords

__all__ = ["slerp", "nlerp", "squad", "squad_control", "interpolate"]

# slerp without and with its array argument ``spins``.
_SPINS = variants("slerp", "spins", {None: _core.slerp, ...: _core.slerp_spins})


@overload
def slerp(
    p: NDArray[FloatT],
    q: NDArray[FloatT],
    t: NDArray[FloatT] | float,
    *,
    spins: NDArray[FloatT] | None = ...,
    **kwargs: Unpack[KeepDtype],
) -> NDArray[FloatT]: ...
@overload
def slerp(
    p: ArrayLike, q: ArrayLike, t: ArrayLike, *, spins: ArrayLike | None = ..., **kwargs: Unpack[UFuncKeywords]
) -> FloatArray: ...
@chosen_first(_SPINS)
def slerp(
    p: ArrayLike, q: ArrayLike, t: ArrayLike, *, spins: ArrayLike | None = None, **kwargs: Unpack[UFuncKeywords]
) -> FloatArray:
    """Spherical linear interpolation (Shoemake's Slerp) on the shorter arc.

    ``Slerp(p, q; t) = p sin((1 − t)Ω) / sin Ω + q sin(tΩ) / sin Ω`` with
    ``cos Ω = p·q``, after ``q`` is negated when ``p·q < 0`` (the shorter of the two
    arcs between the rotations). The coefficients are evaluated through
    ``sin(x) / x``, so ``p ≈ ±q`` is accurate (no 0/0), and ``t = 0`` and ``t = 1``
    give ``p`` and ``±q`` normalized, to rounding (not always the bits of
    :func:`normalize`); ``Ω`` comes from ``atan2(|p − q|, |p + q|)``, accurate where
    ``acos`` is not.
    ``t`` outside ``[0, 1]`` extrapolates along the same great circle.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        The rotations at ``t = 0`` and ``t = 1``, any non-zero norm.
    t : array_like, shape (...)
        Interpolation parameter; broadcast against ``p`` and ``q``.
    spins : array_like, shape (...), optional
        Extra full turns ``k`` about the arc's axis (GLM's slerp with a spin count,
        "spin an object more than a full turn" in the reference text): the result
        moves through the angle ``t (Ω + kπ)`` on the quaternion sphere, so it
        arrives at ``(−1)^k q``, the same rotation, after ``k`` more turns. Negative
        ``k`` turns the other way. When ``p`` and ``q`` are the same rotation the arc
        has no axis of its own and the turns are about ``p``'s own z axis.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> p = qk.identity()
    >>> q = qk.from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)
    >>> round(float(qk.to_axis_angle(qk.slerp(p, q, 0.5))[1]), 12)  # half of a quarter turn
    0.785398163397
    >>> qk.slerp(p, -q, [0.0, 1.0]).round(12)  # -q is the same rotation: the same arc
    array([[0.        , 0.        , 0.        , 1.        ],
           [0.        , 0.        , 0.70710678, 0.70710678]])
    >>> r = qk.slerp(p, q, 0.5, spins=1)  # half a turn more than plain slerp
    >>> round(float(qk.angular_distance(r, qk.slerp(p, q, 0.5))), 12)
    3.14159265359
    """
    if spins is None:
        return call("slerp", _SPINS[None], p, q, t, **kwargs)
    return call("slerp", _SPINS[...], p, q, t, spins, **kwargs)


@overload
def nlerp(
    p: NDArray[FloatT], q: NDArray[FloatT], t: NDArray[FloatT] | float, **kwargs: Unpack[KeepDtype]
) -> NDArray[FloatT]: ...
@overload
def nlerp(p: ArrayLike, q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.nlerp)
def nlerp(p: ArrayLike, q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Normalized linear interpolation ``normalize((1 − t) p + t q)`` on the shorter arc.

    ``q`` is negated when ``p·q < 0``. The path is slerp's, traversed at a varying
    speed; no trigonometry, so cheaper.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        The rotations at ``t = 0`` and ``t = 1``, any non-zero norm.
    t : array_like, shape (...)
        Interpolation parameter; broadcast against ``p`` and ``q``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions.

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.nlerp([0.0, 0, 0, 1], [0.0, 0, 1, 0], 0.5).round(12)
    array([0.        , 0.        , 0.70710678, 0.70710678])
    """
    return call("nlerp", _core.nlerp, p, q, t, **kwargs)


@overload
def squad(
    q1: NDArray[FloatT],
    a1: NDArray[FloatT],
    b2: NDArray[FloatT],
    q2: NDArray[FloatT],
    t: NDArray[FloatT] | float,
    **kwargs: Unpack[KeepDtype],
) -> NDArray[FloatT]: ...
@overload
def squad(
    q1: ArrayLike, a1: ArrayLike, b2: ArrayLike, q2: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]
) -> FloatArray: ...
@raw_first(_core.squad)
def squad(
    q1: ArrayLike, a1: ArrayLike, b2: ArrayLike, q2: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]
) -> FloatArray:
    """Shoemake's spherical quadrangle interpolation between ``q1`` and ``q2``.

    ``squad(q1, a1, b2, q2; t) = slerp*(slerp*(q1, q2; t), slerp*(a1, b2; t); 2t(1 − t))``,
    the reference text's formula, where ``slerp*`` does *not* flip hemispheres
    (Shoemake's definition): the caller's signs choose the arcs. For a keyframe
    track, make the keys' hemispheres consistent and take the control points from
    :func:`squad_control` (:func:`interpolate` with ``method="squad"`` does both).

    Parameters
    ----------
    q1 : array_like, shape (..., 4)
        The key at ``t = 0``.
    a1, b2 : array_like, shape (..., 4)
        The control points after ``q1`` and before ``q2``.
    q2 : array_like, shape (..., 4)
        The key at ``t = 1``.
    t : array_like, shape (...)
        Interpolation parameter.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions; ``q1`` at ``t = 0`` and ``q2`` at ``t = 1``.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q1, q2 = qk.identity(), qk.from_rotvec([0.0, 0.0, 1.0])
    >>> bool(np.allclose(qk.squad(q1, q1, q2, q2, 0.3), qk.slerp(q1, q2, 0.3)))
    True
    """
    return call("squad", _core.squad, q1, a1, b2, q2, t, **kwargs)


@overload
def squad_control(
    prev: NDArray[FloatT], cur: NDArray[FloatT], next: NDArray[FloatT], **kwargs: Unpack[KeepDtype]
) -> NDArray[FloatT]: ...
@overload
def squad_control(prev: ArrayLike, cur: ArrayLike, next: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.squad_control)
def squad_control(prev: ArrayLike, cur: ArrayLike, next: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Shoemake's Squad control point ("intermediate") of the key ``cur``.

    ``a = cur ⊗ exp(−(log(cur⁻¹ ⊗ next) + log(cur⁻¹ ⊗ prev)) / 4)``, computed as the
    formula gives it, with no hemisphere flips inside: pass keys whose signs are
    already consistent (neighbours with non-negative dot products).

    Parameters
    ----------
    prev, cur, next : array_like, shape (..., 4)
        Three consecutive keys.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions.

    Examples
    --------
    >>> import quatkit as qk
    >>> keys = qk.from_rotvec([[0.0, 0, 0], [0, 0, 0.5], [0, 0, 1.0]])
    >>> qk.squad_control(keys[0], keys[1], keys[2]).round(12)  # evenly spaced: the key itself
    array([0.        , 0.        , 0.24740396, 0.96891242])
    """
    return call("squad_control", _core.squad_control, prev, cur, next, **kwargs)


_TRACKS = variants(
    "interpolate",
    "method",
    {"slerp": _core.track_slerp, "nlerp": _core.track_nlerp, "squad": _core.track_squad, "cubic": _core.track_cubic},
)

# The ufuncs of interpolate's derivatives: (method, derivative) -> ufunc.
_DERIVATIVES = {
    ("slerp", 1): _core.track_slerp_rate,
    ("slerp", 2): _core.track_slerp_acceleration,
    ("nlerp", 1): _core.track_nlerp_rate,
    ("nlerp", 2): _core.track_nlerp_acceleration,
    ("squad", 1): _core.track_squad_rate,
    ("cubic", 1): _core.track_cubic_rate,
    ("cubic", 2): _core.track_cubic_acceleration,
}

_Method = Literal["slerp", "nlerp", "squad", "cubic"]


def _derivative_order(derivative: object) -> int:
    """``derivative`` checked: the int 0, 1 or 2 (a bool or a float is refused)."""
    if isinstance(derivative, (bool, np.bool_)) or not isinstance(derivative, numbers.Integral):
        raise TypeError(f"interpolate: `derivative` must be an integer (0, 1 or 2), got {type(derivative).__name__}")
    if int(derivative) not in (0, 1, 2):
        raise ValueError(f"interpolate: `derivative` must be 0, 1 or 2, got {int(derivative)}")
    return int(derivative)


def _track_ufunc(method: str, derivative: int) -> np.ufunc:
    """The ufunc evaluating ``method``'s track (``derivative = 0``) or its derivative."""
    track = _TRACKS.pick(method)
    if derivative == 0:
        return track
    ufunc = _DERIVATIVES.get((method, derivative))
    if ufunc is None:
        raise ValueError(f"interpolate: `derivative` must be 0 or 1 with method={method!r}, got {derivative}")
    return ufunc


def _track_operands(ufunc: np.ufunc, times: Any, keys: Any, extra: Any, t: Any) -> tuple[Any, ...]:
    """The operands of a track ufunc by its arguments: the times, then the keys, the
    Squad control points or the spline's three coefficient arrays (``extra``: the
    control points (K, 4) or the coefficients' tuple), then ``t``."""
    c1, c2, c3 = extra if isinstance(extra, tuple) else (None, None, None)
    pieces = {"times": times, "keys": keys, "controls": extra, "c1": c1, "c2": c2, "c3": c3, "t": t}
    return tuple(pieces[name] for name in _core.ARGUMENTS[ufunc.__name__])


def _spline(times: Any, keys: Any, loop: np.dtype[Any]) -> tuple[Any, Any, Any]:
    """The cubic spline's coefficients (three (K, 3) arrays, in ``loop``) from ``times``
    and hemisphere-consistent ``keys``; ``ValueError`` when its continuity equations do
    not converge."""
    c1, c2, c3, steps = call(
        "interpolate", _core.spline_coefficients, times.astype(loop, copy=False), keys.astype(loop, copy=False)
    )
    if steps < 0:
        raise ValueError(
            "interpolate: `keys` must give a cubic spline whose continuity equations converge, got no convergence "
            "within the Newton steps allowed (keys far apart at very unequal time steps)"
        )
    return c1, c2, c3


@overload
def interpolate(
    times: NDArray[FloatT],
    keys: NDArray[FloatT],
    t: NDArray[FloatT] | float,
    *,
    method: _Method = ...,
    derivative: Literal[0, 1, 2] = ...,
    **kwargs: Unpack[KeepDtype],
) -> NDArray[FloatT]: ...
@overload
def interpolate(
    times: ArrayLike,
    keys: ArrayLike,
    t: ArrayLike,
    *,
    method: _Method = ...,
    derivative: Literal[0, 1, 2] = ...,
    **kwargs: Unpack[UFuncKeywords],
) -> FloatArray: ...
def interpolate(
    times: ArrayLike,
    keys: ArrayLike,
    t: ArrayLike,
    *,
    method: _Method = "slerp",
    derivative: Literal[0, 1, 2] = 0,
    **kwargs: Unpack[UFuncKeywords],
) -> FloatArray:
    """A keyframe track: the rotation (or its rate) at ``t`` through ``keys`` at ``times``.

    With ``derivative=1`` or ``2`` the result is the track's angular rate or angular
    acceleration instead of its rotation.

    The keys' hemispheres are made consistent once (each key negated where needed
    so that neighbours have non-negative dot products), and for ``"squad"`` the
    control points, for ``"cubic"`` the spline, are computed once per call
    (:func:`squad_control`; the end keys are their own control points). Each query
    then finds its segment by a binary search started where evenly spaced keys would
    put it (an exponential search: O(1) steps for evenly or smoothly spaced times, at
    most about twice a plain bisection for any spacing), so ``K`` keys and ``M``
    queries cost ``O((K + M) log K)``; a million queries into 10⁵ keys take a
    fraction of a second. Outside ``[times[0], times[-1]]`` the end keys hold, except
    for ``"cubic"``, whose end cubics continue.

    ``"cubic"`` is SciPy's ``RotationSpline``: on each segment the rotation is
    ``keys[i] ⊗ exp(θ(t − times[i]) / 2)`` with ``θ`` a cubic in rotation vectors
    from ``0`` to the rotation vector of ``keys[i]⁻¹ ⊗ keys[i + 1]``, and the angular
    rate and acceleration are continuous at the keys; the end rates are the first and
    the last segment's mean rates. Its continuity equations (nonlinear in the rates)
    are solved by Newton's method to convergence, in O(K) per step, so the
    acceleration is continuous to rounding even for keys far apart.

    ``derivative=1`` gives the angular rate and ``derivative=2`` the angular
    acceleration, body-frame vectors (``ω = 2 vec(q⁻¹ ⊗ dq/dt)`` and ``dω/dt``), as
    ``RotationSpline(times, rotations)(t, order)`` returns them. For ``"slerp"`` the
    rate is constant on each segment (the acceleration zero); ``"nlerp"`` and
    ``"squad"`` give their analytic rates, ``"nlerp"`` also its acceleration. Where an
    end key holds (before ``times[0]``, and from ``times[-1]`` on) they are zero; a
    query at a key time takes the segment that starts there, the one the rotation's
    search picks.

    ``times`` are checked as the kernel sees them, in the loop's dtype (float32 or
    float64, from numpy's casting rules and ``dtype=``): int64 nanosecond stamps
    near 1.7e18 that are 100 ns apart are equal in float64 and refused, as are
    float64 times that round to equal float32 values under ``dtype=np.float32``.

    With a dask array among ``times``, ``keys`` and ``t`` the result is a dask array
    and nothing is computed until it is. A dask track is checked (and its Squad
    control points or spline computed) in each chunk of ``t``, which sees the whole
    track.

    Parameters
    ----------
    times : array_like, shape (K,)
        Finite, strictly increasing key times.
    keys : array_like, shape (K, 4)
        The rotations at those times, any non-zero norm and any signs.
    t : array_like, any shape
        Query times: ``±inf`` gives the end keys (NaN for ``"cubic"``), NaN gives NaN
        (with no warning).
    method : {"slerp", "nlerp", "squad", "cubic"}
        Per segment: constant-speed Slerp, normalized lerp, Shoemake's Squad, which
        passes through every key and is C¹ at the keys for uniformly spaced times, or
        the cubic rotation spline, C² at the keys.
    derivative : {0, 1, 2}
        The rotation (0), its angular rate (1) or its angular acceleration (2).
        ``"squad"`` takes 0 and 1.
    **kwargs
        numpy ufunc keywords for the queries (``out``, ``dtype``, ``casting``, ...).

    Returns
    -------
    ndarray, shape t.shape + (4,) or, for a derivative, t.shape + (3,)
        Unit quaternions, signs continuous along the track, or rates (rad per unit of
        time) or accelerations. No keys give NaN; one key holds (zero derivatives).

    Raises
    ------
    ValueError
        If ``times`` is not finite and strictly increasing in the loop's dtype, the
        shapes do not fit, ``method`` is not one of the four, ``derivative`` is not
        0, 1 or 2 (or 2 with ``"squad"``), or the cubic spline's equations do not
        converge.
    TypeError
        If ``derivative`` is not an integer.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> keys = qk.from_rotvec([[0.0, 0, 0], [0, 0, np.pi / 2], [0, 0, np.pi]])
    >>> qk.interpolate([0.0, 1.0, 2.0], keys, [-1.0, 0.5, 1.5, 5.0]).round(6)
    array([[0.      , 0.      , 0.      , 1.      ],
           [0.      , 0.      , 0.382683, 0.92388 ],
           [0.      , 0.      , 0.92388 , 0.382683],
           [0.      , 0.      , 1.      , 0.      ]])
    >>> qk.interpolate([0.0, 1.0, 2.0], keys, 1.0, method="squad").round(6)
    array([0.      , 0.      , 0.707107, 0.707107])
    >>> qk.interpolate([0.0, 1.0, 2.0], keys, [0.5, 2.0], derivative=1).round(6)  # π/2 per unit; held at the end
    array([[0.      , 0.      , 1.570796],
           [0.      , 0.      , 0.      ]])

    The cubic spline through keys turning about z at a constant rate turns at that
    rate throughout, beyond the keys too, with no acceleration:

    >>> times, rates = [0.0, 1.0, 3.0, 4.0], [0.0, 0.0, 0.5]
    >>> keys = qk.from_rotvec(np.multiply.outer(times, rates))
    >>> qk.to_rotvec(qk.interpolate(times, keys, [2.0, 5.0], method="cubic")).round(12)
    array([[0. , 0. , 1. ],
           [0. , 0. , 2.5]])
    >>> qk.interpolate(times, keys, 2.0, method="cubic", derivative=1).round(12)
    array([0. , 0. , 0.5])
    >>> bool(np.abs(qk.interpolate(times, keys, 2.0, method="cubic", derivative=2)).max() < 1e-12)
    True
    """
    order = _derivative_order(derivative)
    ufunc = _track_ufunc(method, order)
    times_array, (keys_array,) = track_arrays("interpolate", times, {"keys": (keys, 4)})
    placeholder = (keys_array[:, :3],) * 3 if method == "cubic" else keys_array
    operands = _track_operands(ufunc, times_array, keys_array, placeholder, t)
    if holds_dask(times_array, keys_array):  # (a dask `t` alone goes lazy in the track's call)
        function = functools.partial(interpolate, method=method, derivative=order)
        arguments = {"times": times_array, "keys": keys_array, "t": t}
        signature = "(n),(n,4),()->(4)" if order == 0 else "(n),(n,4),()->(3)"
        lazy = track_lazily("interpolate", function, ufunc, signature, arguments, operands, kwargs)
        return lazy  # type: ignore[no-any-return]
    times_array = increasing_times("interpolate", ufunc, times_array, operands, kwargs)
    consistent = consistent_hemispheres(keys_array)
    extra: Any = consistent
    if method in ("squad", "cubic"):
        # The control points or the spline are computed first: a dtype no loop takes is
        # named as the track's call would name it, not as their own ufunc's arguments.
        problem = dtype_problem("interpolate", ("times", "keys", "t"), (times_array, consistent, t))
        if problem is not None:
            raise problem
    if method == "squad":
        extra = consistent.copy()  # the end keys are their own control points
        if len(consistent) >= 3:
            inner = consistent[:-2], consistent[1:-1], consistent[2:]
            call("interpolate", _core.squad_control, *inner, out=extra[1:-1])
    elif method == "cubic":
        try:
            loop = loop_dtypes(ufunc, _track_operands(ufunc, times_array, consistent, placeholder, t), dict(kwargs))[-1]
        except TypeError:  # no loop for these dtypes: the track's call says why
            loop = None
        if loop is not None:
            extra = _spline(times_array, consistent, loop)
            times_array = times_array.astype(loop, copy=False)
        else:
            extra = placeholder
    evaluated = _track_operands(ufunc, times_array, consistent, extra, t)
    return call("interpolate", ufunc, *apart_from_out(evaluated, kwargs), **kwargs)
