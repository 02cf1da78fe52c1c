"""Types shared by the façade's signatures.

Each public function has two overloads: arrays of one float dtype in, arrays of
that dtype out (``NDArray[np.float64]`` for float64, ``NDArray[np.float32]`` for
float32), keyed on :data:`FloatT`; anything else array-like in, :data:`FloatArray`
out. Only the keywords that cannot change the result's dtype (:class:`KeepDtype`)
keep the first overload; ``out=``, ``dtype=`` and ``signature=`` select the second.
scripts/generate.py writes both from the implementation's signature.
Python floats beside a float32 array keep it float32, as numpy's casting does, so
scalar-core arguments (``t`` of :func:`~quatkit.power`, ``angle`` of
:func:`~quatkit.from_axis_angle`) accept ``float`` in the first overload.

Two runtime facts the types round off: a function with a scalar core (``norm``,
``dot``...) returns a numpy scalar, not a 0-d array, for a single quaternion; and
dask arrays in give dask arrays out (typed as the arrays they compute to).

This module is imported by the façade only when type checking.
"""

from __future__ import annotations

from typing import Any, Literal, Tuple, TypedDict, TypeVar, Union

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

__all__ = [
    "FloatT",
    "FloatArray",
    "IndexArrayLike",
    "KeepDtype",
    "UFuncKeywords",
    "KeepDtypeNoAxis",
    "UFuncKeywordsNoAxis",
    "KeepDtypeNoAxesOrder",
    "UFuncKeywordsNoAxesOrder",
]

#: The two dtypes quatkit computes in.
FloatT = TypeVar("FloatT", np.float32, np.float64)

#: What a quatkit function returns for inputs of no single float dtype: a float32 or
#: float64 array, as numpy's casting rules pick.
FloatArray = NDArray[np.floating[Any]]

#: An integer array-like of indices (``bones`` of :func:`~quatkit.skin`): kept as it is
#: in both overloads, whatever the float dtype of the other arguments.
IndexArrayLike = Union[NDArray[np.integer[Any]], ArrayLike]


class _Placement(TypedDict, total=False):
    axes: list[Union[int, Tuple[int, ...]]]
    keepdims: bool
    casting: Literal["no", "equiv", "safe", "same_kind", "unsafe"]
    order: Literal["K", "A", "C", "F"]
    subok: bool


class KeepDtype(_Placement, total=False):
    """The numpy ufunc keywords that leave the result's dtype the inputs' own.

    See :ref:`numpy's ufunc keyword arguments <ufuncs.kwargs>`: they mean exactly
    what they mean for a numpy gufunc such as ``np.matmul``. ``axes`` places the core
    dimensions (the quaternion's 4, the matrix's 3 x 3) elsewhere than at the end;
    ``axis`` does so for functions whose operands share one core dimension.
    (Generalized ufuncs take no ``where``.)
    """

    axis: int


class UFuncKeywords(KeepDtype, total=False):
    """Every numpy ufunc keyword a quatkit function passes through: :class:`KeepDtype`
    and those that choose the result's dtype or array (``out``, ``dtype``,
    ``signature``). ``out`` is a tuple of arrays for functions with two outputs."""

    out: Union[NDArray[Any], Tuple[NDArray[Any], ...], None]
    dtype: DTypeLike
    signature: Union[str, Tuple[DTypeLike, ...], None]


class KeepDtypeNoAxis(_Placement, total=False):
    """:class:`KeepDtype` for a function with an argument named ``axis``
    (:func:`~quatkit.from_axis_angle`), where numpy's ``axis=`` does not apply."""


class UFuncKeywordsNoAxis(KeepDtypeNoAxis, total=False):
    """:class:`UFuncKeywords` without ``axis`` (see :class:`KeepDtypeNoAxis`)."""

    out: Union[NDArray[Any], Tuple[NDArray[Any], ...], None]
    dtype: DTypeLike
    signature: Union[str, Tuple[DTypeLike, ...], None]


class KeepDtypeNoAxesOrder(TypedDict, total=False):
    """:class:`KeepDtype` for a function with arguments named ``axes`` and ``order``
    (:func:`~quatkit.from_davenport`), where numpy's ``axes=``, ``axis=`` and
    ``order=`` do not apply."""

    keepdims: bool
    casting: Literal["no", "equiv", "safe", "same_kind", "unsafe"]
    subok: bool


class UFuncKeywordsNoAxesOrder(KeepDtypeNoAxesOrder, total=False):
    """:class:`UFuncKeywords` without ``axes``, ``axis`` and ``order`` (see
    :class:`KeepDtypeNoAxesOrder`)."""

    out: Union[NDArray[Any], Tuple[NDArray[Any], ...], None]
    dtype: DTypeLike
    signature: Union[str, Tuple[DTypeLike, ...], None]
