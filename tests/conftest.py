"""Shared pytest configuration.

Tests import the *installed* package (``--import-mode=importlib``); developers working from the
source tree set ``PYTHONPATH=$PWD`` after building the extensions in place
(``cmake -S . -B build/dev -G Ninja && cmake --build build/dev``).

The compiled extensions and the test dependencies are required: a session whose ``import
truss`` finds a package without its extensions (typically ``python -m pytest`` from the
repository root, which puts the unbuilt source tree first on ``sys.path``) stops before
collecting anything, with one message naming the missing extension and how to build it.
"""

import contextlib
import faulthandler
import importlib
import os
import pathlib
import signal
import sys
import tempfile

import mpmath
import numpy as np
import pytest
from hypothesis import settings

#: The compiled extensions of the package; every test session needs all of them.
EXTENSIONS = ("truss._odecore", "truss._rodcore")

#: How to get them, quoted in the error message of a session without them.
BUILD_HINT = (
    'build and install the package with  pip install ".[test]"  and run  pytest,\n'
    "or build the extensions in place with\n"
    "    cmake -S . -B build/dev -G Ninja && cmake --build build/dev\n"
    "and run  PYTHONPATH=$PWD pytest  from the repository root."
)

# Keep the test session away from the user's derivation cache (~/.cache/vmtruss): a cold
# derivation costs about 1.5 s, and tests must not depend on what an earlier run left there.
os.environ.setdefault("VMTRUSS_CACHE_DIR", tempfile.mkdtemp(prefix="vmtruss-test-cache-"))

# Hypothesis keeps its example database and caches in a temporary directory, not the checkout.
os.environ.setdefault(
    "HYPOTHESIS_STORAGE_DIRECTORY", tempfile.mkdtemp(prefix="vmtruss-test-hypothesis-")
)

