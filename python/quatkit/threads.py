"""The thread pool that splits large batches (inside the extension, no OpenMP)."""

from __future__ import annotations

from . import _core

__all__ = ["set_num_threads", "get_num_threads"]


def set_num_threads(n: int) -> None:
    """Split large batches over ``n`` threads (the calling thread included).

    The default is the number of CPUs this process may run on, or the
    ``QUATKIT_NUM_THREADS`` environment variable when set. Results are
    bit-identical for every thread count; small batches always run on the calling
    thread alone. The setting survives ``fork``. Lowering the count parks the
    threads beyond it (asleep, using no CPU) rather than ending them, so that
    changing it back is free; a process that is never to start one can set
    ``QUATKIT_NUM_THREADS=1`` before it imports quatkit.

    Parameters
    ----------
    n : int
        A positive number of threads.

    Examples
    --------
    >>> import quatkit as qk
    >>> before = qk.get_num_threads()
    >>> qk.set_num_threads(1)
    >>> qk.get_num_threads()
    1
    >>> qk.set_num_threads(before)
    """
    if isinstance(n, bool) or not isinstance(n, int):
        raise TypeError(f"set_num_threads: `n` must be an int, got {type(n).__name__}")
    _core.set_num_threads(n)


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
