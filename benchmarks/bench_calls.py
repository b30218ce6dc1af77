"""Cost of one public call, against the work it does, measured side by side in one run.

    python benchmarks/bench_calls.py [--repeats N]

* ``simulate(method="fast")`` on a cached experiment (error estimate off and on) against the
  compiled core's own ``run`` with the same arguments: the ratio is the Python overhead;
* ``critical_rate()`` (adiabatic) at its default tolerances and at rtol 1e-7, against one SciPy
  reference run of the same experiment;
* a 1,000-point grid of the critical equation's closed form (16 digits) against SciPy's
  DOP853 on the same grid at rtol 1e-12, with the error of each against 30 digits.

Medians over repeats; machines are noisy, so read the ratios.
"""

import argparse
import statistics
import time

import numpy as np


def median_time(fn, repeats, number=1):
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        out.append((time.perf_counter() - t0) / number)
    return statistics.median(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()

    import truss
    from truss import dynamics
    from truss.dynamics import _core

    exp = truss.Experiment(
        rate=0.05,
        dalpha=1e-3,
        psi_a0=1e-3,
        protocol="adiabatic",
        method="fast",
        error_estimate=False,
    )
    dynamics.simulate(exp)
    model, p, kw, _, _ = exp.fast_arguments
    y0 = exp.y0
    core = _core.core()
    t_core = median_time(lambda: core.run(model, y0, p, **kw), args.repeats, 300)
    t_sim = median_time(lambda: dynamics.simulate(exp), args.repeats, 300)
    e2 = exp.replace(error_estimate=True)
    dynamics.simulate(e2)
    t_sim_err = median_time(lambda: dynamics.simulate(e2), args.repeats, 100)
    print(f"compiled core run            {t_core * 1e6:8.1f} us")
    print(f"simulate(fast)               {t_sim * 1e6:8.1f} us   ({t_sim / t_core:.2f} x core)")
    ratio = t_sim_err / t_core
    print(f"simulate(fast) + estimate    {t_sim_err * 1e6:8.1f} us   ({ratio:.2f} x core)")

    ref = exp.replace(method="reference", rate=0.105, dalpha=0.0, psi_a0=0.0, window="to-snap")
    dynamics.simulate(ref)
    t_ref = median_time(lambda: dynamics.simulate(ref), args.repeats)
    dynamics.critical_rate()
    t_cr = median_time(lambda: dynamics.critical_rate(), args.repeats)
    t_cr7 = median_time(
        lambda: dynamics.critical_rate(rtol=1e-7, atol=1e-10, xtol=1e-7), args.repeats
    )
    print(f"one SciPy reference run      {t_ref * 1e3:8.2f} ms")
    print(
        f"critical_rate() default      {t_cr * 1e3:8.2f} ms   ({t_cr / t_ref:.1f} x reference run)"
    )
    ratio = t_cr7 / t_ref
    print(f"critical_rate(rtol=1e-7)     {t_cr7 * 1e3:8.2f} ms   ({ratio:.1f} x reference run)")

    from asymptotics import CriticalSolution, solve_dop853

    sol = CriticalSolution(0.3855, 4.0, digits=16)
    ref30 = CriticalSolution(0.3855, 4.0, digits=30)
    taus = np.linspace(-4.0, 4.0, 1000)
    exact = ref30.evaluate(taus, "phi_da")
    t0 = time.perf_counter()
    closed = sol.evaluate(taus, "phi_da")
    t_closed = time.perf_counter() - t0
    y0, dy0 = float(sol.y0), float(sol.dy0)

    def ode():
        return solve_dop853(0.3855, -4.0, y0, dy0, 4.0, rtol=1e-12, atol=1e-14).sol(taus)[0]

    t_ode = median_time(ode, args.repeats)
    scale = np.max(np.abs(exact))
    err_closed = np.max(np.abs(closed - exact)) / scale
    err_ode = np.max(np.abs(ode() - exact)) / scale
    print(f"1000-point grid, closed form {t_closed:8.3f} s    error {err_closed:.1e}")
    print(f"1000-point grid, DOP853      {t_ode:8.3f} s    error {err_ode:.1e}")


if __name__ == "__main__":
    main()
