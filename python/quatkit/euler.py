"""Euler angles in all 24 conventions, straight from and to quaternions.

A sequence is three letters from ``x``, ``y``, ``z`` with no letter twice in a row:
six Tait–Bryan sequences (``xyz``, ``xzy``, ``yxz``, ``yzx``, ``zxy``, ``zyx``) and six
proper Euler sequences (``xyx``, ``xzx``, ``yxy``, ``yzy``, ``zxz``, ``zyz``). Lowercase
means extrinsic (rotations about the fixed axes, applied left to right), uppercase
intrinsic (about the moving axes); mixing cases is an error. This is SciPy's
spelling: ``from_euler(a, "ZYX")`` means what ``Rotation.from_euler("ZYX", a)`` means.
An intrinsic sequence equals the extrinsic one reversed with the angles reversed:
``"XYZ"`` with ``(a, b, c)`` is ``"zyx"`` with ``(c, b, a)``.

Davenport angles (:func:`from_davenport`, :func:`to_davenport`) are the same three
rotations about any three axes whose middle one is perpendicular to the other two,
given as the rows of a (3, 3) array; ``order`` says extrinsic or intrinsic.
"""

from __future__ import annotations

import functools
from itertools import product
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import ArrayLike

from . import _core
from ._dispatch import call, chosen_first, holds_dask, variants

if TYPE_CHECKING:
    from numpy.typing import NDArray
    from typing_extensions import Unpack

    from ._typing import FloatArray, FloatT, KeepDtype, KeepDtypeNoAxesOrder, UFuncKeywords, UFuncKeywordsNoAxesOrder

__all__ = ["from_euler", "to_euler", "from_davenport", "to_davenport"]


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
@chosen_first(_FROM_EULER)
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
        angles = _radians(angles, kwargs)
    return call("from_euler", ufunc, angles, **kwargs)


@overload
def to_euler(q: NDArray[FloatT], seq: str, *, degrees: bool = ..., **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]: ...
@overload
def to_euler(q: ArrayLike, seq: str, *, degrees: bool = ..., **kwargs: Unpack[UFuncKeywords]) -> FloatArray: ...
@chosen_first(_TO_EULER)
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
        _check_degrees_out("to_euler", kwargs.get("out"))
    angles: Any = call("to_euler", ufunc, q, **kwargs)
    return _degrees(angles) if degrees else angles  # type: ignore[no-any-return]


def _orders(direction: str) -> dict[str, np.ufunc]:
    """``order -> raw ufunc`` for SciPy's four spellings, e.g. ``"i" -> to_davenport_intrinsic``."""
    extrinsic, intrinsic = (getattr(_core, f"{direction}_{frame}") for frame in ("extrinsic", "intrinsic"))
    return {"extrinsic": extrinsic, "intrinsic": intrinsic, "e": extrinsic, "i": intrinsic}


_ORDERS = "'extrinsic' (or 'e') or 'intrinsic' (or 'i')"
#: SciPy's bound on |n1·n2| and |n2·n3| of the normalized axes.
_PERPENDICULAR = 1e-7
_FROM_DAVENPORT = variants("from_davenport", "order", _orders("from_davenport"), _ORDERS)
_TO_DAVENPORT = variants("to_davenport", "order", _orders("to_davenport"), _ORDERS)


