"""Calling a raw ufunc from the façade: one call path for every public function.

Every façade function ends in ``call(function, ufunc, *args, **kwargs)``: the ufunc
call on behalf of the public function ``function``, whose name then leads every
message, whichever compiled variant runs (``slerp_spins`` for ``slerp(spins=)``, a
track for ``interpolate``, one of 48 Euler ufuncs). The success path is the ufunc
call inside a ``try``, in an error state that makes floating-point warnings point
at the caller's line (see "floating-point warnings" below). Only when the call
raises does :func:`call` look further. Then either an argument is a dask array, and
the call is rebuilt lazily with :func:`dask.array.apply_gufunc`, or numpy refused
the arguments, and :func:`explain` works out which one was wrong and says so by
name (numpy's own messages name only an operand index), for fixed core sizes
(``(4)``, ``(3,3)``) and for lengths that operands share (``(n,4)``) alike.

Why dask arrays are found in the ``except`` branch
--------------------------------------------------
A dask array handed to a numpy gufunc goes to dask's ``__array_ufunc__``, which
calls ``apply_gufunc`` without output dtypes. dask then infers them by calling the
ufunc on size-1 stand-ins, which every quatkit gufunc refuses (a core dimension of
fixed size 4 or 3 cannot be 1: dask issue 5097), and dask raises ``ValueError``.
So numpy inputs never pay for a dask check: no argument is inspected before the
call succeeds.
dask's own route can succeed only when every dask argument has a scalar core (as
``power(list_q, dask_t)``); it then computes the right numbers by dask's own
rules, so it is left alone. The one thing checked before the call is a dask
``out=`` (see :func:`call`), and only when keywords are given.

Why each ufunc call is routed, not each façade function
-------------------------------------------------------
A façade function that makes several ufunc calls (``to_euler(..., degrees=True)``
and the interpolation and motion functions) works on dask arrays because each of
its ufunc calls comes through :func:`call` and returns a dask array, and the glue
between them is numpy functions that dask implements (arithmetic, ``np.rad2deg``,
``np.where``, ``np.stack``...: NEP 13 and NEP 18 dispatch). The whole function
becomes one lazy graph, with no second signature per façade function to keep in
step with the kernels. The rule for façade code is therefore: glue with numpy
functions, never ``np.asarray``/``np.ascontiguousarray`` of an input or writes into
one (``out=`` of the caller's array is fine: dask refuses ``out=`` up front). A
function whose glue cannot be lazy (say, a search over a whole keyframe axis) can
check :func:`holds_dask` and hand itself to :func:`apply_gufunc` with its own
signature, so that it runs blockwise on numpy chunks.

dask itself is imported only once a dask array has been seen: ``import quatkit``
never imports it (``sys.modules`` is consulted, never an import).
"""

from __future__ import annotations

import copyreg
import functools
import importlib
import math
import re
import sys
import warnings
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence, TypeVar, Union, overload

import numpy as np

from . import _core

if TYPE_CHECKING:
    from ._core import _TwoOutputs
    from ._typing import FloatArray

__all__ = [
    "call",
    "raw_first",
    "chosen_first",
    "variants",
    "explain",
    "named",
    "as_array",
    "dtype_problem",
    "dtype_of",
    "loop_dtypes",
    "holds_dask",
    "apply_gufunc",
    "no_lazy_out",
]

# Kinds numpy would never cast to a float loop: complex, object, bytes, str, void,
# datetime, timedelta.
_NON_REAL_KINDS = frozenset("cOSUVMm")


_Function = TypeVar("_Function", bound=Callable[..., Any])


