"""The thread pool that splits large batches (inside the extension, no OpenMP)."""

from __future__ import annotations

import numbers
import operator
from typing import SupportsIndex

import numpy as np

from . import _core

__all__ = ["set_num_threads", "get_num_threads", "MAX_NUM_THREADS"]

#: The most threads :func:`set_num_threads` and ``QUATKIT_NUM_THREADS`` accept:
#: 4 × ``os.cpu_count()``, at most 1024.
MAX_NUM_THREADS: int = int(_core.MAX_NUM_THREADS)


def set_num_threads(n: SupportsIndex) -> None:
    """Split large batches over ``n`` threads (the calling thread included).

    ``n`` is an integer (a Python or numpy integer, not a bool or a float) from 1 to
    the maximum, ``MAX_NUM_THREADS`` = 4 × ``os.cpu_count()`` and at most 1024:
    more threads than that only wait for a core. The default is the number of CPUs
    this process may run on, or the ``QUATKIT_NUM_THREADS`` environment variable
    when set; a value of it that is not an integer within the same bounds is
    ignored (the default is used) with a ``RuntimeWarning`` at import. Results are
    bit-identical for every thread count; small batches always run on the calling
    thread alone. The setting survives ``fork``. Lowering the count parks the
    threads beyond it (asleep, using no CPU) rather than ending them, so that
    changing it back is free; a process that is never to start one can set
    ``QUATKIT_NUM_THREADS=1`` before it imports quatkit.

    Parameters
    ----------
    n : int
        The number of threads, ``1 <= n <= MAX_NUM_THREADS``.

    Raises
    ------
    TypeError
        If ``n`` is not an integer.
    ValueError
        If ``n`` is outside ``[1, MAX_NUM_THREADS]``.

    Examples
    --------
    >>> import quatkit as qk
    >>> before = qk.get_num_threads()
    >>> qk.set_num_threads(1)
    >>> qk.get_num_threads()
    1
    >>> qk.set_num_threads(before)
    >>> import os
    >>> from quatkit.threads import MAX_NUM_THREADS
    >>> MAX_NUM_THREADS == min(4 * os.cpu_count(), 1024)
    True
    """
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, numbers.Integral):
        raise TypeError(f"set_num_threads: `n` must be an integer, got {type(n).__name__}")
    _core.set_num_threads(operator.index(n))


def get_num_threads() -> int:
    """The number of threads large batches are split over.

    Returns
    -------
    int
        At least 1; see :func:`set_num_threads`.

    Examples
    --------
    >>> import quatkit as qk
    >>> qk.get_num_threads() >= 1
    True
    """
    return int(_core.get_num_threads())
