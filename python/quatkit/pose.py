"""Poses (rigid transforms): a rotation followed by a translation.

A pose is a pair ``(q, t)``, ``q`` of shape (..., 4) ``[x, y, z, w]`` and ``t`` of
shape (..., 3), acting on points as ``x' = rotate(q, x) + t`` (:func:`~quatkit.transform`):
the homogeneous matrix ``[R t; 0 1]``, SciPy's ``RigidTransform.from_components(t, r)``.
Any non-zero ``q`` acts as ``q / |q|`` and zero as the identity. Functions that return
a pose return the tuple ``(q, t)``; the constructors (``pose_from_matrix``,
``from_dual_quaternion``) give ``w >= 0``, the operations (``compose_poses``,
``invert_pose``) keep the sign as ``multiply`` and ``conjugate`` do. A dual quaternion
is (..., 8): the real part ``[x, y, z, w]``, then the dual part ``½ [t, 0] ⊗ q``
(SciPy's ``as_dual_quat()`` layout). A NaN anywhere in a pose makes the whole result NaN.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any, Literal, Mapping, cast, overload

import numpy as np
from numpy.typing import ArrayLike

from . import _core
from ._dispatch import as_array, call, holds_dask, raw_first, variants
from ._sequence import apart_from_out, weights_like
from ._tracks import consistent_hemispheres, increasing_times, track_arrays, track_lazily

if TYPE_CHECKING:
    from numpy.typing import NDArray
    from typing_extensions import Unpack

    from ._typing import (
        FloatArray,
        FloatT,
        IndexArrayLike,
        KeepDtype,
        KeepDtypeNoAxis,
        UFuncKeywords,
        UFuncKeywordsNoAxis,
    )

__all__ = [
    "compose_poses",
    "invert_pose",
    "inverse_transform",
    "pose_to_matrix",
    "pose_from_matrix",
    "to_dual_quaternion",
    "from_dual_quaternion",
    "normalize_dual_quaternion",
    "pose_exp",
    "pose_log",
    "pose_power",
    "sclerp",
    "interpolate_poses",
    "skin",
    "mean_pose",
]


@overload
def compose_poses(
    q1: NDArray[FloatT], t1: NDArray[FloatT], q2: NDArray[FloatT], t2: NDArray[FloatT], **kwargs: Unpack[KeepDtype]
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def compose_poses(
    q1: ArrayLike, t1: ArrayLike, q2: ArrayLike, t2: ArrayLike, **kwargs: Unpack[UFuncKeywords]
) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.compose_poses)
def compose_poses(
    q1: ArrayLike, t1: ArrayLike, q2: ArrayLike, t2: ArrayLike, **kwargs: Unpack[UFuncKeywords]
) -> tuple[FloatArray, FloatArray]:
    """The pose that applies pose 2 first, then pose 1: ``(q1 ⊗ q2, rotate(q1, t2) + t1)``.

    The order of :func:`~quatkit.multiply` (whose bits the rotation is), and of SciPy's
    ``RigidTransform`` product ``tf1 * tf2``: ``transform(q, t, x)`` of the result is
    ``transform(q1, t1, transform(q2, t2, x))``. ``q`` is the product as it comes, of norm
    ``|q1| |q2|``, with no sign rule.

    Parameters
    ----------
    q1, t1 : array_like, shapes (..., 4) and (..., 3)
        The pose applied second.
    q2, t2 : array_like, shapes (..., 4) and (..., 3)
        The pose applied first; leading axes of all four broadcast.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
    t : ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> quarter_turn_z = [0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]
    >>> q, t = qk.compose_poses(quarter_turn_z, [1.0, 0, 0], [0.0, 0, 0, 1], [1.0, 0, 0])
    >>> q, t.round(12)
    (array([0.        , 0.        , 0.70710678, 0.70710678]), array([1., 1., 0.]))
    >>> x = [0.0, 0.0, 1.0]
    >>> twice = qk.transform(quarter_turn_z, [1.0, 0, 0], qk.transform([0.0, 0, 0, 1], [1.0, 0, 0], x))
    >>> bool(np.allclose(qk.transform(q, t, x), twice))
    True
    """
    return call("compose_poses", _core.compose_poses, q1, t1, q2, t2, **kwargs)


@overload
def invert_pose(
    q: NDArray[FloatT], t: NDArray[FloatT], **kwargs: Unpack[KeepDtype]
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def invert_pose(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.invert_pose)
def invert_pose(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]:
    """The inverse poses ``(q⁻¹, −rotate(q⁻¹, t))``, with ``q⁻¹`` of unit norm.

    ``q⁻¹ = conjugate(q / |q|)`` keeps the sign of ``q``'s ``w``; the zero quaternion
    (the identity rotation) gives ``[0, 0, 0, 1]``. The translation is ``−Rᵀ t`` with
    ``R = to_matrix(q)``. Composed with the pose in either order
    (:func:`compose_poses`) the result is the identity pose to rounding.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations ``[x, y, z, w]``, any norm.
    t : array_like, shape (..., 3)
        Translations; leading axes broadcast against those of ``q``.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
    t : ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q, t = qk.from_rotvec([0.0, 0.0, np.pi / 2]), np.array([1.0, 2.0, 3.0])
    >>> q_inverse, t_inverse = qk.invert_pose(q, t)
    >>> t_inverse.round(12)
    array([-2.,  1., -3.])
    >>> p, s = qk.compose_poses(q, t, q_inverse, t_inverse)  # the identity pose
    >>> bool(np.allclose(p, [0, 0, 0, 1]) and np.allclose(s, 0))
    True
    """
    return call("invert_pose", _core.invert_pose, q, t, **kwargs)


@overload
def inverse_transform(
    q: NDArray[FloatT], t: NDArray[FloatT], v: NDArray[FloatT], **kwargs: Unpack[KeepDtype]
) -> NDArray[FloatT]: ...
@overload
def inverse_transform(q: ArrayLike, t: ArrayLike, v: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.inverse_transform)
def inverse_transform(q: ArrayLike, t: ArrayLike, v: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Points back through poses: ``rotate(q⁻¹, v − t)`` in one pass.

    The inverse of :func:`~quatkit.transform`, and SciPy's ``apply(v, inverse=True)``,
    without forming the inverse pose: ``Rᵀ (v − t)`` with ``R = to_matrix(q)``, so
    points near the pose's origin keep the relative accuracy of ``v − t``. One pose of
    shapes (4,) and (3,) takes a whole point cloud back, converting ``q`` once.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations ``[x, y, z, w]`` (any non-zero norm; zero acts as the identity).
    t : array_like, shape (..., 3)
        Translations.
    v : array_like, shape (..., 3)
        Points; leading axes of all three arguments broadcast.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q, t = qk.from_rotvec([0.0, 0.0, np.pi / 2]), [1.0, 2.0, 3.0]
    >>> moved = qk.transform(q, t, [[1.0, 0, 0], [0, 0, 5.0]])
    >>> qk.inverse_transform(q, t, moved).round(12) + 0.0
    array([[1., 0., 0.],
           [0., 0., 5.]])
    """
    return call("inverse_transform", _core.inverse_transform, q, t, v, **kwargs)


