"""The rod section of the main job (``vmtruss run``): its scene table and its computation.

Scene table ``[rod]`` (every key optional; rates per t* (rod) = per t_osc (truss)):

================  ===============================================  ====================
key               meaning                                          default
================  ===============================================  ====================
``alpha``         clamp angle α (rad), in (0, π/2)                 0.1
``n_nodes``       odd number of rod nodes, in [5, 2001]            61
``dt``            rod time step (t*), in (0, 0.1]                  0.005
``mu0``           initial end-shortening, in (0.2475, 2]           0.35
``rates``         list of |μ̇| for the check (each in (0, 10])      [0.1, 0.25, 0.5, 1.0]
``n_phase``       precursor phases per envelope, in [1, 64]        4
``force``         precursor body force (B/L³) for 𝒜, (0, 1e3]     2.0
``forces``        list of forces for θ_max vs θ_osc                [1.0, 2.0, 4.0]
``dalpha_growth`` list of δα̂ for G against the rate               [0.001, 0.1]
``dalpha_fixed``  δα̂ of θ_max vs θ_osc                             0.001
``rate_fixed``    rate of θ_max vs θ_osc                           0.1
``demo_dalpha``   δα̂ of the θ(t), h(t) figure                      0.1
``demo_rates``    rates of the θ(t), h(t) figure                   [0.1, 0.5, 1.0]
``truss_model``   "linear" or "quartic"                            "linear"
``window``        rod θ_max window: "to-snap", "snap", ...         "snap"
``t_star``        rod time unit of the rates (L²√(ρA/B)), (0, 1]   0.108
``time_unit_mode`` calibrated comparison's time unit:              "antisymmetric"
                  "antisymmetric" or "symmetric" mode period
``validity_rates`` rates of the calibrated map (per mode period)   [0.1, 0.5]
``validity_dalphas`` δα̂ of the calibrated map, each in (0, 0.5]    [0.01]
``validity_gammas`` precursor γ = θ_osc/δα of the map, in [0, 1e3]  [0.0, 1.0]
================  ===============================================  ====================

Its study runs the demonstration experiments and the truss-versus-rod check
(:func:`truss.rod.compare_with_truss`) and returns a :class:`RodStudy`, which
:mod:`truss.report` draws.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..rod import ArchSpec, Protocol, compare_with_truss, run
from ..validation import (
    ParameterError,
    as_choice,
    as_in_range,
    as_int_in_range,
    check_scene_types,
)
from ._base import Context, Section

__all__ = ["DEFAULTS", "SECTION", "RodStudy"]

DEFAULTS = {
    "alpha": 0.1,
    "n_nodes": 61,
    "dt": 0.005,
    "mu0": 0.35,
    "rates": [0.1, 0.25, 0.5, 1.0],
    "n_phase": 4,
    "force": 2.0,
    "forces": [1.0, 2.0, 4.0],
    "dalpha_growth": [0.001, 0.1],
    "dalpha_fixed": 0.001,
    "rate_fixed": 0.1,
    "demo_dalpha": 0.1,
    "demo_rates": [0.1, 0.5, 1.0],
    "truss_model": "linear",
    "window": "snap",
    "t_star": 0.108,
    "time_unit_mode": "antisymmetric",
    "validity_rates": [0.1, 0.5],
    "validity_dalphas": [0.01],
    "validity_gammas": [0.0, 1.0],
}

_RANGES = {
    "alpha": (0.0, math.pi / 2, True, True),
    "dt": (0.0, 0.1, True, False),
    "mu0": (0.2475, 2.0, True, False),
    "force": (0.0, 1e3, True, False),
    "dalpha_fixed": (-0.5, 0.5, False, False),
    "rate_fixed": (0.0, 10.0, True, False),
    "demo_dalpha": (-0.5, 0.5, False, False),
    "t_star": (0.0, 1.0, True, False),
}
_LISTS = {
    "rates": (0.0, 10.0, True, False),
    "forces": (0.0, 1e3, True, False),
    "dalpha_growth": (-0.5, 0.5, False, False),
    "demo_rates": (0.0, 10.0, True, False),
    "validity_rates": (0.0, 10.0, True, False),
    "validity_dalphas": (0.0, 0.5, True, False),
    "validity_gammas": (0.0, 1e3, False, False),
}
_CHOICES = {
    "truss_model": ("linear", "quartic"),
    "window": ("to-snap", "snap", "through-snap"),
    "time_unit_mode": ("antisymmetric", "symmetric"),
}


def _validate(table: dict, prefix: str) -> dict:
    """Check every key of the ``[rod]`` table and fill the defaults (see the module docstring)."""
    if not isinstance(table, dict):
        raise ParameterError(f"{prefix} must be a table (got {table!r})")
    out = dict(DEFAULTS)
    check_scene_types({k: v for k, v in table.items() if k in DEFAULTS}, DEFAULTS, prefix)
    for key, value in table.items():
        name = f"{prefix}.{key}"
        if key not in DEFAULTS:
            raise ParameterError(f"{name} is not a known key (allowed: {', '.join(DEFAULTS)})")
        if key in _RANGES:
            lo, hi, lo_open, hi_open = _RANGES[key]
            out[key] = as_in_range(name, value, lo, hi, lo_open=lo_open, hi_open=hi_open)
        elif key in _LISTS:
            out[key] = _as_list(name, value, _LISTS[key])
        elif key in _CHOICES:
            out[key] = as_choice(name, value, _CHOICES[key])
        elif key == "n_nodes":
            out[key] = as_int_in_range(name, value, 5, 2001)
            if out[key] % 2 == 0:
                raise ParameterError(f"{name} must be an odd integer in [5, 2001] (got {value!r})")
        elif key == "n_phase":
            out[key] = as_int_in_range(name, value, 1, 64)
    return out


def _as_list(name: str, value, bounds) -> list[float]:
    lo, hi, lo_open, hi_open = bounds
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or not value or len(value) > 50:
        raise ParameterError(
            f"{name} must be a non-empty list of at most 50 numbers (got {value!r})"
        )
    return [
        as_in_range(f"{name}[{i}]", v, lo, hi, lo_open=lo_open, hi_open=hi_open)
        for i, v in enumerate(value)
    ]


@dataclass(frozen=True)
class RodStudy:
    """The results of the rod section of a scene (times in t*, angles in rad).

    Attributes
    ----------
    arch : ArchSpec
        The arch of the demonstration runs (δα̂ = ``demo_dalpha``).
    demos : tuple of RodResult
        One unloading experiment per ``demo_rates`` entry, without precursor pulse.
    check : dict
        The JSON-able result of :func:`truss.rod.compare_with_truss` (its keys ``statics``,
        ``mapping``, ``truss_available``, ``amplification_vs_rate``, ``growth_vs_rate``,
        ``theta_max_vs_theta_osc``, ``calibration``, ``validity``, ``time_unit_effect``,
        ``summary``, ...).
    """

    def __repr__(self) -> str:
        c = self.check
        cal = c.get("calibration", {})
        grades = c.get("validity_grades", [])
        ok = sum(g["10%"] for g in grades)
        n = sum(g["10%"] + g["30%"] + g["fail"] for g in grades)
        return (
            f"RodStudy(alpha={self.arch.alpha:g} rad, n_nodes={self.arch.n_nodes}, "
            f"{len(self.demos)} demonstration runs)\n"
            f"  rod mu_c = {c['statics']['rod']['mu_c']:.5g}, "
            f"mu* = {c['statics']['rod']['mu_star']:.5g}\n"
            f"  calibrated truss: beta = {cal.get('beta', float('nan')):.5g}, "
            f"L0C = {cal.get('l0c', float('nan')):.5g}, time unit: "
            f"{cal.get('time_unit_mode', '-')} mode\n"
            f"  validity map: {ok} of {n} rows within 10 %"
        )

    arch: ArchSpec
    demos: tuple
    check: dict


def _study(config: dict, context: Context) -> RodStudy:
    """Compute the rod section: the demonstration runs and the truss-versus-rod check.

    Parameters
    ----------
    config : dict
        A validated ``[rod]`` table.
    context : Context
        The scene's context, told of each demonstration run and of the check as steps (the
        truss side of the check has :func:`truss.rod.compare_with_truss`'s own truss
        parameters, fitted to the rod).
    """
    arch = ArchSpec(alpha=config["alpha"], n_nodes=config["n_nodes"], dalpha=config["demo_dalpha"])
    n = len(config["demo_rates"]) + 1  # the demonstration runs, then the check
    demos = []
    for i, r in enumerate(config["demo_rates"]):
        demos.append(run(arch, Protocol(mu0=config["mu0"], rate=r, dt=config["dt"])))
        context.step(i + 1, n)
    demos = tuple(demos)
    out = compare_with_truss(
        alpha=config["alpha"],
        n_nodes=config["n_nodes"],
        dt=config["dt"],
        rates=config["rates"],
        mu0=config["mu0"],
        force=config["force"],
        forces=config["forces"],
        dalpha_growth=config["dalpha_growth"],
        dalpha_fixed=config["dalpha_fixed"],
        rate_fixed=config["rate_fixed"],
        n_phase=config["n_phase"],
        model=config["truss_model"],
        t_star=config["t_star"],
        window=config["window"],
        time_unit_mode=config["time_unit_mode"],
        validity_rates=config["validity_rates"],
        validity_dalphas=config["validity_dalphas"],
        validity_gammas=config["validity_gammas"],
    )
    context.step(n, n)
    return RodStudy(arch=arch, demos=demos, check=out)


#: The ``[rod]`` section.
SECTION = Section("rod", _validate, _study)
