"""The package keeps one direction: no import cycle, no import from a lower layer to a higher
one, imports at the top of modules (a function-level import only loads an optional heavy
dependency lazily, and says so), no hand-written function over 80 lines.

The checker is ``benchmarks/layers.py``; it is first shown to find each fault in a small tree
made here, so that a clean report on the package means something.
"""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import pytest

#: The checkout the tests run from (the source tree is read, nothing of it is run).
SOURCE_ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def layers():
    spec = importlib.util.spec_from_file_location(
        "layers", SOURCE_ROOT / "benchmarks" / "layers.py"
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules["layers"] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def package(layers):
    mods = layers.modules(SOURCE_ROOT)
    edges, local = layers.import_graph(mods)
    return mods, edges, local


def _tree(tmp_path, files: dict) -> None:
    for rel, text in files.items():
        path = tmp_path / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def test_the_checker_finds_a_cycle_an_upward_import_and_a_long_function(layers, tmp_path):
    long_body = "\n".join(f"    x{i} = {i}" for i in range(81))
    _tree(
        tmp_path,
        {
            "truss/__init__.py": "",
            "truss/statics/__init__.py": "from ..dynamics import simulate\n",
            "truss/dynamics/__init__.py": "from .. import statics\n",
            "truss/constants.py": "from .engine import x\n",
            "truss/engine/__init__.py": f"def f():\n    import os\n{long_body}\n",
            "asymptotics/__init__.py": "",
        },
    )
    mods = layers.modules(tmp_path)
    edges, local = layers.import_graph(mods)
    assert layers.cycles(edges, list(mods)) == [["truss.dynamics", "truss.statics"]]
    assert ("truss.constants", "truss.engine") in layers.upward(edges)
    assert ("truss.statics", "truss.dynamics") in layers.upward(edges)
    assert [n for n, _ in layers.long_functions(mods)] == [82]
    assert [text for _, _, text in local] == ["import os"]


def test_no_import_cycle(layers, package):
    mods, edges, _ = package
    assert layers.cycles(edges, list(mods)) == []


def test_no_import_from_a_lower_layer_to_a_higher_one(layers, package):
    mods, edges, _ = package
    assert all(layers.layer(m) is not None for m in mods), [
        m for m in mods if layers.layer(m) is None
    ]
    assert layers.upward(edges) == []


def test_function_level_imports_are_lazy_loads_that_say_so(package):
    _, _, local = package
    unmarked = []
    for path, line, text in local:
        source = path.read_text(encoding="utf-8").splitlines()[line - 1]
        if "lazy" not in source:
            unmarked.append(f"{path.relative_to(SOURCE_ROOT)}:{line}: {text}")
    assert unmarked == []


def test_no_hand_written_function_over_80_lines(layers, package):
    mods, _, _ = package
    assert layers.long_functions(mods) == []
