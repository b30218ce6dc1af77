"""The compiled DOP853 integrator (truss._odecore) on problems with closed-form solutions.

These tests use the TEST-ONLY models of ``cpp/ode/test_models.h`` (harmonic oscillator, Airy
equation, a finite-time blow-up and a forced oscillator shaped like an unloading experiment),
so they check the integrator, its dense output, the event/extremum location and the batch
machinery independently of the generated truss equations.
"""

from __future__ import annotations

import importlib.util
import pathlib

import numpy as np
import pytest
import truss._odecore as oc
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar
from scipy.special import airy

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _solve(name, y0, params, t0, t1, t_eval=(), rtol=1e-10, atol=1e-12, fixed_step=0.0):
    return oc._solve_test(
        name,
        np.asarray(y0, float),
        np.asarray(params, float),
        t0,
        t1,
        np.asarray(t_eval, float),
        rtol,
        atol,
        fixed_step,
    )


def test_coefficient_header_is_regenerated_identically():
    # The Butcher tables are generated from SciPy's; the checked-in header must be current.
    spec = importlib.util.spec_from_file_location(
        "gen_dop853", ROOT / "cpp" / "ode" / "gen_dop853_coefficients.py"
    )
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert (ROOT / "cpp" / "ode" / "dop853_coefficients.h").read_text() == gen.render()


def test_fixed_step_global_error_is_eighth_order():
    # y'' = -y, y(0) = 1: y(T) = cos T. With fixed steps (no error control) DOP853's global
    # error is O(h^8). Steps T/20 .. T/80 are in the asymptotic range and above round-off
    # (errors 1e-9 .. 2e-14); the fitted slope must be 8 within 0.5 (pre-asymptotic
    # contamination at the coarsest step lowers it to about 7.8).
    T = 10.0
    ns = np.array([20, 40, 80])
    errs = []
    for n in ns:
        _, yf, nstep, _ = _solve("harmonic", [1.0, 0.0], [1.0], 0.0, T, fixed_step=T / n)
        assert nstep == n
        errs.append(abs(yf[0, 0] - np.cos(T)))
    order = np.polyfit(np.log(T / ns), np.log(errs), 1)[0]
    assert 7.5 < order < 8.5, order


def test_dense_output_local_error_is_eighth_power():
    # One fixed step of size h, the interpolant evaluated at h/2: its local error is O(h^8)
    # (7th-order dense output). Measured ratios are 2^8.0 within 2 %; allow slope 7.6 .. 8.4.
    hs = np.array([0.8, 0.4, 0.2])
    errs = []
    for h in hs:
        y, _, nstep, _ = _solve("harmonic", [1.0, 0.0], [1.0], 0.0, h, [0.5 * h], fixed_step=h)
        assert nstep == 1
        errs.append(abs(y[0, 0] - np.cos(0.5 * h)))
    order = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 7.6 < order < 8.4, order


def _airy_exact(t):
    # y'' = -t y with y(0) = 1, y'(0) = 0: y = c1 Ai(-t) + c2 Bi(-t).
    ai0, aip0, bi0, bip0 = airy(0.0)
    c = np.linalg.solve([[ai0, bi0], [-aip0, -bip0]], [1.0, 0.0])
    ai, aip, bi, bip = airy(-np.asarray(t))
    return c[0] * ai + c[1] * bi, -(c[0] * aip + c[1] * bip)


@pytest.mark.parametrize("rtol", [1e-6, 1e-9, 1e-12])
def test_adaptive_dense_output_matches_airy_closed_form(rtol):
    # The tolerance-normalised error err / (atol + rtol |y|) of the dense output on a grid must
    # be O(1): local errors are controlled to 1 per step and accumulate over ~60..800 steps on
    # this oscillatory problem, so we allow a factor 300 (measured: 4 .. 60).
    atol = 1e-14
    t = np.linspace(0.0, 20.0, 97)
    y, yf, nstep, _ = _solve("airy", [1.0, 0.0], [0.0], 0.0, 20.0, t, rtol=rtol, atol=atol)
    y_ex, dy_ex = _airy_exact(t)
    normalised = np.abs(y[:, 0] - y_ex) / (atol + rtol * np.abs(y_ex).max())
    assert normalised.max() < 300, normalised.max()
    assert abs(yf[0, 1] - dy_ex[-1]) / (atol + rtol) < 300