def raw_first(
    ufunc: np.ufunc, *, cores_only: bool = False, direct_only: bool = False, homogeneous: bool = False
) -> Callable[[_Function], _Function]:
    """Decorator: the façade function as an entry point that calls ``ufunc`` itself.

    For a function that, given exactly the ufunc's inputs by position and no keyword,
    only calls the ufunc: such a call then goes to the ufunc from C, with no Python
    frame, and a small one on exact float arrays, lists or tuples straight to the
    ufunc's loop (cpp/entry.hpp, the small-call fast path). Every other call, and one
    the ufunc refuses (``ValueError``, ``TypeError``), runs the function, which names
    the bad argument (:func:`call`) or routes dask arrays. The entry point passes for
    the function (inspect, doctest, help, pickling); what differs is in cpp/entry.hpp.

    ``direct_only``: the ufunc runs from C on the small-call fast path alone; a bare
    call that path declines runs the function (``pose_power``, ``sclerp``: dask's own
    route for a lazy argument of no core dimension fails on their two outputs with an
    error only :func:`call` reroutes).

    ``cores_only``: the function is the ufunc call only on inputs of their core's
    dimensions alone (``make_continuous``, whose sequence axis is the first): a bare
    call on such inputs that the fast path takes runs there, every other call runs the
    function.

    ``homogeneous``: as ``direct_only``, for a function whose input is homogeneous
    matrices it checks with an error of its own (``pose_from_matrix``): the fast path
    also declines a call with a last row other than exactly ``[0, 0, 0, 1]``, and the
    function raises.
    """

    def decorate(function: _Function) -> _Function:
        return _core.entry_point_for(
            function, ufunc, cores_only=cores_only, direct_only=direct_only, homogeneous=homogeneous
        )

    return decorate


def chosen_first(table: Variants, *, axes_bound: float | None = None) -> Callable[[_Function], _Function]:
    """Decorator: the façade function as an entry point whose option picks the ufunc
    from ``table``, for a function that, given its inputs by position and no keyword,
    only calls the ufunc its option picks.

    An option that follows the inputs (``from_euler(angles, seq)``): a bare call is the
    inputs and the option by position, or the inputs alone where the option has a
    default; a small one on exact float arrays, lists or tuples runs the chosen ufunc's
    loop from C (cpp/entry.hpp, the small-call fast path), and every other call, or one
    that path declines (floating-point flags among them), runs the function. A
    keyword-only option (``slerp(..., spins=None)``): the entry point of
    :func:`raw_first` on its default's ufunc, ``direct_only`` where that ufunc has
    another name than the function (numpy's warnings would name it). The option's
    position and default are read off the function.

    ``axes_bound``: the second input is a set of Davenport axes that the function
    checks (``from_davenport``); the fast path takes a call only where every set passes
    that check with this bound, and leaves the others to the function and its error.
    """

    def decorate(function: _Function) -> _Function:
        code: Any = function.__code__
        keyword_only = code.co_varnames[code.co_argcount : code.co_argcount + code.co_kwonlyargcount]
        if table.option in keyword_only:
            ufunc = table[(function.__kwdefaults__ or {})[table.option]]
            return raw_first(ufunc, direct_only=ufunc.__name__ != function.__name__)(function)
        choices = {value: ufunc for value, ufunc in table.items() if isinstance(value, str)}
        nin = next(iter(choices.values())).nin
        if code.co_varnames[nin] != table.option:
            raise TypeError(f"{function.__name__}: `{table.option}` must follow the {nin} inputs")
        defaults: tuple[Any, ...] = function.__defaults__ or ()
        first_default = code.co_argcount - len(defaults)
        default = defaults[nin - first_default] if nin >= first_default else None
        return _core.entry_point_choosing(function, choices, default=default, axes_bound=axes_bound)

    return decorate


class Variants(Mapping[Any, np.ufunc]):
    """The compiled variants among which one option of a façade function chooses:
    ``value -> ufunc``, with ``...`` for an option that is an array argument when given
    (``slerp``'s ``spins``). Made by :func:`variants`."""

    def __init__(self, function: str, option: str, table: Mapping[Any, np.ufunc], expected: str | None) -> None:
        self.function, self.option = function, option
        self._table: dict[Any, np.ufunc] = dict(table)
        names = [repr(value) for value in self._table if value is not None and value is not ...]
        self._expected = expected or (", ".join(names[:-1]) + " or " + names[-1] if len(names) > 1 else "".join(names))

    def __getitem__(self, value: Any) -> np.ufunc:
        return self._table[value]

    def __iter__(self) -> Any:
        return iter(self._table)

    def __len__(self) -> int:
        return len(self._table)

    def pick(self, value: Any) -> np.ufunc:
        """The ufunc of ``value``, or ``ValueError`` naming the function, the option and
        the values it takes."""
        ufunc: np.ufunc | None = self._table.get(value) if isinstance(value, str) else None
        if ufunc is None:
            raise ValueError(f"{self.function}: `{self.option}` must be {self._expected}, got {value!r}")
        return ufunc


