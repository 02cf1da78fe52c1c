"""Packaging: one version, a changelog entry for it, and an sdist with no GLM in it.

The sdist is made by scikit-build-core's PEP 517 hook in-process (a second or two,
no compiler); building and installing a wheel takes a full compile, so that is
done by hand before a release (see CHANGELOG.md) rather than on every test run.
"""

from __future__ import annotations

import importlib.metadata
import re
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest

import quatkit

ROOT = Path(__file__).resolve().parent.parent
SOURCE_TREE = (ROOT / "pyproject.toml").exists() and (ROOT / "python" / "quatkit").is_dir()


def test_version_is_single_sourced():
    version_file = Path(quatkit.__file__).parent / "_version.py"
    assert re.fullmatch(r'__version__ = "(\d+\.\d+\.\d+[\w.]*)"\n', version_file.read_text())
    if SOURCE_TREE:
        pyproject = (ROOT / "pyproject.toml").read_text()
        assert 'dynamic = ["version"]' in pyproject
        assert 'input = "python/quatkit/_version.py"' in pyproject
        assert not re.search(r"^version\s*=", pyproject, re.M)


def test_installed_metadata_has_the_package_version():
    """When the quatkit under test is an installed one (CI installs the wheel), its
    metadata carries the version read from _version.py at build time."""
    try:
        distribution = importlib.metadata.distribution("quatkit")
        installed = Path(distribution.locate_file("quatkit")).resolve() == Path(quatkit.__file__).parent.resolve()
    except importlib.metadata.PackageNotFoundError:
        installed = False
    if installed:
        assert distribution.version == quatkit.__version__
    else:  # the source tree or a copy of its package (the sanitizer build): the build reads this file
        assert SOURCE_TREE
        assert f'"{quatkit.__version__}"' in (ROOT / "python" / "quatkit" / "_version.py").read_text()


@pytest.mark.skipif(not SOURCE_TREE, reason="needs the source tree (CHANGELOG.md)")
def test_changelog_has_an_entry_for_this_version():
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert re.search(rf"^## \[{re.escape(quatkit.__version__)}\]", changelog, re.M)


@pytest.fixture(scope="module")
def sdist_names(tmp_path_factory) -> list[str]:
    if not SOURCE_TREE:
        pytest.skip("needs the source tree")
    pytest.importorskip("scikit_build_core", reason="pip install scikit-build-core (in the test extra) to build the sdist")
    out = tmp_path_factory.mktemp("sdist")
    code = "import sys; from scikit_build_core.build import build_sdist; print(build_sdist(sys.argv[1]))"
    run = subprocess.run([sys.executable, "-c", code, str(out)], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    archive = out / run.stdout.strip().splitlines()[-1]
    with tarfile.open(archive) as tar:
        names = tar.getnames()
    prefix = f"quatkit-{quatkit.__version__}/"
    assert all(n.startswith(prefix) or n == prefix.rstrip("/") for n in names)
    return [n[len(prefix) :] for n in names if n.startswith(prefix)]


def test_sdist_contains_no_glm(sdist_names):
    glm = [n for n in sdist_names if re.search(r"(^|/)(glm|glm-src|_deps)(/|$)|glm\.hpp$|\.inl$", n, re.I)]
    assert not glm, glm


def test_sdist_contains_no_build_products(sdist_names):
    products = ("build/", ".venv/", "dist/", "docs/_build/", "docs/api/", "docs/auto_examples/")
    built = [n for n in sdist_names if n.startswith(products) or n.endswith((".so", ".pyd", ".o"))]
    assert not built, built


def test_sdist_contains_what_a_build_needs(sdist_names):
    needed = {
        "pyproject.toml", "CMakeLists.txt", "README.md", "CHANGELOG.md", "cpp/module.cpp", "cpp/register/rows.hpp", "cpp/register/algebra.cpp",
        "python/quatkit/__init__.py", "python/quatkit/_version.py", "python/quatkit/_core.pyi",
        "python/quatkit/py.typed", "PKG-INFO",
    }
    assert needed <= set(sdist_names), needed - set(sdist_names)