@overload
def pose_to_matrix(q: NDArray[FloatT], t: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def pose_to_matrix(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.pose_to_matrix)
def pose_to_matrix(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Homogeneous matrices ``[R t; 0 1]`` of poses, acting on ``[x, 1]`` as columns.

    ``R = to_matrix(q)``: the rotation of ``q / |q|`` for any non-zero ``q``, the
    identity for zero. The last row is ``[0, 0, 0, 1]`` whatever the pose (NaN
    included), so :func:`pose_from_matrix` takes back every matrix made here.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations ``[x, y, z, w]``.
    t : array_like, shape (..., 3)
        Translations; leading axes broadcast against those of ``q``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4, 4)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.pose_to_matrix([0.0, 0.0, 1.0, 1.0], [1.0, 2.0, 3.0])  # a quarter turn about z, not normalized
    array([[ 0., -1.,  0.,  1.],
           [ 1.,  0.,  0.,  2.],
           [ 0.,  0.,  1.,  3.],
           [ 0.,  0.,  0.,  1.]])
    """
    return call("pose_to_matrix", _core.pose_to_matrix, q, t, **kwargs)


@overload
def pose_from_matrix(m: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def pose_from_matrix(m: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.pose_from_matrix, homogeneous=True)
def pose_from_matrix(m: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]:
    """Poses ``(q, t)`` of homogeneous matrices ``[R t; 0 1]``, ``q`` unit with ``w >= 0``.

    ``q`` is :func:`~quatkit.from_matrix` of the 3 x 3 block: exact for a rotation
    block, and the nearest rotation (in the Frobenius norm) for any block with a
    positive determinant, as SciPy's ``RigidTransform.from_matrix`` orthogonalizes it.
    ``t`` is the last column. A block of determinant ``<= 0`` or with a NaN gives a NaN
    pose (the former with numpy's "invalid value" warning). The last row must be exactly ``[0, 0, 0, 1]``, as SciPy requires: any
    other (NaN included) raises ``ValueError`` naming the first matrix that has one
    and its last row, before anything is computed (for a dask array, as each chunk is
    computed: the first such matrix of the chunk, by its index in the whole array).

    Parameters
    ----------
    m : array_like, shape (..., 4, 4)
        Homogeneous matrices acting on ``[x, 1]`` as columns.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
    t : ndarray, shape (..., 3)

    Raises
    ------
    ValueError
        If a last row is not exactly ``[0, 0, 0, 1]``, or ``m`` is not (..., 4, 4).

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q, t = qk.pose_from_matrix(qk.pose_to_matrix([0.0, 0.0, 1.0, 1.0], [1.0, 2.0, 3.0]))
    >>> q, t
    (array([0.        , 0.        , 0.70710678, 0.70710678]), array([1., 2., 3.]))
    >>> m = np.tile(np.eye(4), (2, 3, 1, 1))
    >>> m[1, 2, 3] = [0.0, 0.0, 0.5, 1.0]
    >>> qk.pose_from_matrix(m)
    Traceback (most recent call last):
    ...
    ValueError: pose_from_matrix: the last row of `m` must be exactly [0, 0, 0, 1],
    got [0.0, 0.0, 0.5, 1.0] in the matrix at index (1, 2)
    """
    return call("pose_from_matrix", _core.pose_from_matrix, _homogeneous("pose_from_matrix", m, kwargs), **kwargs)


@overload
def to_dual_quaternion(q: NDArray[FloatT], t: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def to_dual_quaternion(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.to_dual_quaternion)
def to_dual_quaternion(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Unit dual quaternions ``[q̂ | ½ [t, 0] ⊗ q̂]`` of poses, ``q̂ = q / |q|``.

    The layout of SciPy's ``as_dual_quat()``: the real part ``[x, y, z, w]``, then the
    dual part ``[x, y, z, w]``. ``t`` is the pose's translation whatever ``|q|`` (the
    pose acts as ``q̂`` does), so the result always has a unit real part and a dual
    part orthogonal to it; ``q``'s sign is kept (``-q`` gives ``-dq``, the same pose),
    and the zero quaternion gives the real part ``[0, 0, 0, 1]``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations ``[x, y, z, w]``, any norm.
    t : array_like, shape (..., 3)
        Translations; leading axes broadcast against those of ``q``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 8)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.to_dual_quaternion([0.0, 0.0, 0.0, 2.0], [2.0, 4.0, 6.0])  # a translation alone
    array([0., 0., 0., 1., 1., 2., 3., 0.])
    >>> qk.to_dual_quaternion([0.0, 0.0, 1.0, 0.0], [2.0, 0.0, 0.0])  # a half turn about z, then x += 2
    array([ 0.,  0.,  1.,  0.,  0., -1.,  0.,  0.])
    """
    return call("to_dual_quaternion", _core.to_dual_quaternion, q, t, **kwargs)


@overload
def from_dual_quaternion(
    dq: NDArray[FloatT], **kwargs: Unpack[KeepDtype]
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def from_dual_quaternion(dq: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.from_dual_quaternion)
def from_dual_quaternion(dq: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]:
    """Poses ``(q, t)`` of dual quaternions ``[a | b]``, ``q`` unit with ``w >= 0``.

    Any non-zero real part ``a`` is accepted and read as SciPy's
    ``RigidTransform.from_dual_quat`` reads it, normalized as by
    :func:`normalize_dual_quaternion`: ``q = ±a / |a|`` and ``t = 2 vec(b ⊗ a*) / |a|²``
    (the part of ``b`` along ``a``, which the normalization removes, does not change
    ``t``, so it is computed from ``[a | b]`` as given). A zero real part gives the
    identity rotation and ``t = 2 vec(b)``.

    Parameters
    ----------
    dq : array_like, shape (..., 8)
        Dual quaternions: real part ``[x, y, z, w]``, then dual part ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
    t : ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> dq = qk.to_dual_quaternion(qk.from_rotvec([0.0, 0.0, 0.5]), [1.0, 2.0, 3.0])
    >>> q, t = qk.from_dual_quaternion(-3.0 * dq)  # any non-zero scale, either sign
    >>> qk.to_rotvec(q).round(12), t.round(12)
    (array([0. , 0. , 0.5]), array([1., 2., 3.]))
    """
    return call("from_dual_quaternion", _core.from_dual_quaternion, dq, **kwargs)


@overload
def normalize_dual_quaternion(dq: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def normalize_dual_quaternion(dq: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.normalize_dual_quaternion)
def normalize_dual_quaternion(dq: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Unit dual quaternions: ``[a | b] / |a|`` with the dual part made orthogonal to the real one.

    SciPy's normalization: ``r = a / |a|`` (the bits of :func:`~quatkit.normalize`) and
    ``d = b / |a| − (r · b / |a|) r``, so that the dual norm is ``1 + 0ε``. The sign is
    kept; a zero real part becomes ``[0, 0, 0, 1]``. The pose it stands for
    (:func:`from_dual_quaternion`) does not change.

    Parameters
    ----------
    dq : array_like, shape (..., 8)
        Dual quaternions: real part ``[x, y, z, w]``, then dual part ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 8)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.normalize_dual_quaternion([0.0, 0.0, 0.0, 2.0, 1.0, 2.0, 3.0, 4.0])
    array([0. , 0. , 0. , 1. , 0.5, 1. , 1.5, 0. ])
    """
    return call("normalize_dual_quaternion", _core.normalize_dual_quaternion, dq, **kwargs)



@overload
def pose_exp(xi: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def pose_exp(xi: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.pose_exp)
def pose_exp(xi: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]:
    """Poses ``(q, t)`` of exponential coordinates ``xi = [ω, ρ]``, ``q`` unit with ``w >= 0``.

    The SE(3) exponential, SciPy's ``RigidTransform.from_exp_coords``: ``q`` is
    :func:`~quatkit.from_rotvec` of the rotation vector ``ω`` and
    ``t = V(ω) ρ``, ``V = I + (1 − cos θ)/θ² W + (θ − sin θ)/θ³ W²`` with ``θ = |ω|``
    and ``W x = ω × x``: the pose reached by moving along the screw of ``ξ`` for unit
    time. Accurate at every ``θ`` (series near zero, where ``t → ρ``); ``ω`` of any
    length is taken, beyond a half turn too.

    Parameters
    ----------
    xi : array_like, shape (..., 6)
        The rotation vector ``ω``, then the translational part ``ρ`` (not ``t``).
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
    t : ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q, t = qk.pose_exp([0.0, 0.0, np.pi, 1.0, 0.0, 2.0])  # half a turn of a screw along z
    >>> q.round(12) + 0.0, t.round(12) + 0.0
    (array([0., 0., 1., 0.]), array([0.        , 0.63661977, 2.        ]))
    """
    return call("pose_exp", _core.pose_exp, xi, **kwargs)


@overload
def pose_log(q: NDArray[FloatT], t: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def pose_log(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.pose_log)
def pose_log(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Exponential coordinates ``[ω, ρ]`` of poses: the SE(3) logarithm, ``|ω| <= π``.

    SciPy's ``RigidTransform.as_exp_coords``: ``ω`` is :func:`~quatkit.to_rotvec` of
    ``q`` (its bits; ``q`` and ``-q`` agree) and ``ρ = V(ω)⁻¹ t`` (see
    :func:`pose_exp`), ``V⁻¹ = I − ½ W + (1 − (θ/2) cot(θ/2))/θ² W²``. Accurate from
    zero rotation (series) up to and at a half turn; ``pose_exp(pose_log(q, t))`` is the
    pose and ``pose_log(pose_exp(xi))`` is ``xi`` for ``|ω| < π``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations ``[x, y, z, w]``, any norm.
    t : array_like, shape (..., 3)
        Translations; leading axes broadcast against those of ``q``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 6)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> qk.pose_log([0.0, 0.0, 0.0, 1.0], [1.0, 2.0, 3.0])  # a translation alone
    array([0., 0., 0., 1., 2., 3.])
    >>> xi = np.array([0.1, -0.2, 0.3, 1.0, 2.0, 3.0])
    >>> bool(np.allclose(qk.pose_log(*qk.pose_exp(xi)), xi, rtol=0, atol=1e-15))
    True
    """
    return call("pose_log", _core.pose_log, q, t, **kwargs)


@overload
def pose_power(
    q: NDArray[FloatT], t: NDArray[FloatT], n: NDArray[FloatT] | float, **kwargs: Unpack[KeepDtype]
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def pose_power(
    q: ArrayLike, t: ArrayLike, n: ArrayLike, **kwargs: Unpack[UFuncKeywords]
) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.pose_power, direct_only=True)
def pose_power(
    q: ArrayLike, t: ArrayLike, n: ArrayLike, **kwargs: Unpack[UFuncKeywords]
) -> tuple[FloatArray, FloatArray]:
    """Powers ``exp(n log(q, t))`` of poses: ``n`` times the motion along their screw.

    SciPy's ``RigidTransform ** n``, computed as :func:`pose_exp` of ``n`` times
    :func:`pose_log`, so ``q`` has ``w >= 0``, for all but three exact cases: ``n = 0``
    gives the identity ``([0, 0, 0, 1], [0, 0, 0])``, ``n = 1`` the pose as given (its
    ``q``, norm and sign included) and ``n = -1`` :func:`invert_pose`'s bits. A NaN in
    the pose or in ``n`` gives a NaN pose whatever ``n``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations ``[x, y, z, w]``, any norm.
    t : array_like, shape (..., 3)
        Translations.
    n : array_like, shape (...)
        Exponents, any real; leading axes of all three broadcast.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
    t : ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q, t = qk.pose_exp([0.0, 0.0, np.pi / 2, 0.0, 0.0, 1.0])  # a quarter turn, 1 up
    >>> q2, t2 = qk.pose_power(q, t, 2.0)
    >>> bool(np.allclose(q2, [0, 0, 1, 0]) and np.allclose(t2, [0, 0, 2]))
    True
    >>> [bool(np.array_equal(a, b)) for a, b in zip(qk.pose_power(q, t, -1.0), qk.invert_pose(q, t))]
    [True, True]
    """
    return call("pose_power", _core.pose_power, q, t, n, **kwargs)


@overload
def sclerp(
    q1: NDArray[FloatT],
    t1: NDArray[FloatT],
    q2: NDArray[FloatT],
    t2: NDArray[FloatT],
    s: NDArray[FloatT] | float,
    **kwargs: Unpack[KeepDtype],
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def sclerp(
    q1: ArrayLike, t1: ArrayLike, q2: ArrayLike, t2: ArrayLike, s: ArrayLike, **kwargs: Unpack[UFuncKeywords]
) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.sclerp, direct_only=True)
def sclerp(
    q1: ArrayLike, t1: ArrayLike, q2: ArrayLike, t2: ArrayLike, s: ArrayLike, **kwargs: Unpack[UFuncKeywords]
) -> tuple[FloatArray, FloatArray]:
    """Screw linear interpolation (Kavan et al. 2006) from pose 1 (``s = 0``) to pose 2 (``s = 1``).

    Constant-speed motion along the screw taking pose 1 to pose 2, on the shorter arc:
    ``compose_poses(pose1, pose_power(compose_poses(invert_pose(pose1), pose2), s))``
    with ``q1`` and ``q2`` taken as unit and ``q2`` flipped to ``q1``'s hemisphere. The
    rotation part is :func:`~quatkit.slerp`'s path, the translation follows the screw's
    helix (not a line). ``q`` is unit and stays in ``q1``'s hemisphere (no ``w >= 0``
    rule); ``s = 0`` gives ``(q1 / |q1|, t1)`` exactly. ``s`` outside [0, 1]
    extrapolates along the same screw.

    Parameters
    ----------
    q1, t1 : array_like, shapes (..., 4) and (..., 3)
        The pose at ``s = 0``.
    q2, t2 : array_like, shapes (..., 4) and (..., 3)
        The pose at ``s = 1``.
    s : array_like, shape (...)
        Interpolation parameters; leading axes of all five broadcast.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
    t : ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> half_turn_z = [0.0, 0.0, 1.0, 0.0]
    >>> q, t = qk.sclerp([0.0, 0, 0, 1], [1.0, 0, 0], half_turn_z, [-1.0, 0, 2], 0.5)
    >>> q.round(12), t.round(12) + 0.0  # a quarter turn and half the rise: the helix about z
    (array([0.        , 0.        , 0.70710678, 0.70710678]), array([0., 1., 1.]))
    """
    return call("sclerp", _core.sclerp, q1, t1, q2, t2, s, **kwargs)



_POSE_TRACKS = variants(
    "interpolate_poses", "method", {"sclerp": _core.track_sclerp, "slerp": _core.track_slerp_and_lerp}
)


@overload
def interpolate_poses(
    times: NDArray[FloatT],
    q_keys: NDArray[FloatT],
    t_keys: NDArray[FloatT],
    t: NDArray[FloatT] | float,
    *,
    method: Literal["sclerp", "slerp"] = ...,
    **kwargs: Unpack[KeepDtype],
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def interpolate_poses(
    times: ArrayLike,
    q_keys: ArrayLike,
    t_keys: ArrayLike,
    t: ArrayLike,
    *,
    method: Literal["sclerp", "slerp"] = ...,
    **kwargs: Unpack[UFuncKeywords],
) -> tuple[FloatArray, FloatArray]: ...
def interpolate_poses(
    times: ArrayLike,
    q_keys: ArrayLike,
    t_keys: ArrayLike,
    t: ArrayLike,
    *,
    method: Literal["sclerp", "slerp"] = "sclerp",
    **kwargs: Unpack[UFuncKeywords],
) -> tuple[FloatArray, FloatArray]:
    """A keyframe track of poses: the pose at times ``t`` through the keys ``(q_keys, t_keys)`` at ``times``.

    :func:`~quatkit.interpolate`'s rules, for poses: the rotation keys' hemispheres are
    made consistent once (each key negated where needed so that neighbours have
    non-negative dot products; the pose does not change), each query finds its
    segment by the same search, queries outside ``[times[0], times[-1]]`` hold the end
    keys (the unit rotation and the translation), and a NaN query gives a NaN pose.
    ``times`` are checked as the kernel sees them, in the loop's dtype. With a dask
    array among the arguments the result is a pair of dask arrays, computed per chunk
    of ``t``.

    Parameters
    ----------
    times : array_like, shape (K,)
        Finite, strictly increasing key times.
    q_keys : array_like, shape (K, 4)
        The rotations at those times, any non-zero norm and any signs.
    t_keys : array_like, shape (K, 3)
        The translations at those times.
    t : array_like, any shape
        Query times: ``±inf`` gives the end keys, NaN gives NaN (with no warning).
    method : {"sclerp", "slerp"}
        Per segment: :func:`sclerp`, the constant-speed screw motion between the keys,
        or :func:`~quatkit.slerp` of the rotations with the translation moved linearly,
        ``t1 (1 − s) + t2 s`` (the common robotics choice).
    **kwargs
        numpy ufunc keywords for the queries (``out`` is a pair of arrays, ``dtype``, ...).

    Returns
    -------
    q : ndarray, shape t.shape + (4,)
        Unit quaternions, signs continuous along the track.
    t : ndarray, shape t.shape + (3,)

    Raises
    ------
    ValueError
        If ``times`` is not finite and strictly increasing in the loop's dtype, the
        shapes do not fit, or ``method`` is not one of the two.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q_keys = qk.from_rotvec([[0.0, 0, 0], [0, 0, np.pi]])
    >>> t_keys = [[1.0, 0, 0], [-1.0, 0, 2]]
    >>> q, t = qk.interpolate_poses([0.0, 2.0], q_keys, t_keys, [1.0, 5.0])
    >>> t.round(12) + 0.0  # halfway along the helix about z, then the last key held
    array([[ 0.,  1.,  1.],
           [-1.,  0.,  2.]])
    >>> q, t = qk.interpolate_poses([0.0, 2.0], q_keys, t_keys, 1.0, method="slerp")
    >>> t
    array([0., 0., 1.])
    """
    track = _POSE_TRACKS.pick(method)
    times_array, (q_array, t_array) = track_arrays("interpolate_poses", times, {"q_keys": (q_keys, 4), "t_keys": (t_keys, 3)})
    operands = (times_array, q_array, t_array, t)
    if holds_dask(times_array, q_array, t_array):  # (a dask `t` alone goes lazy in the track's call)
        arguments = {"times": times_array, "q_keys": q_array, "t_keys": t_array, "t": t}
        function = functools.partial(interpolate_poses, method=method)
        signature = "(n),(n,4),(n,3),()->(4),(3)"
        lazy: tuple[FloatArray, FloatArray] = track_lazily(
            "interpolate_poses", function, track, signature, arguments, operands, kwargs
        )
        return lazy
    times_array = increasing_times("interpolate_poses", track, times_array, operands, kwargs)
    consistent = consistent_hemispheres(q_array)
    pose = call("interpolate_poses", track, *apart_from_out((times_array, consistent, t_array, t), kwargs), **kwargs)
    return cast("tuple[FloatArray, FloatArray]", pose)  # the track's two outputs (a ufunc picked from the table)


# ------------------------------------------------- the last row of a matrix

_LAST_ROW_VALUES = [0.0, 0.0, 0.0, 1.0]
_LAST_ROW = np.array(_LAST_ROW_VALUES)


def _homogeneous(function: str, m: Any, kwargs: Mapping[str, Any]) -> Any:
    """``m`` with each matrix's last row checked to be exactly [0, 0, 0, 1]: at once for
    numpy input, as each chunk is computed for a dask array (which stays lazy). An
    argument the ufunc call refuses anyway (a wrong shape or dtype, ``axes`` that do
    not apply) is passed on unchecked, for that call's error."""
    if holds_dask(m):
        axes = _matrix_axes(m.shape, kwargs)
        if axes is None or m.dtype.kind not in "biuf":
            return m
        whole = m.rechunk(dict.fromkeys(axes, -1))  # each chunk holds whole matrices
        return whole.map_blocks(functools.partial(_checked_chunk, function, axes), dtype=m.dtype)
    try:
        array = m if isinstance(m, np.ndarray) else np.asarray(m)
    except Exception:  # ragged or otherwise not an array: the ufunc call says so
        return m
    axes = _matrix_axes(array.shape, kwargs)
    if axes is None or array.dtype.kind not in "biuf":
        return m
    _check_last_rows(function, array, axes)
    return array


def _matrix_axes(shape: tuple[Any, ...], kwargs: Mapping[str, Any]) -> tuple[int, int] | None:
    """The axes of ``m``'s rows and columns (the last two, or ``axes[0]``), when they have
    length 4; None otherwise."""
    ndim = len(shape)
    given: Any = kwargs.get("axes")
    if given is None:  # the last two
        return (ndim - 2, ndim - 1) if ndim >= 2 and shape[-1] == shape[-2] == 4 else None
    try:
        rows, columns = (int(a) for a in given[0])
    except (TypeError, ValueError, IndexError):
        return None
    if not (-ndim <= rows < ndim and -ndim <= columns < ndim) or rows % ndim == columns % ndim:
        return None
    axes = (rows % ndim, columns % ndim)
    return axes if all(shape[a] == 4 for a in axes) else None


def _check_last_rows(
    function: str, m: np.ndarray[Any, Any], axes: tuple[int, int], offset: tuple[int, ...] = ()
) -> None:
    """Raises the ValueError naming the first matrix of ``m`` (its index among the
    matrices, plus ``offset``: a chunk's place in its array) whose last row is not
    exactly [0, 0, 0, 1]."""
    rows = (m if axes == (m.ndim - 2, m.ndim - 1) else np.moveaxis(m, axes, (-2, -1)))[..., 3, :]
    if rows.size == 4 and rows.reshape(4).tolist() == _LAST_ROW_VALUES:  # one matrix: no array operation
        return
    differ = rows != _LAST_ROW
    if not differ.any():  # one reduction over everything; the one per row only to name the matrix
        return
    bad = differ.any(axis=-1)
    index = tuple(int(i) for i in np.unravel_index(int(np.argmax(bad)), bad.shape))
    found = "[" + ", ".join(str(x) for x in rows[index]) + "]"
    where = tuple(i + o for i, o in zip(index, offset)) if offset else index
    raise ValueError(
        f"{function}: the last row of `m` must be exactly [0, 0, 0, 1], got {found} in the matrix at index {where}"
    )


def _checked_chunk(function: str, axes: tuple[int, int], chunk: Any, block_info: Any = None) -> Any:
    """A dask chunk of ``m``, checked as :func:`_check_last_rows` checks numpy input."""
    location = block_info[0]["array-location"] if block_info else None
    offset = tuple(start for k, (start, _) in enumerate(location) if k not in axes) if location else ()
    _check_last_rows(function, np.asarray(chunk), axes, offset)
    return chunk


# ------------------------------------------------------------------- skinning

_SKIN = variants("skin", "method", {"dual_quaternion": _core.skin, "linear": _core.skin_linear})


@overload
def skin(
    q: NDArray[FloatT],
    t: NDArray[FloatT],
    bones: IndexArrayLike,
    weights: NDArray[FloatT],
    points: NDArray[FloatT],
    *,
    method: Literal["dual_quaternion", "linear"] = ...,
    **kwargs: Unpack[KeepDtype],
) -> NDArray[FloatT]: ...
@overload
def skin(
    q: ArrayLike,
    t: ArrayLike,
    bones: IndexArrayLike,
    weights: ArrayLike,
    points: ArrayLike,
    *,
    method: Literal["dual_quaternion", "linear"] = ...,
    **kwargs: Unpack[UFuncKeywords],
) -> FloatArray: ...
def skin(
    q: ArrayLike,
    t: ArrayLike,
    bones: IndexArrayLike,
    weights: ArrayLike,
    points: ArrayLike,
    *,
    method: Literal["dual_quaternion", "linear"] = "dual_quaternion",
    **kwargs: Unpack[UFuncKeywords],
) -> FloatArray:
    """Mesh skinning: ``points`` moved by weighted blends of the bone poses ``(q, t)``.

    Vertex ``i`` blends the ``K`` bones ``bones[i]`` with the weights ``weights[i]``.
    ``"dual_quaternion"`` is dual-quaternion linear blending (Kavan, Collins, Žára &
    O'Sullivan 2008): the weighted sum of the bones' unit dual quaternions
    (:func:`to_dual_quaternion`), each negated where its real part lies in the other
    hemisphere from the vertex's first bone's, normalized, then applied to the point
    as a pose. It keeps the volume where bones twist apart. ``"linear"`` is linear
    blend skinning, ``Σ w_k (rotate(q_k, p) + t_k) / Σ w_k``, which collapses a joint
    twisted by half a turn to its axis (the candy wrapper). Weights need not sum to 1:
    both blends are divided by their sum, and a vertex whose weights sum to 0 is left
    where it is. Each bone is prepared (its rotation matrix or its dual quaternion)
    once per call, then the vertices are blended in one pass.

    Parameters
    ----------
    q, t : array_like, shapes (B, 4) and (B, 3)
        The bone poses, acting as ``rotate(q, x) + t``; any non-zero ``q``. One
        table of bones for every vertex.
    bones : array_like of int, shape (..., K)
        Each vertex's bone indices into the ``B`` bones, ``0 <= bones < B``.
    weights : array_like, shape (..., K)
        Each vertex's non-negative weights of those bones.
    points : array_like, shape (..., 3)
        The rest positions.
    method : {"dual_quaternion", "linear"}
        The blend.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 3)
        The skinned positions. A NaN in a bone pose makes every vertex it influences
        NaN.

    Raises
    ------
    IndexError
        If a bone index is negative or not below ``B``: the message names the first
        such entry of ``bones``.
    TypeError
        If ``bones`` is not an integer array.
    ValueError
        If a weight is negative, or ``q`` and ``t`` are not one table (B, 4), (B, 3).

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]]
    >>> t = [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    >>> qk.skin(q, t, [[0, 1], [1, 0]], [[1.0, 0.0], [0.5, 0.5]], [[1.0, 0, 0], [1.0, 0, 0]]).round(6)
    array([[1.      , 0.      , 0.      ],
           [0.707107, 0.707107, 0.5     ]])
    >>> qk.skin(q, t, [[2, 0]], [[1.0, 0.0]], [[1.0, 0, 0]])
    Traceback (most recent call last):
    ...
    IndexError: skin: `bones` must index the B = 2 bones, got bones[0, 0] = 2
    """
    ufunc = _SKIN.pick(method)
    if kwargs.get("axes") is None:
        q, t = _bone_table("skin", q, t)
    indices = _bone_indices("skin", bones, q, kwargs)
    checked = None if weights is None else weights_like("skin", weights, points, 1, kwargs)  # None: the call refuses it
    return call("skin", ufunc, *apart_from_out((q, t, indices, checked, points), kwargs), **kwargs)


def _bone_table(function: str, q: Any, t: Any) -> tuple[Any, Any]:
    """``q`` (B, 4) and ``t`` (B, 3) as arrays (dask ones as given), their shapes
    checked: one table of bones for the whole call."""
    qa = q if holds_dask(q) else as_array(function, "q", q)
    ta = t if holds_dask(t) else as_array(function, "t", t)
    if any(d != d for d in qa.shape + ta.shape) or qa.dtype.kind not in "fiub" or ta.dtype.kind not in "fiub":
        return qa, ta  # a dask shape of unknown length, or no numbers: the ufunc call says so
    if qa.ndim != 2 or qa.shape[1] != 4:
        raise ValueError(f"{function}: `q` must have shape (B, 4), got {qa.shape}")
    if ta.shape != (qa.shape[0], 3):
        raise ValueError(f"{function}: `t` must have shape (B, 3) with B = {qa.shape[0]} as in `q`, got {ta.shape}")
    return qa, ta


def _bone_count(q: Any, kwargs: Mapping[str, Any]) -> int | None:
    """B, the length of ``q``'s bone axis (the first of its core axes); None when it
    cannot be told (the ufunc call then names what is wrong)."""
    shape = np.shape(q) if not holds_dask(q) else q.shape
    axes: Any = kwargs.get("axes")
    try:
        b = int(shape[tuple(axes[0])[0]] if axes is not None else shape[-2])
    except Exception:
        return None
    return b if b == b else None  # a dask shape of unknown length is NaN


def _bone_indices(function: str, bones: Any, q: Any, kwargs: Mapping[str, Any]) -> Any:
    """``bones`` as npy_intp indices, checked to be integers (TypeError) in [0, B)
    (IndexError naming the first entry that is not): at once for numpy input, chunk by
    chunk as they are computed for a dask array (which stays lazy)."""
    count = _bone_count(q, kwargs)
    if holds_dask(bones):
        _integer_kind(function, bones.dtype)
        if count is None:
            return bones.astype(np.intp)
        checked = bones.map_blocks(functools.partial(_checked_bone_chunk, function, count), dtype=bones.dtype)
        return checked.astype(np.intp)
    array = as_array(function, "bones", bones)
    _integer_kind(function, array.dtype)
    if count is not None:
        _check_bone_range(function, array, count)
    return array.astype(np.intp, copy=False)


def _integer_kind(function: str, dtype: np.dtype[Any]) -> None:
    if dtype.kind not in "iu":
        raise TypeError(f"{function}: `bones` must be an integer array (bone indices), got {dtype}")


def _check_bone_range(function: str, bones: np.ndarray[Any, Any], count: int, offset: tuple[int, ...] = ()) -> None:
    """Raises the IndexError naming the first entry of ``bones`` (by its index, plus
    ``offset``: a chunk's place in its array) outside [0, count)."""
    if bones.size == 0 or (int(bones.min()) >= 0 and int(bones.max()) < count):
        return  # two reductions over everything; the elementwise test only to name the entry
    bad = (bones < 0) | (bones >= count)
    index = tuple(int(i) for i in np.unravel_index(int(np.argmax(bad)), bones.shape))
    where = ", ".join(str(i + o) for i, o in zip(index, offset or (0,) * len(index)))
    raise IndexError(f"{function}: `bones` must index the B = {count} bones, got bones[{where}] = {bones[index]}")


def _checked_bone_chunk(function: str, count: int, chunk: Any, block_info: Any = None) -> Any:
    """A dask chunk of ``bones``, checked as :func:`_check_bone_range` checks numpy input."""
    location = block_info[0]["array-location"] if block_info else None
    offset = tuple(start for start, _ in location) if location else ()
    _check_bone_range(function, np.asarray(chunk), count, offset)
    return chunk


# -------------------------------------------------------------- mean of poses


@overload
def mean_pose(
    q: NDArray[FloatT],
    t: NDArray[FloatT],
    weights: NDArray[FloatT] | None = ...,
    axis: int | tuple[int, ...] | None = ...,
    **kwargs: Unpack[KeepDtypeNoAxis],
) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def mean_pose(
    q: ArrayLike,
    t: ArrayLike,
    weights: ArrayLike | None = ...,
    axis: int | tuple[int, ...] | None = ...,
    **kwargs: Unpack[UFuncKeywordsNoAxis],
) -> tuple[FloatArray, FloatArray]: ...
def mean_pose(
    q: ArrayLike,
    t: ArrayLike,
    weights: ArrayLike | None = None,
    axis: int | tuple[int, ...] | None = None,
    **kwargs: Unpack[UFuncKeywordsNoAxis],
) -> tuple[FloatArray, FloatArray]:
    """The mean pose, as SciPy's ``RigidTransform.mean``.

    The chordal L2 mean of the rotations (:func:`mean`, its bits) and the weighted
    mean of the translations.

    The poses' batch shape is the broadcast of ``q.shape[:-1]``, ``t.shape[:-1]``
    and ``weights.shape``. ``axis`` picks the batch axes averaged over, as SciPy's rules
    say: all of them (None), one (an int) or several (a tuple), negative ones counted
    from the end; the others stay. The translation is ``Σ wᵢ tᵢ / Σ wᵢ``, summed in
    float64 for either dtype.

    Parameters
    ----------
    q, t : array_like, shapes (..., 4) and (..., 3)
        The poses, any non-zero ``q`` and any signs.
    weights : array_like, shape (...,), optional
        Non-negative weights over the batch shape (broadcasting); all 1 when omitted.
    axis : None, int or tuple of ints
        The batch axes to average over (all by default).
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``casting``, ...).

    Returns
    -------
    q : ndarray, shape (..., 4)
        The mean rotations, unit with ``w >= 0``.
    t : ndarray, shape (..., 3)
        The mean translations. No poses, or all weights zero, give NaN.

    Raises
    ------
    ValueError
        If a weight is negative, an axis is out of range or repeated, or the shapes do
        not broadcast.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = qk.from_rotvec([[0.0, 0.0, 0.1], [0.0, 0.0, 0.3]])
    >>> mq, mt = qk.mean_pose(q, [[0.0, 0.0, 0.0], [2.0, 4.0, 0.0]])
    >>> qk.to_rotvec(mq).round(12), mt
    (array([0. , 0. , 0.2]), array([1., 2., 0.]))
    """
    if axis is not None and _is_last_batch_axis(axis):
        qa, ta, wa = q, t, weights  # the ufunc's own sequence axis n
    else:
        qa, ta, wa = _pose_sequence("mean_pose", q, t, weights, axis)
    w = weights_like("mean_pose", wa, qa, 2, kwargs)
    args = apart_from_out((qa, ta, w), kwargs)
    return call("mean_pose", _core.mean_pose, *args, **kwargs)


def _is_last_batch_axis(axis: Any) -> bool:
    """Whether ``axis`` is -1 alone (as an int or a 1-tuple)."""
    given = axis if isinstance(axis, tuple) and len(axis) == 1 else (axis,)
    return isinstance(given[0], (int, np.integer)) and not isinstance(given[0], bool) and int(given[0]) == -1


def _pose_sequence(function: str, q: Any, t: Any, weights: Any, axis: Any) -> tuple[Any, Any, Any]:
    """``q`` (..., n, 4), ``t`` (..., n, 3) and ``weights`` (..., n) with the batch axes
    named by ``axis`` moved to the end and merged into one axis n of the poses averaged
    over (numpy or dask alike)."""
    qa = q if holds_dask(q) else as_array(function, "q", q)
    ta = t if holds_dask(t) else as_array(function, "t", t)
    if qa.ndim < 1 or ta.ndim < 1 or qa.shape[-1] != 4 or ta.shape[-1] != 3:
        return qa, ta, weights  # the ufunc call names the argument
    wa = None if weights is None else weights if holds_dask(weights) else as_array(function, "weights", weights)
    try:
        batch = tuple(np.broadcast_shapes(qa.shape[:-1], ta.shape[:-1]))
    except ValueError:
        raise ValueError(
            f"{function}: cannot broadcast `q` with shape {qa.shape} against `t` with shape {ta.shape}"
        ) from None
    if wa is not None:
        try:
            batch = tuple(np.broadcast_shapes(batch, wa.shape))
        except ValueError:
            raise ValueError(
                f"{function}: cannot broadcast `weights` with shape {wa.shape} against the poses' shape {batch}"
            ) from None
    axes = _mean_axes(function, axis, len(batch))
    kept = [a for a in range(len(batch)) if a not in axes]
    order = kept + list(axes)
    n = int(np.prod([batch[a] for a in axes], dtype=np.int64))
    lead = tuple(batch[a] for a in kept)

    def gathered(x: Any, core: tuple[int, ...]) -> Any:
        full = np.broadcast_to(x, batch + core)
        moved = np.transpose(full, order + list(range(len(batch), len(batch) + len(core))))
        return moved.reshape(lead + (n,) + core)

    return gathered(qa, (4,)), gathered(ta, (3,)), None if wa is None else gathered(wa, ())


def _mean_axes(function: str, axis: Any, ndim: int) -> tuple[int, ...]:
    """The batch axes ``axis`` names, each in [0, ndim), in increasing order."""
    if axis is None:
        return tuple(range(ndim))
    given = (axis,) if isinstance(axis, (int, np.integer)) else tuple(axis)
    axes = []
    for a in given:
        if not isinstance(a, (int, np.integer)) or not -ndim <= a < ndim:
            raise ValueError(f"{function}: `axis` must name axes of the batch shape (ndim {ndim}), got {axis!r}")
        axes.append(int(a) % ndim)
    if len(set(axes)) != len(axes):
        raise ValueError(f"{function}: `axis` must not repeat an axis, got {axis!r}")
    return tuple(sorted(axes))
