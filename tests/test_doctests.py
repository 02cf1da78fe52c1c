"""Every docstring Example of the installed quatkit package runs and passes."""

from __future__ import annotations

import doctest
import importlib
import inspect
import pkgutil
import re

import pytest

import quatkit


def public_modules():
    names = ["quatkit"]
    for info in pkgutil.walk_packages(quatkit.__path__, prefix="quatkit."):
        if any(part.startswith("_") for part in info.name.split(".")[1:]):
            continue
        names.append(info.name)
    return names


MODULES = public_modules()
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def test_the_family_modules_are_covered():
    assert {"quatkit.algebra", "quatkit.rotation", "quatkit.convert"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_module_doctests(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS, report=True)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"


def test_doctests_exist():
    attempted = 0
    for name in MODULES:
        finder = doctest.DocTestFinder()
        attempted += sum(len(t.examples) for t in finder.find(importlib.import_module(name)))
    assert attempted > 0


#: Every public function of the package (the façade; the raw ufuncs are documented
#: by the functions that call them).
FUNCTIONS = sorted(n for n in quatkit.__all__ if inspect.isfunction(getattr(quatkit, n)))


def sections(doc: str) -> dict[str, str]:
    """numpydoc sections of a docstring: title -> body."""
    parts = re.split(r"^(\w[\w ]*)\n-{3,}\n", doc, flags=re.M)
    return {title: body for title, body in zip(parts[1::2], parts[2::2])}


def facade_of(ufunc_name: str) -> str:
    """The public function that calls a raw ufunc: its namesake, or the function one of
    whose options picks this variant (``skin_linear`` for ``method="linear"``, ``to_euler_zyx_intrinsic`` for ``to_euler(q, "ZYX")``,
    ``integrate_body`` for ``frame="body"``, ``slerp_spins``, ``reduce_indices`` for
    ``return_indices=True``, ``align_vectors_sensitivity`` for ``return_sensitivity=True``,
    ``track_squad`` and the cubic spline's ``spline_coefficients`` for ``interpolate``)."""
    from quatkit import _dispatch

    for function, table in _dispatch.VARIANTS.items():  # the option tables (skin's method=)
        if any(ufunc.__name__ == ufunc_name for ufunc in table.values()):
            return function
    if ufunc_name.startswith(("from_euler_", "to_euler_")):
        return ufunc_name.split("_", 2)[0] + "_euler"
    if ufunc_name.startswith(("track_", "spline_")):
        return "interpolate"
    return re.sub(r"_(body|spins|indices|sensitivity)$", "", ufunc_name)


def test_every_raw_ufunc_has_a_facade_function():
    for name in quatkit.ufuncs.__all__:
        facade = facade_of(name)
        assert facade in FUNCTIONS, f"quatkit.ufuncs.{name} has no documented function quatkit.{facade}"


@pytest.mark.parametrize("name", FUNCTIONS)
def test_every_public_function_has_a_numpydoc_docstring_with_examples(name):
    function = getattr(quatkit, name)
    doc = inspect.getdoc(function) or ""
    found = sections(doc)
    assert "Examples" in found and ">>>" in found["Examples"], f"quatkit.{name} has no runnable Examples"
    assert doctest.DocTestFinder().find(function, name, globs={}), f"quatkit.{name}: no doctest found"
    signature = inspect.signature(function)
    named = [p for p in signature.parameters.values() if p.kind is not p.VAR_KEYWORD]
    if named:
        documented = found.get("Parameters", "")
        for parameter in named:
            assert re.search(rf"^{parameter.name}\b|, {parameter.name}\b", documented, re.M), (
                f"quatkit.{name}: `{parameter.name}` is not in its Parameters section"
            )
            if "ArrayLike" in str(parameter.annotation):
                entry = re.search(rf"^(\w+, )*{parameter.name}\b.*$", documented, re.M)
                assert entry and "shape" in entry.group(0), f"quatkit.{name}: `{parameter.name}` has no shape"
    if any(p.kind is p.VAR_KEYWORD for p in signature.parameters.values()):
        assert "**kwargs" in found.get("Parameters", ""), f"quatkit.{name}: **kwargs undocumented"
    if signature.return_annotation not in ("None", None):
        assert "Returns" in found, f"quatkit.{name} has no Returns section"
