"""Euler angles in all 24 conventions, straight from and to quaternions.

A sequence is three letters from ``x``, ``y``, ``z`` with no letter twice in a row:
six Tait–Bryan sequences (``xyz``, ``xzy``, ``yxz``, ``yzx``, ``zxy``, ``zyx``) and six
proper Euler sequences (``xyx``, ``xzx``, ``yxy``, ``yzy``, ``zxz``, ``zyz``). Lowercase
means extrinsic (rotations about the fixed axes, applied left to right), uppercase
intrinsic (about the moving axes); mixing cases is an error. This is SciPy's
spelling: ``from_euler(a, "ZYX")`` means what ``Rotation.from_euler("ZYX", a)`` means.
An intrinsic sequence equals the extrinsic one reversed with the angles reversed:
``"XYZ"`` with ``(a, b, c)`` is ``"zyx"`` with ``(c, b, a)``.
"""

from __future__ import annotations

from itertools import product
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import ArrayLike

from . import _core
from ._dispatch import call, variants

if TYPE_CHECKING:
    from numpy.typing import NDArray
    from typing_extensions import Unpack

    from ._typing import FloatArray, FloatT, KeepDtype, UFuncKeywords

__all__ = ["from_euler", "to_euler"]


def _raw_ufuncs(direction: str) -> dict[str, np.ufunc]:
    """``seq -> raw ufunc`` for all 24 spellings, e.g. ``"ZYX" -> to_euler_zyx_intrinsic``."""
    table = {}
    for axes in product("xyz", repeat=3):
        if axes[0] == axes[1] or axes[1] == axes[2]:
            continue
        seq = "".join(axes)
        table[seq] = getattr(_core, f"{direction}_{seq}_extrinsic")
        table[seq.upper()] = getattr(_core, f"{direction}_{seq}_intrinsic")
    return table


# One dict lookup per call picks the convention's own compiled loop.
_SEQUENCES = (
    "3 letters from x, y, z (all lowercase: extrinsic, or all uppercase: intrinsic) with no letter twice in a row"
)
_FROM_EULER = variants("from_euler", "seq", _raw_ufuncs("from_euler"), _SEQUENCES)
_TO_EULER = variants("to_euler", "seq", _raw_ufuncs("to_euler"), _SEQUENCES)