@pytest.mark.parametrize("rtol", [1e-6, 1e-10])
def test_takes_the_same_steps_as_scipy_dop853(rtol):
    # The C++ integrator mirrors SciPy's error norm, step control and initial step, so on the
    # same problem it takes the same number of steps, and the states agree to round-off
    # (1e-12 relative: the arithmetic order differs, so bitwise equality is not expected).
    atol = 1e-12
    _, yf, nstep, _ = _solve("airy", [1.0, 0.0], [0.0], 0.0, 20.0, rtol=rtol, atol=atol)
    sol = solve_ivp(
        lambda t, y: [y[1], -t * y[0]],
        (0.0, 20.0),
        [1.0, 0.0],
        method="DOP853",
        rtol=rtol,
        atol=atol,
    )
    assert nstep == len(sol.t) - 1
    np.testing.assert_allclose(yf[0], sol.y[:, -1], rtol=1e-12, atol=1e-14)


def test_step_size_underflow_is_an_error_not_nan():
    # y' = y^2, y(0) = 1 blows up at t = 1: the integrator must stop with an error there.
    with pytest.raises(RuntimeError, match="step size underflow"):
        _solve("blowup", [1.0, 0.0], [0.0], 0.0, 2.0, rtol=1e-8, atol=1e-10)


def test_non_finite_initial_state_is_a_value_error():
    with pytest.raises(ValueError, match="finite"):
        _solve("harmonic", [np.nan, 0.0], [1.0], 0.0, 1.0)


# --- the protocol machinery on the forced test model -----------------------------------------

WS, WA, F, W = 1.0, 3.0, 2.0, 1.7  # psi_s'' = -WS^2 psi_s; psi_a'' = -WA^2 psi_a + F cos(W t)
A0, V0 = 0.3, -0.4  # psi_a(0), dpsi_a(0)
B1, B2, B3 = 0.3, 1.8, 0.5  # f = B1 - B2 mu + B3 psi_s^2
MU0, RATE = 0.35, 0.1
P = np.array([MU0, WS, WA, F, W])
Y0 = np.array([-1.0, A0, 0.0, V0])
T_SNAP = np.pi / (2 * WS)  # psi_s = -cos(WS t) crosses zero upward here


def _psi_a(t):
    c = F / (WA**2 - W**2)
    return (A0 - c) * np.cos(WA * t) + V0 / WA * np.sin(WA * t) + c * np.cos(W * t)


def _dpsi_a(t):
    c = F / (WA**2 - W**2)
    return -(A0 - c) * WA * np.sin(WA * t) + V0 * np.cos(WA * t) - c * W * np.sin(W * t)


def _exact_max(t0, t1):
    """max |psi_a| on [t0, t1] from the closed form: end points and roots of dpsi_a."""
    g = np.linspace(t0, t1, 20001)
    d = _dpsi_a(g)
    roots = [
        brentq(_dpsi_a, g[i], g[i + 1], xtol=1e-15)
        for i in np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]
    ]
    cands = [t0, t1, *roots]
    vals = np.abs(_psi_a(np.array(cands)))
    k = int(np.argmax(vals))
    return vals[k], cands[k]


def _run(window="through-snap", t_after=2.0, rtol=1e-10, **kw):
    return oc.run(
        "test-forced",
        Y0,
        P,
        mu0=MU0,
        rate=RATE,
        t_end=50.0,
        window=window,
        t_after=t_after,
        rtol=rtol,
        atol=1e-12,
        b1=B1,
        b2=B2,
        b3=B3,
        **kw,
    )


@pytest.mark.parametrize(
    ("window", "t_after", "interval"),
    [
        ("to-snap", 0.0, None),
        ("through-snap", 2.0, None),
        ("through-snap", 0.05, None),
        ("interval", 0.0, (0.7, 4.2)),
    ],
)
def test_snap_time_and_window_maximum_match_closed_form(window, t_after, interval):
    # t_snap and the maximum are roots on the 7th-order interpolant: with rtol 1e-10 the
    # solution itself is accurate to ~1e-10 relative, and the value at a maximum is second
    # order in the location error, so 1e-9 absolute is a safe bound (measured: < 3e-12).
    kw = {}
    if interval:
        kw = {"window_start": interval[0], "window_end": interval[1]}
    r = _run(window=window, t_after=t_after, **kw)
    assert r["snapped"]
    assert abs(r["t_snap"] - T_SNAP) < 1e-9
    assert abs(r["mu_snap"] - (MU0 - RATE * T_SNAP)) < 1e-10
    t0, t1 = interval if interval else (0.0, T_SNAP + t_after)
    vmax, tmax = _exact_max(t0, t1)
    assert abs(r["t_final"] - t1) < 1e-9
    assert abs(r["max_abs_psi_a"] - vmax) < 1e-9
    assert abs(r["t_max"] - tmax) < 1e-6  # location: first order in the value error
    assert abs(abs(r["psi_a_at_max"]) - r["max_abs_psi_a"]) == 0.0


