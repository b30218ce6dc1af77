"""Fuzz the public API and the CLI: every input gives a finite answer or a named error.

Hypothesis draws, for one parameter at a time, finite, huge, tiny, non-finite and wrong-typed
values; the call must either return finite headline numbers or raise
:class:`truss.ParameterError` whose message names the parameter. Through the CLI the same values
must give exit status 0 or 2 and never a traceback.

No wall time is measured: each test runs under the suite's hang guard (``hang_guard`` in
tests/conftest.py, which interrupts a test still running after 600 s), and hypothesis has no
per-example deadline (``deadline=None`` below and in every profile).
"""

from __future__ import annotations

import math
import pathlib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from truss import ParameterError, dynamics
from truss.cli import main

pytestmark = pytest.mark.usefixtures("hang_guard")

SPECIAL = [0.0, -0.0, 1e-320, -1e-320, 1e308, -1e308, math.inf, -math.inf, math.nan, 1.0, -1.0]

values = st.one_of(
    st.sampled_from(SPECIAL),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.text(max_size=4),
    st.none(),
    st.booleans(),
)

#: Parameters of simulate and the words their error messages use for them.
PARAMETERS = {
    "rate": "rate",
    "mu0": "mu0",
    "dalpha": "dalpha",
    "psi_a0": "psi_a0",
    "phase": "phase",
    "t_ramp": "t_ramp",
    "beta": "beta",
    "l0c": "l0c",
    "t_osc": "t_osc",
    "rtol": "rtol",
    "atol": "atol",
}


def _check_simulate(name, value):
    kw = {"rate": 0.2, "method": "fast", "error_estimate": False, name: value}
    if name == "t_ramp":
        kw["protocol"] = "ramp"
    try:
        res = dynamics.simulate(**kw)
    except ParameterError as exc:
        assert PARAMETERS[name] in str(exc), (name, value, str(exc))
    else:
        assert math.isfinite(res.max_abs_psi_a), (name, value)
        if res.t_snap is not None:
            assert math.isfinite(res.t_snap) and math.isfinite(res.mu_snap), (name, value)


@pytest.mark.parametrize("name", list(PARAMETERS))
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(value=values)
def test_simulate_answers_or_names_the_parameter(name, value):
    _check_simulate(name, value)


CLI_OPTIONS = {
    "--rate": ["simulate", "--method", "fast", "--no-error-estimate"],
    "--dalpha": ["simulate", "--rate", "0.2", "--method", "fast", "--no-error-estimate"],
    "--psi-a0": ["simulate", "--rate", "0.2", "--method", "fast", "--no-error-estimate"],
    "--beta": ["statics"],
    "--l0c": ["statics"],
    "--t-osc": ["simulate", "--rate", "0.2", "--method", "fast", "--no-error-estimate"],
}


@pytest.mark.parametrize("option", list(CLI_OPTIONS))
@settings(
    max_examples=8,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(value=st.one_of(st.sampled_from(SPECIAL), st.floats(), st.text(max_size=4)))
def test_cli_exits_cleanly_whatever_the_value(option, value, capsys):
    base = CLI_OPTIONS[option]
    argv = [*base, f"{option}={value}", "--json"]
    status = _run(argv)
    out, err = capsys.readouterr()
    assert status in (0, 2), (argv, status, err)
    assert "Traceback" not in err and "Traceback" not in out, argv
    assert not any(pathlib.Path.cwd().iterdir()), argv  # no file written, whatever happened
    if status == 2:
        assert option in err, (argv, err)


def _run(argv):
    try:
        return main(argv)
    except SystemExit as exc:  # argparse's own exit for a rejected value
        return exc.code
