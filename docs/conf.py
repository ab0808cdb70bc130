"""Sphinx configuration of the hgvmodel documentation (``./dev.sh docs`` builds it into
``docs/_build/html``; the README's test command builds it with warnings as errors)."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import hgvmodel  # noqa: E402

project = "hgvmodel"
author = "the hgvmodel developers"
copyright = "2026, the hgvmodel developers"  # noqa: A001 -- Sphinx's name
release = version = hgvmodel.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "hgv_reference",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = [
    "_build",
    "tutorials/README.txt",
    "**/*.ipynb",
    "**/*.py.md5",
]
myst_enable_extensions = ["colon_fence", "deflist", "dollarmath"]
myst_heading_anchors = 3

# docstrings: NumPy style; the public API's pages list members in source order
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}

# the tutorials are run when the docs build: their printed output and figures are real
sphinx_gallery_conf = {
    "examples_dirs": "tutorials",
    "gallery_dirs": "getting-started/tutorials",
    "filename_pattern": r"/tutorial_",
    "ignore_pattern": r"__init__\.py",
    "download_all_examples": False,
    "abort_on_example_error": True,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("matplotlib",),
    "show_memory": False,
    "show_signature": False,
}

html_theme = "alabaster"
html_title = f"hgvmodel {release}"
html_static_path = ["_static"]
html_theme_options = {
    "description": "Hypersonic glide trajectory optimization",
    "fixed_sidebar": True,
    "page_width": "1280px",
    "sidebar_width": "250px",
}
html_sidebars = {"**": ["about.html", "navigation.html", "relations.html", "searchbox.html"]}
