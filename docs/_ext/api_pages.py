"""The API reference's sources, written from the package itself at every build.

A public name's family is the façade module it is defined in (its ``__module__``,
``quatkit.rotation`` for ``quatkit.rotate``); a name defined elsewhere (a constant,
or a function from a private module) belongs to the public module whose ``__all__``
lists it. Each family gets a page with a summary table, each function a page of its
own; the family's title is the first line of its module's docstring. Nothing here
names a function, so a function added to a family's ``__all__`` appears on the next
build. Importable without Sphinx (tests/test_docs.py checks what it writes).
"""

from __future__ import annotations

import importlib
import inspect
import re
import types
from pathlib import Path

PACKAGE = "quatkit"
#: The modules under ``PACKAGE`` that are not a family of functions: the raw ufuncs
#: have a page of their own (their docstrings are numpy's, not numpydoc's).
NOT_FAMILIES = {"ufuncs"}


def _public_modules(package: types.ModuleType) -> list[types.ModuleType]:
    """The package's public submodules that it imports, with an ``__all__``."""
    return [value for name, value in vars(package).items()
            if inspect.ismodule(value) and value.__name__.startswith(package.__name__ + ".")
            and not name.startswith("_") and hasattr(value, "__all__")]


def families(package: types.ModuleType) -> dict[str, list[str]]:
    """{family module's short name: the public names it holds, in ``__all__`` order}.

    Families are in the order their first name appears in the package's ``__all__``.
    The names of the package's ``__all__`` left out are its modules and its own
    attributes (``__version__``): see :func:`package_names`.
    """
    modules = [m for m in _public_modules(package) if m.__name__.rsplit(".", 1)[1] not in NOT_FAMILIES]
    result: dict[str, list[str]] = {}
    for name in package.__all__:
        value = getattr(package, name)
        if inspect.ismodule(value) or name.startswith("__"):
            continue
        home = getattr(value, "__module__", None) if callable(value) else None
        module = next((m for m in modules if m.__name__ == home and name in m.__all__), None)
        if module is None:
            module = next((m for m in modules if name in m.__all__), None)
        if module is None:
            raise LookupError(f"{package.__name__}.{name} is in no public module's __all__")
        result.setdefault(module.__name__.rsplit(".", 1)[1], []).append(name)
    return result


def package_names(package: types.ModuleType) -> list[str]:
    """The names of the package's ``__all__`` that belong to no family."""
    grouped = {name for names in families(package).values() for name in names}
    return [name for name in package.__all__ if name not in grouped]


def _doc_comment(module: types.ModuleType, name: str) -> str:
    """The ``#:`` comment lines just above ``name``'s assignment in `module`'s source."""
    lines = inspect.getsource(module).splitlines()
    start = next(i for i, line in enumerate(lines) if re.match(rf"{re.escape(name)}\s*[:=]", line))
    comment = []
    for line in reversed(lines[:start]):
        if not line.startswith("#:"):
            break
        comment.insert(0, line[2:].strip())
    if not comment:
        raise LookupError(f"{module.__name__}.{name} has no #: comment to document it")
    return " ".join(comment)


def _heading(text: str, underline: str) -> str:
    return f"{text}\n{underline * len(text)}\n"


def _summary(module: types.ModuleType) -> str:
    return inspect.cleandoc(module.__doc__ or module.__name__).split("\n\n", 1)[0].replace("\n", " ")


def pages(package: types.ModuleType) -> dict[str, str]:
    """{path relative to the API folder: reStructuredText} of the whole reference."""
    pkg = package.__name__
    grouped = families(package)
    out: dict[str, str] = {}
    index = [".. This file is written at build time by docs/_ext/api_pages.py.\n",
             _heading("API reference", "="),
             f".. automodule:: {pkg}\n   :no-members:\n",
             "Every function is in the top-level namespace (``import quatkit as qk; qk.rotate(...)``).",
             "The families below are the modules the functions are defined in.\n",
             ".. toctree::\n   :maxdepth: 2\n"]
    index += [f"   {family}" for family in grouped]
    index += ["   ufuncs", ""]
    for name in package_names(package):
        value = getattr(package, name)
        if inspect.ismodule(value):
            continue
        index += [f".. py:data:: {pkg}.{name}\n   :no-index:\n",
                  f"   ``{value!r}``: the package's {name.strip('_')}.\n"]
    out["index.rst"] = "\n".join(index)

    for family, names in grouped.items():
        module = importlib.import_module(f"{pkg}.{family}")
        text = [_heading(f"{family.capitalize()}", "="), _summary(module) + "\n",
                f".. currentmodule:: {pkg}\n"]
        functions = [n for n in names if callable(getattr(package, n))]
        others = [n for n in names if n not in functions]
        if functions:
            text += [".. autosummary::", "   :nosignatures:\n"] + [f"   {name}" for name in functions] + [""]
            text += [".. toctree::", "   :hidden:\n"] + [f"   generated/{pkg}.{name}" for name in functions] + [""]
        for name in others:
            text += [f".. py:data:: {name}", f"   :type: {type(getattr(package, name)).__name__}\n",
                     "   " + _doc_comment(module, name) + "\n"]
        out[f"{family}.rst"] = "\n".join(text)
        for name in functions:
            out[f"generated/{pkg}.{name}.rst"] = "\n".join([
                _heading(f"{pkg}.{name}", "="), f".. currentmodule:: {pkg}\n", f".. autofunction:: {name}\n"])

    ufuncs = importlib.import_module(f"{pkg}.ufuncs")
    out["ufuncs.rst"] = "\n".join([
        _heading("Raw ufuncs", "="),
        f".. automodule:: {pkg}.ufuncs\n   :no-members:\n",
        f"The {len(ufuncs.__all__)} :class:`numpy.ufunc` objects, by name:\n",
        ", ".join(f"``{name}``" for name in ufuncs.__all__) + "\n"])
    return out


def write(folder: Path, package_name: str = PACKAGE) -> list[Path]:
    """Write the reference's sources into `folder`, leaving files whose text is unchanged
    untouched (Sphinx then rereads only what changed). Returns the paths written."""
    package = importlib.import_module(package_name)
    written = []
    for relative, text in pages(package).items():
        path = folder / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
            written.append(path)
    return written


def setup(app):
    def builder_inited(app):
        write(Path(app.srcdir) / "api")

    app.connect("builder-inited", builder_inited)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
