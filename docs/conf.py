"""Sphinx configuration of the strapdown documentation (``make docs``; issue 11 item 9).

The pages are the project's Markdown files (MyST) and API pages generated from the docstrings
of the public modules (autodoc + numpydoc: the docstrings are numpy style with Sphinx roles).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

project = "strapdown"
author = "The strapdown contributors"
copyright = "2026, The strapdown contributors"
_CARGO = tomllib.loads((ROOT / "Cargo.toml").read_text(encoding="utf-8"))
release = _CARGO["workspace"]["package"]["version"]

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["results/make_results.py"]
myst_heading_anchors = 3
# The tables docs/results/*_compare*.md and convergence.md (written by make_results.py) have no
# heading; they are in a hidden toctree so that every page is built, and reached by the links of
# docs/results/README.md, so a title-less toctree entry is expected there.
suppress_warnings = ["toc.no_title"]
html_theme = "furo"
html_title = f"strapdown {release}"

autodoc_member_order = "bysource"
autodoc_typehints = "signature"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
