"""The command line never shows a traceback unless asked: user errors, internal errors, broken
pipes, non-finite JSON and unwritable output paths are one line (or silence) and a status."""

import os
import subprocess
import sys
import time

import pytest

from truss.cli import OutputError, check_finite, main

_CODE = "import sys; from truss.cli import main; sys.exit(main())"


def _cli(*args, cwd=None, timeout=60):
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
            timeout=60,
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


@pytest.mark.parametrize(
    "target, what",
    [
        ("existing.nc", "is a directory"),
        ("missing/x.nc", "does not exist"),
        ("afile/x.nc", "is not a folder"),
        ("x.txt", "ending in .nc"),
    ],
)
def test_sweep_out_checked_before_computing(tmp_path, target, what):
    (tmp_path / "existing.nc").mkdir()
    (tmp_path / "afile").write_text("")
    before = sorted(p.name for p in tmp_path.iterdir())
    start = time.monotonic()
    # a sweep that would take minutes: it must not start
    res = _cli(
        "sweep",
        "--method",
        "reference",
        "--workers",
        "1",
        "--rates",
        "0.01:1:200",
        "--out",
        str(tmp_path / target),
        cwd=tmp_path,
    )
    assert time.monotonic() - start < 5
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and what in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert list((tmp_path / "existing.nc").iterdir()) == []


def test_run_out_uncreatable_parent_checked_first(tmp_path):
    (tmp_path / "afile").write_text("")
    start = time.monotonic()
    res = _cli("run", "--out", str(tmp_path / "afile" / "res"), cwd=tmp_path)
    assert time.monotonic() - start < 5
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "is a file, not a folder" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]
