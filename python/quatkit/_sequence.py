"""Default arguments along a core dimension ``n`` of the sequence ufuncs.

The sequence ufuncs (``integrate_path``, ``mean``, ``align_vectors``, ...) have
signatures such as ``(4),(n,3),(n)->(n,4)``, whose length ``n`` must agree between
operands. A façade function's optional or scalar argument along ``n`` (unit weights,
one step length for every step) is made here as a stride-0 view of that length.
Calling the ufuncs and explaining their errors is :func:`._dispatch.call`'s job.
"""

from __future__ import annotations

import functools
from typing import Any, Mapping, Sequence

import numpy as np

from ._dispatch import as_array, dtype_of, holds_dask

__all__ = ["apart_from_out", "steps_like", "weights_like"]


# --------------------------------------------------------- defaults along n


def _loop_dtype(*values: Any, weak: int | float | None = None) -> np.dtype[Any]:
    """The dtype numpy's type resolution gives these arguments' float loop: the first of
    float32 and float64 their promoted type casts to safely (float32 for float16/bool/small
    integers, float64 for wider ones), with a Python number ``weak`` among them promoted as
    numpy promotes one (NEP 50: a float beside integers alone makes float64). Read from
    ``.dtype`` where there is one, so a dask array is not computed for it."""
    dtypes = [d for d in (dtype_of(v) for v in values) if d is not None]
    try:
        found = np.result_type(*dtypes, *(() if weak is None else (weak,)))
    except (TypeError, ValueError):  # a non-real argument, or none: the ufunc call will say
        return np.dtype(np.float32)
    return np.dtype(np.float32) if np.can_cast(found, np.float32, "safe") else np.dtype(np.float64)


def _length(value: Any, core_ndim: int, kwargs: Mapping[str, Any], position: int) -> int | None:
    """The length n of ``value``'s sequence axis (the first of its ``core_ndim`` core
    axes, moved by ``axes=`` if given); None when ``value`` has too few axes."""
    shape = np.shape(value)
    axes = kwargs.get("axes")
    if axes is not None:
        try:
            return int(shape[tuple(axes[position])[0]])
        except Exception:
            return None
    return int(shape[-core_ndim]) if len(shape) >= core_ndim else None


def steps_like(function: str, dt: Any, omega: Any, dtype_of: Sequence[Any], kwargs: Mapping[str, Any]) -> Any:
    """``dt`` as given when it has a step axis; a scalar step repeated along omega's
    ``n`` steps (a stride-0 view, nothing copied). A Python number takes the dtype of
    the other arguments' loop, as it would in any ufunc call."""
    if type(dt) in (int, float):
        dt = np.asarray(dt, dtype=_loop_dtype(*dtype_of, weak=dt))
    elif not holds_dask(dt):
        dt = as_array(function, "dt", dt)
    if dt.ndim != 0:
        return dt
    n = _length(omega, 2, kwargs, 1)
    if n is None:
        return dt  # omega has no step axis: the ufunc's error will name it
    return np.broadcast_to(dt, (n,))  # dask's broadcast_to for a dask dt


def weights_like(
    function: str, weights: Any, items: Any, core_ndim: int, kwargs: Mapping[str, Any], position: int = 0
) -> Any:
    """Unit weights along ``items``' sequence axis when ``weights`` is None (a stride-0
    view), else ``weights`` checked to have none negative: at once for numpy input,
    chunk by chunk as they are computed for a dask array (which stays lazy)."""
    if weights is None:
        n = _length(items, core_ndim, kwargs, position)
        if n is None:
            return np.ones((), dtype=np.float32)  # items has no sequence axis: the ufunc's error names it
        return np.broadcast_to(np.ones((), dtype=_loop_dtype(items)), (n,))
    if holds_dask(weights):
        if weights.dtype.kind not in "fiub":
            return weights  # the ufunc call names the dtype
        return weights.map_blocks(functools.partial(_non_negative, function), dtype=weights.dtype)
    return _non_negative(function, as_array(function, "weights", weights))


def _non_negative(function: str, w: np.ndarray[Any, Any]) -> np.ndarray[Any, Any]:
    """``w``, checked: no weight below 0 (NaN passes, as in the kernel's sums)."""
    if w.dtype.kind in "fiub" and w.size and bool(np.any(w < 0)):
        raise ValueError(f"{function}: `weights` must be non-negative")
    return w


# ------------------------------------------------------- outputs over inputs


def apart_from_out(args: Sequence[Any], kwargs: Mapping[str, Any]) -> tuple[Any, ...]:
    """``args`` with a copy in place of each numpy array that may share memory with
    an ``out=`` array: for ufuncs whose output element reads more than its own
    input element (a whole track, a path's steps, a sequence's ``n`` items).

    numpy copies an input that overlaps an output itself, except when the two are
    the same array (same address, shape and strides), which it takes as safe for
    elementwise work: ``interpolate(times, keys, t, out=keys)`` would overwrite the
    keys it still reads. The test is :func:`numpy.may_share_memory` (the arrays'
    address ranges; no exact solve), so a false positive costs one copy of an input
    and nothing else. Without ``out=``, ``args`` comes back as it was.
    """
    out = kwargs.get("out")
    if out is None:
        return tuple(args)
    outs = [o for o in (out if isinstance(out, tuple) else (out,)) if isinstance(o, np.ndarray)]
    return tuple(
        a.copy() if isinstance(a, np.ndarray) and any(np.may_share_memory(a, o) for o in outs) else a for a in args
    )