@overload
def from_davenport(
    angles: NDArray[FloatT],
    axes: NDArray[FloatT],
    order: str = ...,
    *,
    degrees: bool = ...,
    **kwargs: Unpack[KeepDtypeNoAxesOrder],
) -> NDArray[FloatT]: ...
@overload
def from_davenport(
    angles: ArrayLike,
    axes: ArrayLike,
    order: str = ...,
    *,
    degrees: bool = ...,
    **kwargs: Unpack[UFuncKeywordsNoAxesOrder],
) -> FloatArray: ...
@chosen_first(_FROM_DAVENPORT, axes_bound=_PERPENDICULAR)
def from_davenport(
    angles: ArrayLike,
    axes: ArrayLike,
    order: str = "extrinsic",
    *,
    degrees: bool = False,
    **kwargs: Unpack[UFuncKeywordsNoAxesOrder],
) -> FloatArray:
    """Unit quaternions (``w >= 0``) of Davenport angles about three axes.

    With ``e_i = [n_i sin(θ_i/2), cos(θ_i/2)]`` the rotation by the ``i``-th angle
    about the unit ``i``-th axis, the result is ``e3 ⊗ e2 ⊗ e1`` for an extrinsic
    sequence (about the fixed axes, the first applied first) and ``e1 ⊗ e2 ⊗ e3`` for
    an intrinsic one (about the moving axes), as SciPy's
    ``Rotation.from_davenport(axes, order, angles)``. For the coordinate axes this
    is :func:`from_euler`. Any angles are accepted.

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        The first, second and third angle, in radians (degrees with ``degrees=True``).
    axes : array_like, shape (..., 3, 3)
        The three axes, as rows, any non-zero lengths (normalized here), the middle
        one perpendicular to the other two (``|n1·n2|`` and ``|n2·n3|`` at most 1e-7
        once normalized, SciPy's tolerance); broadcast against ``angles``.
    order : {"extrinsic", "intrinsic"}, optional
        ``"e"`` and ``"i"`` are accepted too.
    degrees : bool, optional
        Whether ``angles`` are in degrees.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ...; not ``axes``
        nor ``order``, which are this function's own).

    Returns
    -------
    ndarray, shape (..., 4)
        Quaternions ``[x, y, z, w]``.

    Raises
    ------
    ValueError
        If ``order`` is not one of the four spellings, or ``axes`` holds a zero axis
        or a middle axis not perpendicular to the first or last.

    See Also
    --------
    to_davenport : The inverse conversion.
    from_euler : The coordinate axes.

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> axes = [[0.0, 0, 1], [0, 1, 0], [1, 0, 0]]  # z, y, x
    >>> np.allclose(qk.from_davenport([0.1, 0.2, 0.3], axes), qk.from_euler([0.1, 0.2, 0.3], "zyx"))
    True

    Axes need be neither unit nor mutually perpendicular, only the middle one to the
    others (SciPy's example):

    >>> axes = [[2.0, 0, 0], [0, 1, 0], [1, 0, 1]]
    >>> qk.from_davenport([90.0, 45, 30], axes, degrees=True).round(6)
    array([ 0.701057,  0.430459, -0.092296,  0.560986])
    """
    ufunc = _FROM_DAVENPORT.pick(order)
    axes = _checked_axes("from_davenport", axes, kwargs, angles)
    if degrees:
        angles = _radians(angles, kwargs)
    return call("from_davenport", ufunc, angles, axes, **kwargs)


