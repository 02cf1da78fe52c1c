"""Default arguments along a core dimension ``n`` of the sequence ufuncs.

The sequence ufuncs (``integrate_path``, ``mean``, ``align_vectors``, ...) have
signatures such as ``(4),(n,3),(n)->(n,4)``, whose length ``n`` must agree between
operands. A façade function's optional or scalar argument along ``n`` (unit weights,
one step length for every step) is made here as a stride-0 view of that length.
Calling the ufuncs and explaining their errors is :func:`._dispatch.call`'s job.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

__all__ = ["steps_like", "weights_like"]


# --------------------------------------------------------- defaults along n


def _loop_dtype(*values: Any) -> np.dtype[Any]:
    """The dtype numpy's type resolution gives these arguments' float loop
    (float32 for float16/bool/small integers, float64 for wider ones)."""
    try:
        return np.result_type(*(np.asarray(v).dtype for v in values), np.float32)
    except TypeError:  # a non-real argument: the ufunc call will say which
        return np.dtype(np.float32)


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


def steps_like(dt: Any, omega: Any, dtype_of: Sequence[Any], kwargs: Mapping[str, Any]) -> Any:
    """``dt`` as given when it has a step axis; a scalar step repeated along omega's
    ``n`` steps (a stride-0 view, nothing copied). A Python number takes the dtype of
    the other arguments' loop, as it would in any ufunc call."""
    if np.ndim(dt) != 0:
        return dt
    n = _length(omega, 2, kwargs, 1)
    if n is None:
        return dt  # omega has no step axis: the ufunc's error will name it
    value = np.asarray(dt, dtype=_loop_dtype(*dtype_of)) if type(dt) in (int, float) else np.asarray(dt)
    return np.broadcast_to(value, (n,))


def weights_like(
    function: str, weights: Any, items: Any, core_ndim: int, kwargs: Mapping[str, Any], position: int = 0
) -> Any:
    """Unit weights along ``items``' sequence axis when ``weights`` is None (a stride-0
    view), else ``weights`` after checking that none is negative."""
    if weights is None:
        n = _length(items, core_ndim, kwargs, position)
        if n is None:
            return np.ones((), dtype=np.float32)  # items has no sequence axis: the ufunc's error names it
        return np.broadcast_to(np.ones((), dtype=_loop_dtype(items)), (n,))
    w = np.asarray(weights)
    if w.dtype.kind in "fiub" and w.size and bool(np.any(w < 0)):
        raise ValueError(f"{function}: `weights` must be non-negative")
    return w