def test_window_end_may_lie_beyond_t_end():
    # t_end bounds the search for the snap only; the through-snap window runs to its end.
    r = oc.run(
        "test-forced",
        Y0,
        P,
        mu0=MU0,
        rate=RATE,
        t_end=2.0,
        window="through-snap",
        t_after=2.0,
        b1=B1,
        b2=B2,
        b3=B3,
    )
    assert r["snapped"] and abs(r["t_final"] - (T_SNAP + 2.0)) < 1e-9
    vmax, _ = _exact_max(0.0, T_SNAP + 2.0)
    assert abs(r["max_abs_psi_a"] - vmax) < 1e-9


def test_minimum_of_f_matches_closed_form():
    # f(t) = B1 - B2 (MU0 - RATE t) + B3 cos^2(WS t): its minimum over the through-snap window
    # from the closed form by bounded scalar minimisation (xatol 1e-12) and the end points.
    t1 = T_SNAP + 2.0
    r = _run()

    def f(t):
        return B1 - B2 * (MU0 - RATE * t) + B3 * np.cos(WS * t) ** 2

    grid = np.linspace(0.0, t1, 4001)
    k = int(np.argmin(f(grid)))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    res = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    fmin = min(res.fun, f(0.0), f(t1))
    assert abs(r["f_min"] - fmin) < 1e-9
    assert abs(r["t_fmin"] - res.x) < 1e-5


def test_ramp_law_matches_the_python_protocol_definition():
    # mu(t) is implemented twice (C++ protocol.h, Python _protocols.mu_of_t): independent code,
    # same formula; compare at the end of a window inside and after the ramp.
    from truss.dynamics._protocols import mu_of_t

    for t1 in (0.6, 3.0):
        r = oc.run(
            "test-forced",
            Y0,
            P,
            mu0=MU0,
            rate=RATE,
            law="ramp",
            t_ramp=1.5,
            t_end=t1,
            window="interval",
            window_start=0.0,
            window_end=t1,
            b1=B1,
            b2=B2,
            b3=B3,
        )
        assert r["t_final"] == t1
        assert abs(r["mu_final"] - mu_of_t(t1, MU0, RATE, "ramp", 1.5)) < 1e-15


def _batch_inputs(n, rng):
    y0 = np.tile(Y0, (n, 1))
    y0[:, 1] += rng.uniform(-0.2, 0.2, n)
    y0[:, 3] += rng.uniform(-0.2, 0.2, n)
    params = np.tile(P, (n, 1))
    params[:, 2] = rng.uniform(2.0, 4.0, n)
    mu0 = np.full(n, MU0)
    rate = rng.uniform(0.05, 0.5, n)
    ramp = np.zeros(n)
    t_end = np.full(n, 50.0)
    t_after = rng.uniform(0.0, 3.0, n)
    fcoef = np.tile([B1, B2, B3], (n, 1))
    return y0, params, mu0, rate, ramp, t_end, t_after, fcoef


def test_batch_equals_serial_bitwise(rng):
    # Each case runs the same deterministic code whatever thread runs it: exact equality.
    n = 67
    args = _batch_inputs(n, rng)
    out1 = oc.run_batch("test-forced", *args, n_threads=1, rtol=1e-9, atol=1e-12)
    out2 = oc.run_batch("test-forced", *args, n_threads=2, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(out1, out2)
    fields = oc.result_fields()
    y0, params, mu0, rate, _, t_end, t_after, _ = args
    for i in (0, 31, n - 1):
        r = oc.run(
            "test-forced",
            y0[i],
            params[i],
            mu0=mu0[i],
            rate=rate[i],
            t_end=t_end[i],
            t_after=t_after[i],
            rtol=1e-9,
            atol=1e-12,
            b1=B1,
            b2=B2,
            b3=B3,
        )
        for k, name in enumerate(fields):
            assert out1[i, k] == float(r[name]), name
        np.testing.assert_array_equal(out1[i, len(fields) :], r["y_final"][0])


def test_batch_bad_case_is_named(rng):
    args = list(_batch_inputs(20, rng))
    args[3] = args[3].copy()
    args[3][7] = -1.0  # a negative rate in case 7
    with pytest.raises(ValueError, match="case 7: rate"):
        oc.run_batch("test-forced", *args, n_threads=2)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"rate": 0.0}, "rate"),
        ({"rate": -1.0}, "rate"),
        ({"t_end": 0.0}, "t_end"),
        ({"rtol": 1.0}, "rtol"),
        ({"rtol": 1e-17}, "rtol"),
        ({"atol": 0.0}, "atol"),
        ({"law": "ramp", "t_ramp": 0.0}, "t_ramp"),
        ({"window": "interval", "window_start": 2.0, "window_end": 1.0}, "window"),
    ],
)
def test_bad_input_is_a_value_error(kw, match):
    base = {"mu0": MU0, "rate": RATE, "t_end": 50.0, "rtol": 1e-8, "atol": 1e-12}
    base.update(kw)
    with pytest.raises(ValueError, match=match):
        oc.run("test-forced", Y0, P, **base)


