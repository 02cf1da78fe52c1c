"""The files scripts/generate.py writes are the ones committed.

The registration table (cpp/register/, as the built extension reports it) is the
one spec of every gufunc; ``_core.pyi``, ``quatkit.ufuncs`` and the façade's
``@overload`` pairs are generated from it and from the façade's signatures. A
committed copy that differs from what the script writes now fails here: rerun
``PYTHONPATH=python python3 scripts/generate.py``.
"""

import inspect
import shutil
from pathlib import Path

import numpy as np
import pytest

import quatkit
import quatkit._core as core
from conftest import load_generator

ROOT = Path(__file__).resolve().parents[2]
generate = load_generator()
PACKAGE = Path(quatkit.__file__).parent
pytestmark = pytest.mark.skipif(
    PACKAGE != ROOT / generate.PACKAGE, reason="an installed quatkit: its files are the wheel's, not the tree's"
)


GENERATED = generate.generated()


@pytest.mark.parametrize("path", [p.relative_to(ROOT) for p in GENERATED], ids=str)
def test_committed_file_is_what_the_script_writes(path):
    expected = GENERATED[ROOT / path]
    assert (ROOT / path).read_text() == expected, f"{path} is stale: run PYTHONPATH=python python3 scripts/generate.py"


def test_a_hand_edit_is_reported_stale(tmp_path):
    copy = tmp_path / generate.PACKAGE
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    assert generate.stale(tmp_path) == []
    rotation = copy / "rotation.py"
    text = rotation.read_text().replace("**kwargs: Unpack[KeepDtype]", "**kwargs: Unpack[UFuncKeywords]", 1)
    rotation.write_text(text)
    (copy / "ufuncs.py").write_text((copy / "ufuncs.py").read_text().replace("    rotate,\n", ""))
    assert generate.stale(tmp_path) == [copy / "ufuncs.py", rotation]


def test_ufuncs_module_holds_every_registered_ufunc():
    registered = sorted(name for name in dir(core) if isinstance(getattr(core, name), np.ufunc))
    assert quatkit.ufuncs.__all__ == registered
    assert all(getattr(quatkit.ufuncs, name) is getattr(core, name) for name in registered)


def test_every_ufunc_has_argument_names_for_each_input():
    for name in quatkit.ufuncs.__all__:
        assert len(core.ARGUMENTS[name]) == getattr(core, name).nin, name


def test_overloads_keep_the_dtype_for_one_float_dtype_and_take_floats_for_scalar_cores():
    # rotate: two array cores; power: t has the core (); integrate_path: dt broadcast along n.
    for function, scalars in (("rotate", set()), ("power", {"t"}), ("integrate_path", {"dt"})):
        assert generate.scalar_parameters(function) == scalars
    text = generate.facade_module((PACKAGE / "algebra.py").read_text())
    kept = "def power(q: NDArray[FloatT], t: NDArray[FloatT] | float, **kwargs: Unpack[KeepDtype]) -> NDArray[FloatT]"
    assert kept + ": ..." in text


def facade_functions():
    """Every public function that takes the ufunc keywords, with the ufunc whose
    argument names and core shapes type it (generate.ufunc_of)."""
    for name in quatkit.__all__:
        function = getattr(quatkit, name)
        if callable(function) and "kwargs" in inspect.signature(function).parameters:
            yield name, generate.ufunc_of(name)


@pytest.mark.parametrize("name, ufunc", list(facade_functions()), ids=lambda v: getattr(v, "__name__", v))
def test_facade_parameters_begin_with_the_registered_argument_names(name, ufunc):
    # The façade's signature is written by hand (it carries the docs); the names the
    # error messages use come from the registration row. They must be the same.
    assert ufunc is not None, f"{name}: no ufunc of its name or of its option's table (_dispatch.variants)"
    arguments = core.ARGUMENTS[ufunc.__name__]
    parameters = [
        p.name for p in inspect.signature(getattr(quatkit, name)).parameters.values()
        if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
    ]
    assert tuple(parameters[: len(arguments)]) == arguments
