"""Motion: angular velocity, paths, arcball, swing-twist, random rotations, mean and alignment.

World-frame angular velocity ``ω`` follows the reference text's ``2 dq = ω q dt``;
one exact step is ``q ← exp(ω dt / 2) ⊗ q``, and ``q ← q ⊗ exp(ω dt / 2)`` for ``ω``
in the body frame. Constructors (``from_two_vectors``, ``mean``, ``align_vectors``)
return unit quaternions with ``w >= 0``; operations on given quaternions keep signs.
"""

from __future__ import annotations

import functools
import operator
from typing import TYPE_CHECKING, Any, Literal, Sequence, Union, overload

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from . import _core
from ._dispatch import as_array, call, chosen_first, holds_dask, raw_first, variants
from ._sequence import apart_from_out, steps_like, weights_like
from ._tracks import increasing_times
from .algebra import _float_dtype, _leading_shape

if TYPE_CHECKING:
    from numpy.typing import NDArray
    from typing_extensions import Unpack

    from ._typing import FloatArray, FloatT, KeepDtype, KeepDtypeNoAxis, UFuncKeywords, UFuncKeywordsNoAxis

__all__ = [
    "integrate",
    "angular_velocity",
    "integrate_path",
    "from_two_vectors",
    "arcball",
    "arcball_point",
    "swing_twist",
    "mean",
    "align_vectors",
    "random",
    "make_continuous",
    "angular_velocity_of_track",
]

Frame = Literal["world", "body"]


_INTEGRATE = variants("integrate", "frame", {"world": _core.integrate, "body": _core.integrate_body})
_ANGULAR_VELOCITY = variants(
    "angular_velocity", "frame", {"world": _core.angular_velocity, "body": _core.angular_velocity_body}
)
_INTEGRATE_PATH = variants("integrate_path", "frame", {"world": _core.integrate_path, "body": _core.integrate_path_body})
_ANGULAR_VELOCITY_OF_TRACK = variants(
    "angular_velocity_of_track",
    "frame",
    {"world": _core.angular_velocity_of_track, "body": _core.angular_velocity_of_track_body},
)


@overload
def integrate(
    q: NDArray[FloatT],
    omega: NDArray[FloatT],
    dt: NDArray[FloatT] | float,
    *,
    frame: Frame = ...,
    **kwargs: Unpack[KeepDtype],
) -> NDArray[FloatT]: ...
@overload
def integrate(
    q: ArrayLike, omega: ArrayLike, dt: ArrayLike, *, frame: Frame = ..., **kwargs: Unpack[UFuncKeywords]
) -> FloatArray: ...
@chosen_first(_INTEGRATE)
def integrate(
    q: ArrayLike, omega: ArrayLike, dt: ArrayLike, *, frame: Frame = "world", **kwargs: Unpack[UFuncKeywords]
) -> FloatArray:
    """One exact step of ``2 dq = ω q dt`` at constant angular velocity.

    ``exp(ω dt / 2) ⊗ q`` for ``ω`` in the world frame, ``q ⊗ exp(ω dt / 2)`` in the
    body frame: the rotation by ``|ω| dt`` about ``ω`` applied after (world) or
    before (body) ``q``. Exact for any step length; ``|q|`` is kept as it is.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Orientations ``[x, y, z, w]``.
    omega : array_like, shape (..., 3)
        Angular velocities (radians per unit time).
    dt : array_like, shape (...)
        Step lengths.
    frame : {"world", "body"}
        The frame ``omega`` is expressed in.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> qk.integrate(qk.identity(), [0.0, 0.0, np.pi], 0.5).round(12)  # a quarter turn about z
    array([0.        , 0.        , 0.70710678, 0.70710678])
    """
    return call("integrate", _INTEGRATE.pick(frame), q, omega, dt, **kwargs)


