"""Symmetry groups: the rotations of the cyclic, dihedral and polyhedral groups, and
reduction of rotations by them (SciPy's ``Rotation.create_group`` and ``Rotation.reduce``).

A group is an array ``(k, 4)`` of unit quaternions, one of each element's two signs.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING, Any, Literal, Union, overload

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from . import _core
from ._dispatch import as_array, call, dtype_of, dtype_problem, holds_dask
from ._sequence import apart_from_out
from .algebra import _float_dtype

if TYPE_CHECKING:
    from numpy.typing import NDArray
    from typing_extensions import Unpack

    from ._typing import FloatArray, FloatT, KeepDtype, UFuncKeywords

__all__ = ["rotation_group", "reduce"]

Axis = Literal["X", "Y", "Z", "x", "y", "z"]

_AXES = ("X", "Y", "Z", "x", "y", "z")
_GROUPS = "'I', 'O', 'T', 'Dn', 'Cn'"


def _cyclic(n: int, axis: int) -> np.ndarray[Any, Any]:
    """C_n: the turns by 2πk/n, k = 0 … n − 1, about the axis: [sin(πk/n) e, cos(πk/n)]
    (w < 0 past the half turn, as SciPy gives them)."""
    half = np.pi * np.arange(n) / n
    g = np.zeros((n, 4))
    g[:, axis], g[:, 3] = np.sin(half), np.cos(half)
    return g


def _dihedral(n: int, axis: int) -> np.ndarray[Any, Any]:
    """D_n: C_n with w >= 0 (each turn by its angle in [−π, π]), then the half turns about
    the n axes cos(πj/n) e1 + sin(πj/n) e2 perpendicular to it, (e, e1, e2) right-handed."""
    turns = _cyclic(n, axis)
    turns[turns[:, 3] < 0] *= -1
    angle = np.pi * np.arange(n) / n
    flips = np.zeros((n, 4))
    flips[:, (axis + 1) % 3], flips[:, (axis + 2) % 3] = np.cos(angle), np.sin(angle)
    return np.concatenate([turns, flips])


def _tetrahedral() -> np.ndarray[Any, Any]:
    """T (12): the half turns about x, y and z, the identity, then the turns by ±2π/3 about
    the cube's diagonals, [1/2, ±1/2, ±1/2, ±1/2] (w outermost: +, then −)."""
    thirds = [[0.5, y, z, w] for w in (0.5, -0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
    return np.concatenate([np.eye(4), thirds])


def _octahedral() -> np.ndarray[Any, Any]:
    """O (24): T, the quarter turns about +x, +y, +z, −z, −y, −x, then the half turns
    about the face diagonals (±e_j + e_k)/√2 of the pairs (y, z), (x, z), (x, y)."""
    c = np.sqrt(0.5)
    quarters = np.zeros((6, 4))
    for row, (axis, sign) in enumerate([(0, 1), (1, 1), (2, 1), (2, -1), (1, -1), (0, -1)]):
        quarters[row, axis], quarters[row, 3] = sign * c, c
    halves = np.zeros((6, 4))
    for row, ((j, k), sign) in enumerate(itertools.product([(1, 2), (0, 2), (0, 1)], (1, -1))):
        halves[row, j], halves[row, k] = sign * c, c
    return np.concatenate([_tetrahedral(), quarters, halves])


def _icosahedral() -> np.ndarray[Any, Any]:
    """I (60): T, then the 48 unit quaternions whose components are an even permutation
    of (±a, ±b, ±c, 0), a = 1/2, b = 1/(2φ), c = φ/2 (the icosians beyond T, each with its
    first non-zero component positive), in lexicographic order of the components ranked
    +a, +b, +c, −a, −b, −c, 0."""
    phi = (1 + np.sqrt(5.0)) / 2
    values = (0.5, 0.5 / phi, phi / 2, 0.0)
    ranked = [values[0], values[1], values[2], -values[0], -values[1], -values[2], 0.0]
    rows = []
    for perm in itertools.permutations(range(4)):
        inversions = sum(perm[i] > perm[j] for i in range(4) for j in range(i + 1, 4))
        if inversions % 2:
            continue
        for signs in itertools.product((1.0, -1.0), repeat=2):  # the first non-zero stays positive
            row, flips = [values[p] for p in perm], iter((1.0,) + signs)
            rows.append([x * next(flips) if x else x for x in row])
    rows.sort(key=lambda row: [ranked.index(x) for x in row])
    return np.concatenate([_tetrahedral(), rows])


def rotation_group(group: str, axis: Axis = "Z", *, dtype: DTypeLike = np.float64) -> FloatArray:
    """The rotations of a symmetry group, as SciPy's ``Rotation.create_group`` makes them.

    ``"C<n>"`` (cyclic, ``n`` turns about the main axis), ``"D<n>"`` (dihedral, ``2n``:
    those turns and ``n`` half turns about axes perpendicular to it), ``"T"``
    (tetrahedral, 12), ``"O"`` (octahedral, 24) and ``"I"`` (icosahedral, 60). The
    polyhedral groups are those of the polyhedra centred at the origin with their
    symmetry axes on the coordinate axes (``axis`` is checked, then ignored). The
    elements, their order and their signs are SciPy's: the first element of ``C<n>`` and
    ``D<n>`` is the identity, and ``C<n>`` keeps the sign of ``exp(πk/n · axis)`` (so
    ``w < 0`` past the half turn).

    Parameters
    ----------
    group : str
        ``"I"``, ``"O"``, ``"T"``, ``"C<n>"`` or ``"D<n>"``, ``n >= 1`` in decimal digits
        (upper case, as SciPy takes them).
    axis : {"X", "Y", "Z"}, default "Z"
        The main axis of ``C<n>`` and ``D<n>`` (lower case too); the ``D<n>`` half-turn
        axes start at the next coordinate axis (``x`` for ``"Z"``, ``y`` for ``"X"``,
        ``z`` for ``"Y"``) and turn towards the one after it.
    dtype : {numpy.float64, numpy.float32}
        The dtype returned.

    Returns
    -------
    ndarray, shape (k, 4)
        Unit quaternions, one of each rotation of the group.

    Raises
    ------
    ValueError
        If ``group`` is not a string or names no group, its ``n`` is 0, or ``axis`` is
        not one of ``"X"``, ``"Y"``, ``"Z"`` (or lower case).
    TypeError
        If ``dtype`` is not float32 or float64.

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.rotation_group("C4").round(6)
    array([[ 0.      ,  0.      ,  0.      ,  1.      ],
           [ 0.      ,  0.      ,  0.707107,  0.707107],
           [ 0.      ,  0.      ,  1.      ,  0.      ],
           [ 0.      ,  0.      ,  0.707107, -0.707107]])
    >>> [len(qk.rotation_group(g)) for g in ("D3", "T", "O", "I")]
    [6, 12, 24, 60]
    """
    if not isinstance(group, str):
        raise ValueError(f"rotation_group: `group` must be a string ({_GROUPS}), got {group!r}")
    if not isinstance(axis, str) or axis not in _AXES:
        raise ValueError(f"rotation_group: `axis` must be one of 'X', 'Y', 'Z' (or lower case), got {axis!r}")
    kind = _float_dtype("rotation_group", dtype)
    order = group[1:]
    if group not in ("I", "O", "T") and not (group[:1] in ("C", "D") and order.isascii() and order.isdigit()):
        raise ValueError(f"rotation_group: `group` must be one of {_GROUPS}, n a positive integer, got {group!r}")
    if group[:1] in ("C", "D") and int(order) < 1:
        raise ValueError(
            f"rotation_group: `group` must have n >= 1 in 'Cn' or 'Dn' (Group order must be positive), got {group!r}"
        )
    main = "xyz".index(axis.lower())
    if group == "I":
        g = _icosahedral()
    elif group == "O":
        g = _octahedral()
    elif group == "T":
        g = _tetrahedral()
    elif group[0] == "C":
        g = _cyclic(int(order), main)
    else:
        g = _dihedral(int(order), main)
    return g.astype(kind)


def _identity_group(*values: Any) -> np.ndarray[Any, Any]:
    """The group of the identity alone, [[0, 0, 0, 1]], in the dtype the given arguments'
    loop takes (so that it never widens a float32 call)."""
    dtypes = [d for d in map(dtype_of, values) if d is not None and d.kind in "fiub"]
    return np.array([[0.0, 0.0, 0.0, 1.0]], dtype=np.result_type(*dtypes, np.float32))


def _group_argument(name: str, value: Any) -> Any:
    """``value`` (None, a dask array, or as an array), checked to be one set of quaternions
    ``(L, 4)`` (``(R, 4)`` on the right): a group is one value for the whole call."""
    if value is None:
        return None
    if not holds_dask(value):
        value = as_array("reduce", name, value)
    problem = dtype_problem("reduce", [name], [value])
    if problem is not None:
        raise problem
    if len(value.shape) != 2 or value.shape[1] != 4:
        length = "L" if name == "left" else "R"
        raise ValueError(f"reduce: `{name}` must have shape ({length}, 4), got {tuple(value.shape)}")
    return value


@overload
def reduce(
    q: NDArray[FloatT],
    left: NDArray[FloatT] | None = ...,
    right: NDArray[FloatT] | None = ...,
    *,
    return_indices: bool = ...,
    **kwargs: Unpack[KeepDtype],
) -> Union[NDArray[FloatT], tuple[NDArray[FloatT], Union[NDArray[np.intp], None], Union[NDArray[np.intp], None]]]: ...
@overload
def reduce(
    q: ArrayLike,
    left: ArrayLike | None = ...,
    right: ArrayLike | None = ...,
    *,
    return_indices: bool = ...,
    **kwargs: Unpack[UFuncKeywords],
) -> Union[FloatArray, tuple[FloatArray, Union[NDArray[np.intp], None], Union[NDArray[np.intp], None]]]: ...
def reduce(
    q: ArrayLike,
    left: ArrayLike | None = None,
    right: ArrayLike | None = None,
    *,
    return_indices: bool = False,
    **kwargs: Unpack[UFuncKeywords],
) -> Union[FloatArray, tuple[FloatArray, Union[NDArray[np.intp], None], Union[NDArray[np.intp], None]]]:
    """Reduce rotations by symmetry groups: the product ``l ⊗ q ⊗ r`` of smallest angle.

    Of the products with ``l`` in ``left`` and ``r`` in ``right``, the one of the
    smallest rotation angle, as SciPy's ``Rotation.reduce`` chooses it.

    The angle of a unit product is ``2 acos(|w|)``, so the product chosen is the one of
    the largest ``|w|`` (normalized). If ``left`` and ``right`` are the symmetries of two
    objects that ``q`` rotates, the result is the smallest rotation aligning them, up to
    those symmetries. The elements of ``left`` and ``right`` act as rotations (each
    normalized); ``q`` is taken as given, and the result is the product as it comes
    (``|q|`` and the product's sign kept, no ``w >= 0`` rule), as in SciPy.

    Ties go to the first pair in the order of SciPy's ``argmax`` over the grid of
    ``(l, r)``, ``l`` major: the smallest ``left`` index, then the smallest ``right``
    index. Pairs tie exactly when their ``r ⊗ l`` agree up to sign (the scalar part of
    ``l ⊗ q ⊗ r`` is that of ``r ⊗ l ⊗ q``), as many do when both sides are groups: such
    pairs count as one, within rounding, so the first of them is chosen whatever the
    rounding of the products (SciPy's choice among them follows its rounding). A NaN ``q``
    gives NaN (and the pair ``(0, 0)``, NaN counting as the largest, as for ``argmax``).
    An empty group gives NaN and indices ``-1`` (SciPy raises there).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        The rotations to reduce.
    left, right : array_like, shape (L, 4) and (R, 4), optional
        The groups (any sets of rotations: :func:`rotation_group` makes the usual ones),
        each one set for every ``q``; ``None`` is the identity alone.
    return_indices : bool, default False
        Also return the indices in ``left`` and ``right`` of the elements used.
    **kwargs
        numpy ufunc keywords (``out``, ``dtype``, ``casting``, ``axes``, ...); with
        ``return_indices=True``, ``out`` is a tuple of three arrays, the indices
        ``numpy.intp``.

    Returns
    -------
    reduced : ndarray, shape (..., 4)
    left_index, right_index : ndarray of numpy.intp, shape (...), or None
        With ``return_indices=True``: the indices of ``l`` and ``r``; ``None`` for a group
        not given (as in SciPy).

    Examples
    --------
    >>> import numpy as np
    >>> import quatkit as qk
    >>> q = qk.from_axis_angle([0.0, 0.0, 1.0], 0.6 * np.pi)  # 108° about z
    >>> r, i, _ = qk.reduce(q, qk.rotation_group("C4"), return_indices=True)
    >>> print(round(float(np.degrees(qk.angular_distance(qk.identity(), r))), 6), int(i))
    18.0 3
    """
    left, right = _group_argument("left", left), _group_argument("right", right)
    group = _identity_group(q, left, right) if left is None or right is None else None
    args = apart_from_out((q, group if left is None else left, group if right is None else right), kwargs)
    if not return_indices:
        return call("reduce", _core.reduce, *args, **kwargs)
    reduced, left_index, right_index = call("reduce", _core.reduce_indices, *args, **kwargs)
    return reduced, None if left is None else left_index, None if right is None else right_index
