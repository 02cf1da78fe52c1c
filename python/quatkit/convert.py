"""Conversions between quaternions and matrices, axis-angle pairs, rotation vectors and
modified Rodrigues parameters.

Constructors (``from_*``) return unit quaternions with ``w >= 0`` (but
:func:`from_mrp`, which returns SciPy's quaternion of each parameter set); conversions to
other forms accept any non-zero quaternion and act as ``q / |q|``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, overload

from numpy.typing import ArrayLike

from . import _core
from ._dispatch import call, raw_first

if TYPE_CHECKING:
    from numpy.typing import NDArray
    from typing_extensions import Unpack

    from ._typing import FloatArray, FloatT, KeepDtype, KeepDtypeNoAxis, UFuncKeywords, UFuncKeywordsNoAxis

__all__ = ["to_matrix", "from_matrix", "from_axis_angle", "to_axis_angle", "from_rotvec", "to_rotvec", "from_mrp", "to_mrp"]


@overload
def to_matrix(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def to_matrix(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.to_matrix)
def to_matrix(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Rotation matrices of quaternions, acting on column vectors: ``p' = R @ p``.

    The reference text's robust conversion with ``s = 2 / N(q)``: any non-zero
    ``q`` gives the orthonormal matrix of ``q / |q|`` (no square root), the zero
    quaternion gives the identity, and huge components do not overflow.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.to_matrix([0.0, 0.0, 1.0, 1.0])  # a quarter turn about z, not normalized
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    return call("to_matrix", _core.to_matrix, q, **kwargs)


@overload
def from_matrix(m: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def from_matrix(m: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.from_matrix)
def from_matrix(m: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Unit quaternions (``w >= 0``) of the rotations nearest to matrices.

    For any ``m`` with a positive determinant (a rotation matrix, or one scaled,
    noisy or slightly sheared) the result is the rotation ``R`` minimizing the
    Frobenius norm ``‖m − R‖``, the orthogonal factor of ``m``'s polar
    decomposition: as SciPy's ``Rotation.from_matrix``. A matrix orthonormal with
    determinant +1 to within 16 ulp (every rotation matrix that conversions or a few
    products produce) takes Shoemake's method: the square root of the largest of
    ``4w², 4x², 4y², 4z²`` (read off the trace and the diagonal), so no component is
    recovered by dividing by a small number. Any other matrix takes Bar-Itzhack's
    method: the top eigenvector of a symmetric 4×4 matrix built from ``m``'s
    entries (Davenport's matrix of Wahba's problem), in float64 for either dtype.
    A determinant that is zero or negative (a reflection, a singular matrix) has no
    nearest rotation in this sense: NaN, with numpy's "invalid value" warning. A NaN
    or infinite entry gives NaN.

    Parameters
    ----------
    m : array_like, shape (..., 3, 3)
        Matrices acting on column vectors, ``det m > 0``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> qk.from_matrix([[-1.0, 0, 0], [0, -1.0, 0], [0, 0, 1.0]])  # half turn about z
    array([0., 0., 1., 0.])
    >>> m = 2.0 * qk.to_matrix(qk.from_rotvec([0.0, 0.0, 0.5]))  # scaled
    >>> qk.to_rotvec(qk.from_matrix(m)).round(12)
    array([0. , 0. , 0.5])
    >>> with np.errstate(invalid="ignore"):
    ...     qk.from_matrix(np.diag([1.0, 1.0, -1.0]))  # a reflection
    array([nan, nan, nan, nan])
    """
    return call("from_matrix", _core.from_matrix, m, **kwargs)


@overload
def from_axis_angle(
    axis: NDArray[FloatT], angle: NDArray[FloatT] | float, **kwargs: Unpack[KeepDtypeNoAxis]
) -> NDArray[FloatT]: ...
@overload
def from_axis_angle(axis: ArrayLike, angle: ArrayLike, **kwargs: Unpack[UFuncKeywordsNoAxis]) -> FloatArray: ...
@raw_first(_core.from_axis_angle)
def from_axis_angle(axis: ArrayLike, angle: ArrayLike, **kwargs: Unpack[UFuncKeywordsNoAxis]) -> FloatArray:
    """Unit quaternions (``w >= 0``) rotating by ``angle`` radians about ``axis``.

    ``[u sin(θ/2), cos(θ/2)]`` for the unit vector ``u`` along ``axis``. The axis
    need not be unit; a zero axis gives the identity.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axes, any non-zero length.
    angle : array_like, shape (...)
        Angles in radians (right-hand rule); broadcast against ``axis``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> qk.from_axis_angle([0.0, 0.0, 2.0], np.pi).round(12)
    array([0., 0., 1., 0.])
    """
    return call("from_axis_angle", _core.from_axis_angle, axis, angle, **kwargs)