@overload
def angular_velocity(
    p: NDArray[FloatT],
    q: NDArray[FloatT],
    dt: NDArray[FloatT] | float,
    *,
    frame: Frame = ...,
    **kwargs: Unpack[KeepDtype],
) -> NDArray[FloatT]: ...
@overload
def angular_velocity(
    p: ArrayLike, q: ArrayLike, dt: ArrayLike, *, frame: Frame = ..., **kwargs: Unpack[UFuncKeywords]
) -> FloatArray: ...
@chosen_first(_ANGULAR_VELOCITY)
def angular_velocity(
    p: ArrayLike, q: ArrayLike, dt: ArrayLike, *, frame: Frame = "world", **kwargs: Unpack[UFuncKeywords]
) -> FloatArray:
    """The constant angular velocity that turns ``p`` into ``q`` in time ``dt``.

    The inverse of :func:`integrate`: ``integrate(p, ω, dt, frame=frame) == ±q``,
    with ``ω = 2 log(q ⊗ p⁻¹) / dt`` (world) or ``2 log(p⁻¹ ⊗ q) / dt`` (body) on the
    shorter arc, so ``|ω| dt <= π``. ``p`` and ``q`` act as rotations (any norm).

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Orientations before and after.
    dt : array_like, shape (...)
        Time between them.
    frame : {"world", "body"}
        The frame to express ``ω`` in.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = qk.from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)
    >>> qk.angular_velocity(qk.identity(), q, 0.5).round(12)
    array([0.        , 0.        , 3.14159265])
    """
    return call("angular_velocity", _ANGULAR_VELOCITY.pick(frame), p, q, dt, **kwargs)


@overload
def integrate_path(
    q0: NDArray[FloatT],
    omega: NDArray[FloatT],
    dt: NDArray[FloatT] | float,
    *,
    frame: Frame = ...,
    **kwargs: Unpack[KeepDtype],
) -> NDArray[FloatT]: ...
@overload
def integrate_path(
    q0: ArrayLike, omega: ArrayLike, dt: ArrayLike, *, frame: Frame = ..., **kwargs: Unpack[UFuncKeywords]
) -> FloatArray: ...
def integrate_path(
    q0: ArrayLike, omega: ArrayLike, dt: ArrayLike, *, frame: Frame = "world", **kwargs: Unpack[UFuncKeywords]
) -> FloatArray:
    """The states after each of ``n`` exact steps of :func:`integrate` from ``q0``.

    ``states[..., i, :] = integrate(states[..., i - 1, :], omega[..., i, :], dt[..., i])``
    with ``states[..., -1, :]`` standing for ``q0``: a sequential recurrence along
    ``n``, computed in one call and vectorised over the leading dimensions.

    Parameters
    ----------
    q0 : array_like, shape (..., 4)
        Initial orientations.
    omega : array_like, shape (..., n, 3)
        Angular velocity during each step.
    dt : array_like, shape (..., n) or scalar
        Step lengths; a scalar is used for every step.
    frame : {"world", "body"}
        The frame ``omega`` is expressed in.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., n, 4)
        The ``n`` states (not including ``q0``); ``n = 0`` gives an empty result.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> spin = np.tile([0.0, 0.0, np.pi / 2], (4, 1))  # a quarter turn per second about z
    >>> qk.integrate_path(qk.identity(), spin, 1.0).round(6)  # signs stay continuous
    array([[ 0.      ,  0.      ,  0.707107,  0.707107],
           [ 0.      ,  0.      ,  1.      ,  0.      ],
           [ 0.      ,  0.      ,  0.707107, -0.707107],
           [ 0.      ,  0.      ,  0.      , -1.      ]])
    """
    ufunc = _INTEGRATE_PATH.pick(frame)
    args = apart_from_out((q0, omega, steps_like("integrate_path", dt, omega, (q0, omega), kwargs)), kwargs)
    return call("integrate_path", ufunc, *args, **kwargs)


