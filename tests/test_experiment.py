"""The experiment object: one description, the same numbers through the object and keywords.

Every public entry point accepts a :class:`truss.Experiment` or builds one from its keywords;
both routes must give bit-identical results (the same floats, not merely close ones), since the
keyword call is defined as building the object.
"""

from __future__ import annotations

import dataclasses
import json
import pickle

import numpy as np
import pytest

import truss
from truss import Experiment, ParameterError, dynamics, rod, sweeps
from truss.cli import main
from truss.constants import T_OSC


def _same(a: dict, b: dict):
    assert a.keys() == b.keys()
    for k in a:
        assert a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]), k  # NaN == NaN here


CASES = [
    dict(rate=0.05, dalpha=1e-3, psi_a0=1e-3, phase=0.7, protocol="slow-manifold"),
    dict(rate=0.3, dalpha=-2e-3, protocol="ramp", t_ramp=3.0, window="to-snap"),
    dict(rate=0.005, dalpha=1e-3, model="quartic", time_unit="natural", window=(0.0, 40.0)),
    dict(rate=0.1, dalpha=1e-3, model="exact", alpha=0.05, psi_a0=1e-3),
]


@pytest.mark.parametrize("method", ["reference", "fast"])
@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c.get('model', 'linear')}")
def test_simulate_is_bit_identical_through_the_object_and_keywords(case, method):
    kw = dict(case, method=method)
    rate = kw.pop("rate")
    by_keywords = dynamics.simulate(rate, **kw)
    exp = Experiment(rate=rate, **kw)
    by_object = dynamics.simulate(exp)
    _same(by_keywords.summary(), by_object.summary())
    assert np.array_equal(by_keywords.psi, by_object.psi)
    assert by_object.experiment == exp
    # a replaced field equals a fresh object with that field
    other = dynamics.simulate(exp.replace(phase=1.3))
    _same(other.summary(), dynamics.simulate(rate, **{**kw, "phase": 1.3}).summary())


def test_critical_rate_is_bit_identical_through_the_object_and_keywords():
    kw = dict(protocol="rest", mu0=0.37, time_unit="natural")
    by_keywords = dynamics.critical_rate(**kw)
    exp = Experiment(**kw, rtol=1e-12, atol=1e-14)
    by_object = dynamics.critical_rate(exp)
    _same(by_keywords.summary(), by_object.summary())
    # the keyword defaults of critical_rate are the documented ones
    assert by_keywords.experiment.rtol == dynamics.CRITICAL_DEFAULTS["rtol"]
    # the returned experiment is the perfect one at the critical rate, in the requested unit
    e = by_object.experiment
    assert (e.rate, e.dalpha, e.psi_a0, e.window) == (by_object.rate, 0.0, 0.0, "to-snap")
    # min f of the perfect experiment just above / below the root changes sign (independent of
    # the root finder's own bookkeeping)
    above = e.replace(rate=e.rate * (1 + 1e-6))
    below = e.replace(rate=e.rate * (1 - 1e-6))
    assert dynamics.min_f(below)[0] < 0 < dynamics.min_f(above)[0]


def test_critical_rate_ignores_the_imperfection_and_precursor_of_the_experiment():
    base = Experiment(protocol="slow-manifold", rtol=1e-12, atol=1e-14)
    imperfect = base.replace(rate=0.3, dalpha=1e-2, psi_a0=1e-2, window="through-snap")
    _same(dynamics.critical_rate(base).summary(), dynamics.critical_rate(imperfect).summary())


def test_phase_envelope_and_initial_state_are_bit_identical():
    kw = dict(dalpha=1e-3, psi_a0=1e-3, method="fast")
    a = dynamics.phase_envelope(0.1, nphase=6, **kw)
    b = dynamics.phase_envelope(Experiment(rate=0.1, **kw), nphase=6)
    assert (a.envelope, a.best_phase) == (b.envelope, b.best_phase)
    assert np.array_equal(a.max_abs_psi_a, b.max_abs_psi_a)
    y_kw = dynamics.initial_state([0.05, 0.1], phase=[0.0, 1.0], psi_a0=1e-3)
    exp = Experiment(rate=0.05, psi_a0=1e-3)
    y_obj = exp.initial_states(np.array([0.05, 0.1]) / T_OSC, [0.0, 1.0])
    assert np.array_equal(y_kw, y_obj)
    assert np.array_equal(dynamics.initial_state(exp.replace(rate=0.1, phase=1.0)), y_kw[1])


@pytest.mark.parametrize("method", ["fast", "reference"])
def test_sweep_is_bit_identical_through_the_object_and_keywords(method):
    axes = dict(phase=sweeps.phase_grid(3), gamma=[0.0, 1.0])
    a = sweeps.sweep(
        [0.05, 0.2], dalpha=[1e-3, 2e-3], method=method, n_workers=1, progress=False, **axes
    )
    exp = Experiment(method=method)
    b = sweeps.sweep(
        exp, rate=[0.05, 0.2], dalpha=[1e-3, 2e-3], n_workers=1, progress=False, **axes
    )
    for k in a.data_vars:
        assert np.array_equal(a[k].values, b[k].values, equal_nan=True), k
    # every grid point equals one simulate() of the experiment at that point
    i = dict(rate=1, dalpha=0, gamma=1, phase=2)
    pt = a.isel(**i)
    one = dynamics.simulate(
        exp.replace(
            rate=float(pt.rate),
            dalpha=float(pt.dalpha),
            psi_a0=float(pt.psi_a0),
            phase=float(pt.phase),
        )
    )
    assert one.max_abs_psi_a == float(pt.max_abs_psi_a)


