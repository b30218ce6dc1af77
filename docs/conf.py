"""Sphinx configuration for the vmtruss documentation.

Which ``truss`` the build imports
---------------------------------
The examples are executed and autodoc imports the package, so the build needs ``truss`` *with*
its compiled extensions (``truss._odecore``, ``truss._rodcore``). The documented command,
``python -m sphinx -b html -W --keep-going docs docs/_build/html`` run from the repository root
after ``pip install ".[docs]"``, puts the root first on ``sys.path`` (``python -m`` does), and a
fresh clone's ``truss/`` has no extensions: imported from there, most examples would fail.
The rule, applied below before anything imports the package:

* if the source tree beside ``docs/`` holds built extensions (an in-place build, ``cmake
  --build build/dev``), it is left on ``sys.path``: the docs show the working tree, as the tests
  do with ``PYTHONPATH=$PWD``;
* otherwise the source tree's root is removed from ``sys.path`` (whichever way it got there:
  ``python -m``, ``PYTHONPATH``) and any ``truss`` or ``asymptotics`` already imported from it
  is dropped, so the build imports the *installed* package (``pip install ".[docs]"`` installed
  it, extensions included). ``sphinx-build`` never had the root on ``sys.path``; the two
  commands build the same pages.

A reduced gallery
-----------------
``VMTRUSS_DOCS_EXAMPLES``, if set, is a comma-separated list of example file names (of
``examples/`` or ``docs/tutorials_src/``, e.g. ``plot_00_coefficients.py``): only those are
executed, the others are rendered without their output. ``tests/test_docs_command.py`` builds
so, with the documented command; unset (the default), every example is executed.
"""

import importlib.machinery
import os
import pathlib
import re
import sys

DOCS = pathlib.Path(__file__).resolve().parent
SOURCE_ROOT = DOCS.parent

#: The compiled extensions of the package (as in tests/conftest.py).
EXTENSIONS = ("_odecore", "_rodcore")


def source_tree_is_built(root: pathlib.Path = SOURCE_ROOT) -> bool:
    """Whether ``root/truss`` holds every compiled extension, built for this interpreter."""
    suffixes = importlib.machinery.EXTENSION_SUFFIXES
    return all(
        any((root / "truss" / f"{name}{suffix}").is_file() for suffix in suffixes)
        for name in EXTENSIONS
    )


def _is_source_root(entry: str) -> bool:
    """Whether the ``sys.path`` entry names the source tree's root. A relative entry (``''`` of
    ``python -c``, ``PYTHONPATH=.``) follows the working directory, which Sphinx changes to
    ``docs/`` while it reads this file: it is taken from the directory the build was started
    in (``PWD``) as well as from the current one."""
    path = pathlib.Path(entry or os.curdir)
    bases = [pathlib.Path.cwd()]
    if not path.is_absolute() and os.environ.get("PWD"):
        bases.append(pathlib.Path(os.environ["PWD"]))
    try:
        return any((base / path).resolve() == SOURCE_ROOT for base in bases)
    except OSError:
        return False


def use_installed_package() -> list[str]:
    """Take the unbuilt source tree off ``sys.path`` and out of ``sys.modules`` (see above);
    returns the names of the modules dropped."""
    sys.path[:] = [entry for entry in sys.path if not _is_source_root(entry)]
    dropped = []
    for name, module in list(sys.modules.items()):
        if name.split(".")[0] not in ("truss", "asymptotics"):
            continue
        where = getattr(module, "__file__", None) or ""
        if where and pathlib.Path(where).resolve().is_relative_to(SOURCE_ROOT):
            del sys.modules[name]
            dropped.append(name)
    return dropped


if not source_tree_is_built():
    use_installed_package()

# local extensions (docs/_ext): the scene-file reference generated from the validation code
sys.path.insert(0, str(DOCS / "_ext"))


def _gallery_pattern() -> str:
    """sphinx-gallery's ``filename_pattern``: every ``plot_`` file, or the files named by
    ``VMTRUSS_DOCS_EXAMPLES`` (a name that is no example is an error, not an empty gallery)."""
    names = [n.strip() for n in os.environ.get("VMTRUSS_DOCS_EXAMPLES", "").split(",")]
    names = [n for n in names if n]
    if not names:
        return r"/plot_"
    known = {
        p.name for d in (SOURCE_ROOT / "examples", DOCS / "tutorials_src") for p in d.iterdir()
    }
    unknown = sorted(set(names) - known)
    if unknown:
        raise ValueError(f"VMTRUSS_DOCS_EXAMPLES names no example: {', '.join(unknown)}")
    return "/(" + "|".join(map(re.escape, names)) + ")$"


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
    # every example is executed (VMTRUSS_DOCS_EXAMPLES: only those it names, see the top)
    "filename_pattern": _gallery_pattern(),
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
