"""The adiabatic (protocol-free) critical rate, every root of min f, and their error estimates.

Independent checks: the adiabatic start must not depend on where the unloading starts (the
slow manifold is one trajectory), must agree with a long smooth ramp from far up the branch (a
different protocol, run on the compiled core), and must lie on its own slow manifold further
down; the roots of min f are checked by the sign of min f on either side, on the reference
path, and by refining the scan; the error estimates against runs at much tighter tolerance.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from truss import Experiment, dynamics
from truss.cli import main


@pytest.fixture(scope="module")
def adiabatic():
    return dynamics.critical_rate()  # the default: protocol "adiabatic", mu0 = 0.35


def test_the_default_protocol_is_adiabatic(adiabatic):
    assert adiabatic.experiment.protocol == "adiabatic"
    assert adiabatic.rate_all == (adiabatic.rate,)
    assert adiabatic.free_oscillation < 1e-11


@pytest.mark.parametrize("mu0", [0.6, 1.6])
def test_adiabatic_critical_rate_does_not_depend_on_the_start(adiabatic, mu0):
    other = dynamics.critical_rate(mu0=mu0)
    assert other.rate == pytest.approx(adiabatic.rate, rel=1e-7)
    assert other.kappa == pytest.approx(adiabatic.kappa, rel=1e-5)
    assert other.c == pytest.approx(adiabatic.c, rel=1e-5)
    # the first-order slow-manifold start does depend on it, by far more than 1e-7
    sm = [dynamics.critical_rate(protocol="slow-manifold", mu0=m).rate for m in (0.35, mu0)]
    assert abs(sm[0] - sm[1]) > 1e-4 * adiabatic.rate


def test_a_long_smooth_ramp_from_far_up_brackets_the_adiabatic_rate(adiabatic):
    # A different protocol (rest at mu0 = 12, rate switched on over 120 t_osc), integrated on
    # the compiled core: its min f changes sign within 1e-7 of the adiabatic rate.
    ramp = Experiment(
        protocol="ramp", mu0=12.0, t_ramp=120.0, window="to-snap", rtol=1e-12, atol=1e-14
    )
    r = adiabatic.rate
    below = dynamics.run_fast(ramp.replace(rate=r * (1 - 1e-7)))["f_min"]
    above = dynamics.run_fast(ramp.replace(rate=r * (1 + 1e-7)))["f_min"]
    assert below < 0 < above


def test_the_adiabatic_start_lies_on_its_own_slow_manifold():
    # Integrating the adiabatic start at mu0 = 0.6 down to mu = 0.4 lands on the adiabatic start
    # at mu0 = 0.4 (the slow manifold is invariant), to the integration tolerance.
    r = 0.2 / 9.477
    hi = Experiment(rate=r, time_unit="natural", mu0=0.6, protocol="adiabatic")
    lo = hi.replace(mu0=0.4)
    t_end = (0.6 - 0.4) / r
    # mu = 0.6 - r t (the law of the adiabatic protocol) from the adiabatic start at 0.6
    out = dynamics.run_fast(hi.replace(window=(0.0, t_end), rtol=1e-13, atol=1e-15))
    np.testing.assert_allclose(out["y_final"], lo.y0, rtol=0, atol=1e-10)
    # ... whereas the first-order slow-manifold start at mu0 = 0.4 is off by O(r^2)
    first = lo.replace(protocol="slow-manifold").y0
    assert np.abs(first - lo.y0).max() > 1e-5


@pytest.fixture(scope="module")
def rest():
    return dynamics.critical_rate(protocol="rest", mu0=0.37)


def test_every_root_is_a_zero_of_min_f_and_the_sign_alternates(rest):
    assert len(rest.rate_all) == 3
    assert list(rest.rate_all) == sorted(rest.rate_all) and rest.rate == rest.rate_all[0]
    perfect = rest.experiment.replace(time_unit="natural", rate=1.0, window="to-snap")
    signs = []
    for r in rest.rate_all:
        rn = r / 9.477
        lo = dynamics.min_f(perfect.replace(rate=rn * (1 - 1e-7)))[0]
        hi = dynamics.min_f(perfect.replace(rate=rn * (1 + 1e-7)))[0]
        assert np.sign(lo) == -np.sign(hi), (r, lo, hi)
        signs.append(np.sign(hi))
    assert signs == [1.0, -1.0, 1.0]  # growth below the first, between the second and third
    (a, b), (c, d) = rest.growth_intervals
    assert (a, b, c, d) == (0.01, rest.rate_all[0], rest.rate_all[1], rest.rate_all[2])


def test_halving_the_scan_step_finds_no_new_root(rest):
    finer = dynamics.critical_rate(protocol="rest", mu0=0.37, resolution=48)
    assert finer.scan.rates.size > 1.9 * rest.scan.rates.size
    np.testing.assert_allclose(finer.rate_all, rest.rate_all, rtol=1e-9)


@pytest.mark.parametrize("rtol", [1e-8, 1e-9, 1e-10])
def test_error_estimates_bound_the_actual_error(adiabatic, rtol):
    loose = dynamics.critical_rate(rtol=rtol, atol=rtol * 1e-2)
    for name in ("rate", "kappa", "c"):
        actual = abs(getattr(loose, name) - getattr(adiabatic, name))
        estimate = loose.errors[name]
        assert actual <= estimate, (name, actual, estimate)
        assert estimate < 100 * max(actual, 1e-11 * abs(getattr(adiabatic, name))), name


def test_cli_reports_the_adiabatic_rate_and_every_root(capsys, adiabatic):
    assert main(["critical-rate", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["protocol"] == "adiabatic" and out["time_unit"] == "t_osc"
    assert out["rate_c"] == adiabatic.rate and out["rate_c_error"] == adiabatic.errors["rate"]
    assert {"kappa", "c", "rate_c_all"} <= set(out)
    assert main(["critical-rate", "--protocol", "rest", "--mu0", "0.37", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["rate_c_all"]) == 3 and out["search_range"] == [0.01, 1.0]
