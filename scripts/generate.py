"""Write the files derived from the registration table, the one spec of every gufunc.

The registration table (cpp/register/) names each ufunc and its arguments; its signature (core
shapes) and its float32/float64 loops come from the kernel's C++ types. The built
module carries all of it (``_core.<name>.signature``, ``.nin``, ``.nout``, ``.types``,
``_core.ARGUMENTS``). From it, and from the signatures of the façade functions,
this script writes:

- ``python/quatkit/_core.pyi``: a typed stub line per ufunc, a class per arity;
- ``python/quatkit/ufuncs.py``: the public module of raw ufuncs;
- the ``@overload`` pair above every façade function that takes the ufunc keywords
  (``**kwargs: Unpack[UFuncKeywords]``): one that keeps a single float dtype
  (``NDArray[FloatT]`` in and out, ``float`` beside it for a scalar core ``()``), one
  for any array-like, from the implementation's own parameters; a pair for each value
  of a keyword-only ``return_<x>: bool = False`` flag when the implementation returns
  ``A | B`` (``Literal[False]`` gives ``A``, ``Literal[True]`` gives ``B``).

tests/internals/test_generated.py fails when a committed file differs from what
this script writes now. After changing a registration row or a façade signature,
rebuild and run::

    PYTHONPATH=python python3 scripts/generate.py          # rewrite what is stale
    PYTHONPATH=python python3 scripts/generate.py --check  # list it, exit 1 if any
"""

from __future__ import annotations

import argparse
import functools
import ast
import re
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path("python/quatkit")
WIDTH = 120  # the longest line the formatter writes, as the rest of the code keeps

# Parameters the façade broadcasts along n itself, so that a scalar stands for one
# value per step (steps_like): typed as a scalar core is.
SCALAR_TOO = {"integrate_path": {"dt"}}


def _core():
    """The built extension: quatkit's as PYTHONPATH finds it, else this tree's."""
    try:
        import quatkit._core as core
    except ImportError:
        sys.path.insert(0, str(ROOT / "python"))
        import quatkit._core as core
    return core


@functools.cache
def ufuncs() -> dict[str, np.ufunc]:
    core = _core()
    return {name: u for name in sorted(dir(core)) if isinstance(u := getattr(core, name), np.ufunc)}


def core_shapes(signature: str) -> tuple[list[tuple[str, ...]], list[tuple[str, ...]]]:
    """``"(4),(n,3)->(n,4)"`` -> ``([("4",), ("n", "3")], [("n", "4")])``."""
    inputs, outputs = signature.split("->")

    def parse(side: str) -> list[tuple[str, ...]]:
        return [tuple(d for d in dims.split(",") if d) for dims in re.findall(r"\(([^)]*)\)", side)]

    return parse(inputs), parse(outputs)


# ------------------------------------------------------------------- formatting


def definition(name: str, params: list[str], returns: str, indent: str = "") -> str:
    """``def name(params) -> returns: ...`` on one line, or its parameters on one
    indented line, or one per line (as black lays out a signature)."""
    one = f"{indent}def {name}({', '.join(params)}) -> {returns}: ..."
    if len(one) <= WIDTH:
        return one + "\n"
    inner = f"{indent}    {', '.join(params)}"
    if len(inner) <= WIDTH:
        return f"{indent}def {name}(\n{inner}\n{indent}) -> {returns}: ...\n"
    lines = "".join(f"{indent}    {p},\n" for p in params)
    return f"{indent}def {name}(\n{lines}{indent}) -> {returns}: ...\n"


# ------------------------------------------------------------------ _core.pyi

_STUB_HEAD = '''\
"""Type stubs for the compiled extension: every public name is a numpy gufunc.

Written by scripts/generate.py from the extension's registrations: do not edit.
Each ufunc is typed by its arity (``_GUFunc2to1``: two inputs, one output), with its
name and signature as literals, and calls typed as the façade's are: arrays of one
float dtype in, that dtype out (see quatkit._typing). The classes exist only for
type checking: at run time every ufunc is a plain numpy.ufunc.
"""

from typing import Any, Callable, Final, Generic, Literal, TypeVar, overload, type_check_only

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import Unpack

from ._typing import FloatArray, FloatT, KeepDtype, UFuncKeywords

_Name = TypeVar("_Name", bound=str, covariant=True)
_Signature = TypeVar("_Signature", bound=str, covariant=True)

#: Argument names of each ufunc, as the façade names them in its errors.
ARGUMENTS: Final[dict[str, tuple[str, ...]]]

#: The most threads set_num_threads and QUATKIT_NUM_THREADS accept.
MAX_NUM_THREADS: Final[int]

def set_num_threads(n: int) -> None: ...
def get_num_threads() -> int: ...

_F = TypeVar("_F", bound=Callable[..., Any])

@type_check_only
class entry_point:  # a façade function's entry point (cpp/entry.hpp): it passes for the function
    def __call__(self, *args: Any, **kwargs: Any) -> Any: ...

def entry_point_for(
    function: _F, ufunc: np.ufunc, *, cores_only: bool = False, direct_only: bool = False, homogeneous: bool = False
) -> _F: ...
def entry_point_choosing(
    function: _F, table: dict[str, np.ufunc], *, default: str | None = None, axes_bound: float | None = None
) -> _F: ...
def direct_call(function: Callable[..., Any], /, *args: Any) -> Any: ...
def davenport_axes_fault(axes: ArrayLike, bound: float) -> tuple[str, int, float] | None: ...

# numpy.ufunc is final in numpy's stubs; numpy's own typed ufuncs subclass it all the
# same (numpy/_typing/_ufunc.pyi), and so do these.
@type_check_only
class _GUFunc(np.ufunc, Generic[_Name, _Signature]):  # type: ignore[misc]
    @property
    def __name__(self) -> _Name: ...
    @property
    def signature(self) -> _Signature: ...
    @property
    def ntypes(self) -> Literal[2]: ...
    @property
    def identity(self) -> None: ...

@type_check_only
class _TwoOutputs(_GUFunc[_Name, _Signature]):  # type: ignore[misc]
    """A gufunc that returns a pair of arrays."""
'''


