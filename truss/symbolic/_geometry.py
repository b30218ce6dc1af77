"""Exact geometry and energies of the double-mass von Mises truss (finite clamp angle).

Layout (the paper's Fig. "schematicSM"): the left clamp is at the origin, the right clamp at
horizontal distance ``l - dl`` with ``l = 2 l0 + l0c`` (the flat, stress-free span). The left
(right) mass is at horizontal distance ``w_L`` (``w_R``) from its own clamp, measured towards the
centre, and at height ``w_L tan(theta_L)`` (``w_R tan(theta_R)``): ``theta_L``, ``theta_R`` are the
angles (radians) of the side springs above the horizontal, each measured at its own clamp, so
the flat truss has ``theta_L = theta_R = 0`` and the symmetric arch has ``theta_L = theta_R``.

The central spring's angle below the horizontal, going from the left to the right mass, is
``Delta_theta = atan2(Delta_h, w_C)`` with ``Delta_h = h_L - h_R`` and ``w_C`` the central width.
In the paper's notation this is ``arctan(w_C, Delta_h)``: the two-argument arctangent with the
*x* argument first (Mathematica's ``ArcTan[x, y]``), i.e. NumPy's ``arctan2(Delta_h, w_C)``.
The turning angles at the masses are ``pi - theta_LC = theta_L + Delta_theta`` and
``pi - theta_RC = Delta_theta - theta_R``; the flat truss has both equal to zero.
"""

from __future__ import annotations

import sympy as sp

from ._symbols import (
    L0C,
    B,
    alpha,
    beta,
    dalpha,
    dl,
    dx_L,
    dx_R,
    dy_L,
    dy_R,
    k,
    l0,
    l0c,
    mu,
    x_L,
    x_R,
    y_L,
    y_R,
)

__all__ = [
    "w_L",
    "w_R",
    "theta_L",
    "theta_R",
    "geometry",
    "exact_energy",
    "exact_energy_masses",
    "exact_kinetic_masses",
    "exact_lagrangian",
    "MASS_STATES",
    "MASS_VELOCITIES",
]

w_L, w_R = sp.symbols("w_L w_R", positive=True)
theta_L, theta_R = sp.symbols("theta_L theta_R", real=True)

MASS_STATES = (x_L, y_L, x_R, y_R)
MASS_VELOCITIES = (dx_L, dy_L, dx_R, dy_R)


def geometry(wl=w_L, wr=w_R, thl=theta_L, thr=theta_R, span=None) -> dict:
    """The paper's geometric relations, as SymPy expressions of the widths and side angles.

    Parameters
    ----------
    wl, wr, thl, thr
        Widths (length) and side-spring angles (radians, above the horizontal, each measured at
        its own clamp). Default: the symbols ``w_L, w_R, theta_L, theta_R``.
    span
        Distance between the clamps (default ``2*l0 + l0c - dl``).

    Returns
    -------
    dict
        ``l_L, l_R`` (side-spring lengths), ``w_C`` (central width), ``Delta_h`` (height of the left
        mass minus that of the right), ``l_C`` (central length), ``Delta_theta`` (central-spring
        angle below the horizontal from left to right, radians), ``theta_LC, theta_RC`` (interior
        angles between the side springs and the central one, radians; pi when straight).
    """
    if span is None:
        span = 2 * l0 + l0c - dl
    w_C = span - wl - wr
    Delta_h = wl * sp.tan(thl) - wr * sp.tan(thr)
    Delta_theta = sp.atan2(Delta_h, w_C)
    return {
        "l_L": wl / sp.cos(thl),
        "l_R": wr / sp.cos(thr),
        "w_C": w_C,
        "Delta_h": Delta_h,
        "l_C": sp.sqrt(Delta_h**2 + w_C**2),
        "Delta_theta": Delta_theta,
        "theta_LC": (sp.pi / 2 - thl) + (sp.pi / 2 - Delta_theta),
        "theta_RC": (sp.pi / 2 - thr) + (sp.pi / 2 + Delta_theta),
    }


