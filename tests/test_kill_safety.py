"""Kill safety: a ``vmtruss run`` killed with SIGKILL at any moment while it replaces a results
folder leaves the old or the new complete results (repaired by the next run), stale temporary
files and folders of killed runs are removed, and a killed reference sweep leaves no worker.

The tests assert invariants that hold at every kill moment, never timings."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

from truss.job import prepare_target

pytestmark = pytest.mark.skipif(os.name != "posix", reason="SIGKILL and /proc are POSIX/Linux")


_MAIN = "import sys; from truss.cli import main; sys.exit(main())"

#: Hang guard of each subprocess and wait (seconds): far above what a correct run takes even on
#: a busy machine; only a hang reaches it. No test measures how long a command takes.
TIMEOUT = 600


def _popen(code, *args, cwd, stderr=subprocess.PIPE):
    return subprocess.Popen(
        [sys.executable, "-c", code, *args],
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=stderr,
        text=True,
    )


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _make_old(out: pathlib.Path) -> None:
    """A complete earlier result of ``vmtruss run`` (recognisable by its old.txt)."""
    out.mkdir()
    (out / "old.txt").write_text("old")
    summary = {"generator": "vmtruss", "sections": {"old": {"files": ["old.txt"]}}}
    (out / "summary.json").write_text(json.dumps(summary))


def _complete(out: pathlib.Path) -> str:
    """'old' or 'new' if ``out`` holds complete results; fails otherwise."""
    summary = json.loads((out / "summary.json").read_text())
    assert summary["generator"] == "vmtruss"
    for section in summary["sections"].values():
        for f in section["files"]:
            assert (out / f).is_file(), f
    return "old" if (out / "old.txt").exists() else "new"


def _leftovers(folder: pathlib.Path, name: str) -> list[str]:
    prefixes = (f".{name}.partial-", f".{name}.old-")
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(prefixes))


def test_sigkill_while_replacing_keeps_old_or_new(tmp_path, tiny_scene):
    scene = tiny_scene
    out = tmp_path / "res"
    _make_old(out)
    for delay in (0.5, 2.5):
        proc = _popen(_MAIN, "run", str(scene), "--out", str(out), "--quiet", cwd=tmp_path)
        time.sleep(delay)
        proc.kill()
        proc.communicate()
        prepare_target(out)  # what the next run does first
        assert _complete(out) in ("old", "new")
        assert _leftovers(tmp_path, "res") == []
    # a complete rerun replaces whatever is there and leaves nothing beside it
    proc = _popen(_MAIN, "run", str(scene), "--out", str(out), "--quiet", cwd=tmp_path)
    _, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == 0, err
    assert _complete(out) == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res", "tiny.toml"]


# A run whose section is a stub writing one file, killed by itself with SIGKILL at an exact
# point of the replacement: right after the old folder is renamed aside, or right after the new
# one is renamed in (before the old one is deleted).
_SELF_KILL = """
import os, signal, sys
import truss.job as job

def section(name, table, model, outdir, accuracy=None):
    (outdir / "new.txt").write_text("new")
    return {"files": ["new.txt"], "choices": []}

job.run_section = section
rename = os.rename
moment = sys.argv.pop(1)

def killing_rename(src, dst):
    rename(src, dst)
    if moment == "old-aside" and ".old-" in os.path.basename(dst):
        os.kill(os.getpid(), signal.SIGKILL)
    if moment == "new-in" and ".partial-" in os.path.basename(src):
        os.kill(os.getpid(), signal.SIGKILL)