@overload
def from_euler(
    angles: NDArray[FloatT], seq: str, *, degrees: bool = ..., **kwargs: Unpack[KeepDtype]
) -> NDArray[FloatT]: ...
@overload
def from_euler(angles: ArrayLike, seq: str, *, degrees: bool = ..., **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
def from_euler(angles: ArrayLike, seq: str, *, degrees: bool = False, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Unit quaternions (``w >= 0``) of Euler angles in any of the 24 conventions.

    The product of the three elemental rotations ``e_n = [sin(θ_n/2) axis_n,
    cos(θ_n/2)]``: ``e3 ⊗ e2 ⊗ e1`` for an extrinsic sequence (the first rotation, about
    a fixed axis, is applied first), ``e1 ⊗ e2 ⊗ e3`` for an intrinsic one (each later
    rotation is about the already moved axis). Any angles are accepted, not only
    those in :func:`to_euler`'s ranges.

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        The first, second and third angle of each rotation, in radians (degrees
        with ``degrees=True``).
    seq : str
        Axis sequence such as ``"xyz"`` (extrinsic) or ``"ZYX"`` (intrinsic): three
        letters from x, y, z, all lowercase or all uppercase, no letter twice in a
        row (see the module docstring).
    degrees : bool, optional
        Whether ``angles`` are in degrees.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...).

    Returns
    -------
    ndarray, shape (..., 4)
        Quaternions ``[x, y, z, w]``.

    Raises
    ------
    ValueError
        If ``seq`` is not one of the 24 sequences.

    See Also
    --------
    to_euler : The inverse conversion.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> qk.from_euler([0.0, 0.0, 90.0], "xyz", degrees=True).round(12)  # quarter turn about z
    array([0.        , 0.        , 0.70710678, 0.70710678])

    Intrinsic ``"XYZ"`` is extrinsic ``"zyx"`` with the angles reversed:

    >>> a = np.array([0.1, 0.2, 0.3])
    >>> np.allclose(qk.from_euler(a, "XYZ"), qk.from_euler(a[::-1], "zyx"))
    True

    Leading axes broadcast, as for any ufunc:

    >>> qk.from_euler(np.zeros((2, 5, 3)), "zxz").shape
    (2, 5, 4)
    """
    ufunc = _FROM_EULER.pick(seq)
    if degrees:
        try:
            if not hasattr(angles, "dtype"):  # a dask array stays one (and stays lazy)
                angles = np.asarray(angles)
            # In the loop's precision: np.deg2rad alone computes float16, bool and int8
            # angles in float16, rounding them before the float32 loop sees them.
            dtype = np.result_type(angles.dtype, np.float32)
            if isinstance(angles, np.ndarray):
                angles = np.deg2rad(angles, dtype=dtype, casting=kwargs.get("casting", "same_kind"))
            else:
                angles = np.deg2rad(angles.astype(dtype))  # type: ignore[union-attr]
        except (TypeError, ValueError):
            pass  # not real numbers: the ufunc call below names `angles` in its error
    return call("from_euler", ufunc, angles, **kwargs)


@overload
def to_euler(q: NDArray[FloatT], seq: str, *, degrees: bool = ..., **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def to_euler(q: ArrayLike, seq: str, *, degrees: bool = ..., **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
def to_euler(q: ArrayLike, seq: str, *, degrees: bool = False, **kwargs: Unpack[UFuncKeywords]) -> FloatArray:
    """Euler angles, in any of the 24 conventions, of the rotations ``q / |q|``.

    The direct method of Bernardes & Viollet [1]_ (no rotation matrix on the way),
    which also keeps full accuracy next to gimbal lock: ``from_euler(to_euler(q, seq),
    seq)`` gives back ``±q / |q|`` to rounding, including rotations within 1e-8 rad of
    the lock. ``q`` and ``-q`` give the same angles.

    Ranges: the first and third angles lie in [-π, π]; the second in [-π/2, π/2]
    for Tait–Bryan sequences (``xyz``, ...) and in [0, π] for proper ones (``zxz``,
    ...). At gimbal lock (second angle ±π/2, or 0 or π, to within rounding) only
    the sum or difference of the first and third angles is defined: the third is
    then set to 0 and the first carries the whole remaining rotation, with no
    warning. The zero quaternion gives ``(0, 0, 0)``, the identity's angles.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``, any non-zero norm.
    seq : str
        Axis sequence such as ``"xyz"`` (extrinsic) or ``"ZYX"`` (intrinsic): three
        letters from x, y, z, all lowercase or all uppercase, no letter twice in a
        row (see the module docstring).
    degrees : bool, optional
        Whether to return degrees instead of radians.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...). With
        ``degrees=True`` and ``out=``, the conversion to degrees happens in ``out``.

    Returns
    -------
    ndarray, shape (..., 3)
        The first, second and third angle of each rotation.

    Raises
    ------
    ValueError
        If ``seq`` is not one of the 24 sequences.

    See Also
    --------
    from_euler : The inverse conversion.

    References
    ----------
    .. [1] E. Bernardes and S. Viollet, "Quaternion to Euler angles conversion: A
       direct, general and computationally efficient method", PLoS ONE 17(11):
       e0276302, 2022. https://doi.org/10.1371/journal.pone.0276302

    Examples
    --------
    >>> import quatkit as qk
    >>> q = qk.from_euler([10.0, 20.0, 30.0], "ZYX", degrees=True)
    >>> qk.to_euler(q, "ZYX", degrees=True).round(9)
    array([10., 20., 30.])

    A half turn about z, read as proper ``zxz`` angles (not normalized):

    >>> qk.to_euler([0.0, 0.0, 2.0, 0.0], "zxz").round(12)
    array([3.14159265, 0.        , 0.        ])

    At gimbal lock the third angle is 0 and the first carries the rest:

    >>> q = qk.from_euler([50.0, 90.0, 20.0], "xyz", degrees=True)
    >>> qk.to_euler(q, "xyz", degrees=True).round(9)
    array([30., 90.,  0.])
    """
    ufunc = _TO_EULER.pick(seq)
    if degrees:
        _check_degrees_out(kwargs.get("out"))
    angles: Any = call("to_euler", ufunc, q, **kwargs)
    if degrees:
        if isinstance(angles, np.ndarray) and angles.dtype.kind == "f":
            np.rad2deg(angles, out=angles)  # in place: `angles` is `out` when given, else ours
        elif isinstance(angles, np.ndarray):  # a complex or object out: rad2deg has float loops only
            np.multiply(angles, 180.0 / np.pi, out=angles)
        else:
            angles = np.rad2deg(angles)
    return angles  # type: ignore[no-any-return]


def _check_degrees_out(out: Any) -> None:
    """Refuse, before anything is written, an ``out`` that could hold radians but not
    be converted to degrees in place (integers, under ``casting="unsafe"``)."""
    target = out[0] if isinstance(out, tuple) and len(out) == 1 else out
    if isinstance(target, np.ndarray) and target.dtype.kind not in "fcO":
        raise TypeError(
            f"to_euler: with degrees=True, `out` must be a float, complex or object array (degrees are "
            f"computed in place), got {target.dtype}"
        )
