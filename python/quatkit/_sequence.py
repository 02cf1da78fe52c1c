"""Calling a raw ufunc over a core dimension ``n``, or one variant of a public function,
and explaining its errors.

The sequence ufuncs (``integrate_path``, ``mean``, the keyframe tracks, ...) have
signatures such as ``(4),(n,3),(n)->(n,4)``, whose length ``n`` must agree between
operands. :mod:`._dispatch` explains errors for numeric core shapes only, so these
calls go through :func:`call_sequence`, which does the same for named lengths.
Functions whose options select one of several ufuncs (``slerp`` with ``spins``,
``frame="body"``, ``interpolate``'s tracks) call through :func:`call_as`, so that
an error names the function the user called, not the variant. On the success path
both are the bare ufunc call inside a ``try``; only a refused call is examined.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any, Mapping, Sequence, overload

import numpy as np

from . import _core
from ._dispatch import (
    _NON_REAL_KINDS,
    _call_lazily,
    _core_shapes,
    _expected,
    _prefixed,
    explain,
    holds_dask,
    refuse_lazy_out,
    run,
)

if TYPE_CHECKING:
    from ._core import _TwoOutputs
    from ._typing import FloatArray

__all__ = ["call_as", "call_sequence", "steps_like", "weights_like"]




@overload
def call_sequence(ufunc: _TwoOutputs[Any, Any], /, *args: Any, **kwargs: Any) -> tuple[FloatArray, FloatArray]: ...
@overload
def call_sequence(ufunc: np.ufunc, /, *args: Any, **kwargs: Any) -> FloatArray: ...
def call_sequence(ufunc: np.ufunc, /, *args: Any, **kwargs: Any) -> Any:
    """``ufunc(*args, **kwargs)``, lazily for dask arrays (as :func:`._dispatch.call`),
    with a message naming the argument when it fails."""
    if kwargs:
        refuse_lazy_out(ufunc, kwargs)
    try:
        return run(ufunc.__name__, ufunc, args, kwargs)
    except Exception as exc:
        if holds_dask(*args, kwargs.get("out")):
            return _call_lazily(ufunc, args, kwargs)
        if not isinstance(exc, (ValueError, TypeError)):
            raise
        raise explain_sequence(ufunc, args, kwargs, exc) from None


@overload
def call_as(name: str, ufunc: _TwoOutputs[Any, Any], /, *args: Any, **kwargs: Any) -> tuple[FloatArray, FloatArray]: ...
@overload
def call_as(name: str, ufunc: np.ufunc, /, *args: Any, **kwargs: Any) -> FloatArray: ...
def call_as(name: str, ufunc: np.ufunc, /, *args: Any, **kwargs: Any) -> Any:
    """``ufunc(*args, **kwargs)`` on behalf of the public function ``name``: lazily for
    dask arrays, errors explained as by :func:`call_sequence` or
    :func:`._dispatch.call`, led by ``name``."""
    if kwargs:
        refuse_lazy_out(ufunc, kwargs)
    try:
        return run(name, ufunc, args, kwargs)
    except Exception as exc:
        if holds_dask(*args, kwargs.get("out")):
            try:
                return _call_lazily(ufunc, args, kwargs)
            except (ValueError, TypeError) as lazy:
                raise _renamed(name, ufunc, lazy) from None
        if not isinstance(exc, (ValueError, TypeError)):
            raise
        named = re.search(r"[A-Za-z]", ufunc.signature or "") is not None
        raise _renamed(name, ufunc, (explain_sequence if named else explain)(ufunc, args, kwargs, exc)) from None


def _renamed(name: str, ufunc: np.ufunc, exc: Exception) -> Exception:
    """``exc`` led by the public function's ``name`` instead of the ufunc's."""
    text, prefix = str(exc), f"{ufunc.__name__}: "
    kind = TypeError if isinstance(exc, TypeError) else ValueError  # numpy's subclasses take other arguments
    return kind(f"{name}: {text[len(prefix):]}" if text.startswith(prefix) else text)


def explain_sequence(ufunc: np.ufunc, args: Sequence[Any], kwargs: dict[str, Any], exc: Exception) -> Exception:
    """An exception of the same kind as ``exc`` that names the offending argument."""
    name = ufunc.__name__
    names = _core.ARGUMENTS.get(name, tuple(f"x{i + 1}" for i in range(len(args))))
    in_cores, out_cores = _core_shapes(ufunc.signature or "->")

    if isinstance(exc, TypeError):
        for arg_name, value in zip(names, args):
            dtype = getattr(value, "dtype", None)
            if dtype is None:
                try:
                    dtype = np.asarray(value).dtype
                except Exception:
                    continue
            if isinstance(dtype, np.dtype) and dtype.kind in _NON_REAL_KINDS:
                return TypeError(
                    f"{name}: `{arg_name}` must be a real number array (computed in float32 or float64), got {dtype}"
                )
        return _prefixed(name, exc)
    if kwargs.get("axes") is not None or kwargs.get("axis") is not None:
        return _prefixed(name, exc)  # core axes moved: numpy's message says it best

    lengths: dict[str, tuple[int, str]] = {}  # named length -> (value, argument that set it)
    loops: list[tuple[str, tuple[int, ...], tuple[int, ...]]] = []
    for arg_name, value, core in zip(names, args, in_cores):
        try:
            shape = tuple(np.shape(value))
        except Exception:
            return _prefixed(name, exc)
        if len(shape) < len(core):
            return ValueError(f"{name}: `{arg_name}` must have shape {_expected(core)}, got {shape}")
        tail = shape[len(shape) - len(core) :]
        for want, got in zip(core, tail):
            if isinstance(want, int) and want != got:
                return ValueError(f"{name}: `{arg_name}` must have shape {_expected(core)}, got {shape}")
            if isinstance(want, str):
                if want in lengths and lengths[want][0] != got:
                    length, source = lengths[want]
                    return ValueError(
                        f"{name}: `{arg_name}` must have shape {_expected(core)} with {want} = {length} "
                        f"as in `{source}`, got {shape}"
                    )
                lengths.setdefault(want, (got, arg_name))
        loops.append((arg_name, shape[: len(shape) - len(core)], shape))

    for j in range(1, len(loops)):
        for k in range(j):
            try:
                np.broadcast_shapes(loops[k][1], loops[j][1])
            except ValueError:
                (a, _, sa), (b, _, sb) = loops[k], loops[j]
                return ValueError(f"{name}: cannot broadcast `{a}` with shape {sa} against `{b}` with shape {sb}")

    out = kwargs.get("out")
    if out is not None:
        outs = out if isinstance(out, tuple) else (out,)
        loop_shape = np.broadcast_shapes(*(s for _, s, _ in loops)) if loops else ()
        for k, (array, core) in enumerate(zip(outs, out_cores)):
            if array is None:
                continue
            wanted = tuple(loop_shape) + tuple(lengths.get(d, (d, ""))[0] if isinstance(d, str) else d for d in core)
            got = tuple(np.shape(array))
            if got != wanted:
                label = "out" if len(outs) == 1 else f"out[{k}]"
                return ValueError(f"{name}: `{label}` must have shape {wanted}, got {got}")
    return _prefixed(name, exc)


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
