"""The truss calibrated to the rod: thresholds, time unit, θ ↔ ψ_A map, and agreement where the
reduced model is exact."""

import math

import numpy as np
import pytest

from truss import ParameterError, statics
from truss.rod import (
    ArchSpec,
    calibrate,
    critical_mu,
    fold_mu,
    inverted_branch,
    shallow_natural_period,
    validity_map,
)


@pytest.fixture(scope="module")
def cal():
    # coarse mesh 41 → fine 81 nodes; α = 0.05: shallow enough for the reduced model
    return calibrate(0.05, n_nodes=41, mu0=0.35)


def test_calibration_reproduces_the_rods_thresholds_to_its_mesh_error(cal):
    # the calibrated truss's own closed forms give the rod's extrapolated thresholds
    cp = statics.critical_points(beta=cal.beta.value, l0c=cal.l0c.value)
    assert cp.mu_c == pytest.approx(cal.mu_c.value, abs=1e-10)
    assert cp.mu_star == pytest.approx(cal.mu_star.value, abs=1e-10)
    # an independent finer mesh (161 nodes, ℓ a quarter of the coarse one) lies within the
    # stated mesh error of the extrapolated values (second-order convergence)
    fine = ArchSpec(alpha=0.05, n_nodes=161)
    assert abs(critical_mu(fine) - cal.mu_c.value) <= cal.mu_c.error
    assert abs(fold_mu(fine) - cal.mu_star.value) <= cal.mu_star.error
    assert 0 < cal.mu_c.error < 1e-3 and 0 < cal.mu_star.error < 1e-3
    # the uncertainty of β and L0C is that of the thresholds propagated: moving μ_c by its
    # error moves the fit by no more than the stated uncertainty
    b2, l2 = statics.truss_for_thresholds(cal.mu_c.value + cal.mu_c.error, cal.mu_star.value)
    assert abs(b2 - cal.beta.value) <= cal.beta.error * (1 + 1e-9)
    assert abs(l2 - cal.l0c.value) <= cal.l0c.error * (1 + 1e-9)


def test_time_unit_is_the_chosen_modes_period(cal):
    # truss: the period of the same mode of the natural state at μ = 1/4, recomputed by the
    # closed-form symmetric frequency (statics.natural_period) for the symmetric choice
    sym = cal.with_time_unit("symmetric")
    b, lc = cal.beta.value, cal.l0c.value
    assert sym.t_osc == pytest.approx(statics.natural_period(0.25, beta=b, l0c=lc), rel=1e-9)
    assert sym.experiment(rate=1.0).t_osc == sym.t_osc
    # rod: the shallow inextensible closed form (antisymmetric 0.10859, symmetric 2× faster:
    # ω_S/ω_A = 1.9947) up to the finite-α and extensibility effects (≤ 0.3 % at α = 0.05)
    closed = shallow_natural_period()
    anti = cal.rod_periods["antisymmetric"]
    assert cal.time_unit_mode == "antisymmetric" and cal.t_unit == anti
    assert anti.value == pytest.approx(closed["period"], rel=3e-3)
    w = closed["omega_symmetric"]
    assert cal.rod_periods["symmetric"].value == pytest.approx(2 * math.pi / w, rel=3e-3)
    with pytest.raises(ParameterError, match="time_unit_mode"):
        cal.with_time_unit("torsional")


def test_theta_psi_map_is_the_ratio_of_static_responses_along_the_branch(cal):
    # c(μ) recomputed at one tabulated point from the rod's and the truss's equilibria
    mu = float(cal.map_mu[3])
    a = ArchSpec(alpha=0.05, n_nodes=81, dalpha=1e-3)
    th = inverted_branch(a, list(np.linspace(0.35, mu, 4)))["theta"][-1] / a.delta_alpha
    eq = statics.equilibrium(
        mu, dalpha=1e-3, model="quartic", beta=cal.beta.value, l0c=cal.l0c.value
    )
    assert cal.c_at(mu) == pytest.approx(th / (eq.q[1] / 1e-3), rel=1e-9)
    # it varies along the branch (the reason one constant is not enough): by 10-40 %
    assert 0.1 < cal.map_spread < 0.4
    # held constant outside the tabulated range
    assert cal.c_at(0.1) == pytest.approx(cal.map_c[-1])
    assert cal.c_at(5.0) == pytest.approx(cal.map_c[0])


def test_bad_calibration_input_is_rejected():
    with pytest.raises(ParameterError, match="n_nodes"):
        calibrate(0.1, n_nodes=40)
    with pytest.raises(ParameterError, match="alpha"):
        calibrate(2.0)
    with pytest.raises(ParameterError, match="time_unit_mode"):
        calibrate(0.1, time_unit_mode="x")


def test_truss_and_rod_agree_on_theta_max_where_the_reduced_model_is_exact(cal):
    # shallow arch (α = 0.05), slow unloading (0.02 per t*), small imperfection, no precursor:
    # the calibrated truss's θ_max equals the rod's within the two stated error bars
    out = validity_map(cal, rates=(0.02,), dalphas=(1e-3,), gammas=(0.0,), models=("quartic",))
    row = next(r for r in out["rows"] if r["quantity"] == "theta_max")
    assert row["rod_error"] > 0 and row["truss_error"] > 0
    assert abs(row["truss"] - row["rod"]) <= row["rod_error"] + row["truss_error"]
    # and the snap μ to 2 % (the calibrated time unit carries the lag)
    snap = next(r for r in out["rows"] if r["quantity"] == "mu_snap")
    assert abs(snap["rel_diff"]) < 0.02
