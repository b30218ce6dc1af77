"""The documented documentation build works as written, from a fresh clone.

The README (and ``docs/quickstart.rst``) give ``pip install ".[docs]" && python -m sphinx -b html
-W --keep-going docs docs/_build/html``, run from the repository root. ``python -m`` puts the
root first on ``sys.path``, and a fresh clone's ``truss/`` has no compiled extensions, so
``docs/conf.py`` must make the build import the installed package (its rule is at the top of
conf.py). Here the README's command, read from the README, is run from a copy of the tracked
files (no compiled extension, as in a fresh clone) with the package of this session installed
(``pip install`` itself is not run: the session already has the package and the docs extra). The
gallery is reduced to three examples (``VMTRUSS_DOCS_EXAMPLES``): two that need the compiled
extensions (the truss's fast path and the rod) and one that does not; ``python
docs/check_site.py`` builds the full gallery with the same command.
"""

import importlib
import importlib.machinery
import importlib.util
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

#: Executed in the reduced build: truss._odecore, truss._rodcore, and pure Python.
EXAMPLES = {
    "plot_05_fig2c_truss_amplification": "truss._odecore",
    "plot_03_fig1c_rod_angle_height": "truss._rodcore",
    "plot_00_coefficients": None,
}

#: Not executed in the reduced build (the restriction does restrict).
NOT_EXECUTED = "plot_01_bifurcations"

#: Hang guard (seconds): the reduced build takes under a minute on a quiet machine.
TIMEOUT = 1800


def _check_site(source_root):
    spec = importlib.util.spec_from_file_location(
        "check_site", source_root / "docs" / "check_site.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _fresh_copy(source_root, dest) -> pathlib.Path:
    """The tracked files of the checkout (as in the working tree) in ``dest``: what a clone
    holds, without build products."""
    files = subprocess.run(
        ["git", "ls-files", "-z"], cwd=source_root, capture_output=True, text=True, check=True
    ).stdout.split("\0")
    for name in filter(None, files):
        src = source_root / name
        if src.is_file() or src.is_symlink():  # a file deleted in the working tree is skipped
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name, follow_symlinks=False)
    return dest


def _extension_files(root):
    return sorted(
        p.name
        for suffix in importlib.machinery.EXTENSION_SUFFIXES
        for p in (root / "truss").glob(f"*{suffix}")
    )


def test_the_documented_command_is_one(source_root):
    check = _check_site(source_root)
    install, argv = check.documented_build(source_root / "README.md")
    assert install == 'pip install ".[docs]"'
    assert argv[:3] == ["python", "-m", "sphinx"] and argv[-2:] == ["docs", "docs/_build/html"]
    line = f"{install} && {' '.join(argv)}"
    assert line in (source_root / "README.md").read_text(encoding="utf-8")
    assert line in (source_root / "docs" / "quickstart.rst").read_text(encoding="utf-8")


def test_documented_build_from_a_fresh_clone(source_root, tmp_path):
    # the docs extra the README installs is a requirement of the test session (never a skip)
    for module in (
        "sphinx",
        "sphinx_gallery",
        "sphinx-mathjax-offline",
        "sphinxarg",
    ):  # as conf.py names them
        importlib.import_module(module)
    install, argv = _check_site(source_root).documented_build(source_root / "README.md")
    clone = _fresh_copy(source_root, tmp_path / "clone")
    assert _extension_files(clone) == []  # the situation of a fresh clone
    assert (clone / "truss" / "__init__.py").is_file()  # the unbuilt source tree is there
    env = dict(os.environ, VMTRUSS_DOCS_EXAMPLES=",".join(f"{n}.py" for n in EXAMPLES))
    argv = [sys.executable, *argv[1:]]  # ``python``: the interpreter of this session
    res = subprocess.run(argv, cwd=clone, env=env, capture_output=True, text=True, timeout=TIMEOUT)
    report = res.stdout[-5000:] + res.stderr
    assert res.returncode == 0, report
    assert "WARNING" not in res.stderr and "ERROR" not in res.stderr, res.stderr
    html = clone / "docs" / "_build" / "html"
    generated = clone / "docs" / "auto_examples"
    for name in EXAMPLES:  # executed: the page holds what the example printed
        assert "sphx-glr-script-out" in (generated / f"{name}.rst").read_text(), name
        assert (html / "auto_examples" / f"{name}.html").is_file(), name
    # the others are rendered without being run
    assert "sphx-glr-script-out" not in (generated / f"{NOT_EXECUTED}.rst").read_text()
    assert (html / "auto_examples" / f"{NOT_EXECUTED}.html").is_file()


_WHICH_TRUSS = """
import runpy, sys
sys.path.insert(0, sys.argv[1])  # as python -m does from the root
import truss                    # imported from the source tree before the configuration
runpy.run_path("docs/conf.py")
import truss
print(truss.__file__)
"""


@pytest.mark.parametrize("built", [False, True])
def test_conf_chooses_the_package_by_its_extensions(source_root, tmp_path, built):
    # conf.py's rule: the source tree is used only if it holds the compiled extensions
    clone = _fresh_copy(source_root, tmp_path / "clone")
    if built:  # an in-place build: the extensions' files are there (their content is not read)
        for name in ("_odecore", "_rodcore"):
            (clone / "truss" / f"{name}{importlib.machinery.EXTENSION_SUFFIXES[0]}").touch()
    res = subprocess.run(
        [sys.executable, "-c", _WHICH_TRUSS, str(clone)],
        cwd=clone,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert res.returncode == 0, res.stderr
    where = pathlib.Path(res.stdout.strip()).resolve()
    assert where.is_relative_to(clone.resolve()) == built, where