# Keep hypothesis runs bounded and reproducible in CI. No profile has a per-example deadline:
# the time an example takes depends on the load of the machine, not on the code (every
# ``@settings`` of the suite says ``deadline=None`` as well, so that no file relies on this).
settings.register_profile("ci", max_examples=50, deadline=None, derandomize=True)
settings.register_profile("dev", max_examples=50, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

#: The suite's hang guard (seconds): the timeout of each subprocess a test starts and of each
#: in-process case guarded by :func:`hang_guard`. Far above what a correct run takes even on a
#: machine ten times busier than a quiet one; reaching it means a hang, never slowness. No test
#: compares a wall time with a number otherwise. (The test modules repeat the value: with
#: ``--import-mode=importlib`` they cannot import this file.)
HANG_TIMEOUT = 600.0


class Hang(BaseException):
    """Raised by :func:`hang_guard` when the guarded code is still running after the timeout
    (a ``BaseException``, so that no ``except Exception`` of the code under test swallows it)."""


@contextlib.contextmanager
def _hang_guard(seconds: float = HANG_TIMEOUT):
    """Interrupt the code inside after ``seconds``: a test that hangs fails instead of running
    forever. Python code is interrupted by SIGALRM (the test fails with :class:`Hang`); code stuck
    in a compiled extension, which never returns to the interpreter, makes faulthandler print
    every thread's traceback and end the session a minute later."""
    alarm = hasattr(signal, "setitimer") and hasattr(signal, "SIGALRM")
    if alarm:

        def expired(signum, frame):
            raise Hang(f"still running after {seconds:g} s: a hang (see tests/conftest.py)")

        previous = signal.signal(signal.SIGALRM, expired)
        signal.setitimer(signal.ITIMER_REAL, seconds)
    faulthandler.dump_traceback_later(seconds + 60, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()
        if alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)


@pytest.fixture
def hang_guard():
    """Run the test under :func:`_hang_guard` (use it with ``pytest.mark.usefixtures``)."""
    with _hang_guard():
        yield


def extension_problems() -> list[tuple[str, ImportError]]:
    """``(name, error)`` for each compiled extension that cannot be imported (empty if none)."""
    problems = []
    for name in EXTENSIONS:
        try:
            importlib.import_module(name)
        except ImportError as exc:
            problems.append((name, exc))
    return problems


def pytest_sessionstart(session):
    """Refuse to run without the compiled extensions (a usage error: nothing is collected)."""
    problems = extension_problems()
    if not problems:
        return
    details = "".join(f"    {name}: {exc}\n" for name, exc in problems)
    missing = [name for name, exc in problems if exc.name == name]
    if not missing:  # the package itself (or one of its dependencies) does not import
        raise pytest.UsageError(f"the package truss cannot be imported:\n{details}{BUILD_HINT}")
    pkg = sys.modules.get("truss")
    where = pathlib.Path(pkg.__file__).resolve().parent if getattr(pkg, "__file__", None) else "?"
    raise pytest.UsageError(
        f"compiled extension missing: {', '.join(missing)} (import truss found {where}).\n"
        f"{details}{BUILD_HINT}"
    )


@pytest.fixture
def rng():
    """A seeded generator: random test points are reproducible."""
    return np.random.default_rng(20261213)


#: The checkout the tests belong to (the generated sources and C++ headers live here; the
#: installed package holds only the Python side).
SOURCE_ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture
def source_root():
    """The source tree beside ``tests/``; the tests are run from the checkout, so a missing
    tree is an error, not a skip."""
    for part in ("cpp/generated", "examples", "truss"):
        if not (SOURCE_ROOT / part).is_dir():
            pytest.fail(
                f"{SOURCE_ROOT / part} is missing: the tests must be run from a checkout "
                "of the repository (tests/ beside cpp/, examples/ and truss/)",
                pytrace=False,
            )
    return SOURCE_ROOT


# Each test runs in its own empty directory (below), so a relative PYTHONPATH (a source-tree
# run: ``PYTHONPATH=. pytest``) is made absolute once, for every subprocess a test starts.
if os.environ.get("PYTHONPATH"):
    os.environ["PYTHONPATH"] = os.pathsep.join(
        map(os.path.abspath, os.environ["PYTHONPATH"].split(os.pathsep))
    )


@pytest.fixture
def run_cpp(tmp_path, source_root):
    """``run_cpp(code) -> stdout``: compile a C++17 program against the headers of ``cpp/``
    (``-Wall -Wextra -Werror``) with the compiler the build uses, run it and return its output.
    The compiler is a required tool: its absence fails the test."""
    import shutil
    import subprocess

    cxx = shutil.which(os.environ.get("CXX", "c++")) or shutil.which("g++")
    assert cxx, "no C++ compiler found (set CXX); the package cannot be built without one"

    def run(code: str) -> str:
        src, exe = tmp_path / "check.cpp", tmp_path / "check"
        src.write_text(code)
        flags = ["-std=c++17", "-O1", "-Wall", "-Wextra", "-Werror"]
        cmd = [cxx, *flags, "-I", str(source_root / "cpp"), str(src), "-o", str(exe)]
        subprocess.run(cmd, check=True)
        return subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout

    return run


@pytest.fixture(autouse=True)
def _run_in_a_temporary_directory(tmp_path_factory, monkeypatch):
    """Run each test in an empty directory: nothing is written into the checkout, and
    subprocesses import the installed package, not the source tree beside it."""
    monkeypatch.chdir(tmp_path_factory.mktemp("cwd"))


@pytest.fixture(autouse=True)
def _restore_mpmath_precision():
    """Give every test the ambient mpmath precision it started with, whatever the test (or
    the code under test) does to ``mpmath.mp``: results never depend on the test order."""
    prec = mpmath.mp.prec
    try:
        yield
    finally:
        mpmath.mp.prec = prec


#: A scene of only the asymptotics section, on the paper's c, with the smallest scans (a few
#: seconds): for the tests that interrupt or kill ``vmtruss run``.
TINY_SCENE = """
[scene]
name = "tiny"
description = "a scene of seconds, for the tests that interrupt vmtruss run"

[dynamics]
enabled = false

[asymptotics]
c_source = "paper"
compare_truss = false
gammas = [0.0]
nphase = 2
n_tau_i = 2
digits = 15
tau_end = 2.0

[rod]
enabled = false
"""


@pytest.fixture
def tiny_scene(tmp_path):
    """The path of :data:`TINY_SCENE`, written in ``tmp_path``."""
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_SCENE)
    return path
