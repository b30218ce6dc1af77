"""Shared pytest configuration.

Tests import the *installed* package (``--import-mode=importlib``); developers working from the
source tree set ``PYTHONPATH=$PWD`` after building the extensions in place
(``cmake -S . -B build/dev -G Ninja && cmake --build build/dev``).
"""

import os
import pathlib
import tempfile

import numpy as np
import pytest

# Keep the test session away from the user's derivation cache (~/.cache/vmtruss): a cold
# derivation costs about 1.5 s, and tests must not depend on what an earlier run left there.
os.environ.setdefault("VMTRUSS_CACHE_DIR", tempfile.mkdtemp(prefix="vmtruss-test-cache-"))

# Keep hypothesis runs bounded and reproducible in CI.
try:
    from hypothesis import settings

    settings.register_profile("ci", max_examples=50, deadline=None, derandomize=True)
    settings.register_profile("dev", max_examples=50, deadline=None)
    settings.load_profile("ci" if os.environ.get("CI") else "dev")
except ImportError:  # pragma: no cover - hypothesis is a test dependency
    pass


@pytest.fixture
def rng():
    """A seeded generator: random test points are reproducible."""
    return np.random.default_rng(20261213)


#: The checkout the tests belong to (the generated sources and C++ headers live here; the
#: installed package holds only the Python side).
SOURCE_ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture
def source_root():
    """The source tree beside ``tests/`` (skips if the tests were copied elsewhere)."""
    if not (SOURCE_ROOT / "cpp" / "generated").is_dir():
        pytest.skip("the source tree (cpp/generated) is not beside tests/")
    return SOURCE_ROOT


@pytest.fixture(autouse=True)
def _run_in_a_temporary_directory(tmp_path_factory, monkeypatch):
    """Run each test in an empty directory: nothing is written into the checkout, and
    subprocesses import the installed package, not the source tree beside it."""
    monkeypatch.chdir(tmp_path_factory.mktemp("cwd"))