@overload
def to_davenport(
    q: NDArray[FloatT],
    axes: NDArray[FloatT],
    order: str = ...,
    *,
    degrees: bool = ...,
    **kwargs: Unpack[KeepDtypeNoAxesOrder],
) -> NDArray[FloatT]: ...
@overload
def to_davenport(
    q: ArrayLike, axes: ArrayLike, order: str = ..., *, degrees: bool = ..., **kwargs: Unpack[UFuncKeywordsNoAxesOrder]
) -> FloatArray: ...
@chosen_first(_TO_DAVENPORT, axes_bound=_PERPENDICULAR)
def to_davenport(
    q: ArrayLike,
    axes: ArrayLike,
    order: str = "extrinsic",
    *,
    degrees: bool = False,
    **kwargs: Unpack[UFuncKeywordsNoAxesOrder],
) -> FloatArray:
    """Davenport angles about three axes of the rotations ``q / |q|``.

    The inverse of :func:`from_davenport`, by Bernardes & Viollet's direct method [1]_
    in the frame of the axes: the problem is rotated so that the first and middle
    axes become x and y, and the angles are then those of a proper Euler sequence
    x, y, x, with the middle angle offset by the angle between the first and last
    axes. For the coordinate axes this is :func:`to_euler` (to a few ulp). ``q`` and
    ``-q`` give the same angles.

    Ranges, as SciPy's ``Rotation.as_davenport``: the first and third angles lie in
    [-π, π]; with φ in (-π, π] the angle about the middle axis from the first axis to
    the last (for an intrinsic order, from the last to the first), the second lies in
    ``[φ, φ + π]`` for ``φ <= 0`` and in ``[φ - π, φ]`` for ``φ > 0``: ``[-π/2, π/2]``
    for perpendicular first and last axes, ``[0, π]`` for parallel ones (equal or
    opposite, to within rounding), as for Euler angles. At
    gimbal lock (the second angle at an end of its range, to within rounding) only
    the sum or difference of the first and third is defined: as in :func:`to_euler`,
    the third is then 0 and the first carries the rest, with no warning.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions ``[x, y, z, w]``, any non-zero norm.
    axes : array_like, shape (..., 3, 3)
        The three axes, as rows, as for :func:`from_davenport`; broadcast against ``q``.
    order : {"extrinsic", "intrinsic"}, optional
        ``"e"`` and ``"i"`` are accepted too.
    degrees : bool, optional
        Whether to return degrees instead of radians.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ...; not ``axes``
        nor ``order``). With ``degrees=True`` and ``out=``, the conversion to
        degrees happens in ``out``.

    Returns
    -------
    ndarray, shape (..., 3)
        The first, second and third angle of each rotation.

    Raises
    ------
    ValueError
        As :func:`from_davenport`.

    See Also
    --------
    from_davenport : The inverse conversion.
    to_euler : The coordinate axes.

    References
    ----------
    .. [1] E. Bernardes and S. Viollet, "Quaternion to Euler angles conversion: A
       direct, general and computationally efficient method", PLoS ONE 17(11):
       e0276302, 2022. https://doi.org/10.1371/journal.pone.0276302

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> axes = np.array([[1.0, 0, 0], [0, 1, 0], [1, 0, 1]])  # the last 45° from the first
    >>> q = qk.from_davenport([10.0, 20.0, 30.0], axes, degrees=True)
    >>> qk.to_davenport(q, axes, degrees=True).round(9)
    array([10., 20., 30.])
    """
    ufunc = _TO_DAVENPORT.pick(order)
    axes = _checked_axes("to_davenport", axes, kwargs, q)
    if degrees:
        _check_degrees_out("to_davenport", kwargs.get("out"))
    angles: Any = call("to_davenport", ufunc, q, axes, **kwargs)
    return _degrees(angles) if degrees else angles  # type: ignore[no-any-return]


#: The dtypes of the Davenport ufuncs' loops, float32 and float64 (their first operand's).
_LOOP_DTYPES = tuple(np.dtype(types[0]) for types in _FROM_DAVENPORT["extrinsic"].types)


def _refused_anyway(axes: Any, kwargs: Any) -> bool:
    """Whether the ufunc call refuses ``axes`` whatever its values: not (..., 3, 3), or
    of a dtype that casts to neither loop under ``casting``."""
    if axes.ndim < 2 or axes.shape[-2:] != (3, 3) or axes.dtype.kind not in "biuf":
        return True
    if "casting" not in kwargs and axes.dtype in _LOOP_DTYPES:  # its own loop's type
        return False
    casting = kwargs.get("casting", "same_kind")
    try:
        return not any(np.can_cast(axes.dtype, loop, casting) for loop in _LOOP_DTYPES)
    except (TypeError, ValueError):  # not a casting rule: the ufunc call says so
        return True