#: Every option table of the façade, ``function -> Variants``, in definition order: the
#: one place that says which compiled variant each option value runs (the tests'
#: registry derives its rows from it).
VARIANTS: dict[str, Variants] = {}


def variants(function: str, option: str, table: Mapping[Any, np.ufunc], expected: str | None = None) -> Variants:
    """Registers and returns the table by which ``option`` of the public function
    ``function`` picks its ufunc. ``expected`` describes the valid values in the error
    message (by default the table's string keys, quoted)."""
    if function in VARIANTS:
        raise RuntimeError(f"{function} has an option table already")
    VARIANTS[function] = table = Variants(function, option, table, expected)
    return table


@overload
def call(
    function: str, ufunc: _TwoOutputs[Any, Any], /, *args: Any, **kwargs: Any
) -> tuple[FloatArray, FloatArray]: ...
@overload
def call(function: str, ufunc: np.ufunc, /, *args: Any, **kwargs: Any) -> FloatArray: ...
def call(function: str, ufunc: np.ufunc, /, *args: Any, **kwargs: Any) -> Any:
    """``ufunc(*args, **kwargs)`` on behalf of the public function ``function``.

    ``kwargs`` are the ufunc's keywords, passed on as given. Floating-point warnings
    point at the caller's line and, as errors, name ``function`` (the state of
    :func:`_reporting_state`); dask arrays give a lazy call (:func:`_call_lazily`); a
    refused call raises the error :func:`explain` gives, led by ``function``.
    """
    if kwargs:
        out = kwargs.get("out")
        if out is not None and type(out) is not np.ndarray and holds_dask(out):
            # Never let numpy see a dask `out`: dask's dtype inference would call the
            # ufunc with it again, and again, each error message quoting the last,
            # until memory runs out.
            raise no_lazy_out(function)
    try:
        if _extobj_contextvar is None:
            return _call_in_errstate(function, ufunc, args, kwargs)
        current = _extobj_contextvar.get()
        cached = _STATES.get(function)
        if cached is None or cached[0] is not current:
            cached = _STATES[function] = (current, _reporting_state(function, _get_extobj_dict()))
        run = _DIRECT_FIRST.get(ufunc) or _direct_first(ufunc)
        if cached[1] is None:
            return run(*args, **kwargs)
        token = _extobj_contextvar.set(cached[1])
        try:
            return run(*args, **kwargs)
        finally:
            _extobj_contextvar.reset(token)
    except Exception as exc:
        if holds_dask(*args, kwargs.get("out")):
            return _call_lazily(function, ufunc, args, kwargs)
        if isinstance(exc, FloatingPointError) and function != ufunc.__name__:
            raise _floating_point_error(function, ufunc, exc) from None
        if isinstance(exc, (ValueError, TypeError)):
            raise explain(function, ufunc, args, kwargs, exc) from None
        raise


# ------------------------------------------------------ floating-point warnings
#
# numpy issues a ufunc's "invalid value encountered in <ufunc>" warning with
# stacklevel 1: at the Python frame that called the ufunc. From a façade function
# that frame is quatkit's own, and the ufunc may be a variant (slerp_spins,
# track_slerp). So for the error kinds whose mode is "warn", :func:`call` switches
# them to "call" for the one ufunc call, with an errcall (:class:`_Reporter`) that
# warns at the first frame outside quatkit and names the public function; and a
# FloatingPointError ("raise") is given the public function's name. Every other
# mode ("ignore", "raise", "print", "log", a user's "call") keeps its meaning, a
# user's errcall included: the reporter passes its calls on. The bare call of an
# entry point (cpp/entry.hpp) that calls the ufunc from C gets numpy's own warning at
# the caller's line, naming the ufunc, the function's namesake: it never comes here.
# One whose entry point runs only the direct path (direct_only, chosen_first) runs the
# function where that path meets a flag, and so comes here.