def test_sweep_of_an_experiment_defaults_its_axes_to_the_experiment():
    exp = Experiment(rate=0.1, dalpha=2e-3, psi_a0=5e-4, phase=0.4, method="fast")
    ds = sweeps.sweep(exp, progress=False)
    assert dict(ds.sizes) == {"rate": 1, "dalpha": 1, "psi_a0": 1, "phase": 1}
    assert ds.max_abs_psi_a.item() == dynamics.simulate(exp).max_abs_psi_a


def test_rod_check_is_bit_identical_through_the_object_and_keywords():
    small = dict(
        rates=(0.5,), forces=(1.0,), dalpha_growth=(0.001,), n_phase=1, n_nodes=31, dt=0.01
    )
    a = rod.compare_with_truss(mu0=0.36, model="quartic", **small)
    b = rod.compare_with_truss(Experiment(mu0=0.36, model="quartic"), **small)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    assert a["settings"]["truss_model"] == "quartic" and a["settings"]["mu0"] == 0.36
    # the shallow-arch closed forms are computed, not quoted: mu_c = 1/4 exactly,
    # mu* is the minimum of mu(tau) on the inverted branch
    sc = a["statics"]["shallow_closed_form"]
    assert sc["mu_c"] == 0.25
    tau, mu_star = rod.shallow_fold()
    assert sc["mu_star"] == mu_star
    assert float(rod.shallow_mu(tau * 1.01)) > mu_star < float(rod.shallow_mu(tau * 0.99))


def test_the_experiment_is_immutable_hashable_and_picklable():
    exp = Experiment(rate=0.2, dalpha=1e-3, window=[0, 30])
    assert exp.window == (0.0, 30.0)  # normalised to a tuple of floats
    with pytest.raises(dataclasses.FrozenInstanceError):
        exp.rate = 0.3
    assert hash(exp) == hash(Experiment(rate=0.2, dalpha=1e-3, window=(0.0, 30.0)))
    exp.y0  # derived values are not part of the state  # noqa: B018
    back = pickle.loads(pickle.dumps(exp))
    assert back == exp and np.array_equal(back.y0, exp.y0)
    assert exp.window_natural == (0.0, 30.0 * T_OSC)
    assert exp.rate_natural == 0.2 / T_OSC


@pytest.mark.parametrize(
    "changes, needle",
    [
        (dict(rate=-1.0), "rate (per t_osc) must be"),
        (dict(rate=float("nan")), "rate"),
        (dict(mu0=0.2), "mu0 must be > mu_c"),
        (dict(model="cubic"), "model"),
        (dict(protocol="sudden"), "protocol"),
        (dict(window=(5.0, 1.0)), "window must end after it begins"),
        (dict(window="forever"), "window"),
        (dict(alpha=0.1), "alpha is only used by model='exact'"),
        (dict(model="exact"), "alpha (clamp angle, radians) is required"),
        (dict(rtol=0.0), "rtol"),
        (dict(atol=1.0), "atol"),
        (dict(method="gpu"), "method"),
        (dict(time_unit="seconds"), "time_unit"),
        (dict(speed=1.0), "unknown experiment parameter(s) speed"),
    ],
)
def test_bad_fields_name_the_parameter(changes, needle):
    with pytest.raises(ParameterError) as info:
        Experiment(rate=0.1).replace(**changes)
    assert needle in str(info.value)
    with pytest.raises(ParameterError) as info2:  # the keyword route says the same
        dynamics.simulate(**{"rate": 0.1, **changes})
    assert str(info2.value) == str(info.value)


def test_a_simulation_needs_a_rate():
    with pytest.raises(ParameterError, match="rate is required"):
        dynamics.simulate(Experiment())
    with pytest.raises(ParameterError, match="rate given twice"):
        dynamics.simulate(0.1, rate=0.2)


def test_the_top_level_package_exports_the_experiment():
    assert truss.Experiment is dynamics.Experiment
    assert "Experiment" in truss.__all__


def test_cli_reads_back_the_experiment_it_printed(tmp_path, capsys):
    def run(*args):
        assert main(list(args)) == 0
        return json.loads(capsys.readouterr().out)

    first = run("simulate", "--rate", "0.07", "--dalpha", "1e-3", "--method", "fast", "--json")
    path = tmp_path / "exp.json"
    path.write_text(json.dumps(first))
    again = run("simulate", "--experiment", str(path), "--json")
    assert again == first
    # a command-line option replaces the file's field
    faster = run("simulate", "--experiment", str(path), "--rate", "0.5", "--json")
    expected = dynamics.simulate(Experiment(**{**first["experiment"], "rate": 0.5}))
    assert faster["max_abs_psi_a"] == expected.max_abs_psi_a
    # the file may be TOML
    toml = tmp_path / "exp.toml"
    toml.write_text('rate = 0.07\ndalpha = 1e-3\nmethod = "fast"\n')
    assert run("simulate", "--experiment", str(toml), "--json") == first
    # the critical rate prints its experiment too, and reading it back gives the same answer
    crit = run("critical-rate", "--rtol", "1e-9", "--json")
    path.write_text(json.dumps(crit))
    assert run("critical-rate", "--experiment", str(path), "--json")["rate_c"] == crit["rate_c"]


def test_cli_rejects_a_bad_experiment_file(tmp_path, capsys):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"rate": 0.1, "speed": 3}))
    assert main(["simulate", "--experiment", str(path)]) == 2
    err = capsys.readouterr().err
    assert "unknown field(s) speed" in err and "Traceback" not in err
    path.write_text("{not json")
    assert main(["simulate", "--experiment", str(path)]) == 2
    assert "is not valid JSON" in capsys.readouterr().err
