"""The reduced model approximates the exact truss with relative error O(alpha^2).

Everything is evaluated from the SymPy expressions in 50-digit mpmath arithmetic, so that the
O(alpha^2) error can be followed down to alpha = 1e-4 (error ~1e-8) without round-off.
"""

import mpmath
import numpy as np
import pytest
import sympy as sp

from truss import symbolic as S
from truss.symbolic._symbols import (
    L0C,
    alpha,
    beta,
    dalpha,
    dmu,
    dpsi_A,
    dpsi_S,
    mu,
    psi_A,
    psi_S,
)

ALPHAS = [mpmath.mpf(10) ** (-j) for j in range(1, 5)]  # 1e-1 ... 1e-4


@pytest.fixture(scope="module")
def funcs():
    exact = S.derive("exact")
    red = S.equations_of_motion("quartic")
    states = exact["exact_states"]
    params = exact["exact_params"]
    rargs = (psi_S, psi_A, dpsi_S, dpsi_A, mu, dalpha, alpha, beta, L0C, dmu)
    lam = sp.lambdify
    return {
        "U": lam((*states, *params), exact["exact_potential"], "mpmath"),
        "T": lam((*states, *params), exact["exact_kinetic"], "mpmath"),
        "to_exact": lam(rargs, exact["from_slaved"], "mpmath"),
        "U_red": lam((psi_S, psi_A, mu, dalpha, beta, L0C), red["potential"], "mpmath"),
        "T_red": lam((dpsi_S, dpsi_A), red["kinetic"], "mpmath"),
    }


def _fit_order(alphas, errors):
    x = np.log([float(a) for a in alphas])
    y = np.log([float(e) for e in errors])
    return np.polyfit(x, y, 1)[0]


def test_energy_relative_error_is_second_order(funcs, rng):
    with mpmath.workdps(50):
        orders = []
        for _ in range(4):
            ps, pa = rng.uniform(-1.5, 1.5), rng.uniform(-0.6, 0.6)
            vs, va = rng.uniform(-1, 1), rng.uniform(-1, 1)
            m, da = rng.uniform(0.1, 0.5), rng.uniform(-0.3, 0.3)
            # every input an mpf: a Python float combined with a float (e.g. L0C + 2) would be
            # evaluated in double precision and spoil the alpha = 1e-4 point.
            b, lc = mpmath.mpf("0.110"), mpmath.mpf("0.655")
            args = [mpmath.mpf(float(v)) for v in (ps, pa, vs, va, m, da)]
            u_red = funcs["U_red"](args[0], args[1], args[4], args[5], b, lc)
            t_red = funcs["T_red"](args[2], args[3])
            err_u, err_t = [], []
            for a in ALPHAS:
                y = funcs["to_exact"](*args, a, b, lc, 0)
                u = funcs["U"](*y, args[4], args[5], a, b, lc)
                t = funcs["T"](*y, args[4], args[5], a, b, lc)
                err_u.append(abs(u - u_red) / abs(u_red))
                err_t.append(abs(t - t_red) / abs(t_red))
            orders.append((_fit_order(ALPHAS, err_u), _fit_order(ALPHAS, err_t)))
            # at alpha = 1e-4 the relative error must be tiny (O(alpha^2) with an O(1) constant)
            assert err_u[-1] < 1e-6 and err_t[-1] < 1e-6
        print(
            "fitted orders (energy, kinetic):",
            [(round(float(a), 4), round(float(b), 4)) for a, b in orders],
        )
        # Fitted orders over four decades: 2 up to the next (alpha^4) term, which bends the
        # log-log line by O(alpha^2) = 1e-2 at alpha = 0.1 (measured: 2 +- 0.001).
        for ou, ot in orders:
            assert abs(ou - 2) < 0.02, orders
            assert abs(ot - 2) < 0.02, orders


def test_widths_form_matches_polar_form_energy(funcs, rng):
    # The exact energy in the masses' coordinates equals the paper's (w, theta) form.
    from truss.symbolic._geometry import exact_energy, theta_L, theta_R, w_L, w_R
    from truss.symbolic._symbols import B, dl, k, l0, l0c

    with mpmath.workdps(30):
        mp = mpmath.mpf
        a = mp("0.3")
        b, lc = mp("0.110"), mp("0.655")
        m, da = mp("0.35"), mp("0.1")
        e = exact_energy()
        for _ in range(3):
            xl, xr = (mp(float(v)) for v in rng.uniform(0.9, 1.0, 2))
            tl, tr = (mp(float(v)) for v in rng.uniform(-0.4, 0.4, 2))
            ym = [xl * mpmath.tan(tl), xr * mpmath.tan(tr)]
            u1 = funcs["U"](xl, ym[0], xr, ym[1], 0, 0, 0, 0, m, da, a, b, lc)
            vals = {
                k: 1,
                l0: 1,
                l0c: lc,
                B: b * a**2 / 3,
                alpha: a,
                dalpha: da,
                dl: a**2 * m * (2 + lc),
                w_L: xl,
                w_R: xr,
                theta_L: tl,
                theta_R: tr,
            }
            u2 = mp(str(e.evalf(40, subs={s: sp.Float(v, 40) for s, v in vals.items()}))) / a**4
            # 30-digit arithmetic; the two forms differ only by round-off
            assert abs(u1 - u2) < mp(10) ** -20 * abs(u1)