# numpy >= 2 keeps the error state in a context variable of opaque, immutable
# objects; older numpy (or one that moves these names) gets np.errstate on every call.
_umath: Any = sys.modules.get("numpy._core.umath") or sys.modules.get("numpy.core.umath")
_extobj_contextvar: Any = getattr(_umath, "_extobj_contextvar", None)
_get_extobj_dict: Any = getattr(_umath, "_get_extobj_dict", None)
_make_extobj: Any = getattr(_umath, "_make_extobj", None)
if _get_extobj_dict is None or _make_extobj is None:
    _extobj_contextvar = None

#: numpy's names of the error kinds in an errcall, and its errstate keywords.
_KINDS = {"divide by zero": "divide", "overflow": "over", "underflow": "under", "invalid value": "invalid"}

#: public function -> (the caller's error state, the state to run its ufuncs in, or
#: None to run them as they are). One entry per function, replaced when the caller's
#: state changes (compared by identity: the state objects are immutable).
_STATES: dict[str, tuple[object, object]] = {}


class _Reporter:
    """numpy's errcall during one public function's ufunc call: a RuntimeWarning at the
    caller's line for the kinds that were "warn", the user's errcall for the others."""

    __slots__ = ("function", "warned", "user")

    def __init__(self, function: str, warned: frozenset[str], user: Any) -> None:
        self.function, self.warned, self.user = function, warned, user

    def __call__(self, kind: str, flag: int) -> None:
        if _KINDS.get(kind) in self.warned:
            warnings.warn(f"{kind} encountered in {self.function}", RuntimeWarning, stacklevel=_outside_level())
        else:
            self.user(kind, flag)

    def write(self, message: str) -> None:  # the "log" mode's call
        self.user.write(message)


def _outside_level() -> int:
    """The ``stacklevel`` of the first frame outside the quatkit package, counted from
    the caller of this function (level 1), however deep the façade's calls go."""
    frame: Any = sys._getframe(1)
    level = 1
    while frame is not None and frame.f_globals.get("__name__", "").partition(".")[0] == "quatkit":
        frame, level = frame.f_back, level + 1
    return level


def _reporting(function: str, modes: Mapping[str, Any]) -> tuple[dict[str, Any], _Reporter] | None:
    """The errstate keywords and the reporter that report ``function``'s warnings under
    the error ``modes`` (np.geterr() and "call"); None when no kind is "warn"."""
    warned = frozenset(kind for kind in _KINDS.values() if modes[kind] == "warn")
    return (dict.fromkeys(warned, "call"), _Reporter(function, warned, modes.get("call"))) if warned else None


def _reporting_state(function: str, modes: Mapping[str, Any]) -> object:
    """numpy's error state for :func:`_reporting`, or None (numpy >= 2)."""
    reporting = _reporting(function, modes)
    return None if reporting is None else _make_extobj(call=reporting[1], **reporting[0])


def _call_in_errstate(function: str, ufunc: np.ufunc, args: Sequence[Any], kwargs: dict[str, Any]) -> Any:
    """:func:`call`'s ufunc call through the public np.errstate (numpy < 2)."""
    reporting = _reporting(function, {**np.geterr(), "call": np.geterrcall()})
    run = _DIRECT_FIRST.get(ufunc) or _direct_first(ufunc)
    if reporting is None:
        return run(*args, **kwargs)
    with np.errstate(call=reporting[1], **reporting[0]):
        return run(*args, **kwargs)


# ufunc -> an entry point standing for the ufunc itself (cpp/entry.hpp): its bare call,
# the ufunc's inputs alone by position, takes the small-call fast path where that path
# takes it, and every other call is the ufunc's own. Results, types, flags and errors
# are the ufunc's either way; what a small call saves is numpy's dispatch.
_DIRECT_FIRST: dict[np.ufunc, Callable[..., Any]] = {}


def _direct_first(ufunc: np.ufunc) -> Callable[..., Any]:
    """The entry point of :data:`_DIRECT_FIRST` for ``ufunc``, made on first use."""
    run = _DIRECT_FIRST[ufunc] = _core.entry_point_for(ufunc, ufunc, direct_only=True)
    return run