def _checked_axes(function: str, axes: Any, kwargs: Any, other: Any) -> Any:
    """``axes`` with each set checked: no zero axis, the middle axis perpendicular to
    the first and to the last (to within _PERPENDICULAR); at once for numpy input, as
    each chunk is computed for a dask array (which stays lazy). An argument the ufunc
    call refuses anyway (_refused_anyway), or axes beside an ``other`` operand of a
    dtype no loop takes, is passed on unchecked, for that call's error; NaN and
    infinite components pass (they give NaN)."""
    if getattr(getattr(other, "dtype", None), "kind", "f") not in "biuf":
        return axes
    if holds_dask(axes):
        if _refused_anyway(axes, kwargs):
            return axes
        whole = axes.rechunk({axes.ndim - 2: -1, axes.ndim - 1: -1})  # each chunk holds whole sets
        return whole.map_blocks(functools.partial(_checked_axes_chunk, function), dtype=axes.dtype)
    try:
        array = axes if isinstance(axes, np.ndarray) else np.asarray(axes)
    except Exception:  # ragged or otherwise not an array: the ufunc call says so
        return axes
    if _refused_anyway(array, kwargs):
        return axes
    _check_axes(function, array)
    return array


def _check_axes(function: str, axes: np.ndarray[Any, Any], offset: tuple[int, ...] = ()) -> None:
    """Raises the ValueError naming the first failed condition and the first set of
    ``axes`` (its index plus ``offset``, a chunk's place in its array) that fails it
    (the conditions: cpp/quatkit/davenport.hpp, davenport_axes_condition_of)."""
    fault = _core.davenport_axes_fault(axes, _PERPENDICULAR)
    if fault is None:
        return
    condition, flat, detail = fault
    where = _where(np.unravel_index(flat, axes.shape[:-2]), offset)
    if condition == "zero":
        which = ("first", "middle", "last")[int(detail)]
        raise ValueError(f"{function}: `axes` must be non-zero, got a zero {which} axis in the set at index {where}")
    raise ValueError(
        f"{function}: `axes` must have its {condition} axes perpendicular (|cos| <= {_PERPENDICULAR:g} "
        f"once normalized), got |cos| = {detail:.3g} in the set at index {where}"
    )


def _where(index: tuple[Any, ...], offset: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(int(i) + o for i, o in zip(index, offset)) if offset else tuple(int(i) for i in index)


def _checked_axes_chunk(function: str, chunk: Any, block_info: Any = None) -> Any:
    """A dask chunk of ``axes``, checked as :func:`_check_axes` checks numpy input."""
    location = block_info[0]["array-location"] if block_info else None
    offset = tuple(start for start, _ in location[:-2]) if location else ()
    _check_axes(function, np.asarray(chunk), offset)
    return chunk


def _radians(angles: Any, kwargs: Any) -> Any:
    """``angles`` in degrees converted to radians in the loop's precision: np.deg2rad
    alone computes float16, bool and int8 angles in float16, rounding them before the
    float32 loop sees them. A dask array stays one (and stays lazy); what is not real
    numbers is passed on for the ufunc call to name in its error."""
    try:
        if not hasattr(angles, "dtype"):
            angles = np.asarray(angles)
        dtype = np.result_type(angles.dtype, np.float32)
        if isinstance(angles, np.ndarray):
            return np.deg2rad(angles, dtype=dtype, casting=kwargs.get("casting", "same_kind"))
        return np.deg2rad(angles.astype(dtype))
    except (TypeError, ValueError):
        return angles


def _degrees(angles: Any) -> Any:
    """Angles in radians, a result of ours or the user's ``out``, converted to degrees:
    in place for an ndarray, lazily for a dask array."""
    if isinstance(angles, np.ndarray) and angles.dtype.kind == "f":
        np.rad2deg(angles, out=angles)
    elif isinstance(angles, np.ndarray):  # a complex or object out: rad2deg has float loops only
        np.multiply(angles, 180.0 / np.pi, out=angles)
    else:
        angles = np.rad2deg(angles)
    return angles


def _check_degrees_out(function: str, out: Any) -> None:
    """Refuse, before anything is written, an ``out`` that could hold radians but not
    be converted to degrees in place (integers, under ``casting="unsafe"``)."""
    target = out[0] if isinstance(out, tuple) and len(out) == 1 else out
    if isinstance(target, np.ndarray) and target.dtype.kind not in "fcO":
        raise TypeError(
            f"{function}: with degrees=True, `out` must be a float, complex or object array (degrees are "
            f"computed in place), got {target.dtype}"
        )