@overload
def from_two_vectors(u: NDArray[FloatT], v: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def from_two_vectors(u: ArrayLike, v: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.from_two_vectors)
def from_two_vectors(u: ArrayLike, v: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """The shortest-arc rotation turning ``u``'s direction into ``v``'s.

    The turn by the angle between them about ``u × v``: ``[a × h, a · h]`` for the
    unit directions ``a`` of ``u`` and ``h`` of the bisector; within about
    ``sqrt(eps)`` of antiparallel, from ``a × b`` made orthogonal to ``a`` instead of
    the bisector (whose direction is there mostly rounding), so the rotation turns
    ``a`` onto ``b`` to rounding however close to antiparallel. Any lengths;
    antiparallel vectors turn half a turn about a perpendicular axis; a zero vector
    gives the identity.

    Parameters
    ----------
    u, v : array_like, shape (..., 3)
        From and to directions.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions with ``w >= 0``.

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.from_two_vectors([2.0, 0, 0], [0, 3.0, 0]).round(12)  # a quarter turn about z
    array([0.        , 0.        , 0.70710678, 0.70710678])
    >>> qk.rotate(qk.from_two_vectors([1.0, 0, 0], [-1.0, 0, 0]), [1.0, 0, 0]).round(12)
    array([-1.,  0.,  0.])
    >>> v = [-1.0, 1e-15, 0]  # 1e-15 rad from opposite
    >>> qk.rotate(qk.from_two_vectors([1.0, 0, 0], v), [1.0, 0, 0])
    array([-1.e+00,  1.e-15,  0.e+00])
    """
    return call("from_two_vectors", _core.from_two_vectors, u, v, **kwargs)


@overload
def arcball(u1: NDArray[FloatT], u2: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def arcball(u1: ArrayLike, u2: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.arcball)
def arcball(u1: ArrayLike, u2: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """The arcball rotation ``q = u2 u1⁻¹ = [u1 × u2, u1 · u2]`` of the reference text.

    On the unit directions of ``u1`` and ``u2``: the turn about ``u1 × u2`` by *twice*
    the arc from ``u1`` to ``u2`` (Shoemake's Arcball: a drag across the ball turns
    the object a full turn). Unit by construction; ``w < 0`` past a quarter circle.
    For the rotation by the arc itself use :func:`from_two_vectors`. A zero vector
    gives the identity.

    Parameters
    ----------
    u1, u2 : array_like, shape (..., 3)
        Points on the ball, typically from :func:`arcball_point`.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.arcball([0.0, 0, 1], [1.0, 0, 0])  # a quarter arc: a half turn about y
    array([0., 1., 0., 0.])
    """
    return call("arcball", _core.arcball, u1, u2, **kwargs)


@overload
def arcball_point(xy: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def arcball_point(xy: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.arcball_point)
def arcball_point(xy: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Shoemake's map of a point of the unit disk to the unit sphere.

    ``(x, y, sqrt(1 − x² − y²))``: the front hemisphere seen from +z. Points
    outside the disk go to the rim, ``(x, y, 0) / sqrt(x² + y²)``.

    Parameters
    ----------
    xy : array_like, shape (..., 2)
        Points in ball coordinates (the ball's centre at 0, its radius 1).
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 3)
        Unit vectors.

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.arcball_point([[0.0, 0.0], [0.6, 0.0], [0.0, 2.0]])
    array([[0. , 0. , 1. ],
           [0.6, 0. , 0.8],
           [0. , 1. , 0. ]])
    """
    return call("arcball_point", _core.arcball_point, xy, **kwargs)


@overload
def swing_twist(
    q: NDArray[FloatT], axis: NDArray[FloatT], **kwargs: Unpack[KeepDtypeNoAxis]
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def swing_twist(
    q: ArrayLike, axis: ArrayLike, **kwargs: Unpack[UFuncKeywordsNoAxis]
) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.swing_twist)
def swing_twist(
    q: ArrayLike, axis: ArrayLike, **kwargs: Unpack[UFuncKeywordsNoAxis]
) -> tuple[FloatArray, FloatArray]:
    """Decompose ``q = swing ⊗ twist``, the twist about ``axis``, the swing perpendicular to it.

    The constrained-joint case of the reference text: a wheel on an axle keeps only
    the twist. With ``q = [v, w]`` normalized and ``n`` the unit axis,
    ``twist = [(v·n) n, w]`` normalized and ``swing = q ⊗ twist⁻¹``, so ``swing``
    has ``w >= 0`` and ``twist`` keeps ``q``'s sign. A zero ``axis`` is ``n = 0``:
    ``twist = [0, 0, 0, ±1]`` with the sign of ``q``'s ``w`` (``+1`` for
    ``w = +0``), and ``swing = ±q / |q|`` with ``w >= 0``. A half turn about an axis
    perpendicular to a non-zero ``axis`` has no twist: ``twist`` is the identity and
    ``swing = q / |q|``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations, any non-zero norm.
    axis : array_like, shape (..., 3)
        Twist axes, any non-zero length.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    swing : ndarray, shape (..., 4)
    twist : ndarray, shape (..., 4)
        Unit quaternions with ``multiply(swing, twist) == q / |q|``.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = qk.multiply(qk.from_rotvec([0.5, 0, 0]), qk.from_rotvec([0, 0, 0.25]))
    >>> swing, twist = qk.swing_twist(q, [0.0, 0.0, 1.0])
    >>> bool(np.allclose(swing, qk.from_rotvec([0.5, 0, 0])))
    True
    >>> qk.to_rotvec(twist).round(12)
    array([0.  , 0.  , 0.25])
    """
    return call("swing_twist", _core.swing_twist, q, axis, **kwargs)


@overload
def mean(q: NDArray[FloatT], weights: NDArray[FloatT] | None = ..., **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def mean(q: ArrayLike, weights: ArrayLike | None = ..., **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
def mean(q: ArrayLike, weights: ArrayLike | None = None, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """The chordal L2 mean of ``n`` rotations (Markley, Cheng, Crassidis & Oshman 2007).

    The unit eigenvector of the largest eigenvalue of ``Σ wᵢ q̂ᵢ q̂ᵢᵀ`` over the
    normalized ``qᵢ``: the rotation minimizing the weighted sum of squared Frobenius
    distances between rotation matrices. Blind to the sign of each ``qᵢ``. Sums and
    the eigen-solve are in float64 for either dtype. The result depends only on the
    directions of the ``qᵢ`` and the ratios of the weights, over the whole float
    range of either (the weights are scaled by a power of two, exactly).

    Parameters
    ----------
    q : array_like, shape (..., n, 4)
        Rotations, any non-zero norms and signs.
    weights : array_like, shape (..., n), optional
        Non-negative weights; all 1 when omitted.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions with ``w >= 0``; NaN for ``n = 0`` or all weights zero.

    Raises
    ------
    ValueError
        If a weight is negative.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = qk.from_rotvec([[0.0, 0, 0.1], [0, 0, 0.3]])
    >>> qk.to_rotvec(qk.mean(q * [[1.0], [-1.0]])).round(12)  # signs do not matter
    array([0. , 0. , 0.2])
    """
    args = apart_from_out((q, weights_like("mean", weights, q, 2, kwargs)), kwargs)
    return call("mean", _core.mean, *args, **kwargs)


@overload
def align_vectors(
    a: NDArray[FloatT],
    b: NDArray[FloatT],
    weights: NDArray[FloatT] | None = ...,
    *,
    return_sensitivity: Literal[False] = ...,
    **kwargs: Unpack[KeepDtype],
) -> NDArray[FloatT]: ...
@overload
def align_vectors(
    a: ArrayLike,
    b: ArrayLike,
    weights: ArrayLike | None = ...,
    *,
    return_sensitivity: Literal[False] = ...,
    **kwargs: Unpack[UFuncKeywords],
) -> FloatArray: ...
@overload
def align_vectors(
    a: NDArray[FloatT],
    b: NDArray[FloatT],
    weights: NDArray[FloatT] | None = ...,
    *,
    return_sensitivity: Literal[True],
    **kwargs: Unpack[KeepDtype],
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def align_vectors(
    a: ArrayLike,
    b: ArrayLike,
    weights: ArrayLike | None = ...,
    *,
    return_sensitivity: Literal[True],
    **kwargs: Unpack[UFuncKeywords],
) -> tuple[FloatArray, FloatArray]: ...
def align_vectors(
    a: ArrayLike,
    b: ArrayLike,
    weights: ArrayLike | None = None,
    *,
    return_sensitivity: bool = False,
    **kwargs: Unpack[UFuncKeywords],
) -> FloatArray | tuple[FloatArray, FloatArray]:
    """The rotation that best turns the vectors ``b`` onto ``a`` (Wahba's problem).

    ``q`` minimizing ``Σ wᵢ |aᵢ − rotate(q, bᵢ)|²``; as SciPy's
    ``Rotation.align_vectors(a, b)``. Davenport's q-method gives the optimum up to
    rounding relative to the largest weight; Newton steps on the rotation, whose
    gradient is formed from the small residuals ``âᵢ − R b̂ᵢ``, then bring it to
    ~1e-15 rad even when the weights span ten orders of magnitude (where an SVD of
    the attitude profile matrix alone loses up to 1e-4 rad). One pair gives
    :func:`from_two_vectors` ``(b, a)``; if all pairs are parallel any of the equally
    good rotations is returned. The result depends only on the vectors' directions
    and relative lengths and the ratios of the weights, over the whole float range
    (``a``, ``b`` and the weights are each scaled by a power of two, exactly).

    One infinite weight makes its pair a constraint, as in SciPy: the shortest arc
    turning that ``b`` onto that ``a`` exactly, then the turn about that ``a`` that
    best aligns the other pairs (Σ of their weighted losses, in closed form).

    Parameters
    ----------
    a : array_like, shape (..., n, 3)
        Target vectors.
    b : array_like, shape (..., n, 3)
        Vectors to turn onto ``a``.
    weights : array_like, shape (..., n), optional
        Non-negative weights, at most one of them infinite; all 1 when omitted.
    return_sensitivity : bool
        Also return the sensitivity matrix, as SciPy's ``return_sensitivity=True``:
        ``mean(w) H⁻¹`` with ``H = Σ wᵢ ((aᵢ · R bᵢ) I − sym(aᵢ (R bᵢ)ᵀ))`` at the
        optimum (Markley & Crassidis 2014, §5.5), the covariance of the attitude error
        as a rotation vector of the frame of ``a`` up to the measurements' variance
        (``U diag(1/(s₂+s₃), 1/(s₃+s₁), 1/(s₁+s₂)) Uᵀ mean(w)`` in the singular values
        of ``Σ w a bᵀ``). All +inf where ``H`` is singular (all pairs parallel), NaN
        where the rotation is.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays with ``return_sensitivity``,
        ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
        Unit quaternions with ``w >= 0``; NaN for ``n = 0`` or all weights zero.
    sensitivity : ndarray, shape (..., 3, 3)
        With ``return_sensitivity=True`` only; NaN for ``n = 0``.

    Raises
    ------
    ValueError
        If a weight is negative, more than one weight of a set is infinite, the pair
        of the infinite weight has a zero vector, or ``return_sensitivity`` is asked
        with an infinite weight or a single pair (where it has no meaning).

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = qk.from_rotvec([0.1, 0.2, 0.3])
    >>> b = np.eye(3)
    >>> qk.align_vectors(qk.rotate(q, b), b).round(12) == q.round(12)
    array([ True,  True,  True,  True])
    >>> _, sensitivity = qk.align_vectors(b, b, return_sensitivity=True)
    >>> sensitivity.round(12)  # mean(w) = 1, H = 2 I
    array([[0.5, 0. , 0. ],
           [0. , 0.5, 0. ],
           [0. , 0. , 0.5]])
    >>> qk.align_vectors([[0.0, 1, 0], [0, 0, 1]], [[1.0, 0, 0], [0, 1, 0]], [np.inf, 1]).round(12)
    array([0.5, 0.5, 0.5, 0.5])
    """
    w = weights_like("align_vectors", weights, a, 2, kwargs)
    _check_constraints(a, b, w, return_sensitivity, kwargs)
    args = apart_from_out((a, b, w), kwargs)
    if return_sensitivity:
        return call("align_vectors", _core.align_vectors_sensitivity, *args, **kwargs)
    return call("align_vectors", _core.align_vectors, *args, **kwargs)


def _check_constraints(a: Any, b: Any, weights: Any, sensitivity: bool, kwargs: Any) -> None:
    """align_vectors's checks on the infinite weights and on ``return_sensitivity``, as
    SciPy's: numpy weights with at most one infinite weight per set, whose pair has
    non-zero vectors; no sensitivity with an infinite weight or a single pair. A dask
    argument, or ``axes=``, leaves them to the kernel (NaN results)."""
    if sensitivity and "axes" not in kwargs and not holds_dask(a, b):
        n = np.shape(a)[-2] if np.ndim(a) >= 2 else None
        if n == 1:
            raise ValueError(
                "align_vectors: `return_sensitivity` needs at least 2 pairs (one pair leaves the turn about it "
                "undetermined), got n = 1"
            )
    if holds_dask(weights, a, b) or "axes" in kwargs:
        return
    w = np.asarray(weights)
    if w.dtype.kind != "f" or np.ndim(w) == 0:
        return
    infinite = np.isposinf(w)
    if not infinite.any():
        return
    count = int(infinite.sum(axis=-1).max())
    if count > 1:
        raise ValueError(
            f"align_vectors: `weights` must have at most one infinite weight per set of pairs, got {count}"
        )
    if sensitivity:
        raise ValueError(
            "align_vectors: `return_sensitivity` must be False with an infinite weight (the sensitivity of a "
            "constrained pair has no meaning)"
        )
    for name, v in (("a", a), ("b", b)):
        v = np.asarray(v)
        if v.ndim >= 2 and v.dtype.kind in "fiub":
            zero = ~np.any(v != 0, axis=-1)
            if np.any(infinite & zero):
                raise ValueError(f"align_vectors: `{name}` must be non-zero in the pair with the infinite weight")


@overload
def random(
    size: Union[int, Sequence[int], None] = ...,
    *,
    rng: Union[int, np.random.Generator, np.random.SeedSequence, None] = ...,
) -> NDArray[np.float64]: ...
@overload
def random(
    size: Union[int, Sequence[int], None] = ...,
    *,
    rng: Union[int, np.random.Generator, np.random.SeedSequence, None] = ...,
    dtype: type[FloatT] | np.dtype[FloatT],
) -> NDArray[FloatT]: ...
@overload
def random(
    size: Union[int, Sequence[int], None] = ...,
    *,
    rng: Union[int, np.random.Generator, np.random.SeedSequence, None] = ...,
    dtype: DTypeLike = ...,
) -> FloatArray: ...
def random(
    size: Union[int, Sequence[int], None] = None,
    *,
    rng: Union[int, np.random.Generator, np.random.SeedSequence, None] = None,
    dtype: DTypeLike = np.float64,
) -> FloatArray:
    """Uniformly distributed random rotations (Shoemake, Graphics Gems III).

    From three uniforms ``u0, u1, u2`` in [0, 1): with ``r1 = sqrt(1 − u0)``,
    ``r2 = sqrt(u0)``, ``θ1 = 2π u1``, ``θ2 = 2π u2``,
    ``q = [r1 sin θ1, r1 cos θ1, r2 sin θ2, r2 cos θ2]``, uniform on the unit sphere
    in 4-D and so over rotations. Either sign of ``w`` occurs.

    Parameters
    ----------
    size : int or tuple of ints, optional
        Leading shape; one quaternion, shape (4,), when omitted.
    rng : int, numpy.random.Generator or SeedSequence, optional
        A seed or generator (:func:`numpy.random.default_rng` is applied to it), for
        reproducible draws; fresh entropy when omitted.
    dtype : {numpy.float64, numpy.float32}
        The dtype drawn in and returned.

    Returns
    -------
    ndarray, shape size + (4,)
        Unit quaternions.

    Raises
    ------
    TypeError
        If ``size`` is not an int or a sequence of ints, or ``dtype`` is not
        float32 or float64.
    ValueError
        If ``size`` has a negative length.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = qk.random(1000, rng=7)
    >>> q.shape, bool(np.allclose(qk.magnitude(q), 1.0))
    ((1000, 4), True)
    >>> bool(np.array_equal(q, qk.random(1000, rng=np.random.default_rng(7))))
    True
    """
    kind = _float_dtype("random", dtype)
    shape = () if size is None else _leading_shape("random", "size", size)
    u = np.random.default_rng(rng).random(shape + (3,), dtype=kind)
    r1, r2 = np.sqrt(1 - u[..., 0]), np.sqrt(u[..., 0])
    theta1, theta2 = kind.type(2 * np.pi) * u[..., 1], kind.type(2 * np.pi) * u[..., 2]
    return np.stack([r1 * np.sin(theta1), r1 * np.cos(theta1), r2 * np.sin(theta2), r2 * np.cos(theta2)], axis=-1)


@overload
def make_continuous(q: NDArray[FloatT], axis: int = ..., **kwargs: Unpack[KeepDtypeNoAxis]) -> NDArray[FloatT]: ...
@overload
def make_continuous(q: ArrayLike, axis: int = ..., **kwargs: Unpack[UFuncKeywordsNoAxis]) -> FloatArray: ...
@raw_first(_core.make_continuous, cores_only=True)
def make_continuous(q: ArrayLike, axis: int = 0, **kwargs: Unpack[UFuncKeywordsNoAxis]) -> FloatArray:
    """``q`` with signs flipped along ``axis`` so that neighbours have ``qᵢ₋₁ · qᵢ >= 0``.

    numpy-quaternion's ``unflip_rotors``: each quaternion is negated or not (the same
    rotation either way) so that it has a non-negative dot product with the one before
    it along ``axis``; the first keeps its sign. A track built from matrices or Euler
    angles (whose signs are arbitrary) then interpolates and differentiates without
    jumps. Sign changes are counted between the given neighbours: a zero dot product
    (rotations a half turn apart) or a NaN one (a NaN neighbour) changes nothing, so
    the quaternions after a NaN keep the sign the ones before it had. Exact: only signs
    change. ``out=q`` works in place.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions, any norm, in sequence along ``axis``.
    axis : int
        The sequence axis (negative counts from the end); not the last axis, which
        holds the components.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ...; not ``axes``).

    Returns
    -------
    ndarray, the shape of ``q``

    Raises
    ------
    ValueError
        If ``axis`` is out of range or is the last axis.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = qk.from_rotvec([[0.0, 0, 3.0], [0, 0, 3.2]])  # w >= 0: the sign jumps across the half turn
    >>> q.round(6)
    array([[ 0.      ,  0.      ,  0.997495,  0.070737],
           [-0.      , -0.      , -0.999574,  0.0292  ]])
    >>> qk.make_continuous(q).round(6)
    array([[ 0.      ,  0.      ,  0.997495,  0.070737],
           [ 0.      ,  0.      ,  0.999574, -0.0292  ]])
    """
    q = q if holds_dask(q) else as_array("make_continuous", "q", q)
    axes = _sequence_axes("make_continuous", q, axis, kwargs)
    if axes is None:
        return call("make_continuous", _core.make_continuous, q, **kwargs)
    return call("make_continuous", _core.make_continuous, q, axes=axes, **kwargs)


def _sequence_axes(function: str, q: Any, axis: Any, kwargs: Any) -> list[tuple[int, int]] | None:
    """``axes=`` placing the sequence axis ``axis`` of ``q`` (..., 4) and of the result;
    None where that is the ufunc's own (the last but one), or where ``q`` has too few
    axes for one (the ufunc's call then names the shape ``q`` must have)."""
    if "axes" in kwargs:
        raise TypeError(f"{function}: `axes` cannot be given; `axis` names the sequence axis")
    try:
        index = operator.index(axis)
    except TypeError:
        raise TypeError(f"{function}: `axis` must be an integer, got {type(axis).__name__}") from None
    shape = q.shape
    ndim = len(shape)
    if ndim < 2 and index in (0, -1, -2):
        return None
    if not -ndim <= index < ndim - 1 or index == -1:
        raise ValueError(
            f"{function}: `axis` must name an axis of `q` before its last (the components), "
            f"in [{-ndim}, {ndim - 2}] without -1, got {axis} for shape {shape}"
        )
    return None if index % ndim == ndim - 2 else [(index % ndim, -1), (index % ndim, -1)]


@overload
def angular_velocity_of_track(
    times: NDArray[FloatT], q: NDArray[FloatT], *, frame: Frame = ..., **kwargs: Unpack[KeepDtype]
) -> NDArray[FloatT]: ...
@overload
def angular_velocity_of_track(
    times: ArrayLike, q: ArrayLike, *, frame: Frame = ..., **kwargs: Unpack[UFuncKeywords]
) -> FloatArray: ...
def angular_velocity_of_track(
    times: ArrayLike, q: ArrayLike, *, frame: Frame = "world", **kwargs: Unpack[UFuncKeywords]
) -> FloatArray:
    """The angular velocity at each sample of a sampled attitude history ``q`` at ``times``.

    From the rates of the intervals, ``rₖ = angular_velocity(qₖ, qₖ₊₁, hₖ)`` with
    ``hₖ = tₖ₊₁ − tₖ`` (the shorter arc, so the signs of the ``qᵢ`` do not matter: the
    result is that of :func:`make_continuous`'s track), which are the mean rates of
    their intervals to second order. At an inner sample the two are combined with the
    weights of the second-order central difference on unequal spacing,
    ``ωᵢ = (hᵢ rᵢ₋₁ + hᵢ₋₁ rᵢ) / (hᵢ₋₁ + hᵢ)``; at the ends one-sided, the linear
    extrapolation of the two nearest interval rates. Second-order accurate everywhere,
    and exact (to rounding) for a constant rate, with any spacing. ``frame="world"``
    gives ``ω`` with ``dq/dt = ½ ω ⊗ q``, ``"body"`` with ``dq/dt = ½ q ⊗ ω``
    (:func:`angular_velocity`'s frames). Neighbouring samples must be less than a half
    turn apart (a faster turn is seen as the shorter one). Two samples give the one
    interval's rate at both.

    Parameters
    ----------
    times : array_like, shape (n,) or (..., n)
        Sample times, finite and strictly increasing along ``n``.
    q : array_like, shape (..., n, 4)
        Orientations at those times, any norm and signs.
    frame : {"world", "body"}
        The frame to express ``ω`` in.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., n, 3)
        ``n = 0`` gives an empty result.

    Raises
    ------
    ValueError
        If ``times`` is not finite and strictly increasing, or ``n = 1`` (one sample
        has no rate).

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> times = np.array([0.0, 0.1, 0.3, 0.4])
    >>> q = qk.from_rotvec(np.outer(2.0 * times, [0.0, 0.0, 1.0]))  # 2 rad/s about z
    >>> qk.angular_velocity_of_track(times, q * [[1.0], [-1.0], [1.0], [-1.0]]).round(12) + 0.0
    array([[0., 0., 2.],
           [0., 0., 2.],
           [0., 0., 2.],
           [0., 0., 2.]])
    """
    ufunc = _ANGULAR_VELOCITY_OF_TRACK.pick(frame)
    times = _sample_times("angular_velocity_of_track", ufunc, times, q, kwargs)
    return call("angular_velocity_of_track", ufunc, times, q, **kwargs)


def _sample_times(function: str, ufunc: np.ufunc, times: Any, q: Any, kwargs: Any) -> Any:
    """``times`` (..., n) checked finite and strictly increasing along ``n`` in the
    loop's precision (:func:`._tracks.increasing_times`), with ``n != 1``: at once for
    numpy, as each block is computed for dask (``n`` joined into one chunk). Other
    problems (dtype, shape) are the ufunc call's to name."""
    if holds_dask(times):
        if times.ndim == 0 or times.dtype.kind not in "fiub":
            return times
        _enough_samples(function, times.shape[-1])
        check = functools.partial(_increasing_samples, function, ufunc, q=_dtype_stand_in(q), kwargs=dict(kwargs))
        return times.rechunk({times.ndim - 1: -1}).map_blocks(check, dtype=times.dtype)
    if type(times) in (int, float):
        return times
    times = as_array(function, "times", times)
    if times.ndim == 0 or times.dtype.kind not in "fiub" or "axes" in kwargs:
        return times
    _enough_samples(function, times.shape[-1])
    return _increasing_samples(function, ufunc, times, q, dict(kwargs))


def _enough_samples(function: str, n: Any) -> None:
    if n == 1:
        raise ValueError(f"{function}: `times` must have n != 1 samples (one sample has no rate), got n = 1")


def _dtype_stand_in(q: Any) -> Any:
    """A 0-d array of ``q``'s dtype: what the loop's resolution needs of it."""
    dtype = getattr(q, "dtype", None)
    return np.zeros((), dtype) if dtype is not None else np.asarray(q).dtype.type(0)


def _increasing_samples(function: str, ufunc: np.ufunc, times: Any, q: Any, kwargs: Any) -> Any:
    increasing_times(function, ufunc, times, (times, q), kwargs)
    return times
