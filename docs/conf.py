"""Sphinx configuration for the vmtruss documentation."""

# The documentation is built against the *installed* package (``pip install ".[docs]"``), whose
# compiled extensions the examples and autodoc need; set PYTHONPATH to build from a source tree
# with in-place extensions instead.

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

exclude_patterns = ["_build"]
html_theme = "alabaster"
html_static_path: list[str] = []

# The docstrings and notes write absolute values as |x| (|μ̇|, max|ψ_A|), which reST would read as
# substitution references. Escape such bars outside inline literals and roles before parsing.
import re  # noqa: E402

_TICKS = re.compile(r"(``.+?``|:\w+:`[^`]+`|`[^`]+`_?)")
_BARS = re.compile(r"(?<![\\\w])\|(?=[^\s|])([^|`\n]*?[^\s|\\])\|(?!\|)")


def _escape_bars(line: str) -> str:
    stripped = line.strip()
    grid_row = stripped.startswith("+") or (stripped.startswith("|") and stripped.endswith("|"))
    if grid_row or "  " in stripped:  # table rows: escaping would shift the columns
        return line
    parts = _TICKS.split(line)
    for i in range(0, len(parts), 2):
        parts[i] = _BARS.sub(r"\\|\1\\|", parts[i])
    return "".join(parts)


def _escape_docstring(app, what, name, obj, options, lines):
    lines[:] = [_escape_bars(line) for line in lines]


def _escape_source(app, docname, source):
    if docname.startswith(("reproduction", "auto_examples", "cli", "model")):
        source[0] = "\n".join(_escape_bars(line) for line in source[0].split("\n"))


def _include_read(app, relative_path, parent_docname, content):
    content[0] = "\n".join(_escape_bars(line) for line in content[0].split("\n"))


def setup(app):
    app.connect("autodoc-process-docstring", _escape_docstring)
    app.connect("source-read", _escape_source)
    app.connect("include-read", _include_read)
