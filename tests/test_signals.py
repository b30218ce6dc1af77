"""Signals and processes: a SIGINT sent to a command's process group (what Ctrl-C in a terminal
does) ends it with status 130 and one ``interrupted`` line, whatever it is doing, and leaves no
half-written output; and no process of the command outlives it, after a success, an error or a
signal, on the embedded executor, a process pool or a Dask LocalCluster.

Each command runs in its own session; its processes are found by their session id in /proc.
The moments of the signals are found by watching the command (a worker process spawned, a
progress line on stderr), or are fixed short waits where the assertion holds at any moment
(the command may also have finished, or not yet reached ``main``). No test measures a time:
the waits are hang guards only.
"""

import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="process groups and /proc are Linux"
)

_MAIN = "import sys; from truss.cli import main; sys.exit(main())"

#: Hang guard of each command and wait (seconds); only a hang reaches it.
TIMEOUT = 600
#: How long the processes of an ended command may take to go (seconds); a hang guard too.
SURVIVOR_GUARD = 60


SMALL_SWEEP = ["sweep", "--rates", "0.1,0.2", "--nphase", "2"]
#: A reference sweep on a pool of two worker processes, long enough to be interrupted.
REFERENCE_SWEEP = ["sweep", "--method", "reference", "--workers", "2", "--rates", "0.01:1:200"]


class Command:
    """A ``vmtruss`` command in its own session, its output in files under ``cwd``."""

    def __init__(self, args, cwd: pathlib.Path):
        self.cwd = cwd
        self.err_path = cwd / "stderr.txt"
        with open(cwd / "stdout.txt", "w") as out, open(self.err_path, "w") as err:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", _MAIN, *args],
                cwd=cwd,
                stdin=subprocess.DEVNULL,
                stdout=out,
                stderr=err,
                start_new_session=True,
            )
        self.sid = self.proc.pid

    def stderr(self) -> str:
        return self.err_path.read_text(errors="replace")

    def interrupt(self) -> None:
        """SIGINT to the whole process group, like Ctrl-C."""
        try:
            os.killpg(self.sid, signal.SIGINT)
        except ProcessLookupError:  # already gone
            pass

    def wait(self) -> int:
        try:
            return self.proc.wait(timeout=TIMEOUT)
        finally:
            self.assert_no_survivor()

    def wait_for(self, predicate) -> bool:
        """Wait until ``predicate()`` or the end of the command; whether it held."""
        deadline = time.monotonic() + TIMEOUT
        while time.monotonic() < deadline and self.proc.poll() is None:
            if predicate():
                return True
            time.sleep(0.05)
        return predicate()

    def processes(self) -> list[int]:
        """Living processes of the command's session (its pid included while it runs)."""
        found = []
        for entry in pathlib.Path("/proc").iterdir():
            if not entry.name.isdigit():
                continue
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[3]) == self.sid and fields[0] != "Z":  # an unreaped zombie has ended
                found.append(int(entry.name))
        return found

    def spawned(self, with_numpy: bool = False) -> bool:
        """Whether a multiprocessing worker of the command runs (its task's modules loaded)."""
        for pid in self.processes():
            try:
                cmdline = pathlib.Path(f"/proc/{pid}/cmdline").read_bytes()
                maps = pathlib.Path(f"/proc/{pid}/maps").read_text() if with_numpy else ""
            except OSError:
                continue
            if b"spawn_main" in cmdline and (not with_numpy or "_multiarray_umath" in maps):
                return True
        return False

    def assert_no_survivor(self) -> None:
        deadline = time.monotonic() + SURVIVOR_GUARD
        while time.monotonic() < deadline and self.processes():
            time.sleep(0.1)
        survivors = self.processes()
        for pid in survivors:  # do not leave them running after a failure
            os.kill(pid, signal.SIGKILL)
        assert survivors == [], f"processes outlived the command: {survivors}"


def _interrupted(cmd: Command, status: int) -> None:
    assert status == 130, cmd.stderr()
    err = cmd.stderr()
    assert err.rstrip().endswith("interrupted"), err
    assert "Traceback" not in err, err