def _arity_class(nin: int, nout: int) -> str:
    base = "_TwoOutputs" if nout == 2 else "_GUFunc"
    names = ["x"] if nin == 1 else [f"x{i + 1}" for i in range(nin)]

    def call(array: str, keywords: str, result: str) -> str:
        params = ["self", *(f"{x}: {array}" for x in names), "/", f"**kwargs: Unpack[{keywords}]"]
        result = result if nout == 1 else f"tuple[{', '.join([result] * nout)}]"
        return "    @overload\n" + definition("__call__", params, result, indent="    ")

    lines = [
        "@type_check_only",
        f"class _GUFunc{nin}to{nout}({base}[_Name, _Signature]):  # type: ignore[misc]",
    ]
    for prop, value in (("nin", nin), ("nout", nout), ("nargs", nin + nout)):
        lines += ["    @property", f"    def {prop}(self) -> Literal[{value}]: ..."]
    return (
        "\n".join(lines)
        + "\n"
        + call("NDArray[FloatT]", "KeepDtype", "NDArray[FloatT]")
        + call("ArrayLike", "UFuncKeywords", "FloatArray")
    )


def core_stub() -> str:
    table = ufuncs()
    arities = sorted({(u.nout, u.nin) for u in table.values()})
    classes = "".join(f"\n{_arity_class(nin, nout)}" for nout, nin in arities)
    rows = "".join(
        f'{name}: _GUFunc{u.nin}to{u.nout}[Literal["{name}"], Literal["{u.signature}"]]\n'
        for name, u in table.items()
    )
    return _STUB_HEAD + classes + "\n" + rows


# ------------------------------------------------------------------ ufuncs.py


def ufuncs_module() -> str:
    names = list(ufuncs())
    imports = "".join(f"    {name},\n" for name in names)
    listed = "".join(f'    "{name}",\n' for name in names)
    return f'''"""The raw :class:`numpy.ufunc` objects behind quatkit's functions, under the same names.

Written by scripts/generate.py from the extension's registrations: do not edit.
They take positional arguments only and raise numpy's own error messages; the
functions in :mod:`quatkit` add messages that name the argument. A façade
function's non-default options are suffixed (``slerp_spins``, ``integrate_body``);
the Euler ufuncs are ``<direction>_<axes>_<frame>`` (``from_euler_zyx_intrinsic`` is
SciPy's ``"ZYX"``, ``to_euler_zyx_extrinsic`` its ``"zyx"``); ``track_*`` evaluate a
prepared keyframe track (:func:`quatkit.interpolate`).
"""

from ._core import (
{imports})

__all__ = [
{listed}]
'''


# ------------------------------------------------------- the façade's overloads


def ufunc_of(function: str) -> np.ufunc | None:
    """The ufunc whose core shapes type a façade function's parameters: the one of the
    same name or, failing that, the first of its option's table (``from_euler``'s
    ``xyx``, ``interpolate``'s ``slerp``: the façade's ``_dispatch.variants``)."""
    table = ufuncs()
    if function in table:
        return table[function]
    _core()
    from quatkit._dispatch import VARIANTS

    variants = VARIANTS.get(function)
    return next(iter(variants.values()), None) if variants else None


def facade_modules() -> list[str]:
    """The family modules of the façade: those defining quatkit's public functions."""
    import quatkit

    _core()
    modules = {getattr(quatkit, name).__module__ for name in quatkit.__all__ if callable(getattr(quatkit, name))}
    return sorted(module.removeprefix("quatkit.") for module in modules)


def scalar_parameters(function: str) -> set[str]:
    """The façade parameters that a Python float may stand for beside float32 arrays
    (numpy's weak scalars): those whose core in the function's ufunc is ``()``."""
    ufunc = ufunc_of(function)
    scalars = set(SCALAR_TOO.get(function, ()))
    if ufunc is not None:
        inputs, _ = core_shapes(ufunc.signature)
        scalars |= {name for name, core in zip(_core().ARGUMENTS[ufunc.__name__], inputs) if core == ()}
    return scalars


