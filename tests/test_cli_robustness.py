"""The command line never shows a traceback unless asked: user errors, internal errors, broken
pipes, non-finite JSON and unwritable output paths are one line (or silence) and a status."""

import os
import subprocess
import sys

import pytest

from truss.cli import OutputError, check_finite, main

_CODE = "import sys; from truss.cli import main; sys.exit(main())"


#: Hang guard of each subprocess (seconds): a correct run takes a few seconds even on a busy
#: machine; only a hang reaches it. No test measures how long a command takes.
TIMEOUT = 600


def _cli(*args, cwd=None, timeout=TIMEOUT):
    return subprocess.run(
        [sys.executable, "-c", _CODE, *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
    )


def test_broken_pipe_is_quiet():
    # The reading end is closed before the command starts: its first write fails with EPIPE.
    r, w = os.pipe()
    os.close(r)
    try:
        proc = subprocess.run(
            [sys.executable, "-c", _CODE, "derive", "--json"],
            stdout=w,
            stderr=subprocess.PIPE,
            text=True,
            timeout=TIMEOUT,
        )
    finally:
        os.close(w)
    assert proc.returncode in (0, 141), proc.stderr
    assert proc.stderr == ""


def test_broken_pipe_in_process_returns_141(monkeypatch, capsys):
    import truss.cli._derive as derive

    def closed_pipe(args):
        raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(derive, "_main", closed_pipe)
    monkeypatch.setattr("truss.cli._quiet_stdout", lambda: None)
    assert main(["derive"]) == 141
    assert capsys.readouterr().err == ""


def _boom(args):
    return {}["no-such-key"]


def test_internal_error_is_one_line(monkeypatch, capsys):
    import truss.cli._derive as derive

    monkeypatch.setattr(derive, "_main", _boom)
    assert main(["derive"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("vmtruss derive: internal error: KeyError: 'no-such-key'")
    assert "(rerun with --debug for the traceback)" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("argv", [["--debug", "derive"], ["derive", "--debug"]])
def test_debug_reraises(monkeypatch, argv):
    import truss.cli._derive as derive

    monkeypatch.setattr(derive, "_main", _boom)
    with pytest.raises(KeyError, match="no-such-key"):
        main(argv)


def test_debug_shows_a_traceback_in_a_subprocess():
    # a user error re-raised with --debug: the traceback names the exception
    res = _cli("--debug", "sweep", "--rates", "0.1", "--out", "nowhere/x.nc")
    assert res.returncode == 1
    assert "Traceback (most recent call last)" in res.stderr
    assert "UserError" in res.stderr


def test_runtime_error_is_a_user_error(monkeypatch, capsys):
    import truss.cli._derive as derive

    def no_snap(args):
        raise RuntimeError("no snap-through before the end of the window\n(t_end = 3)")

    monkeypatch.setattr(derive, "_main", no_snap)
    assert main(["derive"]) == 2
    err = capsys.readouterr().err
    want = "vmtruss derive: error: no snap-through before the end of the window (t_end = 3)\n"
    assert err == want


def test_non_finite_json_names_the_key(monkeypatch, capsys):
    import truss.cli._derive as derive
    from truss.cli import print_json

    def nan_out(args):
        print_json({"a": 1.0, "b": {"c": [0.5, float("nan")]}})

    monkeypatch.setattr(derive, "_main", nan_out)
    assert main(["derive"]) == 1
    out = capsys.readouterr()
    assert out.out == ""  # checked before anything is printed
    assert out.err.count("\n") == 1
    assert "b.c[1]" in out.err and "nan" in out.err


def test_check_finite():
    obj = {"x": [1.0, 2], "y": None, "z": "inf"}
    assert check_finite(obj) is obj
    with pytest.raises(OutputError, match=r"x\[0\].*inf"):
        check_finite({"x": [float("inf")]})


class _Computed(Exception):
    """Raised by a stubbed computation: the command got past its checks and started."""


@pytest.fixture
def computations(monkeypatch):
    """Replace the expensive entry points of ``vmtruss sweep`` (the sweep and its workers) and
    ``vmtruss run`` (each section of the scene) by stubs that record their call and raise; the
    list of calls is returned. A command that checks its output path first never calls them."""
    import truss.cli._sweep
    import truss.job
    import truss.sweeps

    calls = []

    def stub(name):
        def computing(*args, **kwargs):
            calls.append(name)
            raise _Computed(name)

        return computing

    for module, name in [
        (truss.sweeps, "run_sweep"),
        (truss.sweeps, "as_executor"),
        (truss.job, "run_section"),
    ]:
        monkeypatch.setattr(module, name, stub(f"{module.__name__}.{name}"))
        # the command modules hold their own references to what they call
        if hasattr(truss.cli._sweep, name):
            monkeypatch.setattr(truss.cli._sweep, name, stub(f"{module.__name__}.{name}"))
    return calls


# a sweep that would take minutes: it must not start
_SWEEP = ["sweep", "--method", "reference", "--workers", "1", "--rates", "0.01:1:200"]


@pytest.mark.parametrize(
    "target, what",
    [
        ("existing.nc", "is a directory"),
        ("missing/x.nc", "does not exist"),
        ("afile/x.nc", "is not a folder"),
        ("x.txt", "ending in .nc"),
    ],
)
def test_sweep_out_checked_before_computing(
    tmp_path, monkeypatch, capsys, computations, target, what
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "existing.nc").mkdir()
    (tmp_path / "afile").write_text("")
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main([*_SWEEP, "--out", str(tmp_path / target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and what in err, err
    assert computations == []  # nothing computed, no worker started
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written
    assert list((tmp_path / "existing.nc").iterdir()) == []


def test_run_out_uncreatable_parent_checked_first(tmp_path, monkeypatch, capsys, computations):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("")
    assert main(["run", "--out", str(tmp_path / "afile" / "res")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is a file, not a folder" in err, err
    assert computations == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
    assert (tmp_path / "afile").read_text() == ""


@pytest.mark.parametrize(
    "argv, first",
    [
        ([*_SWEEP, "--out", "fine.nc"], "truss.sweeps.as_executor"),
        (["run", "--out", "res"], "truss.job.run_section"),
    ],
)
def test_the_stubs_are_what_computes(tmp_path, monkeypatch, capsys, computations, argv, first):
    # with a writable output path the same commands reach the stubs: the tests above do see
    # a computation that starts before the check
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 1  # the stub's exception is an internal error
    assert computations == [first]
    assert "_Computed" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # the partial results folder was removed
