"""The README's Python examples run as written (the dask one on fewer points), and the
README and docs/ point only at files the repository has.

Each ```python block runs on its own. The dask example's sizes are one line,
``n, chunk = ...``; here it runs with 200,000 points in chunks of 30,000 and is
checked against numpy.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
if not README.exists():
    pytest.skip("the tests run outside the source tree: no README.md beside them", allow_module_level=True)
BLOCKS = re.findall(r"^```python\n(.*?)^```", README.read_text(encoding="utf-8"), flags=re.M | re.S)
SIZES = re.compile(r"^n, chunk = [\d_]+, [\d_]+", re.M)


def block_id(code: str) -> str:
    if "xarray" in code:
        return "xarray"
    return "dask" if "dask" in code else "numpy"


def test_readme_has_the_tour_dask_and_xarray_examples():
    assert sorted(block_id(b) for b in BLOCKS) == ["dask", "numpy", "xarray"]
    assert len([line for line in BLOCKS[0].splitlines() if line.strip()]) <= 22  # "a 20-line tour"


@pytest.mark.parametrize("code", BLOCKS, ids=block_id)
def test_readme_example_runs(code, capsys):
    if block_id(code) != "numpy":
        pytest.importorskip("dask.array", reason="the README's dask examples need pip install 'quatkit[dask]'")
    if block_id(code) == "xarray":
        pytest.importorskip("xarray", reason="the README's xarray example needs xarray")
    if block_id(code) == "dask":
        assert SIZES.search(code), "the dask example's sizes line changed: update this test"
        code = SIZES.sub("n, chunk = 200_000, 30_000", code)
    namespace: dict = {}
    exec(compile(code, f"README.md[{block_id(code)}]", "exec"), namespace)
    printed = capsys.readouterr().out

    if block_id(code) == "dask":
        import dask.array as da

        assert isinstance(namespace["moved"], da.Array) and namespace["moved"].chunks[0][0] == 30_000
        points = namespace["points"].compute()
        expected = namespace["qk"].rotate(namespace["q"], points)
        np.testing.assert_allclose(namespace["moved"].compute(), expected, rtol=1e-14, atol=1e-14)
        assert float(printed) == pytest.approx(expected[:, 2].max(), rel=1e-14)
    if block_id(code) == "xarray":
        heading = namespace["heading"]
        assert heading.dims == ("time", "space") and list(heading.space.values) == ["x", "y", "z"]
        assert "((250, 250, 250, 250, 1), (3,))" in printed and "[0. 1. 0.]" in printed
        assert namespace["matrices"].dims == ("time", "row", "col")


def test_readme_is_a_short_users_document():
    assert len(README.read_text(encoding="utf-8").splitlines()) <= 150


def test_readme_quick_start_commands_are_tasks_of_run_sh():
    text = README.read_text(encoding="utf-8")
    script = (ROOT / "scripts" / "run.sh").read_text(encoding="utf-8")
    for task in ("bench", "test"):
        assert f"bash scripts/run.sh {task}" in text
        assert re.search(rf"^\s*{task}\)", script, re.M), f"scripts/run.sh has no `{task}` task"


DOCUMENTS = [README, *sorted((ROOT / "docs").glob("*.md"))]


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: p.name)
def test_document_links_point_to_files_in_the_repository(document):
    text = document.read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)\s#]+)(?:#[^)]*)?\)", text)
    local = [link for link in links if not re.match(r"[a-z]+:", link)]
    missing = [link for link in local if not (document.parent / link).resolve().is_file()]
    assert not missing, missing


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: p.name)
def test_documents_refer_to_nothing_outside_the_repository(document):
    text = document.read_text(encoding="utf-8")
    assert not re.search(r"/work/|\.\./shared|shared folder|seed/", text)
