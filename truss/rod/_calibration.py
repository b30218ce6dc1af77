"""A truss calibrated to the rod: β, L0C, the time unit and the θ ↔ ψ_A map.

For one arch (α, extensibility) the rod's thresholds are measured on two meshes (``n`` and
``2n − 1`` nodes, ℓ halved) and extrapolated by Richardson (second order in ℓ): μ_c (the loss
of stability of the inverted branch, :func:`truss.rod.critical_mu`) and μ* (its fold,
:func:`truss.rod.fold_mu`). β and L0C are the values for which the truss's closed forms give
the same μ_c and μ* (:func:`truss.statics.truss_for_thresholds`); their uncertainty is the mesh
error of μ_c and μ* propagated through the calibration (one-sided differences, added in quadrature).

Time unit: one period of the same mode in both models, the mode chosen by ``time_unit_mode``
(of the natural state at μ = 1/4, where the paper defines t* and t_osc):

* ``"antisymmetric"`` (default): the rod's t* (0.1086 L²√(ρA/B), the paper's) against the
  truss's antisymmetric period (8.58 natural units for the paper's β, L0C). The asymmetry ψ_A
  is an antisymmetric motion, so its dynamics is matched;
* ``"symmetric"``: the rod's symmetric period (0.0544) against the truss's t_osc (9.48), the
  unit of the paper's truss rates. The paper compares "per t*" with "per t_osc", i.e. mixes the
  two: the ratio of the two rate units is (0.0544/0.1086)·(8.58/9.48) ≈ 0.45.

Rates are then "per period of that mode" on both sides (the rod's ``Protocol.t_star`` is the
rod's period, the truss's ``Experiment.t_osc`` the truss's period, in their own units).

θ ↔ ψ_A: the rod's midpoint angle θ and the truss's ψ_A = θ_A/α are different coordinates; the
map θ = c(μ) α ψ_A is the ratio of their static responses to a small imperfection along the
inverted branch, c(μ) = (θ_rod/δα)/(ψ_A/δα̂), tabulated from μ0 down to just above μ* (it
varies by about 20 % there). :meth:`Calibration.c_at` interpolates it and holds it constant
outside the tabulated range (after the snap: the value nearest the fold).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .. import dynamics, statics
from ..validation import ParameterError, as_choice, as_in_range, as_int_in_range
from ._model import ArchSpec
from ._run import arch_equilibrium, critical_mu, fold_mu, inverted_branch, modes

__all__ = ["Calibration", "Measured", "TIME_UNIT_MODES", "calibrate"]

TIME_UNIT_MODES = ("antisymmetric", "symmetric")
#: Imperfection of the static responses of the θ ↔ ψ_A map (linear regime).
MAP_DALPHA = 1e-3
#: Smallest coarse mesh of the calibration.
MIN_NODES = 41


@dataclass(frozen=True)
class Measured:
    """A value with an absolute error estimate and how both were obtained."""

    value: float
    error: float
    method: str = ""

    def __repr__(self) -> str:
        return f"{self.value:.6g} ± {self.error:.2g}"

    def as_dict(self) -> dict:
        return {"value": float(self.value), "error": float(self.error), "method": self.method}


def _richardson(coarse: float, fine: float, ratio: float) -> Measured:
    """Second-order extrapolation from meshes with ℓ_coarse/ℓ_fine = ratio; the error is the
    size of the correction (the extrapolated value's own error is of higher order)."""
    corr = (fine - coarse) / (ratio**2 - 1.0)
    return Measured(fine + corr, abs(corr), "Richardson in the nodes (order 2 in ell)")


@dataclass(frozen=True)
class Calibration:
    """The truss calibrated to one arch of the rod.

    Attributes
    ----------
    alpha, extensibility : float
        The arch (rad; B/(EA L²)).
    nodes : tuple of int
        The two meshes of the Richardson extrapolation.
    mu_c, mu_star : Measured
        The rod's thresholds, mesh-extrapolated, with their mesh error.
    beta, l0c : Measured
        The calibrated truss parameters and their uncertainty from the rod's mesh error.
    time_unit_mode : str
        "antisymmetric" or "symmetric" (of the natural state at μ = 1/4).
    t_unit : Measured
        The rod's period of that mode, in L²√(ρA/B) (the rod's ``t_star``).
    t_osc : float
        The truss's period of that mode (natural time units; the truss's ``t_osc``).
    rod_periods, truss_periods : dict
        Both modes' periods (rod: Measured, L²√(ρA/B); truss: natural units).
    map_mu, map_c : ndarray
        c(μ) of θ = c α ψ_A along the inverted branch (μ decreasing).
    truss_mu_c, truss_mu_star : float
        The calibrated truss's own thresholds (closed forms; equal to the rod's to 1e-12).
    """

    alpha: float
    extensibility: float
    nodes: tuple
    mu_c: Measured
    mu_star: Measured
    beta: Measured
    l0c: Measured
    time_unit_mode: str
    t_unit: Measured
    t_osc: float
    rod_periods: dict
    truss_periods: dict
    map_mu: np.ndarray
    map_c: np.ndarray
    truss_mu_c: float
    truss_mu_star: float

    def __repr__(self) -> str:
        c = self.map_c
        return (
            f"Calibration(alpha={self.alpha:g} rad, extensibility={self.extensibility:g}, "
            f"nodes={self.nodes})\n"
            f"  rod mu_c = {self.mu_c!r}, mu* = {self.mu_star!r} (mesh-extrapolated)\n"
            f"  truss beta = {self.beta!r}, L0C = {self.l0c!r}\n"
            f"  time unit: {self.time_unit_mode} mode of the natural state at mu = 1/4: "
            f"rod {self.t_unit!r} L^2 sqrt(rhoA/B) <-> truss {self.t_osc:.5g} natural units\n"
            f"  theta = c(mu) alpha psi_A, c from {c[0]:.4g} (mu = {self.map_mu[0]:.4g}) "
            f"to {c[-1]:.4g} (mu = {self.map_mu[-1]:.4g})"
        )

    def c_at(self, mu) -> float:
        """c(μ) of θ = c α ψ_A (linear interpolation; constant outside the tabulated μ)."""
        m, c = self.map_mu[::-1], self.map_c[::-1]
        return float(np.interp(float(mu), m, c))

    @property
    def map_spread(self) -> float:
        """(max c − min c)/mean c over the tabulated branch: how much one constant would err."""
        c = np.abs(self.map_c)
        return float((c.max() - c.min()) / c.mean())

    def experiment(self, **fields) -> dynamics.Experiment:
        """A :class:`truss.Experiment` with the calibrated β, L0C and time unit (rates per
        period of the chosen mode; ``fields`` are any other Experiment fields)."""
        return dynamics.Experiment(
            beta=self.beta.value, l0c=self.l0c.value, t_osc=self.t_osc, **fields
        )

    def with_time_unit(self, mode: str) -> Calibration:
        """The same calibration with the other time-unit mode."""
        mode = as_choice("time_unit_mode", mode, TIME_UNIT_MODES)
        return dataclasses.replace(
            self,
            time_unit_mode=mode,
            t_unit=self.rod_periods[mode],
            t_osc=float(self.truss_periods[mode]),
        )

    def as_dict(self) -> dict:
        """JSON-able (keys ``beta``, ``l0c``, ``time_unit_mode``, ``t_unit``, ... with errors)."""
        return {
            "alpha": self.alpha,
            "extensibility": self.extensibility,
            "nodes": list(self.nodes),
            "mu_c": self.mu_c.as_dict(),
            "mu_star": self.mu_star.as_dict(),
            "beta": self.beta.value,
            "beta_error": self.beta.error,
            "l0c": self.l0c.value,
            "l0c_error": self.l0c.error,
            "time_unit_mode": self.time_unit_mode,
            "t_unit": self.t_unit.value,
            "t_unit_error": self.t_unit.error,
            "t_unit_units": "L^2 sqrt(rhoA/B) (the rod's period of the mode)",
            "t_osc": self.t_osc,
            "t_osc_units": "natural time units of the truss (the truss's period of the mode)",
            "rod_periods": {k: v.as_dict() for k, v in self.rod_periods.items()},
            "truss_periods": dict(self.truss_periods),
            "truss_mu_c": self.truss_mu_c,
            "truss_mu_star": self.truss_mu_star,
            "map": {
                "mu": [float(x) for x in self.map_mu],
                "c": [float(x) for x in self.map_c],
                "spread": self.map_spread,
                "definition": "theta_rod = c(mu) alpha psi_A, from the static responses to "
                f"dalpha = {MAP_DALPHA:g} along the inverted branch",
            },
            "uncertainty": "beta, l0c: the rod's mesh error of mu_c and mu* propagated "
            "through the closed forms; t_unit: Richardson in the nodes",
        }


def _rod_periods(alpha, extensibility, n) -> dict:
    """Periods (L²√(ρA/B)) of the lowest symmetric and antisymmetric modes of the rod's natural
    state at μ = 1/4."""
    a = ArchSpec(alpha=alpha, extensibility=extensibility, n_nodes=n)
    eq = arch_equilibrium(a, 0.25, branch="natural")
    md = modes(a, eq["hessian_band"], k=4, t_star=1.0)
    out = {}
    for mode, sign in (("symmetric", 1.0), ("antisymmetric", -1.0)):
        j = [i for i in range(len(md["symmetry"])) if sign * md["symmetry"][i] > 0.5][0]
        out[mode] = float(md["period"][j])
    return out


def _truss_periods(beta, l0c) -> dict:
    rows = statics.oscillation_periods(0.25, model="quartic", beta=beta, l0c=l0c)
    return {r["mode"]: float(r["period_natural"]) for r in rows if r["state"] == "natural"}


def _fit(mu_c: float, mu_star: float) -> tuple[float, float]:
    try:
        return statics.truss_for_thresholds(mu_c, mu_star)
    except RuntimeError as exc:
        raise ParameterError(
            f"no truss (beta, l0c) reproduces the rod's mu_c = {mu_c:.6g}, mu* = {mu_star:.6g}: "
            f"{exc}"
        ) from None


def calibrate(
    alpha: float = 0.1,
    *,
    extensibility: float = 1e-7,
    n_nodes: int = 61,
    mu0: float = 0.35,
    time_unit_mode: str = "antisymmetric",
    n_map: int = 12,
) -> Calibration:
    """Calibrate the truss to the rod arch of clamp angle ``alpha``.

    Parameters
    ----------
    alpha : float
        Clamp angle α (rad), in (0, π/2).
    extensibility : float
        B/(EA L²) of the rod.
    n_nodes : int
        The coarse mesh (odd, ≥ 41: coarser meshes are not in the second-order regime of the
        thresholds, e.g. 21/41 nodes extrapolate to μ_c < μ*); the fine one has
        ``2 n_nodes − 1`` nodes.
    mu0 : float
        Upper end of the tabulated θ ↔ ψ_A map (the experiments' μ0).
    time_unit_mode : {"antisymmetric", "symmetric"}
        Mode whose period is the common time unit (see the module docstring).
    n_map : int
        Points of the c(μ) table (≥ 2).

    Returns
    -------
    Calibration
    """
    alpha = as_in_range("alpha", alpha, 0.0, math.pi / 2, lo_open=True, hi_open=True)
    n1 = as_int_in_range("n_nodes", n_nodes, MIN_NODES, 50001)
    if n1 % 2 == 0:
        raise ParameterError(
            f"n_nodes must be an odd integer in [{MIN_NODES}, 50001] (got {n_nodes!r})"
        )
    mode = as_choice("time_unit_mode", time_unit_mode, TIME_UNIT_MODES)
    n_map = as_int_in_range("n_map", n_map, 2, 200)
    n2 = 2 * n1 - 1
    ratio = (n2 - 1) / (n1 - 1)
    arches = [ArchSpec(alpha=alpha, extensibility=extensibility, n_nodes=n) for n in (n1, n2)]
    mu_c = _richardson(*(critical_mu(a) for a in arches), ratio)
    mu_star = _richardson(*(fold_mu(a) for a in arches), ratio)
    if not mu_c.value > mu_star.value:
        raise ParameterError(
            f"n_nodes = {n1} is too coarse for the calibration: the extrapolated mu_c "
            f"({mu_c.value:.6g}) is not above mu* ({mu_star.value:.6g}); increase n_nodes"
        )
    mu0 = as_in_range("mu0", mu0, mu_c.value, 2.0, lo_open=True)
    beta, l0c = _fit(mu_c.value, mu_star.value)
    # uncertainty: one-sided differences over the mesh errors, in quadrature
    db = dl = 0.0
    for dc, ds in ((mu_c.error, 0.0), (0.0, mu_star.error)):
        if dc == 0.0 and ds == 0.0:
            continue
        b2, l2 = _fit(mu_c.value + dc, mu_star.value + ds)
        db, dl = math.hypot(db, b2 - beta), math.hypot(dl, l2 - l0c)
    how = "rod mesh error of mu_c, mu* through statics.truss_for_thresholds"
    p1, p2 = (_rod_periods(alpha, extensibility, n) for n in (n1, n2))
    rod_periods = {k: _richardson(p1[k], p2[k], ratio) for k in TIME_UNIT_MODES}
    truss_periods = _truss_periods(beta, l0c)
    map_mu, map_c = _map(arches[1], mu0, mu_star.value, n_map, beta, l0c)
    cp = statics.critical_points(beta=beta, l0c=l0c)
    return Calibration(
        alpha=alpha,
        extensibility=float(extensibility),
        nodes=(n1, n2),
        mu_c=mu_c,
        mu_star=mu_star,
        beta=Measured(beta, db, how),
        l0c=Measured(l0c, dl, how),
        time_unit_mode=mode,
        t_unit=rod_periods[mode],
        t_osc=truss_periods[mode],
        rod_periods=rod_periods,
        truss_periods=truss_periods,
        map_mu=map_mu,
        map_c=map_c,
        truss_mu_c=float(cp.mu_c),
        truss_mu_star=float(cp.mu_star),
    )


def _map(arch: ArchSpec, mu0: float, mu_star: float, n_map: int, beta: float, l0c: float):
    """c(μ) from μ0 down to μ* + 2 % of (μ0 − μ*) (the linear response diverges at the fold)."""
    a = dataclasses.replace(arch, dalpha=MAP_DALPHA)
    lo = mu_star + 0.02 * (mu0 - mu_star)
    mus = np.linspace(mu0, lo, n_map)
    path = inverted_branch(a, mus)
    k = len(path["mu"])
    if k < 2:
        raise ParameterError(f"the rod's inverted branch could not be continued from mu0 = {mu0}")
    th = np.asarray(path["theta"]) / (a.alpha * MAP_DALPHA)
    psi = np.array(
        [
            float(
                statics.equilibrium(m, dalpha=MAP_DALPHA, model="quartic", beta=beta, l0c=l0c).q[1]
            )
            / MAP_DALPHA
            for m in path["mu"]
        ]
    )
    return np.asarray(path["mu"], dtype=float), th / psi