@overload
def to_axis_angle(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> tuple[NDArray[FloatT], NDArray[FloatT]]: ...
@overload
def to_axis_angle(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]: ...
@raw_first(_core.to_axis_angle)
def to_axis_angle(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> tuple[FloatArray, FloatArray]:
    """Unit axes and angles in [0, π] of the rotations ``q / |q|``.

    ``q`` and ``-q`` give the same pair. The identity has no axis of its own and
    reports ``(0, 0, 1)`` with angle 0.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``, any non-zero norm.
    **kwargs
        numpy ufunc keywords (``out`` is a pair of arrays, ``dtype``, ``axes``, ...).

    Returns
    -------
    axis : ndarray, shape (..., 3)
    angle : ndarray, shape (...)

    Examples
    --------
    >>> import quatkit as qk
    >>> axis, angle = qk.to_axis_angle([0.0, 0.0, -1.0, 1.0])
    >>> axis, round(float(angle), 12)
    (array([ 0.,  0., -1.]), 1.570796326795)
    """
    return call("to_axis_angle", _core.to_axis_angle, q, **kwargs)


@overload
def from_rotvec(r: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def from_rotvec(r: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.from_rotvec)
def from_rotvec(r: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Unit quaternions (``w >= 0``) of rotation vectors ``r = angle × axis``.

    ``[r̂ sin(|r|/2), cos(|r|/2)]``; a Taylor series near ``r = 0`` keeps tiny
    rotations accurate.

    Parameters
    ----------
    r : array_like, shape (..., 3)
        Rotation vectors (radians).
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> qk.from_rotvec([0.0, np.pi / 2, 0.0]).round(12)
    array([0.        , 0.70710678, 0.        , 0.70710678])
    """
    return call("from_rotvec", _core.from_rotvec, r, **kwargs)


@overload
def to_rotvec(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def to_rotvec(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.to_rotvec)
def to_rotvec(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Rotation vectors (``|r| <= π``) of the rotations ``q / |q|``.

    ``q`` and ``-q`` give the same vector; tiny rotations keep full accuracy.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``, any non-zero norm.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.to_rotvec([0.0, 0.0, 1.0, 0.0]).round(12)  # half turn about z
    array([0.        , 0.        , 3.14159265])
    """
    return call("to_rotvec", _core.to_rotvec, q, **kwargs)


@overload
def from_mrp(p: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def from_mrp(p: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.from_mrp)
def from_mrp(p: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Unit quaternions of modified Rodrigues parameters ``p = u tan(θ/4)``.

    ``q = [2p, 1 - |p|²] / (1 + |p|²)``, the rotation by ``θ = 4 atan |p|`` about
    ``p``'s direction. A rotation has two parameter sets, ``p`` and its shadow
    ``-p / |p|²``; they give ``q`` and ``-q``, so ``|p| > 1`` gives ``w < 0``. That
    quaternion is returned as it is, as SciPy's ``Rotation.from_mrp`` does (no
    ``w >= 0`` rule here). Any finite ``p`` is accepted, with no overflow for huge
    ones (which tend to ``[0, 0, 0, -1]``).

    Parameters
    ----------
    p : array_like, shape (..., 3)
        Modified Rodrigues parameters.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Quaternions ``[x, y, z, w]``.

    See Also
    --------
    to_mrp : The inverse conversion.

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.from_mrp([0.0, 0.0, 1.0])  # |p| = 1: a half turn about z
    array([0., 0., 1., 0.])
    >>> qk.from_mrp([[0.0, 0.0, 0.5], [0.0, 0.0, -2.0]])  # one rotation, both sets
    array([[ 0. ,  0. ,  0.8,  0.6],
           [ 0. ,  0. , -0.8, -0.6]])
    """
    return call("from_mrp", _core.from_mrp, p, **kwargs)


@overload
def to_mrp(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def to_mrp(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.to_mrp)
def to_mrp(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Modified Rodrigues parameters (``|p| <= 1``) of the rotations ``q / |q|``.

    ``p = v / (|q| + w)`` on the sign of ``q`` with ``w >= 0`` (a ``w`` of ``-0``
    counts as positive): the shorter rotation's set, ``|p| = tan(θ/4)`` with
    ``θ`` in ``[0, π]``, as SciPy's ``Rotation.as_mrp``. The denominator never
    cancels: the identity gives exactly ``0``, a half turn its unit axis. The zero
    quaternion gives ``0``, the identity's parameters.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``, any non-zero norm.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 3)

    See Also
    --------
    from_mrp : The inverse conversion.

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.to_mrp([0.0, 0.0, 2.0, 0.0])  # half turn about z, not normalized
    array([0., 0., 1.])
    >>> qk.to_mrp(qk.from_mrp([1.0, 2.0, 2.0])).round(12)  # |p| = 3: the shorter set, -p / |p|²
    array([-0.11111111, -0.22222222, -0.22222222])
    """
    return call("to_mrp", _core.to_mrp, q, **kwargs)
