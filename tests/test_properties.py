"""Properties of the public keyword API of the dynamics, on inputs drawn by hypothesis.

Physics: the linear model is linear in the imperfection δα̂ and in the precursor ψ_A⁰; the
mirror ψ_A → −ψ_A, δα̂ → −δα̂ is a symmetry of every model level; the precursor phase is an
angle; rates and times in natural time or in units of t_osc describe the same experiment.
Both integration paths (compiled and SciPy) are checked. Differences of max|ψ_A| are measured
in units of the integrators' error budget, ``|a − b| / (atol + rtol |b|)``.

Validation: every parameter, given one bad value while the others are valid, raises
:class:`truss.ParameterError` whose message names that parameter.
"""

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from truss import ParameterError, phase_envelope, simulate
from truss.codegen import MODELS
from truss.dynamics import INTEGRATORS, METHODS, PROTOCOLS, TIME_UNITS, WINDOWS, Experiment

RTOL, ATOL = 1e-10, 1e-13
#: Tolerance-normalised differences measured on these properties stay below 2.
BUDGET = 10.0
T_OSC = 9.477

rates = st.floats(0.05, 2.0)  # per t_osc: snaps within a few t_osc
dalphas = st.floats(-6.0, -1.0).map(lambda e: 10.0**e)  # log-uniform in [1e-6, 0.1]
methods = st.sampled_from(METHODS)
phases = st.floats(-10.0, 10.0)


def _err(a, b):
    return abs(a - b) / (ATOL + RTOL * abs(b))


def _run(rate, **kw):
    return simulate(rate, rtol=RTOL, atol=ATOL, **kw)


@settings(max_examples=10, deadline=None)
@given(rate=rates, dalpha=dalphas, k=st.floats(0.1, 10.0), method=methods)
def test_linear_model_is_linear_in_dalpha(rate, dalpha, k, method):
    m1 = _run(rate, dalpha=dalpha, model="linear", method=method).max_abs_psi_a
    mk = _run(rate, dalpha=k * dalpha, model="linear", method=method).max_abs_psi_a
    assert m1 > 0
    assert _err(mk, k * m1) < BUDGET


@settings(max_examples=10, deadline=None)
@given(rate=rates, psi_a0=dalphas, k=st.floats(0.1, 10.0), phase=phases, method=methods)
def test_linear_model_is_linear_in_the_precursor(rate, psi_a0, k, phase, method):
    kw = dict(model="linear", method=method, phase=phase)
    m1 = _run(rate, psi_a0=psi_a0, **kw).max_abs_psi_a
    mk = _run(rate, psi_a0=k * psi_a0, **kw).max_abs_psi_a
    assert _err(mk, k * m1) < BUDGET


