"""Quaternion algebra: products, inverses, norms, distances, exp, log and powers.

Quaternions are arrays whose last axis holds ``[x, y, z, w]`` (vector part first,
scalar last). Every function is a numpy generalized ufunc: leading axes broadcast,
and the ufunc keywords (``out=``, ``dtype=``, ``casting=``, ``axes=``, ...) work as
for any ufunc.
"""

from __future__ import annotations

import operator
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from . import _core
from ._dispatch import call, raw_first

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from ._typing import FloatArray, FloatT, KeepDtype, UFuncKeywords

__all__ = [
    "multiply",
    "conjugate",
    "inverse",
    "norm",
    "magnitude",
    "normalize",
    "dot",
    "similarity",
    "angular_distance",
    "canonical",
    "exp",
    "log",
    "power",
    "identity",
]


@overload
def multiply(p: NDArray[FloatT], q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def multiply(p: ArrayLike, q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.multiply)
def multiply(p: ArrayLike, q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Hamilton product ``p ⊗ q``.

    ``[v2, w2][v1, w1] = [v2 × v1 + w2 v1 + w1 v2, w2 w1 − v2 · v1]``. As rotations,
    ``multiply(p, q)`` applies ``q`` first, then ``p``.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``; leading axes broadcast.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import quatkit as qk
    >>> i, j = [1.0, 0, 0, 0], [0, 1.0, 0, 0]
    >>> qk.multiply(i, j)  # i j = k
    array([0., 0., 1., 0.])
    >>> qk.multiply(j, i)  # j i = -k
    array([ 0.,  0., -1.,  0.])
    """
    return call("multiply", _core.multiply, p, q, **kwargs)


@overload
def conjugate(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def conjugate(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.conjugate)
def conjugate(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Conjugate ``[-v, w]``: the inverse rotation of a unit quaternion.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.conjugate([1.0, 2.0, 3.0, 4.0])
    array([-1., -2., -3.,  4.])
    """
    return call("conjugate", _core.conjugate, q, **kwargs)


@overload
def inverse(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def inverse(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.inverse)
def inverse(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Multiplicative inverse ``conjugate(q) / norm(q)``, so that ``q ⊗ q⁻¹ = 1``.

    Huge and tiny quaternions are handled without overflow. The zero quaternion
    has no inverse: the result is NaN with numpy's "invalid value" warning
    (controlled by :func:`numpy.errstate`).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.inverse([0.0, 0.0, 0.0, 2.0])
    array([-0. , -0. , -0. ,  0.5])
    >>> qk.multiply([1.0, 2, 3, 4], qk.inverse([1.0, 2, 3, 4])).round(12)
    array([0., 0., 0., 1.])
    """
    return call("inverse", _core.inverse, q, **kwargs)


@overload
def norm(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def norm(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.norm)
def norm(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Norm ``N(q) = x² + y² + z² + w²``: the sum of squares, as the reference text defines it.

    Use :func:`magnitude` for its square root.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.norm([[1.0, 2, 3, 4], [0, 0, 0, 2]])
    array([30.,  4.])
    """
    return call("norm", _core.norm, q, **kwargs)


@overload
def magnitude(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def magnitude(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.magnitude)
def magnitude(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Magnitude ``|q| = sqrt(norm(q))``, without overflow or underflow for any finite q.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.magnitude([[0.0, 0, 3, 4], [3e300, 4e300, 0, 0]])
    array([5.e+000, 5.e+300])
    """
    return call("magnitude", _core.magnitude, q, **kwargs)


@overload
def normalize(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def normalize(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.normalize)
def normalize(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Unit quaternions ``q / |q|``; exact in direction even for huge or tiny q.

    The zero quaternion has no direction: NaN with numpy's "invalid value" warning.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).
        ``normalize(q, out=q)`` normalizes in place.

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.normalize([0.0, 0.0, 3.0, 4.0])
    array([0. , 0. , 0.6, 0.8])
    """
    return call("normalize", _core.normalize, q, **kwargs)


@overload
def dot(p: NDArray[FloatT], q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def dot(p: ArrayLike, q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.dot)
def dot(p: ArrayLike, q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Four-dimensional dot product ``p · q`` (``cos Ω`` of Slerp for unit quaternions).

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``; leading axes broadcast.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.dot([1.0, 2, 3, 4], [0.0, 0, 1, 1])
    np.float64(7.0)
    """
    return call("dot", _core.dot, p, q, **kwargs)


@overload
def similarity(p: NDArray[FloatT], q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def similarity(p: ArrayLike, q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.similarity)
def similarity(p: ArrayLike, q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Similarity ``|p · q| / (|p| |q|)`` of two rotations, in [0, 1].

    1 for the same rotation (``q`` or ``-q``), 0 for rotations half a turn apart;
    equal to the reference text's ``|q1 · q2|`` for unit quaternions.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``, any non-zero norm; leading axes broadcast.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.similarity([0.0, 0, 0, 2], [0.0, 0, 0, -1])
    np.float64(1.0)
    """
    return call("similarity", _core.similarity, p, q, **kwargs)


@overload
def angular_distance(p: NDArray[FloatT], q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def angular_distance(p: ArrayLike, q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.angular_distance)
def angular_distance(p: ArrayLike, q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Angle in [0, π] of the rotation taking ``p`` to ``q``.

    Blind to the double cover (``q`` and ``-q`` give the same angle) and accurate
    for tiny angles: it is ``2 atan2(|r.v|, |r.w|)`` for ``r = p* ⊗ q``, not an
    arc cosine of the dot product.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``, any non-zero norm; leading axes broadcast.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (...)
        Radians.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> quarter_turn_z = [0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]
    >>> float(qk.angular_distance([0.0, 0, 0, 1], quarter_turn_z)) == np.pi / 2
    True
    """
    return call("angular_distance", _core.angular_distance, p, q, **kwargs)


@overload
def canonical(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def canonical(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.canonical)
def canonical(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """The sign of ``±q`` whose first non-zero component of ``(w, x, y, z)`` is positive.

    A unique representative of each rotation, for comparing or hashing.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.canonical([[1.0, 0, 0, -1], [0, -1.0, 2, 0]])
    array([[-1., -0., -0.,  1.],
           [-0.,  1., -2., -0.]])
    """
    return call("canonical", _core.canonical, q, **kwargs)


@overload
def exp(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def exp(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.exp)
def exp(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Quaternion exponential ``exp([v, w]) = e^w [v sin|v| / |v|, cos|v|]``.

    ``exp([θ u, 0])`` for a unit axis ``u`` is the rotation by ``2θ`` about ``u``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]`` (any, not only pure or unit).
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> qk.exp([0.0, 0.0, np.pi / 4, 0.0]).round(12)  # a quarter turn about z
    array([0.        , 0.        , 0.70710678, 0.70710678])
    """
    return call("exp", _core.exp, q, **kwargs)


@overload
def log(q: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def log(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.log)
def log(q: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Quaternion logarithm, principal branch: ``[v / |v| · atan2(|v|, w), ln |q|]``.

    The vector part has length at most π. A negative real ``[0, 0, 0, -a]`` has no
    preferred axis and gives ``[π, 0, 0, ln a]``. Zero gives ``ln 0 = -inf`` with
    numpy's "divide by zero" warning.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``, any norm.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.log([0.0, 0.0, 0.0, -1.0])
    array([3.14159265, 0.        , 0.        , 0.        ])
    """
    return call("log", _core.log, q, **kwargs)


@overload
def power(q: NDArray[FloatT], t: NDArray[FloatT] | float, **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def power(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.power)
def power(q: ArrayLike, t: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Quaternion power ``q^t = exp(t log q)``.

    For a unit quaternion, the rotation about the same axis by ``t`` times the angle.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``.
    t : array_like, shape (...)
        Exponents; broadcast against the leading axes of ``q``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> half_turn_z = [0.0, 0.0, 1.0, 0.0]
    >>> qk.power(half_turn_z, 0.5).round(12)  # a quarter turn
    array([0.        , 0.        , 0.70710678, 0.70710678])
    """
    return call("power", _core.power, q, t, **kwargs)


@overload
def identity(shape: int | tuple[int, ...] = ...) -> NDArray[np.float64]: ...
@overload
def identity(shape: int | tuple[int, ...], dtype: type[FloatT] | np.dtype[FloatT]) -> NDArray[FloatT]: ...
@overload
def identity(shape: int | tuple[int, ...] = ..., *, dtype: type[FloatT] | np.dtype[FloatT]) -> NDArray[FloatT]: ...
@overload
def identity(shape: int | tuple[int, ...] = ..., dtype: DTypeLike = ...) -> FloatArray: ...
def identity(shape: int | tuple[int, ...] = (), dtype: DTypeLike = np.float64) -> FloatArray:
    """Identity quaternions ``[0, 0, 0, 1]`` of the given leading shape.

    Parameters
    ----------
    shape : int or tuple of ints, default ()
        Leading shape; the result has shape ``shape + (4,)``.
    dtype : dtype, default float64
        float32 or float64.

    Returns
    -------
    ndarray, shape ``(*shape, 4)``

    Raises
    ------
    TypeError
        If ``shape`` is not an int or a sequence of ints, or ``dtype`` is not
        float32 or float64.
    ValueError
        If ``shape`` has a negative length.

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.identity()
    array([0., 0., 0., 1.])
    >>> qk.identity(2, dtype="float32")
    array([[0., 0., 0., 1.],
           [0., 0., 0., 1.]], dtype=float32)
    """
    result = np.zeros(_leading_shape("identity", "shape", shape) + (4,), dtype=_float_dtype("identity", dtype))
    result[..., 3] = 1
    return result


def _leading_shape(function: str, arg: str, shape: Any) -> tuple[int, ...]:
    """``shape``, an int or a sequence of ints (numpy's ``operator.index`` rule, so
    numpy integers but not floats), as a tuple of non-negative lengths."""
    lengths: tuple[int, ...]
    try:
        lengths = (operator.index(shape),)
    except TypeError:
        try:
            lengths = tuple(operator.index(n) for n in shape)
        except TypeError:
            raise TypeError(f"{function}: `{arg}` must be an int or a tuple of ints, got {shape!r}") from None
    if any(n < 0 for n in lengths):
        raise ValueError(f"{function}: `{arg}` must have non-negative lengths, got {shape!r}")
    return lengths


def _float_dtype(function: str, dtype: Any) -> np.dtype[Any]:
    """``dtype`` as float32 or float64; anything else is a TypeError, as numpy's own
    refusal of a dtype it does not understand is."""
    try:
        kind: np.dtype[Any] = np.dtype(dtype)
    except TypeError:
        raise TypeError(f"{function}: `dtype` must be float32 or float64, got {dtype!r}") from None
    if kind not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise TypeError(f"{function}: `dtype` must be float32 or float64, got {kind}")
    return kind
