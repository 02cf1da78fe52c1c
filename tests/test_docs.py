"""The documentation site's sources: the API reference lists every public name, family
by family as the package defines them; the guides' Python examples run as written;
the link check after a build finds broken links. The build itself (Sphinx, numpydoc's
validation, the gallery) is ``bash scripts/run.sh docs``, run by CI.
"""

from __future__ import annotations

import importlib
import re
import sys
import types
from pathlib import Path

import pytest

import quatkit

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
if not (DOCS / "conf.py").exists():
    pytest.skip("the tests run outside the source tree: no docs/ beside them", allow_module_level=True)
sys.path.insert(0, str(DOCS / "_ext"))
api_pages = importlib.import_module("api_pages")
internal_links = importlib.import_module("internal_links")


def documented_names(pages: dict[str, str], package: str) -> set[str]:
    """The names the reference documents: each function's page, each data entry, each module."""
    names = set()
    for text in pages.values():
        names |= set(re.findall(rf"^\.\. autofunction:: ({package}\.)?(\w+)$", text, re.M))
        names |= set(re.findall(rf"^\.\. py:data:: ({package}\.)?(\w+)$", text, re.M))
        names |= {("", m.rsplit(".", 1)[-1]) for m in re.findall(rf"^\.\. automodule:: ({package}\.\w+)$", text, re.M)}
    return {name for _, name in names}


def test_every_public_name_is_in_the_reference():
    pages = api_pages.pages(quatkit)
    missing = set(quatkit.__all__) - documented_names(pages, "quatkit")
    assert not missing, missing
    for name in quatkit.__all__:
        if callable(getattr(quatkit, name)) and not isinstance(getattr(quatkit, name), types.ModuleType):
            assert f"generated/quatkit.{name}.rst" in pages, name


def test_functions_are_grouped_by_the_module_that_defines_them():
    pages = api_pages.pages(quatkit)
    for name in ("rotate", "multiply", "from_euler", "slerp", "skin", "set_num_threads"):
        family = getattr(quatkit, name).__module__.rsplit(".", 1)[1]
        assert re.search(rf"^   {name}$", pages[f"{family}.rst"], re.M), (name, family)
    assert "MAX_NUM_THREADS" in pages["threads.rst"]


@pytest.fixture
def toy_package(monkeypatch):
    """A package shaped as quatkit: family modules with __all__, re-exported at the top."""
    package = types.ModuleType("toykit", "A toy package.")
    package.__path__ = []
    spin = types.ModuleType("toykit.spin", "Spinning things.\n\nMore text.")
    spin.__file__ = "toykit/spin.py"
    ufuncs = types.ModuleType("toykit.ufuncs", "Raw ufuncs.")
    ufuncs.__all__ = []

    def twirl():
        """Twirl."""

    twirl.__module__ = "toykit.spin"
    spin.twirl, spin.__all__ = twirl, ["twirl"]
    package.spin, package.ufuncs, package.twirl, package.__version__ = spin, ufuncs, twirl, "1.0"
    package.__all__ = ["__version__", "ufuncs", "twirl"]
    for module in (package, spin, ufuncs):
        monkeypatch.setitem(sys.modules, module.__name__, module)
    return package, spin


def test_a_function_added_to_a_family_appears_with_no_docs_change(toy_package):
    package, spin = toy_package

    def whirl():
        """Whirl."""

    whirl.__module__ = "toykit.spin"
    spin.whirl, package.whirl = whirl, whirl
    spin.__all__.append("whirl")
    package.__all__.append("whirl")
    pages = api_pages.pages(package)
    assert api_pages.families(package) == {"spin": ["twirl", "whirl"]}
    assert "generated/toykit.whirl.rst" in pages and "   whirl" in pages["spin.rst"]
    assert "Spinning things." in pages["spin.rst"] and "   spin" in pages["index.rst"]
    assert documented_names(pages, "toykit") == {"__version__", "ufuncs", "twirl", "whirl"}


def test_a_public_name_in_no_family_is_an_error(toy_package):
    package, _ = toy_package
    package.stray = lambda: None
    package.__all__.append("stray")
    with pytest.raises(LookupError, match=r"toykit\.stray is in no public module's __all__"):
        api_pages.pages(package)


def test_the_reference_is_written_only_where_it_changed(tmp_path):
    first = api_pages.write(tmp_path)
    assert (tmp_path / "index.rst") in first and (tmp_path / "generated" / "quatkit.rotate.rst") in first
    assert api_pages.write(tmp_path) == []


GUIDES = [DOCS / "dask.md", *sorted((DOCS / "migration").glob("*.md"))]
NEEDS = {"dask.md": ["dask.array", "distributed", "xarray"], "scipy.md": ["scipy.spatial.transform"],
         "numpy-quaternion.md": ["quaternion"]}


def python_blocks(path: Path) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", path.read_text(encoding="utf-8"), flags=re.M | re.S)


@pytest.mark.parametrize("guide", GUIDES, ids=lambda p: p.name)
def test_guide_examples_run(guide, capsys):
    for module in NEEDS.get(guide.name, []):
        pytest.importorskip(module)
    blocks = python_blocks(guide)
    assert blocks, f"{guide.name} has no Python example"
    for i, code in enumerate(blocks):
        exec(compile(code, f"{guide.name}[{i}]", "exec"), {"__name__": "__main__"})


def test_dask_guide_prints_what_it_says(capsys):
    for module in NEEDS["dask.md"]:
        pytest.importorskip(module)
    for code in python_blocks(DOCS / "dask.md"):
        exec(compile(code, "dask.md", "exec"), {"__name__": "__main__"})
        printed = capsys.readouterr().out.splitlines()
        claimed = [line.split("# ", 1)[1].strip() for line in code.splitlines()
                   if line.lstrip().startswith("print(") and "# " in line]
        assert [line.strip() for line in printed] == claimed, code


def test_link_check_finds_missing_pages_and_fragments(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "index.html").write_text(
        '<a href="sub/page.html#here">ok</a> <a href="sub/page.html#gone">bad fragment</a>'
        '<a href="missing.html">bad page</a> <a href="https://example.org/x">external</a>'
        '<img src="sub/pic.png"> <a href="#top">self</a> <p id="top"></p>', encoding="utf-8")
    (tmp_path / "sub" / "page.html").write_text('<h1 id="here">x</h1><a href="../index.html">up</a>', encoding="utf-8")
    (tmp_path / "sub" / "pic.png").write_bytes(b"")
    assert internal_links.broken_links(tmp_path) == ["index.html: sub/page.html#gone", "index.html: missing.html"]


def test_run_sh_builds_the_docs_and_ci_runs_it():
    script = (ROOT / "scripts" / "run.sh").read_text(encoding="utf-8")
    assert re.search(r"^\s*docs\)", script, re.M)
    assert "bash scripts/run.sh docs" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "bash scripts/run.sh docs" in (ROOT / "README.md").read_text(encoding="utf-8")
