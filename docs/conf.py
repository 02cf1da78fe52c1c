"""Sphinx configuration of quatkit's documentation: ``bash scripts/run.sh docs``.

It documents the installed quatkit (run.sh installs it into .venv). The API pages are
written from the package at every build (docs/_ext/api_pages.py); the gallery runs the
scripts of docs/examples/. Warnings are errors (run.sh passes -W): every public
docstring passes numpydoc's validation and every internal reference resolves.
"""

from __future__ import annotations

import sys
from pathlib import Path

import quatkit

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))
sys.path.insert(1, str(ROOT))  # the gallery's roofline example runs benchmarks/

project = "quatkit"
author = "quatkit contributors"
copyright = "quatkit contributors"
release = version = quatkit.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "api_pages",
    "internal_links",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "examples/README.txt", "**/sg_execution_times.rst"]
root_doc = "index"

# The signatures without their annotations: the overloads and typing aliases are for
# type checkers; the docstring's Parameters give each argument's type and shape.
autodoc_typehints = "none"
autodoc_default_options = {"members": False}
autosummary_generate = False  # api_pages writes the function pages itself

# numpydoc renders the sections; its validation makes a docstring problem a warning,
# so a build error under -W. Left out: the checks our style answers otherwise.
#   SA01  See Also: the docstrings refer to their relatives in the text instead.
#   RT03  a Returns without prose: the type line gives the shape, which is the content.
#   ES01  an extended summary: a one-line summary is enough for the simplest functions.
#   PR08  a parameter description's capital: "numpy ufunc keywords" begins with numpy's name.
#   SS05  an infinitive summary: families of constructors are summarized as noun phrases
#         ("Poses (q, t) of dual quaternions").
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks = {"all", "SA01", "RT03", "ES01", "PR08", "SS05"}
# The raw ufuncs' docstrings are numpy's own, made by the extension.
numpydoc_validation_exclude = {r"^quatkit\.ufuncs\.", r"^quatkit$", r"^quatkit\.ufuncs$"}

# Every internal reference must resolve (nitpicky); references into numpy, SciPy and
# dask are left unresolved since the build is offline (no intersphinx inventories).
nitpicky = True
nitpick_ignore_regex = [(r"py:.*", r"(numpy|np|scipy|dask|xarray)(\..*)?")]

myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath"]

sphinx_gallery_conf = {
    "examples_dirs": str(DOCS / "examples"),
    "gallery_dirs": str(DOCS / "auto_examples"),
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "reset_modules": ("matplotlib",),
}

# Repository files outside docs/ that the site shows as pages of their own (each page
# includes its file): the guides link to them by repository path, as on GitHub, and
# the site sends those links to the pages.
SHOWN_AS_PAGES = {"../CONTRIBUTING.md": "contributing.md"}


def _links_to_shown_pages(app, docname, source):
    for path, page in SHOWN_AS_PAGES.items():
        source[0] = source[0].replace(f"]({path})", f"]({page})")


def setup(app):
    app.connect("source-read", _links_to_shown_pages)


html_theme = "pydata_sphinx_theme"
html_title = f"quatkit {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 6,
    "secondary_sidebar_items": ["page-toc"],
}
html_sidebars = {"index": [], "guides/*": [], "migration/*": []}
html_static_path = ["_static"]
html_css_files = ["quatkit.css"]
html_show_sourcelink = False
