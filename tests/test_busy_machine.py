"""The suite holds on a busy machine: the parts that once compared wall times with numbers (the
command line's robustness, the fuzz tests, the parameter ranges and budgets) pass in a separate
``pytest`` run while every core is kept busy by other processes.

The inner run takes about 20 s on a quiet machine. It selects those three files only, so it
cannot collect this one; should it ever do so, the variable ``VMTRUSS_BUSY_INNER_RUN`` makes the
test fail at once instead of starting another run inside itself.
"""

import os
import re
import subprocess
import sys

#: The files of the inner run (formerly time-sensitive; none of them starts a nested pytest).
INNER = ("test_cli_robustness.py", "test_fuzz.py", "test_ranges_and_budgets.py")

#: Set in the inner run's environment.
INNER_FLAG = "VMTRUSS_BUSY_INNER_RUN"

#: Hang guard of the inner run (seconds): about 20 s of tests on a quiet machine, which share the
#: cores with as many busy loops as there are cores. Only a hang reaches it.
TIMEOUT = 1800

# A busy loop that also ends by itself when the test process is gone (its parent changes), so
# that not even a killed session leaves it running.
_BUSY = """
import os
parent = os.getppid()
while os.getppid() == parent:
    for _ in range(100_000):
        pass
"""


def test_formerly_time_sensitive_tests_pass_on_a_busy_machine(source_root, tmp_path):
    assert INNER_FLAG not in os.environ, "the busy-machine test was collected by its own inner run"
    tests = source_root / "tests"
    env = dict(
        os.environ,
        **{INNER_FLAG: "1"},
        # a cold start of its own, as on a fresh clone: no cache left by the outer session
        VMTRUSS_CACHE_DIR=str(tmp_path / "cache"),
        HYPOTHESIS_STORAGE_DIRECTORY=str(tmp_path / "hypothesis"),
    )
    # the package under test stays the outer session's (PYTHONPATH is passed on, made absolute
    # by conftest.py); the inner run starts in an empty folder, so nothing else is imported from
    # the current directory, and writes no cache into the checkout
    cmd = [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q"]
    cmd += ["--rootdir", str(source_root), "-c", str(source_root / "pyproject.toml")]
    cmd += [str(tests / name) for name in INNER]
    busy = [
        subprocess.Popen([sys.executable, "-c", _BUSY], stdin=subprocess.DEVNULL)
        for _ in range(os.cpu_count() or 1)
    ]
    try:
        run = subprocess.run(
            cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=TIMEOUT
        )
        # the load lasted the whole inner run
        still_busy = [p.poll() is None for p in busy]
    finally:
        for p in busy:
            p.kill()
        for p in busy:
            p.wait()
    report = run.stdout + run.stderr
    assert all(still_busy), f"a busy loop ended early: {still_busy}"
    assert run.returncode == 0, report
    summary = report.strip().splitlines()[-1]
    assert re.search(r"\b\d+ passed\b", summary), summary
    # everything collected ran and passed: no skip, no deselection, no failure hidden by a flag
    assert not re.search(r"skipped|deselected|xfail|xpass|error|failed", summary), summary
