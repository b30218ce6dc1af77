"""Sphinx configuration for the vmtruss documentation."""

import os
import sys

sys.path.insert(0, os.path.abspath(".."))

project = "vmtruss"
author = "vmtruss developers"
copyright = "2026, vmtruss developers"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]

napoleon_numpy_docstring = True
napoleon_google_docstring = False
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autosummary_generate = True

sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
}

exclude_patterns = ["_build", "reproduction/*.rst"]
html_theme = "alabaster"
html_static_path: list[str] = []
