"""Rotating points and vectors by quaternions."""

from __future__ import annotations

from typing import TYPE_CHECKING, overload

from numpy.typing import ArrayLike

from . import _core
from ._dispatch import call, raw_first

if TYPE_CHECKING:
    from numpy.typing import NDArray
    from typing_extensions import Unpack

    from ._typing import FloatArray, FloatT, KeepDtype, UFuncKeywords

__all__ = ["rotate", "transform"]


@overload
def rotate(q: NDArray[FloatT], v: NDArray[FloatT], **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def rotate(q: ArrayLike, v: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.rotate)
def rotate(q: ArrayLike, v: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Rotate 3-vectors: ``q v q⁻¹`` (active rotation: the points move, the frame stays).

    Any non-zero ``q`` acts as the rotation ``q / |q|``; the zero quaternion leaves
    ``v`` unchanged (the reference text's ``s = 0``).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``. One quaternion of shape (4,) rotates a whole
        point cloud.
    v : array_like, shape (..., 3)
        Vectors or points; leading axes broadcast against those of ``q``.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> quarter_turn_z = [0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]
    >>> qk.rotate(quarter_turn_z, [[1.0, 0, 0], [0, 0, 1.0]]).round(12)
    array([[0., 1., 0.],
           [0., 0., 1.]])
    """
    return call("rotate", _core.rotate, q, v, **kwargs)


@overload
def transform(
    q: NDArray[FloatT], translation: NDArray[FloatT], v: NDArray[FloatT], **kwargs: Unpack[KeepDtype]
) -> NDArray[FloatT]: ...
@overload
def transform(q: ArrayLike, translation: ArrayLike, v: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@raw_first(_core.transform)
def transform(q: ArrayLike, translation: ArrayLike, v: ArrayLike, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Apply rigid transforms (poses): ``rotate(q, v) + translation`` in one pass.

    The pose's rotation acts first, then its translation, as a 4 x 4 homogeneous
    matrix ``[R t; 0 1]`` would. One pose of shape (4,) and (3,) transforms a whole
    point cloud, converting ``q`` to a matrix once.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations ``[x, y, z, w]`` (any non-zero norm; zero acts as the identity).
    translation : array_like, shape (..., 3)
        Translations, applied after the rotation.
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
    >>> quarter_turn_z = [0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]
    >>> qk.transform(quarter_turn_z, [10.0, 0, 0], [1.0, 0, 0]).round(12)
    array([10.,  1.,  0.])
    """
    return call("transform", _core.transform, q, translation, v, **kwargs)
