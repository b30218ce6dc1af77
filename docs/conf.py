"""Sphinx configuration for the vmtruss documentation."""

# The documentation is built against the *installed* package (``pip install ".[docs]"``), whose
# compiled extensions the examples and autodoc need; set PYTHONPATH to build from a source tree
# with in-place extensions instead.

import pathlib
import sys

# local extensions (docs/_ext): the scene-file reference generated from the validation code
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent / "_ext"))

project = "vmtruss"
author = "vmtruss developers"
copyright = "2026, vmtruss developers"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    # MathJax 3 shipped with the docs (copied to _static/mathjax): equations render offline
    "sphinx-mathjax-offline",
    "sphinx_gallery.gen_gallery",
    "sphinxarg.ext",
    "scene_reference",
]

napoleon_numpy_docstring = True
napoleon_google_docstring = False
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autosummary_generate = True

sphinx_gallery_conf = {
    # the paper's figures (examples/) and the tutorials (docs/tutorials_src/)
    "examples_dirs": ["../examples", "tutorials_src"],
    "gallery_dirs": ["auto_examples", "tutorials"],
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    # the examples are numbered in reading order (paper figure by figure)
    "within_subsection_order": "sphinx_gallery.sorting.FileNameSortKey",
    # no sg_execution_times.rst in the source tree: a build must not modify tracked files
    "write_computation_times": False,
}

exclude_patterns = ["_build", "_ext", "tutorials_src"]
html_theme = "alabaster"
html_static_path: list[str] = []

# The docstrings and notes write absolute values as |x| (|μ̇|, max|ψ_A|), which reST would read as
# substitution references. Escape such bars in prose before parsing: never inside inline
# literals and roles, nor in literal blocks and code, math or include directives (the gallery's
# code and its printed output are such blocks), nor in table rows.
import re  # noqa: E402

_TICKS = re.compile(r"(``.+?``|:\w+:`[^`]+`|`[^`]+`_?)")
_BARS = re.compile(r"(?<![\\\w])\|(?=[^\s|])([^|`\n]*?[^\s|\\])\|(?!\|)")
_VERBATIM = re.compile(
    r"^\s*\.\. (code-block|code|sourcecode|literalinclude|math|highlight|parsed-literal"
    r"|raw|argparse|csv-table)::"
)


def _escape_bars(line: str) -> str:
    stripped = line.strip()
    grid_row = stripped.startswith("+") or (stripped.startswith("|") and stripped.endswith("|"))
    if grid_row or "  " in stripped:  # table rows: escaping would shift the columns
        return line
    parts = _TICKS.split(line)
    for i in range(0, len(parts), 2):
        parts[i] = _BARS.sub(r"\\|\1\\|", parts[i])
    return "".join(parts)


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def escape_text(text: str) -> str:
    """``text`` with the bars of its prose escaped; verbatim blocks are left as they are."""
    out, block = [], None  # block: indentation of the line that opened a verbatim block
    for line in text.split("\n"):
        if block is not None and (not line.strip() or _indent(line) > block):
            out.append(line)
            continue
        block = None
        if _VERBATIM.match(line):
            block = _indent(line)
            out.append(line)
            continue
        if not line.lstrip().startswith("..") and line.rstrip().endswith("::"):
            block = _indent(line)  # a literal block follows this paragraph
        out.append(_escape_bars(line))
    return "\n".join(out)


# napoleon reads the first line of a property's docstring as "type: description"; a summary
# sentence with a colon ("Coefficients (w, p, q): φ = ...") would make its words types.
_PROSE_COLON = re.compile(r"^(\S+ [^:`]*?): ")


def _escape_docstring(app, what, name, obj, options, lines):
    if what in ("property", "attribute") and lines:
        lines[0] = _PROSE_COLON.sub(r"\1 — ", lines[0], count=1)
    lines[:] = escape_text("\n".join(lines)).split("\n")


def _escape_source(app, docname, source):
    source[0] = escape_text(source[0])


def _include_read(app, relative_path, parent_docname, content):
    content[0] = escape_text(content[0])


def _drop_timing_pages(app, exception):
    """Remove sphinx-gallery's computation-time pages from the built site: they are orphans
    (no page links to them) and load jQuery and DataTables from a CDN, which an offline site
    must not (sphinx-gallery writes them whatever ``write_computation_times`` says)."""
    if exception is None and app.builder.format == "html":
        for page in pathlib.Path(app.outdir).rglob("sg_execution_times.html"):
            page.unlink()


def setup(app):
    app.connect("build-finished", _drop_timing_pages)
    app.connect("autodoc-process-docstring", _escape_docstring, priority=400)  # before napoleon
    app.connect("source-read", _escape_source)
    app.connect("include-read", _include_read)
