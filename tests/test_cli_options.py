"""The command line's options: the experiment's declared once, from the fields of
:class:`truss.Experiment`; every flag and default kept; no long hand-written function; each
default stated once in the help."""

from __future__ import annotations

import argparse
import ast
import dataclasses
import pathlib

import pytest

from truss import Experiment, ParameterError
from truss.cli import build_parser, main
from truss.cli._options import experiment_from_args, experiment_options

ROOT = pathlib.Path(__file__).resolve().parents[1]

#: Every option of every command (issue 18: the options were rebuilt from the Experiment's
#: fields; other code, the tests and the documentation use these names).
FLAGS = {
    "asymptotics": "--basis --beta --c --convention --digits --gamma --json --l0c --mu0 "
    "--phase-optimal --protocol --source --tau-end --tau-i",
    "bench": "--json --paths --plot --quick",
    "check-rod": "--alpha --dt --force --json --model --n-phase --nodes --rates --t-star "
    "--time-unit-mode --validity-rates --window",
    "critical-rate": "--beta --experiment --json --l0c --mu0 --protocol --rate-range --rtol "
    "--t-osc --t-ramp --time-unit",
    "derive": "--beta --json --l0c --latex",
    "rod": "--accuracy --alpha --dalpha --damping --dt --extensibility --force --force-duration "
    "--force-start --json --loading --mesh-error --mu0 --nodes --rate --scheme --t-hold --t-ramp "
    "--window",
    "run": "--json --out --quiet",
    "simulate": "--alpha --atol --beta --dalpha --experiment --gamma --json --l0c --method "
    "--model --mu0 --no-error-estimate --nphase --phase --protocol --psi-a0 --rate --rtol "
    "--t-osc --t-ramp --time-unit --window",
    "statics": "--alpha --beta --calibrate --dalpha --json --l0c --mu --t-osc",
    "sweep": "--accuracy --alpha --atol --beta --chunk --dalpha --dt --envelope --experiment "
    "--export --extensibility --force --gamma --json --l0c --max-points --mesh-error --method "
    "--model --mu0 --no-error-estimate --no-progress --nodes --nphase --out --protocol --psi-a0 "
    "--rates --rtol "
    "--scheduler --t-osc --t-ramp --time-unit --window --workers",
}

#: The options with a value of their own (not None, not a flag), as before the rebuild.
DEFAULTS = {
    "asymptotics": {
        "--basis": "d",
        "--beta": 0.11,
        "--convention": "consistent",
        "--digits": 20,
        "--gamma": 0.0,
        "--l0c": 0.655,
        "--mu0": 0.35,
        "--protocol": "adiabatic",
        "--source": "truss",
        "--tau-end": 5.0,
    },
    "check-rod": {
        "--alpha": 0.1,
        "--dt": 0.005,
        "--force": 2.0,
        "--model": "linear",
        "--n-phase": 6,
        "--nodes": 61,
        "--rates": (0.05, 0.1, 0.25, 0.5, 1.0),
        "--t-star": 0.108,
        "--time-unit-mode": "antisymmetric",
        "--validity-rates": (0.1, 0.5),
        "--window": "snap",
    },
    "derive": {"--beta": 0.11, "--l0c": 0.655},
    "rod": {
        "--alpha": 0.1,
        "--dalpha": 0.0,
        "--damping": 0.0,
        "--dt": 0.005,
        "--extensibility": 1e-07,
        "--force": 0.0,
        "--force-duration": 0.05,
        "--force-start": 0.0,
        "--loading": "symmetric",
        "--mu0": 0.35,
        "--nodes": 101,
        "--rate": 0.1,
        "--scheme": "newmark",
        "--t-hold": 0.0,
        "--t-ramp": 0.0,
        "--window": "through-snap",
    },
    "run": {"scene": "default"},
    "simulate": {"--nphase": 0},
    "statics": {"--beta": 0.11, "--dalpha": 0.0, "--l0c": 0.655, "--mu": 0.25, "--t-osc": 9.477},
    "sweep": {"--nphase": 1, "--scheduler": "local"},
}


def _commands() -> dict:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def _actions(p):
    skip = (argparse._HelpAction, argparse._VersionAction)
    return [a for a in p._actions if not isinstance(a, skip) and a.dest != "debug"]


def _is_flag(a) -> bool:
    return isinstance(a, argparse._StoreTrueAction | argparse._StoreConstAction)


def _status(argv) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # argparse refuses a value from inside the parser
        return exc.code


# --------------------------------------------------------------------------- declared once
def test_every_flag_and_default_is_kept():
    for name, p in _commands().items():
        actions = _actions(p)
        assert sorted(o for a in actions for o in a.option_strings) == sorted(FLAGS[name].split())
        concrete = {
            (a.option_strings or [a.dest])[0]: a.default
            for a in actions
            if a.default is not None and not _is_flag(a)
        }
        assert concrete == DEFAULTS.get(name, {}), name