def test_too_many_steps_is_a_runtime_error():
    with pytest.raises(RuntimeError, match="max_steps"):
        _run(max_steps=3)


@pytest.mark.parametrize("window", ["to-snap", "through-snap"])
def test_recorded_trajectory_matches_closed_form(window):
    # record=True returns the accepted step points up to the window's end (its last point);
    # psi_s = -cos(WS t) and psi_a of the forced oscillator are known in closed form, and the
    # step values are accurate to the global error (1e-9 at rtol 1e-10).
    r = _run(window=window, record=True)
    t, y = r["t"][0], r["y"]
    assert t[0] == 0.0 and t[-1] == r["t_final"] and np.all(np.diff(t) > 0)
    assert y.shape == (t.size, 4)
    np.testing.assert_array_equal(y[-1], r["y_final"][0])
    np.testing.assert_allclose(y[:, 0], -np.cos(WS * t), atol=1e-9)
    np.testing.assert_allclose(y[:, 1], _psi_a(t), atol=1e-9)


def test_every_generated_model_is_compiled_in():
    # cpp/ode/models.h includes each generated header unconditionally (a missing one is a build
    # error), so no model can silently drop out of the compiled fast path.
    assert oc.models() == ["linear", "quartic", "exact", "test-forced"]


def test_root_finder_reports_failure(run_cpp):
    # Brent's method converges on any bracketed finite function within the default 200
    # iterations, so its failures cannot be provoked through the module; the header is checked
    # directly instead: a cut-off iteration or a non-finite value is reported, never returned
    # as a root, and the protocol turns a failure into an error naming what was sought.
    code = r"""
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include "ode/protocol.h"
using namespace vmt::ode;
static const char* name(const RootResult& r) {
  switch (r.status) {
    case RootStatus::converged: return "converged";
    case RootStatus::max_iterations: return "max_iterations";
    case RootStatus::not_finite: return "not_finite";
  }
  return "?";
}
int main() {
  auto g = [](double t) { return std::cos(t); };
  const RootResult ok = brent_root(g, 0.0, 3.0, g(0.0), g(3.0));
  const RootResult cut = brent_root(g, 0.0, 3.0, g(0.0), g(3.0), 0.0, 2);
  auto nan = [](double) { return std::nan(""); };
  const RootResult lost = brent_root(nan, 0.0, 3.0, 1.0, -1.0);
  std::printf("%s %.17g\n%s %d\n%s\n", name(ok), ok.x, name(cut), cut.iterations, name(lost));
  std::printf("%.17g\n", checked_root(ok, "the snap", 0.0, 3.0));
  for (const RootResult& r : {cut, lost}) {
    try {
      const double x = checked_root(r, "the snap (psi_S = 0)", 0.0, 3.0);
      std::printf("no error: %g\n", x);
    } catch (const std::runtime_error& e) {
      std::printf("%s\n", e.what());
    }
  }
  return 0;
}
"""
    lines = run_cpp(code).splitlines()
    status, x = lines[0].split()
    assert status == "converged" and abs(float(x) - np.pi / 2) <= 4e-16 * np.pi
    assert lines[1] == "max_iterations 2"
    assert lines[2] == "not_finite"
    assert float(lines[3]) == float(x)
    assert lines[4].startswith("root finder failed locating the snap (psi_S = 0) in [0, 3]")
    assert "no convergence after 2 iterations" in lines[4]
    assert "non-finite value" in lines[5]