def _floating_point_error(function: str, ufunc: np.ufunc, exc: FloatingPointError) -> FloatingPointError:
    """numpy's "invalid value encountered in <ufunc>" error, naming ``function`` instead."""
    text, own = str(exc), f" in {ufunc.__name__}"
    return FloatingPointError(text[: -len(own)] + f" in {function}" if text.endswith(own) else text)


# ---------------------------------------------------------------- dask arrays


def holds_dask(*values: Any) -> bool:
    """Whether any of ``values`` (or of the arrays in a tuple among them) is a dask array.

    Never imports dask: without ``dask.array`` in ``sys.modules`` there can be none.
    """
    module = sys.modules.get("dask.array")
    array_type = getattr(module, "Array", None)
    if array_type is None:
        return False
    for value in values:
        if isinstance(value, array_type) or (
            isinstance(value, tuple) and any(isinstance(v, array_type) for v in value)
        ):
            return True
    return False


def _call_lazily(function: str, ufunc: np.ufunc, args: Sequence[Any], kwargs: dict[str, Any]) -> Any:
    """The ufunc call as a dask graph: checked now, computed chunk by chunk later."""
    options = dict(kwargs)
    if options.pop("out", None) is not None:
        raise no_lazy_out(function)
    if "where" in options:  # as numpy says it for numpy arrays (gufuncs take no `where`)
        raise TypeError(f"{function}: {function}() got an unexpected keyword argument 'where'")

    problem = _shape_problem(function, ufunc, args, _axes_given(ufunc, options), lazy=True)
    if problem is not None:
        raise problem
    try:
        loop = loop_dtypes(ufunc, args, options)
    except TypeError as exc:
        raise explain(function, ufunc, args, kwargs, exc) from None

    # Python scalars are "weak" for numpy (a float32 array times 0.5 stays float32),
    # but would reach the chunks as float64 0-d arrays: give them the loop's dtype.
    operands = [np.asarray(a, dtype=loop[i]) if type(a) in (int, float) else a for i, a in enumerate(args)]
    outputs = loop[ufunc.nin :]
    return apply_gufunc(ufunc, ufunc.signature or "->", operands, options, outputs, name=function)


def no_lazy_out(function: str) -> TypeError:
    return TypeError(
        f"{function}: `out` cannot be given with dask arrays (they are immutable); assign the result instead"
    )


def apply_gufunc(
    func: Callable[..., Any],
    signature: str,
    operands: Sequence[Any],
    options: dict[str, Any],
    output_dtypes: Sequence[np.dtype[Any]],
    *,
    name: str,
) -> Any:
    """``func(*operands, **options)`` on dask arrays, blockwise, by :func:`dask.array.apply_gufunc`.

    ``func`` is a gufunc (or a function acting like one) with ``signature``, whose
    fixed-size core dimensions (``(4)``, ``(3,3)``) dask reads as dimension names
    and is told the sizes of. Core dimensions split over several chunks are joined
    into one (``allow_rechunk``; loop chunks shrink to keep task memory even);
    loop dimensions of different chunking are unified. ``axes``, ``axis`` and
    ``keepdims`` in ``options`` are dask's; the other keywords go to every call of
    ``func``. Returns a dask array, or a tuple of them for several outputs.
    """
    da: Any = importlib.import_module("dask.array")  # optional, so untyped here

    options = dict(options)
    placement = {key: options.pop(key) for key in ("axes", "axis", "keepdims") if key in options}
    if options:  # dtype=, casting=... for every chunk; a partial of a ufunc pickles by reference
        func = functools.partial(func, **options)
    sizes = {str(d): d for cores in _core_shapes(signature) for core in cores for d in core if isinstance(d, int)}
    arrays = [da.asarray(a) for a in operands]  # a dask first operand gives dask its meta (numpy, cupy...)
    try:
        return da.apply_gufunc(
            func,
            signature,
            *arrays,
            output_dtypes=output_dtypes[0] if len(output_dtypes) == 1 else list(output_dtypes),
            output_sizes=sizes,
            vectorize=False,
            allow_rechunk=True,
            **placement,
        )
    except (ValueError, TypeError) as exc:
        raise named(name, exc) from None


