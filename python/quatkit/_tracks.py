"""Keyframe tracks: what the façade checks and prepares before a track ufunc runs.

Shared by ``interpolate`` (rotations) and ``interpolate_poses`` (poses): the times and
keys checked by shape and kind, the times checked increasing in the precision the kernel
will see them in, the keys' hemispheres made consistent, and the lazy call over a dask
``t``. Each message leads with the public function's name.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ._dispatch import apply_gufunc, as_array, dtype_problem, holds_dask, loop_dtypes, named, no_lazy_out

__all__ = ["track_arrays", "increasing_times", "track_lazily", "consistent_hemispheres"]


def track_arrays(function: str, times: Any, keys: Mapping[str, tuple[Any, int]]) -> tuple[Any, list[Any]]:
    """times (K,) and each of ``keys`` (name: (array, width)) of shape (K, width), their
    kinds and shapes checked: numpy arrays, keys of a float dtype, or the dask arrays as
    given (checked from their metadata)."""
    arrays = {"times": times, **{name: value for name, (value, _) in keys.items()}}
    arrays = {arg: value if holds_dask(value) else as_array(function, arg, value) for arg, value in arrays.items()}
    for arg, value in arrays.items():
        if value.dtype.kind not in "fiub":
            raise TypeError(
                f"{function}: `{arg}` must be a real number array (computed in float32 or float64), got {value.dtype}"
            )
    times_array = arrays["times"]
    if times_array.ndim != 1:
        raise ValueError(f"{function}: `times` must have shape (K,), got {times_array.shape}")
    key_arrays = []
    for name, (_, width) in keys.items():
        key = arrays[name]
        if key.shape != (times_array.shape[0], width) and not any(map(math.isnan, key.shape + times_array.shape)):
            raise ValueError(
                f"{function}: `{name}` must have shape (K, {width}) with K = {times_array.shape[0]} as in `times`, "
                f"got {key.shape}"
            )
        if key.dtype.kind != "f" and not holds_dask(key):
            key = key.astype(np.result_type(key.dtype, np.float32))
        key_arrays.append(key)
    return times_array, key_arrays


def increasing_times(
    function: str, track: np.ufunc, times: np.ndarray[Any, Any], operands: tuple[Any, ...], kwargs: Mapping[str, Any]
) -> np.ndarray[Any, Any]:
    """``times`` as the kernel sees them, in the loop's dtype, checked there to be
    strictly increasing and finite along the last axis (a track's (K,), or (..., n)
    sample times, each row on its own; a message indexes the row too). ``operands`` are the track's call's (``times``
    first), for the loop numpy picks for them (``dtype=`` and ``casting=`` included).

    Without ``dtype=`` or ``signature=``, float times go to a loop at least as wide
    as theirs, which holds them exactly: they are checked as given, sparing the
    loop's resolution (which costs more than the check itself).
    """
    loop = times.dtype
    if times.dtype.kind != "f" or "dtype" in kwargs or "signature" in kwargs:
        try:
            loop = loop_dtypes(track, operands, dict(kwargs))[-1]
        except TypeError:  # no loop for these dtypes: the track's call says which argument
            pass
    seen = times
    if loop != times.dtype:
        with np.errstate(over="ignore"):  # a time beyond float32's range: reported as infinite below
            seen = times.astype(loop)
    # Along the last axis: a track's (K,) times, or a batch (..., n) of sample times.
    increasing = seen[..., 1:] > seen[..., :-1]
    if not increasing.all():
        *row, last = np.unravel_index(int(np.argmin(increasing)), increasing.shape)
        i = int(last)
        at = _indexer(row)
        if times[at(i)] < times[at(i + 1)]:  # distinct as given: the conversion made them equal
            raise ValueError(
                f"{function}: `times` must be strictly increasing in {seen.dtype}, the loop's precision; "
                f"times[{_shown(row, i)}] == times[{_shown(row, i + 1)}] after conversion from {times.dtype}"
            )
        raise ValueError(
            f"{function}: `times` must be strictly increasing, got times[{_shown(row, i)}] = {times[at(i)]}, "
            f"times[{_shown(row, i + 1)}] = {times[at(i + 1)]}"
        )
    n = seen.shape[-1] if seen.ndim else 0
    for end in (0, n - 1) if n else ():  # increasing: only an end can be infinite
        ends = np.isfinite(seen[..., end])
        if not ends.all():
            row = list(np.unravel_index(int(np.argmin(ends)), ends.shape))
            at = _indexer(row)
            converted = f" after conversion from {times.dtype}" if math.isfinite(times[at(end)]) else ""
            raise ValueError(
                f"{function}: `times` must be finite, got times[{_shown(row, end)}] = {seen[at(end)]}{converted}"
            )
    return seen


def _indexer(row: list[Any]) -> Any:
    """The index of element i along the last axis in the batch row ``row`` of times."""
    return lambda i: (*(int(r) for r in row), i)


def _shown(row: list[Any], i: int) -> str:
    return ", ".join(str(int(k)) for k in (*row, i))


def track_lazily(
    function: str,
    evaluate: Any,
    track: np.ufunc,
    signature: str,
    arguments: Mapping[str, Any],
    loop_operands: tuple[Any, ...],
    kwargs: Mapping[str, Any],
) -> Any:
    """The track function ``evaluate`` (``function``'s public name, ``signature`` its
    gufunc signature over ``arguments``: the track, then the queries ``t``) as a dask
    graph over the chunks of ``t``, each chunk given the whole track: shapes and dtypes
    are checked now (the loop ``track`` would run for ``loop_operands``), times when a
    chunk is computed."""
    if kwargs.get("out") is not None:
        raise no_lazy_out(function)
    names, values = tuple(arguments), list(arguments.values())
    try:
        loop = loop_dtypes(track, loop_operands, dict(kwargs))[-1]
    except TypeError as exc:
        problem = dtype_problem(function, names, values)
        raise problem or named(function, exc, track) from None
    t = values[-1]
    values[-1] = np.asarray(t, dtype=loop) if type(t) in (int, float) else t  # a weak scalar, as in _dispatch
    return apply_gufunc(evaluate, signature, values, dict(kwargs), [loop] * track.nout, name=function)


def consistent_hemispheres(keys: np.ndarray[Any, Any]) -> np.ndarray[Any, Any]:
    """keys with each one negated where needed so that neighbours have p·q >= 0: the
    parity of the sign changes up to each key says whether it flips."""
    flips = np.einsum("ij,ij->i", keys[1:], keys[:-1]) < 0
    if not flips.any():
        return keys
    sign = np.where(np.logical_xor.accumulate(flips), -1, 1).astype(keys.dtype)
    consistent = keys.copy()
    consistent[1:] *= sign[:, None]
    return consistent