def _takes_ufunc_keywords(node: ast.FunctionDef) -> bool:
    kwarg = node.args.kwarg
    return kwarg is not None and kwarg.annotation is not None and "UFuncKeywords" in ast.unparse(kwarg.annotation)


def overloads(source: str, node: ast.FunctionDef) -> str:
    """The two ``@overload`` stubs of the implementation ``node`` (see the module docstring)."""
    scalars = scalar_parameters(node.name)

    def text(annotation: ast.expr | None) -> str:
        return "" if annotation is None else str(ast.get_source_segment(source, annotation))

    # A keyword-only ``return_<x>: bool = False`` whose implementation returns ``A | B``:
    # the pair of overloads for each value, ``Literal[False]`` giving A and ``Literal[True]`` B.
    flag = next(
        (
            arg.arg
            for arg, default in zip(node.args.kwonlyargs, node.args.kw_defaults)
            if arg.arg.startswith("return_") and text(arg.annotation) == "bool" and default is not None
        ),
        None,
    )
    split = isinstance(node.returns, ast.BinOp) and isinstance(node.returns.op, ast.BitOr)

    def params(keep_dtype: bool, flag_value: bool | None = None) -> list[str]:
        a = node.args
        positional = a.posonlyargs + a.args
        defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
        out: list[str] = []

        def one(arg: ast.arg, default: ast.expr | None) -> str:
            annotation = text(arg.annotation)
            if flag_value is not None and arg.arg == flag:
                return f"{arg.arg}: Literal[{flag_value}]" + (" = ..." if not flag_value else "")
            if keep_dtype and annotation == "ArrayLike":
                annotation = "NDArray[FloatT] | float" if arg.arg in scalars else "NDArray[FloatT]"
            elif keep_dtype and annotation == "ArrayLike | None":
                annotation = "NDArray[FloatT] | None"
            return f"{arg.arg}: {annotation}" + (" = ..." if default is not None else "")

        for i, (arg, default) in enumerate(zip(positional, defaults)):
            out.append(one(arg, default))
            if a.posonlyargs and i == len(a.posonlyargs) - 1:
                out.append("/")
        if a.kwonlyargs:
            out.append("*")
            out += [one(arg, default) for arg, default in zip(a.kwonlyargs, a.kw_defaults)]
        assert a.kwarg is not None
        keywords = text(a.kwarg.annotation)
        if keep_dtype:
            keywords = keywords.replace("UFuncKeywords", "KeepDtype")
        out.append(f"**{a.kwarg.arg}: {keywords}")
        return out

    returns = text(node.returns)
    if flag is not None and split:
        assert isinstance(node.returns, ast.BinOp)
        pairs = [(False, text(node.returns.left)), (True, text(node.returns.right))]
    else:
        pairs = [(None, returns)]
    stubs = ""
    for value, result in pairs:
        kept = result.replace("FloatArray", "NDArray[FloatT]")
        stubs += "@overload\n" + definition(node.name, params(True, value), kept)
        stubs += "@overload\n" + definition(node.name, params(False, value), result)
    return stubs


def facade_module(source: str) -> str:
    """``source`` with the overloads above each function that takes the ufunc keywords
    rewritten; the rest of the text as it is."""
    tree = ast.parse(source)
    lines = source.splitlines(keepends=True)
    edits: list[tuple[int, int, str]] = []  # (first line, line after, text), 0-based
    body = tree.body
    for i, node in enumerate(body):
        if not isinstance(node, ast.FunctionDef) or not _takes_ufunc_keywords(node):
            continue
        if any(ast.unparse(d) == "overload" for d in node.decorator_list):
            continue
        j = i
        while j > 0 and isinstance(body[j - 1], ast.FunctionDef) and body[j - 1].name == node.name:
            j -= 1
        first = node.decorator_list[0].lineno if node.decorator_list else node.lineno
        start = (body[j].decorator_list[0].lineno if j < i else first) - 1
        edits.append((start, first - 1, overloads(source, node)))
    for start, stop, text in reversed(edits):
        lines[start:stop] = [text]
    return "".join(lines)


# ----------------------------------------------------------------- the whole set


def generated(root: Path = ROOT) -> dict[Path, str]:
    """Every generated file under ``root``, as this script writes it now."""
    package = root / PACKAGE
    files = {package / "_core.pyi": core_stub(), package / "ufuncs.py": ufuncs_module()}
    for module in facade_modules():
        path = package / f"{module}.py"
        files[path] = facade_module(path.read_text())
    return files


def stale(root: Path = ROOT) -> list[Path]:
    """The generated files under ``root`` whose text differs from :func:`generated`'s."""
    return [path for path, text in generated(root).items() if not path.exists() or path.read_text() != text]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="only list stale files; exit 1 if any")
    options = parser.parse_args()
    files = generated()
    old = stale()
    for path in old:
        print(f"{'stale' if options.check else 'wrote'}: {path.relative_to(ROOT)}")
        if not options.check:
            path.write_text(files[path])
    return 1 if options.check and old else 0


if __name__ == "__main__":
    sys.exit(main())