def _axes_given(ufunc: np.ufunc, options: dict[str, Any]) -> Any:
    """``axes=`` as given, or spelled out from ``axis=`` (one entry per core-shaped operand)."""
    if options.get("axis") is None:
        return options.get("axes")
    in_cores, _ = _core_shapes(ufunc.signature or "->")
    return [(options["axis"],) if core else () for core in in_cores]


def loop_dtypes(ufunc: np.ufunc, args: Sequence[Any], options: dict[str, Any]) -> tuple[np.dtype[Any], ...]:
    """The dtypes of the loop numpy would pick for ``args`` (inputs then outputs)."""
    given = tuple(_operand_dtype(a) for a in args) + (None,) * ufunc.nout
    signature = options.get("signature")
    if options.get("dtype") is not None:  # numpy: dtype= is a signature fixing the outputs
        signature = (None,) * ufunc.nin + (np.dtype(options["dtype"]),) * ufunc.nout
    extra = {"casting": options["casting"]} if "casting" in options else {}
    if signature is not None:
        extra["signature"] = signature
    return tuple(ufunc.resolve_dtypes(given, **extra))


def _operand_dtype(value: Any) -> Any:
    if type(value) in (int, float, complex):
        return type(value)  # a weak Python scalar, as in the real call
    return dtype_of(value)


# ------------------------------------------------------------ pickling ufuncs

# numpy pickles a ufunc by name and finds its module by searching sys.modules for
# an attribute of that name that is the ufunc, because quatkit's ufuncs come with
# no __module__. The first module found wins, and it may be a user's module that
# did `from quatkit.ufuncs import rotate` (that a dask worker might not import).
# Pinning __module__ makes every pickle say quatkit._core. numpy releases whose
# ufuncs have no __dict__ get a reducer for quatkit's ufuncs instead.


def _core_ufunc(name: str) -> np.ufunc:
    """The ufunc ``quatkit._core.<name>``: what a pickled quatkit ufunc unpickles to."""
    ufunc = getattr(_core, name)
    assert isinstance(ufunc, np.ufunc)
    return ufunc


_numpy_reduce = copyreg.dispatch_table.get(np.ufunc)


def _reduce_ufunc(ufunc: np.ufunc) -> Any:
    """Reducer for all ufuncs: quatkit's by reference to quatkit._core, others as numpy does."""
    if getattr(_core, ufunc.__name__, None) is ufunc:
        return _core_ufunc, (ufunc.__name__,)
    return _numpy_reduce(ufunc) if _numpy_reduce is not None else ufunc.__name__


def _pin_ufunc_module() -> None:
    for name in dir(_core):
        ufunc = getattr(_core, name)
        if not isinstance(ufunc, np.ufunc):
            continue
        try:
            ufunc.__module__ = _core.__name__
        except (AttributeError, TypeError):
            copyreg.pickle(np.ufunc, _reduce_ufunc)
            return


_pin_ufunc_module()


# ----------------------------------------------------------------- the errors


#: A core shape from a signature: fixed sizes, or names such as ``n`` for a length
#: that operands share (the sequence ufuncs' ``(n,4)``).
Core = tuple[Union[int, str], ...]


def _core_shapes(signature: str) -> tuple[list[Core], list[Core]]:
    inputs, outputs = signature.split("->")

    def parse(side: str) -> list[Core]:
        return [
            tuple(int(d) if d.isdigit() else d for d in dims.split(",") if d)
            for dims in re.findall(r"\(([^)]*)\)", side)
        ]

    return parse(inputs), parse(outputs)


def _fits(tail: tuple[int, ...], core: Core) -> bool:
    """Whether the trailing axes ``tail`` have the fixed sizes of ``core`` (names match any length)."""
    return len(tail) == len(core) and all(isinstance(w, str) or w == g for w, g in zip(core, tail))


def _expected(core: Core) -> str:
    return "(" + ", ".join(["..."] + [str(d) for d in core]) + ")"


def _shape_of(value: Any) -> tuple[int, ...] | None:
    try:
        return tuple(np.shape(value))
    except Exception:  # ragged or otherwise not an array: numpy's message stands
        return None