def test_experiment_options_come_from_the_fields():
    fields = {f.name: f for f in dataclasses.fields(Experiment)}
    options = experiment_options()
    # every field has its unit and help in its metadata; the CLI fields are the options
    for f in fields.values():
        assert {"unit", "help", "flag", "cli"} <= set(f.metadata), f.name
    assert [o.name for o in options] == [n for n, f in fields.items() if f.metadata["cli"]]
    commands = _commands()
    not_options = {
        "simulate": set(),
        "sweep": {"rate", "dalpha", "psi_a0", "phase"},  # the grid's axes: its own options
        "critical-rate": {"rate", "dalpha", "psi_a0", "phase", "window", "model", "alpha"}
        | {"atol", "method", "error_estimate"},
    }
    for cmd, absent in not_options.items():
        by_dest = {a.dest: a for a in commands[cmd]._actions}
        for o in options:
            if o.name in absent:
                continue
            a = by_dest[o.name]
            assert o.flag in a.option_strings and a.default is None, (cmd, o.name)
    simulate = {a.dest: a for a in commands["simulate"]._actions}
    for o in options:
        if o.choices is not None:
            assert tuple(simulate[o.name].choices) == o.choices


def test_the_namespace_becomes_the_experiment():
    argv = ["simulate", "--rate", "0.3", "--mu0", "0.4", "--dalpha", "-0.01", "--psi-a0", "2"]
    argv += ["--phase", "1.5", "--protocol", "ramp", "--t-ramp", "2", "--window", "to-zero"]
    argv += ["--model", "exact", "--alpha", "0.2", "--beta", "0.2", "--l0c", "0.7"]
    argv += ["--t-osc", "10", "--time-unit", "natural", "--rtol", "1e-9", "--atol", "1e-11"]
    argv += ["--method", "fast", "--no-error-estimate"]
    args = build_parser().parse_args(argv)
    want = Experiment(
        rate=0.3,
        mu0=0.4,
        dalpha=-0.01,
        psi_a0=2.0,
        phase=1.5,
        protocol="ramp",
        t_ramp=2.0,
        window="to-zero",
        model="exact",
        alpha=0.2,
        beta=0.2,
        l0c=0.7,
        t_osc=10.0,
        time_unit="natural",
        rtol=1e-9,
        atol=1e-11,
        method="fast",
        error_estimate=False,
    )
    assert experiment_from_args(args) == want
    # options left out take the command's defaults, then the Experiment's
    args = build_parser().parse_args(["critical-rate", "--mu0", "0.5"])
    crit = experiment_from_args(args, {"protocol": "adiabatic"})
    assert (crit.mu0, crit.protocol, crit.beta) == (0.5, "adiabatic", Experiment().beta)


def test_a_new_field_is_an_option_with_nothing_else_to_change(monkeypatch, capsys):
    # An experiment with one more field, declared with its metadata and nothing else: every
    # command taking the experiment's options has it, with its range, help and default, it goes
    # back into the experiment, and the API checks it by its metadata.
    from functools import partial

    from truss.cli import _options
    from truss.dynamics._experiment import _option
    from truss.validation import as_in_range

    meta = _option(
        "viscous damping rate per t_osc, in [0, 1] (default {default})",
        check=partial(as_in_range, lo=0.0, hi=1.0),
        unit="1/time_unit",
    )
    damped = dataclasses.make_dataclass(
        "DampedExperiment",
        [("damping", float, dataclasses.field(default=0.0, metadata=meta))],
        bases=(Experiment,),
        frozen=True,
    )
    monkeypatch.setattr(_options, "Experiment", damped)
    monkeypatch.setattr(_options, "as_experiment", lambda e, kw, d: damped(**{**(d or {}), **kw}))
    commands = _commands()
    for cmd in ("simulate", "critical-rate", "sweep"):
        (a,) = [a for a in commands[cmd]._actions if a.dest == "damping"]
        assert a.option_strings == ["--damping"] and a.default is None
        assert a.help == "viscous damping rate per t_osc, in [0, 1] (default 0)"
    args = build_parser().parse_args(["simulate", "--rate", "0.1", "--damping", "0.25"])
    assert experiment_from_args(args).damping == 0.25
    assert _status(["simulate", "--rate", "0.1", "--damping", "2"]) == 2
    assert "--damping must be a finite number in [0, 1] (got '2')" in capsys.readouterr().err
    assert _status(["sweep", "--model", "rod", "--rates", "0.1", "--damping", "0.1"]) == 2
    assert "--damping does not apply to --model rod" in capsys.readouterr().err
    with pytest.raises(ParameterError, match=r"damping must be a finite number in \[0, 1\]"):
        damped(rate=0.1, damping=2.0)
    with pytest.raises(ParameterError, match='damping: expected a number, got the string "0.1"'):
        damped(rate=0.1, damping="0.1")


def test_no_function_of_the_cli_is_longer_than_80_lines():
    for path in sorted((ROOT / "truss" / "cli").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                body = node.end_lineno - node.body[0].lineno + 1
                assert body <= 80, f"{path.name}:{node.name} has a body of {body} lines"


# --------------------------------------------------------------------------- help (22.5)
def test_each_default_is_stated_once():
    for name, p in _commands().items():
        assert p.formatter_class is argparse.HelpFormatter, name  # no formatter adds defaults
        for a in _actions(p):
            assert "%(default)" not in (a.help or ""), (name, a.dest)
            if a.default is not None and not _is_flag(a) and not a.required:
                assert "default" in a.help, (name, a.dest)  # the help states it
    # the reference page does not add a second "Default: ..." (sphinx-argparse's :nodefault:)
    assert ":nodefault:" in (ROOT / "docs" / "cli.rst").read_text(encoding="utf-8")
