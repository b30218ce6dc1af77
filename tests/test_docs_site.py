"""The documentation builds with warnings as errors, reads offline and leaves the tree alone.

A copy of ``docs/`` and ``examples/`` is built (gallery execution off, so this takes seconds
rather than minutes; the full build, with execution and a headless-browser check, is
``python docs/check_site.py``) and checked without a browser: no page loads anything from the
network, the MathJax the pages load is in the build, every internal link and anchor resolves,
the generated references (command line, scene files) are there, and no tracked file of the
source tree was modified by building.
"""

import hashlib
import html
import importlib.util
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _load_check_site(source_root):
    spec = importlib.util.spec_from_file_location(
        "check_site", source_root / "docs" / "check_site.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _text(page):
    """The text of an HTML page (tags removed, entities decoded, spaces collapsed)."""
    text = html.unescape(re.sub(r"<[^>]+>", " ", page.read_text(encoding="utf-8")))
    return " ".join(text.split())


def _tracked_digests(source_root):
    files = subprocess.run(
        ["git", "ls-files", "docs", "examples"],
        cwd=source_root,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    # a file deleted in the working tree (not yet committed) counts as None
    return {
        f: hashlib.sha256((source_root / f).read_bytes()).hexdigest()
        if (source_root / f).is_file()
        else None
        for f in files
    }


@pytest.fixture(scope="module")
def built_site(tmp_path_factory):
    source_root = ROOT
    tmp = tmp_path_factory.mktemp("docs")
    generated = ("_build", "auto_examples", "tutorials", "gen_modules", "__pycache__")
    shutil.copytree(source_root / "docs", tmp / "docs", ignore=shutil.ignore_patterns(*generated))
    shutil.copytree(source_root / "examples", tmp / "examples")
    (tmp / "truss" / "scenes").mkdir(parents=True)  # the scene page includes the default scene
    shutil.copy(source_root / "truss" / "scenes" / "default.toml", tmp / "truss" / "scenes")
    before = _tracked_digests(source_root)
    out = tmp / "html"
    cmd = [sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q"]
    cmd += ["-D", "sphinx_gallery_conf.plot_gallery=0", str(tmp / "docs"), str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    return out, before


def test_docs_build_offline_without_broken_links(built_site, source_root):
    out, _ = built_site
    check = _load_check_site(source_root)
    assert check.static_problems(out) == []
    assert (out / "_static" / "mathjax" / "tex-chtml.js").is_file()
    # the static check does catch a page that loads from a CDN, and a broken link
    page = out / "choosing.html"
    text = page.read_text(encoding="utf-8")
    page.write_text(
        text.replace("</head>", '<script src="https://cdn.example/x.js"></script></head>').replace(
            "</body>", '<a href="nowhere.html#x">x</a></body>'
        ),
        encoding="utf-8",
    )
    try:
        problems = check.static_problems(out)
    finally:
        page.write_text(text, encoding="utf-8")
    assert any("from the network" in p for p in problems)
    assert any("broken link nowhere.html#x" in p for p in problems)


def test_generated_references_are_complete(built_site):
    out, _ = built_site
    from truss.scenes import load_scene
    from truss.sections import SECTIONS

    cli = _text(out / "cli.html")
    # every sub-command of the parser is documented, with the option --rate of simulate
    for command in ("run", "derive", "statics", "simulate", "critical-rate", "sweep", "rod"):
        # the usage line is highlighted token by token: compare without white space
        assert f"vmtruss{command}[-h]" in cli.replace(" ", ""), command
    assert "--rate" in cli and "|dmu/dt|" in cli
    scenes = (out / "scenes.html").read_text(encoding="utf-8")
    for section in SECTIONS:
        # a loaded scene holds each section's validated table; keys starting with "_" are what
        # the section derived (not scene keys, and not in the reference)
        keys = [k for k in load_scene("default").sections.get(section, {}) if k[0] != "_"]
        for key in keys:
            assert (
                f'<code class="docutils literal notranslate"><span class="pre">{key}</span>'
                in scenes
            ), (section, key)
    assert "dynamics.mu0 must be a finite number in [0.26, 2]" in scenes


def test_building_modifies_no_tracked_file(built_site, source_root):
    _, before = built_site
    assert _tracked_digests(source_root) == before