def dtype_of(value: Any) -> np.dtype[Any] | None:
    dtype = getattr(value, "dtype", None)
    if isinstance(dtype, np.dtype):
        return dtype
    try:
        return np.asarray(value).dtype
    except Exception:
        return None


def _moved_core(shape: tuple[int, ...], core_ndim: int, axes: Any) -> tuple[int, ...] | None:
    """The shape with the core axes (given by ``axes=``) moved to the end."""
    if axes is None or core_ndim == 0:
        return shape
    try:
        given = [int(a) for a in ((axes,) if isinstance(axes, int) else tuple(axes))]
    except (TypeError, ValueError):
        return None
    if len(given) != core_ndim or any(not -len(shape) <= a < len(shape) for a in given):
        return None  # numpy's own message about the axes stands
    picked = [a % len(shape) for a in given]
    rest = [d for i, d in enumerate(shape) if i not in picked]
    return tuple(rest) + tuple(shape[i] for i in picked)


def explain(function: str, ufunc: np.ufunc, args: Sequence[Any], kwargs: dict[str, Any], exc: Exception) -> Exception:
    """An exception of the same kind as ``exc``, led by ``function``, that names the
    offending argument when one can be told: a non-real dtype, a core shape that
    does not fit (fixed sizes, or a named length ``n`` that operands disagree on),
    loop shapes that do not broadcast, an ``out`` of the wrong shape."""
    names = _argument_names(ufunc, len(args))
    if isinstance(exc, TypeError):
        return dtype_problem(function, names, args) or named(function, _inputs_named(exc, names), ufunc)
    for arg_name, value in zip(names, args):
        if isinstance(value, (list, tuple)) and _shape_of(value) is None:
            return not_an_array(function, arg_name, exc)  # ragged
    axes = _axes_given(ufunc, kwargs)
    if axes is not None and _has_named_lengths(ufunc):
        return named(function, exc, ufunc)  # core axes moved over a length n: numpy's message says it best
    problem = _shape_problem(function, ufunc, args, axes, out=kwargs.get("out"))
    return problem if problem is not None else named(function, exc, ufunc)


def _inputs_named(exc: TypeError, names: Sequence[str]) -> TypeError:
    """numpy's refusal of a cast ("ufunc 'slerp' input 0 from ...") with the operand's name."""
    def operand(m: re.Match[str]) -> str:
        index = int(m.group(1) or 0)  # numpy gives no index for a ufunc of one input
        return f"`{names[index]}`" if index < len(names) else m.group(0)

    text = re.sub(r"ufunc '[^']*' input(?: (\d+))?", operand, str(exc))
    return TypeError(re.sub(r"ufunc '[^']*' output( \d+)?", "`out`", text))


def dtype_problem(function: str, names: Sequence[str], args: Sequence[Any]) -> TypeError | None:
    """The error naming the first argument of a dtype no float loop takes: a non-real
    kind, or a real one that does not cast safely to float64 (``longdouble``); None
    when every dtype is fine (the refusal was a ``casting=`` or ``dtype=`` choice)."""
    for arg_name, value in zip(names, args):
        dtype = dtype_of(value)
        if dtype is None:
            continue
        if dtype.kind in _NON_REAL_KINDS:
            return TypeError(
                f"{function}: `{arg_name}` must be a real number array (computed in float32 or float64), got {dtype}"
            )
        if not np.can_cast(dtype, np.float64, "safe"):
            return TypeError(
                f"{function}: `{arg_name}` must be float32 or float64 (or a type that casts safely to them), "
                f"got {dtype.type.__name__}"  # "longdouble", the name on every platform (float96, float128)
            )
    return None


def _argument_names(ufunc: np.ufunc, count: int) -> tuple[str, ...]:
    return _core.ARGUMENTS.get(ufunc.__name__, tuple(f"x{i + 1}" for i in range(count)))


def _has_named_lengths(ufunc: np.ufunc) -> bool:
    return re.search(r"[A-Za-z]", ufunc.signature or "") is not None