def _interrupted_at_any_moment(cmd: Command, status: int) -> bool:
    """Whether the command was interrupted (else it finished first, with status 0). Before
    ``main`` the interpreter itself dies of SIGINT, which a shell also reports as 130."""
    if status == -signal.SIGINT:
        return True
    if status == 0:
        return False
    _interrupted(cmd, status)
    return True


def _leftovers(folder: pathlib.Path) -> list[str]:
    """Entries beside the outputs that a run leaves only when interrupted half way."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".") or ".tmp" in p.name)


def test_local_cluster_sweep_leaves_no_process(tmp_path):
    cmd = Command([*SMALL_SWEEP, "--scheduler", "local:1", "--out", "s.zarr"], tmp_path)
    assert cmd.wait() == 0, cmd.stderr()
    assert (tmp_path / "s.zarr").is_dir()
    assert _leftovers(tmp_path) == []


def test_sigint_while_the_local_cluster_starts(tmp_path):
    cmd = Command([*SMALL_SWEEP, "--scheduler", "local:1", "--out", "s.nc"], tmp_path)
    assert cmd.wait_for(cmd.spawned), "the cluster's worker did not start"
    cmd.interrupt()
    _interrupted(cmd, cmd.wait())
    assert not (tmp_path / "s.nc").exists()
    assert _leftovers(tmp_path) == []


def test_sigint_while_the_local_cluster_computes(tmp_path):
    args = [*SMALL_SWEEP, "--out", "s.zarr"]
    cmd = Command([*args, "--scheduler", "local:1"], tmp_path)
    assert cmd.wait_for(lambda: "sweep (" in cmd.stderr()), cmd.stderr()
    cmd.interrupt()
    status = cmd.wait()
    if status != 0:  # else it finished first
        _interrupted(cmd, status)
    assert _leftovers(tmp_path) == []
    # what the store holds is whole: a rerun completes it, on the embedded executor
    again = Command([*args, "--scheduler", "local", "--json"], tmp_path)
    assert again.wait() == 0, again.stderr()


def test_sigint_while_pool_workers_compute(tmp_path):
    cmd = Command([*REFERENCE_SWEEP, "--no-progress", "--out", "s.nc"], tmp_path)
    assert cmd.wait_for(lambda: cmd.spawned(with_numpy=True)), cmd.stderr()
    cmd.interrupt()
    status = cmd.wait()
    if status != 0:
        _interrupted(cmd, status)
        assert not (tmp_path / "s.nc").exists()
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("delay", [0.2, 1.5, 4.0])
def test_sigint_during_run(tmp_path, tiny_scene, delay):
    scene = tiny_scene
    cmd = Command(["run", str(scene), "--out", "res", "--quiet"], tmp_path)
    time.sleep(delay)  # any moment: the assertions hold at each
    cmd.interrupt()
    status = cmd.wait()
    if _interrupted_at_any_moment(cmd, status):
        assert not (tmp_path / "res").exists()
    else:
        assert (tmp_path / "res").is_dir()
    assert [p for p in _leftovers(tmp_path) if p.startswith(".res")] == []


def test_sigint_during_a_slow_rod(tmp_path):
    cmd = Command(["rod", "--rate", "0.001", "--nodes", "201"], tmp_path)
    time.sleep(2.0)  # any moment: the rod takes far longer, and the assertions hold at each
    cmd.interrupt()
    status = cmd.wait()
    assert status != 0, "the slow rod finished before the signal"
    _interrupted_at_any_moment(cmd, status)


@pytest.mark.parametrize(
    "args",
    [
        [*SMALL_SWEEP, "--scheduler", "tcp://127.0.0.1:1"],  # no scheduler there
        [*SMALL_SWEEP, "--scheduler", "local:1", "--rates", "0.1,oops"],
    ],
)
def test_errors_leave_no_process(tmp_path, args):
    cmd = Command(args, tmp_path)
    assert cmd.wait() == 2, cmd.stderr()