def exact_energy():
    """Dimensional elastic energy U(w_L, w_R, theta_L, theta_R; dl) of the exact truss.

    ``U = k/2 [(l_L-l0)^2 + (l_R-l0)^2 + (l_C-l0c)^2] + B/2 [(theta_L - alpha(1+dalpha/2))^2
    + (theta_R - alpha(1-dalpha/2))^2 + (theta_LC-pi)^2 + (theta_RC-pi)^2]`` (the paper's
    U_springs + U_B; units of k*length^2).
    """
    g = geometry()
    springs = k / 2 * ((g["l_L"] - l0) ** 2 + (g["l_R"] - l0) ** 2 + (g["l_C"] - l0c) ** 2)
    clamps = (
        B
        / 2
        * ((theta_L - alpha * (1 + dalpha / 2)) ** 2 + (theta_R - alpha * (1 - dalpha / 2)) ** 2)
    )
    joints = B / 2 * ((g["theta_LC"] - sp.pi) ** 2 + (g["theta_RC"] - sp.pi) ** 2)
    return springs + clamps + joints


def _masses_geometry():
    """Geometry in the masses' coordinates (units of l0), reduced parameters.

    In double precision the elongations (O(α²)) carry an absolute round-off ~1e-16, i.e. the
    forces (divided by α² in natural time) ~1e-16/α²; this is equivalent to perturbing a
    length by ~1e-16 l0, the resolution of the state itself, so no cancellation-free rewrite
    is used (one was tried: SymPy's canonical sums undo the grouping and it gains nothing).
    """
    span = (2 + L0C) * (1 - alpha**2 * mu)  # l - dl with dl = alpha^2 mu l, l = l0 (2 + L0C)
    w_C = span - x_L - x_R
    Delta_h = y_L - y_R
    return {
        "l_L": sp.sqrt(x_L**2 + y_L**2),
        "l_R": sp.sqrt(x_R**2 + y_R**2),
        "theta_L": sp.atan2(y_L, x_L),
        "theta_R": sp.atan2(y_R, x_R),
        "w_C": w_C,
        "Delta_h": Delta_h,
        "l_C": sp.sqrt(w_C**2 + Delta_h**2),
        "Delta_theta": sp.atan2(Delta_h, w_C),
    }


def exact_energy_masses():
    """Exact elastic energy in the masses' coordinates, scaled as the reduced model: U/(k l0² α⁴).

    Coordinates ``x_L, y_L, x_R, y_R`` in units of l0, each mass relative to its own clamp (x
    towards the centre, y up); parameters ``mu`` (dl = α² μ (2 l0 + l0c)), ``dalpha``, ``alpha``
    (radians), ``beta`` (B = β α² k l0²/3), ``L0C`` (l0c/l0).
    """
    g = _masses_geometry()
    springs = sp.Rational(1, 2) * (
        (g["l_L"] - 1) ** 2 + (g["l_R"] - 1) ** 2 + (g["l_C"] - L0C) ** 2
    )
    bend = beta * alpha**2 / 6
    tl, tr, dth = g["theta_L"], g["theta_R"], g["Delta_theta"]
    torsion = bend * (
        (tl - alpha * (1 + dalpha / 2)) ** 2
        + (tr - alpha * (1 - dalpha / 2)) ** 2
        + (tl + dth) ** 2
        + (dth - tr) ** 2
    )
    return (springs + torsion) / alpha**4


def exact_kinetic_masses():
    """Kinetic energy T/(k l0² α⁴) in the masses' coordinates; velocities d/dt^ (natural time).

    Each mass is measured relative to its own clamp: this is the paper's polar form
    ``m/2 [(l θ')² + l'²]`` of each mass about its clamp, exact in an inertial frame when the
    clamps move at constant velocity (the difference is a total time derivative); see
    :func:`kinetic_energy_inertial`.
    """
    return (dx_L**2 + dy_L**2 + dx_R**2 + dy_R**2) / (2 * alpha**2)


def exact_lagrangian():
    """Lagrangian (T - U)/(k l0² α⁴) of the exact truss in the masses' coordinates."""
    return exact_kinetic_masses() - exact_energy_masses()