def _shape_problem(
    function: str, ufunc: np.ufunc, args: Sequence[Any], axes_list: Any, lazy: bool = False, out: Any = None
) -> ValueError | None:
    """The error naming an argument of the wrong core shape, two that disagree on a
    named length, two that do not broadcast, or an ``out`` of the wrong shape (checked
    when the core axes are where the signature puts them); None when the shapes are
    fine or cannot be told (a ragged list, bad ``axes``, a dask array of unknown shape)."""
    names = _argument_names(ufunc, len(args))
    in_cores, out_cores = _core_shapes(ufunc.signature or "->")
    lengths: dict[str, tuple[int, str]] = {}  # named length -> (its value, the argument that set it)
    loops: list[tuple[str, tuple[int, ...]]] = []
    for i, (arg_name, value, core) in enumerate(zip(names, args, in_cores)):
        shape = _shape_of(value)
        if shape is None or (lazy and any(isinstance(d, float) and math.isnan(d) for d in shape)):
            return None
        axes = axes_list[i] if axes_list is not None and i < len(axes_list) else None
        moved = _moved_core(shape, len(core), axes)
        if moved is None:
            return None
        tail = moved[len(moved) - len(core) :]
        if len(moved) < len(core) or not _fits(tail, core):
            return ValueError(f"{function}: `{arg_name}` must have shape {_expected(core)}, got {shape}")
        for want, got in zip(core, tail):
            if isinstance(want, str):
                length, source = lengths.setdefault(want, (got, arg_name))
                if length != got:
                    return ValueError(
                        f"{function}: `{arg_name}` must have shape {_expected(core)} with {want} = {length} "
                        f"as in `{source}`, got {shape}"
                    )
        loops.append((arg_name, moved[: len(moved) - len(core)]))

    for j in range(1, len(loops)):
        try:
            np.broadcast_shapes(*(s for _, s in loops[: j + 1]))
        except ValueError:
            first = next(k for k in range(j) if not _broadcastable(loops[k][1], loops[j][1]))
            (a, _), (b, _) = loops[first], loops[j]
            shape_a, shape_b = _shape_of(args[first]), _shape_of(args[j])
            return ValueError(
                f"{function}: cannot broadcast `{a}` with shape {shape_a} against `{b}` with shape {shape_b}"
            )

    if out is None or axes_list is not None:
        return None
    loop_shape = tuple(np.broadcast_shapes(*(s for _, s in loops))) if loops else ()
    outs = out if isinstance(out, tuple) else (out,)
    for k, (array, core) in enumerate(zip(outs, out_cores)):
        if array is None or any(isinstance(d, str) and d not in lengths for d in core):
            continue
        wanted = loop_shape + tuple(lengths[d][0] if isinstance(d, str) else d for d in core)
        given = _shape_of(array)
        if given != wanted:
            label = "out" if len(outs) == 1 else f"out[{k}]"
            return ValueError(f"{function}: `{label}` must have shape {wanted}, got {given}")
    return None


def as_array(function: str, name: str, value: Any, dtype: Any = None) -> np.ndarray[Any, Any]:
    """``np.asarray(value, dtype)`` for a façade that looks at an argument itself
    before its ufunc call; what numpy refuses (a ragged list) is named by function
    and argument, as the ufunc call would name it."""
    try:
        return np.asarray(value, dtype=dtype)
    except (ValueError, TypeError) as exc:
        raise not_an_array(function, name, exc) from None


def not_an_array(function: str, name: str, exc: Exception) -> Exception:
    """numpy's refusal to make an array of argument ``name`` (a ragged list), named."""
    return named(function, type(exc)(f"`{name}` must be an array of numbers: {exc}"))


def named(function: str, exc: Exception, ufunc: np.ufunc | None = None) -> Exception:
    """``exc``'s message (numpy's or dask's) led once by ``function``, in place of the
    ufunc's own name where numpy put that first."""
    text = str(exc)
    for lead in (f"{function}: ", f"{ufunc.__name__}: " if ufunc is not None else None):
        if lead is not None and text.startswith(lead):
            text = text[len(lead) :]
            break
    kind = TypeError if isinstance(exc, TypeError) else ValueError  # numpy's subclasses take other arguments
    return kind(f"{function}: {text}")


def _broadcastable(a: tuple[int, ...], b: tuple[int, ...]) -> bool:
    try:
        np.broadcast_shapes(a, b)
    except ValueError:
        return False
    return True