os.rename = killing_rename
from truss.cli import main
sys.exit(main())
"""


@pytest.mark.parametrize("moment, expected", [("old-aside", "old"), ("new-in", "new")])
def test_sigkill_between_the_renames(tmp_path, tiny_scene, moment, expected):
    scene = tiny_scene
    out = tmp_path / "res"
    _make_old(out)
    proc = _popen(_SELF_KILL, moment, "run", str(scene), "--out", str(out), cwd=tmp_path)
    _, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == -signal.SIGKILL, err
    assert len([n for n in _leftovers(tmp_path, "res") if ".old-" in n]) == 1
    assert out.exists() == (moment == "new-in")
    prepare_target(out)
    assert _complete(out) == expected
    assert _leftovers(tmp_path, "res") == []


def test_only_stale_leftovers_of_the_target_are_removed(tmp_path):
    dead, alive = _dead_pid(), os.getpid()
    out = tmp_path / "res"
    _make_old(out)
    stale = [f".res.partial-{dead}-abc123", f".res.old-{dead}-1700000000"]
    kept = [
        f".res.partial-{alive}-abc123",  # a run in progress
        f".other.partial-{dead}-abc123",  # another target
        f".res.x.partial-{dead}-abc123",
        ".res.partial-notapid",
        "res.partial-1-abc",
    ]
    for name in stale + kept:
        (tmp_path / name).mkdir()
        (tmp_path / name / "f").write_text("x")
    prepare_target(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["res", *kept])
    assert _complete(out) == "old"


def test_lone_old_folder_is_restored(tmp_path):
    dead = _dead_pid()
    out = tmp_path / "res"
    _make_old(tmp_path / f".res.old-{dead}-1700000000")
    (tmp_path / f".res.partial-{dead}-abc").mkdir()
    prepare_target(out)
    assert _complete(out) == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_netcdf_stale_temporaries_are_removed(tmp_path):
    import numpy as np
    import xarray as xr

    from truss.sweeps import load_netcdf, save_netcdf

    dead, alive = _dead_pid(), os.getpid()
    stale = f".x.nc.{dead}-abc_12.tmp"
    kept = [f".x.nc.{alive}-abc.tmp", f".x.nc.y.nc.{dead}-abc.tmp", f".y.nc.{dead}-abc.tmp"]
    for name in [stale, *kept]:
        (tmp_path / name).write_text("half")
    ds = xr.Dataset({"v": ("i", np.arange(3.0))})
    save_netcdf(ds, tmp_path / "x.nc")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["x.nc", *kept])
    assert load_netcdf(tmp_path / "x.nc")["v"].values.tolist() == [0.0, 1.0, 2.0]


def _children(pid: int) -> list[int]:
    """Processes whose parent is ``pid`` (from /proc)."""
    out = []
    for entry in pathlib.Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
            out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # an unreaped zombie has ended


def _is_busy_worker(pid: int) -> bool:
    """A pool worker that has started importing its task's modules (NumPy is mapped)."""
    try:
        cmdline = pathlib.Path(f"/proc/{pid}/cmdline").read_bytes()
        maps = pathlib.Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False
    return b"spawn_main" in cmdline and "_multiarray_umath" in maps


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux")
def test_killed_reference_sweep_leaves_no_worker(tmp_path):
    args = ["sweep", "--method", "reference", "--workers", "2", "--rates", "0.01:1:400"]
    # no pipes: a surviving worker would hold them open
    proc = _popen(_MAIN, *args, "--no-progress", cwd=tmp_path, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + TIMEOUT  # a hang guard: the loop ends when they run
        workers = []
        while time.monotonic() < deadline and proc.poll() is None:
            workers = [p for p in _children(proc.pid) if _is_busy_worker(p)]
            if len(workers) >= 2:
                break
            time.sleep(0.1)
        assert len(workers) >= 2, "the sweep's workers did not start"
        everything = _children(proc.pid)
        time.sleep(1.5)  # typically past the workers' initializer (any moment must do)
    finally:
        proc.kill()
        proc.wait(timeout=TIMEOUT)
    deadline = time.monotonic() + TIMEOUT  # ends as soon as they are gone
    while time.monotonic() < deadline and any(map(_alive, everything)):
        time.sleep(0.1)
    survivors = [p for p in everything if _alive(p)]
    for p in survivors:  # do not leave them running after a failure
        os.kill(p, signal.SIGKILL)
    assert survivors == []