@settings(max_examples=10, deadline=None)
@given(rate=rates, dalpha=dalphas, model=st.sampled_from(["linear", "quartic"]), method=methods)
def test_mirror_symmetry_flips_psi_a(rate, dalpha, model, method):
    a = _run(rate, dalpha=dalpha, model=model, method=method)
    b = _run(rate, dalpha=-dalpha, model=model, method=method)
    assert _err(b.max_abs_psi_a, a.max_abs_psi_a) < BUDGET
    assert b.t_snap == pytest.approx(a.t_snap, rel=1e-12)
    # the mirrored right-hand side and error norm are exact: the same steps, mirrored states
    np.testing.assert_array_equal(a.t, b.t)
    scale = np.max(np.abs(a.psi[1]))
    np.testing.assert_allclose(b.psi[1], -a.psi[1], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(b.psi[0], a.psi[0], rtol=0, atol=1e-12)


@settings(max_examples=10, deadline=None)
@given(rate=rates, psi_a0=dalphas, phase=phases, method=methods)
def test_precursor_phase_is_an_angle(rate, psi_a0, phase, method):
    # φ and φ + 2π are the same precursor; without an imperfection φ + π mirrors it
    kw = dict(psi_a0=psi_a0, model="linear", method=method)
    m = _run(rate, phase=phase, **kw).max_abs_psi_a
    assert _err(_run(rate, phase=phase + 2 * math.pi, **kw).max_abs_psi_a, m) < BUDGET
    assert _err(_run(rate, phase=phase + math.pi, **kw).max_abs_psi_a, m) < BUDGET


@settings(max_examples=10, deadline=None)
@given(
    rate=rates,
    t_osc=st.floats(1.0, 20.0),
    protocol=st.sampled_from(PROTOCOLS),
    t_ramp=st.floats(0.1, 3.0),
    window=st.one_of(st.sampled_from(WINDOWS), st.floats(0.5, 3.0).map(lambda w: (0.0, w))),
    method=methods,
)
def test_natural_time_units_describe_the_same_experiment(
    rate, t_osc, protocol, t_ramp, window, method
):
    # rate R per t_osc is R/t_osc per natural time; t_ramp and a window pair scale by t_osc
    kw = dict(dalpha=1e-3, psi_a0=2e-3, phase=0.4, protocol=protocol, method=method, t_osc=t_osc)
    a = _run(rate, t_ramp=t_ramp, window=window, **kw)
    natural_window = window if isinstance(window, str) else (0.0, window[1] * t_osc)
    b = _run(rate / t_osc, time_unit="natural", t_ramp=t_ramp * t_osc, window=natural_window, **kw)
    assert b.experiment.rate_natural == pytest.approx(a.experiment.rate_natural, rel=1e-15)
    assert _err(b.max_abs_psi_a, a.max_abs_psi_a) < BUDGET
    assert b.t_max == pytest.approx(a.t_max * t_osc, rel=1e-8, abs=1e-9)
    assert b.window[1] == pytest.approx(a.window[1] * t_osc, rel=1e-9)
    if a.t_snap is None:
        assert b.t_snap is None
    else:
        assert b.t_snap == pytest.approx(a.t_snap * t_osc, rel=1e-10)
        assert b.t_snap_natural == pytest.approx(a.t_snap_natural, rel=1e-10)
        assert b.mu_snap == pytest.approx(a.mu_snap, rel=1e-10, abs=1e-12)


# ------------------------------------------------------------------------------ validation

NAN, INF = math.nan, math.inf
non_positive = st.one_of(st.floats(max_value=0.0), st.sampled_from([NAN, INF, -INF, "x", None]))
non_finite = st.sampled_from([NAN, INF, -INF, "x", "", None, [1.0]])


def _not_one_of(choices):
    return st.one_of(st.text(max_size=12).filter(lambda s: s not in choices), st.integers())


def _bad_window():
    return st.one_of(
        _not_one_of(WINDOWS),
        st.tuples(st.floats(0.0, 10.0), st.floats(-10.0, 0.0)),  # ends before it begins
        st.tuples(st.floats(max_value=-1e-9), st.floats(1.0, 2.0)),  # starts before 0
        st.tuples(st.sampled_from([NAN, INF]), st.floats(1.0, 2.0)),
        st.just((0.0, NAN)),
        st.just((0.0, 1.0, 2.0)),
        st.just(3.0),
    )


BAD = {
    "mu0": st.one_of(st.floats(-10.0, 0.2493), non_finite),  # at or below μ_c = 0.24935
    "dalpha": non_finite,
    "psi_a0": st.one_of(st.floats(max_value=-1e-300), non_finite),
    "phase": non_finite,
    "protocol": _not_one_of(PROTOCOLS),
    "model": _not_one_of(MODELS),
    "beta": non_positive,
    "l0c": non_positive,
    "t_osc": non_positive,
    "time_unit": _not_one_of(TIME_UNITS),
    "window": _bad_window(),
    "t_ramp": non_positive,
    "rtol": st.one_of(non_positive, st.floats(min_value=0.0101)),
    "atol": st.one_of(non_positive, st.floats(min_value=0.0101)),
    "method": _not_one_of(METHODS),
    "integrator": _not_one_of(INTEGRATORS),
}


@pytest.mark.parametrize("name", sorted(BAD))
@given(data=st.data())
def test_every_bad_parameter_is_named(name, data):
    value = data.draw(BAD[name], label=name)
    with pytest.raises(ParameterError, match=re.escape(name)):
        simulate(0.5, **{name: value})
    with pytest.raises(ParameterError, match=re.escape(name)):
        Experiment(rate=0.5, **{name: value})


@given(rate=non_positive)
def test_bad_rate_is_named(rate):
    with pytest.raises(ParameterError, match="rate"):
        simulate(rate)


@given(alpha=st.one_of(st.floats(0.01, 0.5), st.floats(max_value=0.0), st.floats(min_value=1.0)))
def test_alpha_belongs_to_the_exact_model_only(alpha):
    with pytest.raises(ParameterError, match="alpha"):
        simulate(0.5, model="linear", alpha=alpha)
    if not 0 < alpha < 1:
        with pytest.raises(ParameterError, match="alpha"):
            simulate(0.5, model="exact", alpha=alpha)


@given(name=st.from_regex(r"[a-z][a-z_0-9]{0,11}", fullmatch=True))
def test_unknown_parameter_is_named(name):
    if name in Experiment.__dataclass_fields__:
        return
    with pytest.raises(ParameterError, match=re.escape(name)):
        simulate(0.5, **{name: 1.0})


@given(nphase=st.one_of(st.integers(max_value=1), st.sampled_from([2.5, NAN, "x", None, True])))
def test_bad_nphase_is_named(nphase):
    with pytest.raises(ParameterError, match="nphase"):
        phase_envelope(0.5, nphase=nphase, psi_a0=1e-3)
