"""Sphinx configuration of the sb3-cq docs site (``make docs``; docs/development.md).

The API reference is built from the docstrings with autodoc, the way Stable-Baselines3 builds its own
(Sphinx, the Read the Docs theme, MyST for Markdown: SB3's ``docs`` extra); the guide pages are the
Markdown files of this folder. The build is offline (no intersphinx, no remote assets) and runs with
warnings as errors (``sphinx-build -W``).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# The docs document this checkout, installed or not: sb3_cq at the top, wallfollow under envs/.
sys.path[:0] = [str(ROOT), str(ROOT / "envs"), str(ROOT / "docs" / "_ext")]

import sb3_cq  # noqa: E402  (after the path set-up above)

project = "sb3-cq"
author = "sb3-cq developers"
copyright = "sb3-cq developers"
release = sb3_cq.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",  # Google-style docstrings inherited from gymnasium.Env (step, reset, ...)
    "sphinx.ext.viewcode",
    "myst_parser",
    "repo_docs",  # docs/_ext/repo_docs.py: the docstrings' Markdown habits, links out of docs/
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]

# -- autodoc: SB3's docstring style (reST ``:param name:`` fields, types in the signature only)
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
# Each object on the page of the module that defines it: a package's re-exports (``sb3_cq.ContinuousActionQ``,
# ``wallfollow.Arena``) are not documented twice.
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True}
autoclass_content = "class"  # the class docstring documents the constructor's arguments (SB3 style)
napoleon_numpy_docstring = False
napoleon_custom_sections = [("Returns", "params_style")]  # Gymnasium's own docs: step returns a tuple

# -- MyST: the guide pages are plain CommonMark with tables; their links to a heading use GitHub's slugs
myst_enable_extensions = ["colon_fence"]
myst_heading_anchors = 3
# The guide pages open with a second-level heading: they are also read on GitHub beside the README,
# whose title they sit under.
suppress_warnings = ["myst.header"]

html_theme = "sphinx_rtd_theme"
html_title = f"sb3-cq {release}"
html_static_path: list[str] = []
