"""Every bad option is refused before anything is computed: exit status 2, one line on stderr
naming the option and its allowed values, no traceback, nothing written.

"Before anything is computed" is checked by behaviour: the function that would compute is
replaced by one that fails the test, and the working folder must stay empty.
"""

from __future__ import annotations

import json

import pytest

from truss.cli import main


def _status(argv) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # argparse refuses a value from inside the parser
        return exc.code


def _fail(*args, **kwargs):
    raise AssertionError("the computation started although an option was invalid")


# --------------------------------------------------------------------------- up front (21.5)
# (argv, the option the one-line error names, the function that would compute)
BENCH = "truss.cli._bench.measure_work_precision"
SWEEP = "truss.cli._sweep.run_sweep"
ROD = ["sweep", "--model", "rod", "--rates", "0.5", "--nodes", "21"]
EXACT = ["simulate", "--rate", "0.1", "--model", "exact"]
ASY = ["asymptotics", "--tau-i", "4"]
RATES = ["0:1:2", "0.1,0.1", "-0.1", "0", "1e-320", "1e308", "0.1:0.1:2", "0.1,1e308", "1e-6:1:3"]
UP_FRONT = [
    (["bench", "--paths", ""], "--paths", BENCH),
    (["bench", "--paths", ","], "--paths", BENCH),
    (["bench", "--paths", "rod,,rod"], "--paths", BENCH),
    (["bench", "--paths", "rod,rod"], "--paths", BENCH),
    (["bench", "--paths", "bogus"], "--paths", BENCH),
    (["bench", "--quick", "--plot", "x.txt"], "--plot", BENCH),
    (["bench", "--quick", "--plot", "missing/x.png"], "--plot", BENCH),
    (["bench", "--quick", "--plot", "x.png/"], "--plot", BENCH),
    *[(["sweep", f"--rates={r}"], "--rates", SWEEP) for r in RATES],
    (["sweep", "--rates", "1e-7", "--time-unit", "natural"], "--rates", SWEEP),
    (["sweep", "--rates", "0.1", "--out", "x.nc/"], "--out", SWEEP),
    (["sweep", "--rates", "0.1", "--export", "x.nc/"], "--export", SWEEP),
    (["sweep", "--rates", "0.1", "--dalpha", "1.5"], "--dalpha", SWEEP),
    (["sweep", "--rates", "0.1", "--dalpha", "0.1,-1.5"], "--dalpha", SWEEP),
    (["sweep", "--rates", "0.1", "--psi-a0", "0,2000"], "--psi-a0", SWEEP),
    (["sweep", "--rates", "0.1", "--gamma", "1e7"], "--gamma", SWEEP),
    ([*ROD, "--dalpha", "1.5"], "--dalpha", SWEEP),
    ([*ROD, "--dalpha", "0,1.5"], "--dalpha", SWEEP),
    ([*ROD, "--mesh-error"], "--mesh-error", SWEEP),
    ([*ROD, "--rates", "0.5,1e5"], "--rates", SWEEP),
    (["statics", "--alpha", "1e-320"], "--alpha", "truss.cli._statics._results"),
    ([*EXACT, "--alpha", "1e-320"], "--alpha", "truss.cli._simulate.simulate"),
    ([*ASY, "--digits", "1000", "--basis", "real"], "--digits", "truss.cli._asymptotics._run"),
]  # fmt: skip


@pytest.mark.parametrize("argv, option, compute", UP_FRONT)
def test_bad_options_are_refused_before_computing(
    tmp_path, monkeypatch, capsys, argv, option, compute
):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(compute, _fail)
    assert _status([*argv, "--json"]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err.count("\n") == 1 and option in out.err, out.err
    assert "Traceback" not in out.err and "internal error" not in out.err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_a_good_plot_name_passes_the_check(tmp_path, monkeypatch, capsys):
    # the same check accepts what the figure writer writes; measuring is stubbed (no rows)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(BENCH, lambda **kw: [])
    monkeypatch.setattr("truss.report.bench.work_precision_figure", lambda rows, out: out.name)
    assert _status(["bench", "--plot", "wp.pdf", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["rows"] == []


@pytest.mark.parametrize("alpha", [1e-320, 1e-4, 9.99e-4, 1.0])
def test_the_exact_truss_refuses_a_tiny_clamp_angle(alpha):
    # below ALPHA_MIN the exact model's equilibrium solve fails (at 1e-320 alpha^4 underflowed
    # into a ZeroDivisionError, an internal error)
    from truss import Experiment, ParameterError
    from truss.validation import ALPHA_MIN

    with pytest.raises(ParameterError, match=r"^alpha .*\[0\.001, 1\)"):
        Experiment(rate=0.1, model="exact", alpha=alpha)
    Experiment(rate=0.1, model="exact", alpha=ALPHA_MIN)
