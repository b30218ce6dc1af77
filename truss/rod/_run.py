"""One arch experiment, static equilibria and small-oscillation modes of the rod."""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
from scipy.linalg import eig_banded
from scipy.optimize import brentq

from ..validation import ParameterError, as_choice, as_in_range, as_int_in_range
from ._core import RodSolverError, RodWarning, core, make_config, translate_errors
from ._measure import abs_max, half_peak_to_peak
from ._model import DT_MIN, T_STAR, ArchSpec, Protocol, RodResult
from ._ripple import floor_message, predicted_floor, theta_max_part, theta_osc_part

__all__ = [
    "run",
    "arch_equilibrium",
    "modes",
    "antisymmetric_mode",
    "antisymmetric_period",
    "inverted_branch",
    "critical_mu",
    "fold_mu",
    "axial_period",
    "result_warnings",
    "VALIDATED_MIN_NODES",
]

BRANCHES = ("inverted", "natural")


def arch_equilibrium(arch: ArchSpec, mu: float, *, branch: str = "inverted") -> dict:
    """Static equilibrium of the arch at end-shortening μ (symmetric end positions).

    Newton from the shallow-arch closed-form shape, to ``|∇E|_∞ ≤ 1e-8 + 64 ε_mach EA/ℓ`` (B/L²;
    the second term is the round-off floor of the stretching forces). For ``branch="inverted"``
    a C++ error (→ :class:`ParameterError`) is raised if no stable inverted state exists.

    Returns a dict with ``q`` (free dofs), ``positions`` (n_nodes, 2), ``hessian_band`` (upper
    band, scipy order), ``negative_eigenvalues``, ``residual``, ``theta``, ``h`` (units of L).
    """
    branch = as_choice("branch", branch, BRANCHES)
    proto = Protocol(mu0=mu) if branch == "inverted" else None
    cfg = make_config(arch, proto, mu0=float(mu), branch=BRANCHES.index(branch))
    try:
        with translate_errors():
            return core().equilibrium(cfg)
    except ParameterError as exc:
        if "below the fold" in str(exc) and arch.n_nodes < COARSE_NODES:
            raise ParameterError(_coarse_message(arch, f"at mu0 = {float(mu):g}")) from None
        raise


#: Below this many nodes a failed static solve of the inverted state is blamed on the mesh: the
#: discrete fold and bifurcation lie measurably above the fine-mesh ones (alpha = 0.1: mu* =
#: 0.3057, mu_c = 0.3076 with 11 nodes; 0.2865, 0.2887 with 13; 0.2610, 0.2636 with 21), so a
#: mu0 that is fine on a fine mesh can have no stable inverted state on a coarse one. (The
#: static solve itself finds the state wherever it exists: the energy-descent Newton of the
#: core takes over when plain Newton stalls.)
COARSE_NODES: int = 41


def _coarse_message(arch: ArchSpec, where: str) -> str:
    return (
        f"no stable inverted equilibrium found {where} with n_nodes = {arch.n_nodes}: on a "
        "coarse mesh the fold lies above the fine-mesh mu* = 0.24705 and the static solve can "
        "fail above it; increase n_nodes or start higher"
    )


def _mirror_score(vec, n_nodes):
    """<v, P v>/<v, v> for the left-right mirror P (dx → −dx, dy → dy of the mirror node)."""
    d = vec.reshape(n_nodes - 2, 2)
    m = d[::-1].copy()
    m[:, 0] *= -1
    return float(np.sum(d * m) / np.sum(d * d))


def modes(arch: ArchSpec, hessian_band, k: int = 6, *, t_star: float = T_STAR) -> dict:
    """Lowest ``k`` small-oscillation modes: ``K φ = ω² M φ`` with the lumped mass M = ρA ℓ I.

    Parameters
    ----------
    arch : ArchSpec
    hessian_band : ndarray
        Upper band of the Hessian (scipy order), as returned by :func:`equilibrium`.
    k : int
        Number of modes, lowest first.
    t_star : float
        t* in units of L²√(ρA/B).

    Returns
    -------
    dict
        ``eigenvalues`` (ω², (B/(ρA L⁴)), ascending), ``omega`` (rad per L²√(ρA/B)),
        ``period`` (t* units; ``inf`` for ω = 0), ``symmetry`` (the mirror score
        ``<φ, Pφ>/<φ, φ>``: +1 symmetric, −1 antisymmetric under the left-right mirror P;
        intermediate for δα̂ ≠ 0), ``antisymmetric_fraction`` (``(1 − symmetry)/2``, the share
        of ``|φ|²`` in the antisymmetric subspace, in [0, 1]) and ``vectors`` (columns).
    """
    ell = 1.0 / (arch.n_nodes - 1)
    w, v = eig_banded(np.asarray(hessian_band) / ell, select="i", select_range=(0, k - 1))
    if np.any(w <= 0):
        om = np.sqrt(np.clip(w, 0, None))
    else:
        om = np.sqrt(w)
    sym = np.array([_mirror_score(v[:, j], arch.n_nodes) for j in range(v.shape[1])])
    with np.errstate(divide="ignore"):
        period = np.where(om > 0, 2 * np.pi / np.where(om > 0, om, 1.0) / t_star, np.inf)
    return {
        "eigenvalues": w,
        "omega": om,
        "period": period,
        "symmetry": sym,
        "antisymmetric_fraction": 0.5 * (1.0 - sym),
        "vectors": v,
    }


#: A mode counts as antisymmetric when at least this share of its ``|φ|²`` lies in the
#: antisymmetric subspace (mirror score ≤ 0). For δα̂ = 0 the shares are 0 or 1 to round-off
#: (so *which* of the antisymmetric modes is the lowest must come from the frequency, never from
#: the score: the scores of all of them are −1 ± 1e-15); for δα̂ ≠ 0 the lowest symmetric and
#: antisymmetric modes mix near μ_c (δα̂ = 0.1, μ0 = 0.35: shares 0.68 and 0.31) and the mostly
#: antisymmetric one of the pair is the lower.
ANTISYMMETRIC_SHARE = 0.5


def antisymmetric_mode(arch: ArchSpec, mu0: float, t_star: float = T_STAR) -> dict:
    """The lowest-frequency antisymmetric mode of the inverted state at μ0.

    "Antisymmetric": at least :data:`ANTISYMMETRIC_SHARE` of ``|φ|²`` in the antisymmetric
    subspace of the left-right mirror. Among those, the lowest frequency is taken (the lowest
    four modes are searched, then eight).

    Returns
    -------
    dict
        ``period`` (t* units), ``omega`` (rad per L²√(ρA/B)), ``index`` (position among the
        modes, lowest first), ``antisymmetric_fraction`` and ``vector``.
    """
    eq = arch_equilibrium(arch, mu0)
    for k in (4, 8):
        md = modes(arch, eq["hessian_band"], k=min(k, 2 * (arch.n_nodes - 2)), t_star=t_star)
        anti = np.nonzero(md["antisymmetric_fraction"] >= ANTISYMMETRIC_SHARE)[0]
        if anti.size:
            j = int(anti[np.argmin(md["omega"][anti])])
            return {
                "period": float(md["period"][j]),
                "omega": float(md["omega"][j]),
                "index": j,
                "antisymmetric_fraction": float(md["antisymmetric_fraction"][j]),
                "vector": md["vectors"][:, j],
            }
    raise RodSolverError(  # pragma: no cover - the lowest two modes always include one
        f"no antisymmetric mode among the lowest 8 modes at mu0 = {mu0:g}"
    )


def antisymmetric_period(arch: ArchSpec, mu0: float, t_star: float = T_STAR) -> float:
    """Period (t* units) of the lowest-frequency antisymmetric mode of the inverted state at μ0
    (:func:`antisymmetric_mode`)."""
    return antisymmetric_mode(arch, mu0, t_star)["period"]


NO_PRECURSOR_NOTE = (
    "not defined: no precursor pulse (force = 0 or force_duration = 0), theta_osc measures the "
    "drift of theta, not an oscillation"
)
ROUNDOFF_NOTE = "not defined: theta_osc < 1e-12 rad (round-off level)"

#: Smallest mesh whose results and error estimates are validated: from here up the estimates
#: bound the actual errors against runs refined in the nodes and the step after a sudden, a
#: pulsed and a ramped start, δα̂ from 0.001 to 0.1 (tests/test_rod_errors.py). Measured below
#: it: at 61 nodes the mesh estimate (from 31) is 1.6 times low for a θ_max set by the
#: sudden start's high modes (δα̂ = 0.001, pulse, 0.1 per t*: θ_max = 1.190, 1.150, 1.200,
#: 1.226, 1.227, 1.234e-3 rad with 31, 41, 61, 81, 121, 161 nodes, not monotone below 81);
#: with 11 nodes θ_max is 41 % below the 21-node value. Below it: a :class:`RodWarning`,
#: and ``errors["met"]`` is False.
VALIDATED_MIN_NODES = 81


def run(
    arch: ArchSpec,
    protocol: Protocol,
    *,
    record_every: int = 1,
    accuracy: float | None = None,
    mesh_error: bool = False,
) -> RodResult:
    """Run one experiment: the inverted state at μ0, then unloading through the snap.

    The whole time loop runs in C++ with the GIL released. Raises :class:`ParameterError` for
    bad input (also caught in C++) and :class:`RodSolverError` if the solver fails or the arch
    does not snap before ``protocol.t_max``. Issues a :class:`RodWarning` (also listed in
    ``result.warnings``) for a mesh below :data:`VALIDATED_MIN_NODES` nodes and for a snap past
    μ = 0 (the ends went through the flat state before the arch snapped: the unloading is too
    fast for a snap under compression).

    Parameters
    ----------
    arch, protocol : ArchSpec, Protocol
    record_every : int
        Record every n-th step.
    accuracy : float, optional
        Requested relative accuracy of θ_max in time, in (0, 0.5]: step doubling from
        ``protocol.dt`` (runs at Δt, Δt/2, ...), halving Δt until the time estimate of θ_max is
        at most ``accuracy · θ_max`` (at most :data:`MAX_HALVINGS` halvings, and not below
        :data:`DT_MIN`). The finest run is returned. A target below the floor the estimate is
        predicted to reach in those halvings (from the runs at Δt and Δt/2) is refused before
        the further halvings: :class:`ParameterError` naming the floor and why. None: no time
        estimate.
    mesh_error : bool
        Also estimate the mesh error by Richardson in the nodes: a second run on the mesh of
        half as many edges, error of the fine one ``|v_N − v_coarse| / (r² − 1)``, r ≈ 2 the
        ratio of the edge lengths (second order in ℓ). Needs ``n_nodes`` ≥ 41.

    Returns
    -------
    RodResult
        With ``errors`` filled when ``accuracy`` or ``mesh_error`` is given (absolute
        estimates, same units as the values).

    Notes
    -----
    Time estimates (``errors["time"]``):

    * θ_max, θ_osc, 𝒜, G: Richardson ``|v(Δt) − v(Δt/2)| / 3`` of the Δt/2 run (Newmark is
      second order) plus the part of the ripple of θ near each extreme the two runs do not
      resolve, ``max(min(2A, 2D), D)`` (:mod:`truss.rod._ripple`: A the ripple of the arch's
      higher bending modes, D the runs' largest difference there; none at the initial
      equilibrium). The ripple is physical and converged in Δt, its phase converges late. A
      smooth start ``t_ramp > 0`` removes the start's ripple (window "snap": 4e-3 → 5e-4 of
      θ_max), not the snap's (window "through-snap", 0.1 per t*: 10 and 14 % of θ_max after a
      sudden and a ramped start).
    * μ_snap and t_snap: ``max |v_k − v_{k+1}|`` over the last two halvings, no division by
      3: the snap time converges erratically, not at second order (measured after a sudden
      start: 1.7-3 times above the Richardson estimate). A sudden start or a pulse excites the
      strip's axial waves, of period ``2 √extensibility`` L²√(ρA/B) (``errors["axial_period"]``,
      t* units; 0.0059 t* for extensibility 1e-7); while the final Δt does not resolve them
      (``errors["axial_waves_resolved"]``: Δt ≤ period/8) μ_snap and t_snap sit on a plateau
      that step doubling cannot see (measured: 3e-4 in μ_snap at Δt = 0.0025 t*, 0.5 per t*,
      against a difference of 3e-5 between Δt = 0.005 and 0.0025): their time error is then
      None, reason in ``errors["unknown"]``. Start from ``dt`` ≤ period/4 or ramp the start to
      get it.
    * antisymmetric_period: 0 (a static eigenvalue).

    ``errors["total"]`` sums every part that was estimated; where one is missing (not asked
    for, or unknown) ``errors["total_is_lower_bound"]`` is True and ``errors["unknown"]`` says
    why. ``errors["met"]``: the time estimate of θ_max is within ``accuracy`` and the mesh has
    at least :data:`VALIDATED_MIN_NODES` nodes (the mesh error itself is not controlled: it is
    in ``total`` when ``mesh_error=True``).
    """
    record_every, accuracy = _checked_run_args(arch, protocol, record_every, accuracy, mesh_error)
    if accuracy is None and not mesh_error:
        res = _run_once(arch, protocol, record_every)
    else:
        res = _with_errors(arch, protocol, record_every, accuracy, bool(mesh_error))
    return _with_warnings(res)


def _checked_run_args(arch, protocol, record_every, accuracy, mesh_error):
    """:func:`run`'s argument checks: (record_every, accuracy) or :class:`ParameterError`."""
    if not isinstance(arch, ArchSpec) or not isinstance(protocol, Protocol):
        raise ParameterError("run(arch, protocol) needs an ArchSpec and a Protocol")
    record_every = as_int_in_range("record_every", record_every, 1, 10**9)
    if accuracy is not None:
        accuracy = as_in_range("accuracy", accuracy, 0.0, 0.5, lo_open=True)
    if mesh_error and arch.n_nodes < MESH_ERROR_MIN_NODES:
        raise ParameterError(
            f"mesh_error needs n_nodes >= {MESH_ERROR_MIN_NODES} (got {arch.n_nodes}): the "
            "coarse mesh of the estimate, (n_nodes + 1)/2 nodes, must hold the inverted state"
        )
    return record_every, accuracy


def result_warnings(res: RodResult) -> list[str]:
    """The reasons not to trust ``res`` as it stands (see :func:`run`)."""
    out = []
    n = res.arch.n_nodes
    if n < VALIDATED_MIN_NODES:
        out.append(
            f"n_nodes = {n} is below the validated minimum of {VALIDATED_MIN_NODES} nodes: the "
            "mesh error can be tens of per cent (theta_max with 11 nodes is 41 % below the "
            "21-node value at dalpha = 0.01) and is either not estimated (n_nodes < "
            f"{MESH_ERROR_MIN_NODES}) or not validated; use n_nodes >= {VALIDATED_MIN_NODES}"
        )
    if res.mu_snap is not None and res.mu_snap < 0:
        out.append(
            f"the arch snapped at mu = {res.mu_snap:.4g} < 0, after its ends passed the flat "
            f"state: at |dmu/dt| = {res.protocol.rate:g} per t* the unloading outruns the snap "
            "(the paper's snap happens under compression, 0 < mu_snap < mu*); lower the rate"
        )
    return out


def _with_warnings(res: RodResult) -> RodResult:
    msgs = result_warnings(res)
    for m in msgs:
        warnings.warn(m, RodWarning, stacklevel=3)
    return dataclasses.replace(res, warnings=tuple(msgs)) if msgs else res


#: Values whose error estimates are reported.
ESTIMATED = (
    "theta_max",
    "theta_osc",
    "amplification",
    "growth",
    "mu_snap",
    "t_snap",
    "antisymmetric_period",
)
#: Values set by the snap instant, whose time error converges erratically (see :func:`run`).
SNAP_VALUES = ("mu_snap", "t_snap")
#: Largest number of step halvings of :func:`run`'s accuracy control. The runs at Δt, Δt/2,
#: Δt/4 and Δt/8 cost 6-9 times the run at Δt (medians of 5, paper's arch, 101 nodes, 0.05-1
#: per t*; ``benchmarks/bench_rod.py``); a fourth halving would double that. A target the
#: estimate cannot reach in these halvings is refused after the first (:func:`run`).
MAX_HALVINGS = 3
#: Smallest mesh of ``run(..., mesh_error=True)`` (its coarse mesh then has 21 nodes).
MESH_ERROR_MIN_NODES = 41


def _values(r: RodResult) -> dict:
    return {k: getattr(r, k) for k in ESTIMATED}


def _richardson(coarse: dict, fine: dict) -> dict:
    """|v_coarse − v_fine| / 3 (second order, ratio 2), None where a value is undefined."""
    return {
        k: (None if coarse[k] is None or fine[k] is None else abs(coarse[k] - fine[k]) / 3.0)
        for k in fine
    }


def _add_ripple(err: dict, coarse: RodResult, fine: RodResult) -> dict:
    """Add the unresolved ripple's part (:mod:`truss.rod._ripple`) to the step-doubling
    estimates of θ_max and θ_osc: ``max(min(2A, 2D), D)`` at each extreme, A the ripple of θ
    in the finer run, D the two runs' largest difference near the extreme. The ripple of the
    arch's higher bending modes is part of the solution; while its phase is not resolved the
    run's maximum can sit on another crest of it (2A), once the runs agree the part falls with
    D at second order. The initial equilibrium's angle has none."""
    part = theta_max_part(coarse, fine)
    part_osc = theta_osc_part(coarse, fine)
    out = dict(err)
    out["ripple_theta"] = part["amplitude"]
    out["ripple_theta_gap"] = part["gap"]
    out["ripple_theta_osc"] = part_osc["amplitude"]
    out["ripple_theta_osc_gap"] = part_osc["gap"]
    if out.get("theta_max") is not None:
        out["theta_max"] += part["term"]
    if out.get("theta_osc") is not None:
        out["theta_osc"] += part_osc["term"]
    return out  # 𝒜 and G follow from θ_max and θ_osc in _propagate


def axial_period(arch: ArchSpec, t_star: float) -> float:
    """Period (t* units) of the lowest axial mode of the clamped strip: 2 L/c, c = √(EA/ρA),
    i.e. ``2 √extensibility`` L²√(ρA/B)."""
    return 2.0 * math.sqrt(arch.extensibility) / t_star


def _excites_axial_waves(p: Protocol) -> bool:
    """A sudden start of the end speed (no ramp) or a force pulse: both jump the axial load."""
    return p.t_ramp == 0.0 or p.pulse_end > 0.0


def _window_slope(r: RodResult) -> float:
    """|dθ/dt| (rad per t*) at the end of the θ_osc window: how fast θ_osc moves with it."""
    t_end = r.osc_window[1]
    sel = np.nonzero(np.abs(r.t - t_end) <= 0.02)[0]
    if sel.size < 2:
        return 0.0
    return float(np.max(np.abs(np.diff(r.theta[sel]) / np.diff(r.t[sel]))))


def _window_source(r: RodResult) -> str | None:
    """Which value sets the end of the θ_osc window: the snap, T_A, or neither (given)."""
    t_p, t_end = r.osc_window
    if t_end >= r.t_snap - 1e-12:
        return "t_snap"
    return "antisymmetric_period" if r.protocol.theta_osc_window is None else None


def _propagate(err: dict, r: RodResult, window_err: dict) -> dict:
    """Complete one part's estimates from its θ_max, θ_osc and window-end errors: θ_osc gains
    |dθ/dt| × the error of its window end (T_A or t_snap, whichever ends the window: a
    Richardson difference of θ_osc misses it when the end switches between them), 𝒜 =
    θ_max/θ_osc and G = θ_max/δα are propagated to first order."""
    out = dict(err)
    src = _window_source(r)
    if out.get("theta_osc") is not None and src is not None and window_err.get(src) is not None:
        # half the peak-to-peak moves by half of what the extreme at the window's end moves
        out["theta_osc"] += 0.5 * _window_slope(r) * window_err[src]
    if r.amplification is not None and None not in (out.get("theta_max"), out.get("theta_osc")):
        out["amplification"] = r.amplification * (
            out["theta_max"] / r.theta_max + out["theta_osc"] / r.theta_osc
        )
    if r.growth is not None and out.get("theta_max") is not None:
        out["growth"] = out["theta_max"] / abs(r.arch.delta_alpha)
    return out


def _time_estimate(history: list, unknown: dict) -> dict:
    """Time errors of the last run of the step-halving sequence ``history`` (see :func:`run`)."""
    coarse, fine = history[-2], history[-1]
    err = _add_ripple(_richardson(_values(coarse), _values(fine)), coarse, fine)
    p = fine.protocol
    resolved = p.dt <= axial_period(fine.arch, p.t_star) / 8
    spread = {}
    for k in SNAP_VALUES:
        pairs = list(zip(history[:-1], history[1:], strict=True))[-2:]
        spread[k] = float(max(abs(getattr(a, k) - getattr(b, k)) for a, b in pairs))
        err[k] = spread[k]
        if _excites_axial_waves(p) and not resolved:
            err[k] = None
            unknown[f"time:{k}"] = (
                f"not estimated: dt = {p.dt:.3g} t* does not resolve the axial waves a sudden "
                f"start or a pulse excites (period {axial_period(fine.arch, p.t_star):.3g} t*; "
                "needs dt <= period/8), so step doubling cannot see the snap's time error; start "
                "from dt <= period/4 or ramp the start (t_ramp > 0)"
            )
    err["antisymmetric_period"] = 0.0  # a static eigenvalue: no time error
    # the window end's time error: the spread of t_snap even where it is not a bound
    return _propagate(err, fine, {"t_snap": spread["t_snap"], "antisymmetric_period": 0.0})


def _time_part(arch, protocol, record_every, accuracy, unknown):
    """Step halving from ``protocol.dt``: (finest run, time estimate or None, met). After the
    first halving a target below the reachable floor is refused (:func:`_refuse_below_floor`)."""
    p = protocol
    history = [_run_once(arch, p, record_every)]
    if accuracy is None:
        unknown["time"] = "not estimated: pass accuracy= (step doubling in dt)"
        return history[0], None, None
    err, met = None, False
    for k in range(MAX_HALVINGS):
        if p.dt / 2 < DT_MIN:
            break
        p = dataclasses.replace(p, dt=p.dt / 2)
        history.append(_run_once(arch, p, record_every))
        err = _time_estimate(history, unknown)
        met = err["theta_max"] <= accuracy * history[-1].theta_max
        if met:
            break
        if k == 0:
            _refuse_below_floor(accuracy, history, protocol.dt)
    if err is None:
        unknown["time"] = f"not estimated: dt/2 is below the smallest step {DT_MIN:g} t*"
        return history[-1], None, False
    # a later halving clears what an earlier one could not estimate
    for k in SNAP_VALUES:
        if err[k] is not None:
            unknown.pop(f"time:{k}", None)
    return history[-1], err, met


#: θ_max below this (rad) is round-off: no relative accuracy is refused for it.
THETA_ROUNDOFF = 1e-12


def _halvings_left(dt: float) -> int:
    """How many more halvings the controller can make from ``dt`` (t*) after the first."""
    k = 0
    while k < MAX_HALVINGS - 1 and dt / 2 ** (k + 1) >= DT_MIN:
        k += 1
    return k


def _refuse_below_floor(accuracy: float, history: list, dt0: float) -> None:
    """Raise :class:`ParameterError` if ``accuracy`` is below the floor of θ_max's estimate
    predicted (:func:`truss.rod._ripple.predicted_floor`) for the last allowed halving from the
    first pair of runs, before the expensive halvings are run."""
    coarse, fine = history[-2], history[-1]
    left = _halvings_left(fine.protocol.dt)
    if left == 0 or fine.theta_max < THETA_ROUNDOFF:
        return
    part = theta_max_part(coarse, fine)
    rich = abs(coarse.theta_max - fine.theta_max) / 3.0
    floor, rip = predicted_floor(rich, part, left)
    if accuracy * fine.theta_max < floor:
        detail = {
            "part": part,
            "ripple_share": rip,
            "richardson": rich,
            "dt": dt0,
            "halvings": MAX_HALVINGS,
            "window": fine.protocol.window,
        }
        raise ParameterError(floor_message(accuracy, floor, fine.theta_max, detail))


def _coarse_nodes(n: int) -> int:
    """Nodes of the coarse mesh of the mesh-error estimate: half as many edges, rounded to an
    even number of edges (an odd number of nodes, the middle node at the midpoint)."""
    edges = (n - 1) // 2
    edges -= edges % 2
    return edges + 1


#: Safety factor on the two-mesh Richardson estimate (Roache's grid convergence index: 3 for a
#: two-mesh study of unverified order). Measured: Richardson alone is 10-25 % low at 41 nodes
#: (its 21-node partner is not yet in the asymptotic range) and 3 times low for a θ_max set by
#: the high-mode spike of a sudden start (δα̂ = 0.001, pulse, 61 nodes: the 31-node mesh lacks
#: the spike). The antisymmetric period, whose second order is verified down to 61 nodes
#: (tests/test_rod_modes.py), takes Roache's 1.25.
MESH_SAFETY = {"antisymmetric_period": 1.25}
MESH_SAFETY_DEFAULT = 3.0


def _mesh_part(arch, protocol, record_every, res):
    """Richardson in the nodes from a run on the mesh of half as many edges, times the safety
    factor :data:`MESH_SAFETY`."""
    n_c = _coarse_nodes(arch.n_nodes)
    r_c = _run_once(dataclasses.replace(arch, n_nodes=n_c), protocol, record_every)
    # Richardson in ell = 1/(n - 1): fine/coarse ratio (n_c - 1)/(n - 1) ≈ 1/2
    ratio = (arch.n_nodes - 1) / (n_c - 1)
    err = {
        k: (
            None
            if v is None
            else MESH_SAFETY.get(k, MESH_SAFETY_DEFAULT) * v * 3.0 / (ratio**2 - 1.0)
        )
        for k, v in _richardson(_values(r_c), _values(res)).items()
    }
    return _propagate(err, res, err)


def _total(res: RodResult, parts: dict) -> tuple[dict, dict]:
    """Per value: the sum of the estimated parts (None if the value is undefined), and whether
    a part is missing (the sum is then a lower bound)."""
    total, lower = {}, {}
    for k in ESTIMATED:
        if getattr(res, k) is None:
            total[k], lower[k] = None, False
            continue
        known = [e[k] for e in parts.values() if e is not None and e.get(k) is not None]
        total[k] = float(sum(known))
        lower[k] = len(known) < len(parts)
    return total, lower


def _with_errors(arch, protocol, record_every, accuracy, mesh_error) -> RodResult:
    unknown: dict = {}
    res, time_err, met = _time_part(arch, protocol, record_every, accuracy, unknown)
    p = res.protocol
    mesh_err = None
    if mesh_error:
        mesh_err = _mesh_part(arch, p, record_every, res)
    else:
        unknown["mesh"] = (
            "not estimated: pass mesh_error=True (Richardson in the nodes, n_nodes >= "
            f"{MESH_ERROR_MIN_NODES})"
        )
    total, lower = _total(res, {"time": time_err, "mesh": mesh_err})
    if met is not None and arch.n_nodes < VALIDATED_MIN_NODES:
        met = False  # the time estimate is met, but the mesh is outside the validated range
    axial = axial_period(arch, p.t_star)
    errors = {
        "axial_period": axial,
        "axial_waves_resolved": p.dt <= axial / 8,
        "time": time_err,
        "mesh": mesh_err,
        "total": total,
        "total_is_lower_bound": lower,
        "unknown": unknown,
        "dt": p.dt,
        "accuracy": accuracy,
        "met": met,
        "validated_min_nodes": VALIDATED_MIN_NODES,
        "method": "step doubling in dt (Newmark, order 2; Richardson |v(dt) - v(dt/2)|/3 plus "
        "the unresolved ripple of theta, max(min(2A, 2D), D), for the bending values; "
        "max |v(dt) - v(dt/2)| over the last two "
        "halvings for mu_snap and t_snap) and Richardson in the nodes (order 2 in ell) on a "
        "mesh of half as many edges",
    }
    return dataclasses.replace(res, errors=errors)


def _run_once(arch: ArchSpec, protocol: Protocol, record_every: int) -> RodResult:
    """One run of the core at ``protocol.dt``, measured (no error estimate, no warnings)."""
    p = protocol
    ts = p.t_star
    t_max = p.t_max
    if t_max is None:
        t_max = p.t_hold + p.t_ramp + max(p.mu0 - 0.15, 0.05) / p.rate + p.t_after + 2.0
    t_after = 0.0 if p.window == "to-snap" else max(p.t_after, 0.5 if p.window == "snap" else 0.0)
    cfg = make_config(
        arch, p, t_end=t_max * ts, t_after_snap=t_after * ts, record_every=int(record_every)
    )
    with translate_errors():
        r = core().run_arch(cfg)
    for name in ("theta", "h", "e_kin", "e_bend", "e_stretch"):
        if not np.all(np.isfinite(r[name])):  # pragma: no cover - guarded in C++
            raise RodSolverError(f"non-finite {name} in the rod solution")
    if not r["snapped"]:
        raise RodSolverError(
            f"the arch did not snap through before t = {t_max:g} t* (mu = {r['mu'][-1]:.4g}); "
            "increase t_max"
        )
    t = r["t"] / ts
    m = _measure(arch, p, t, r, t_after)
    stats = {
        "steps": int(r["steps"]),
        "rejected_steps": int(r["rejected"]),
        "newton_iterations": int(r["newton_iterations"]),
        "min_dt": float(r["min_dt"] / ts),
        "static_iterations": int(r["static_iterations"]),
    }
    return RodResult(
        t=t,
        mu=r["mu"],
        theta=r["theta"],
        h=r["h"],
        e_kin=r["e_kin"],
        e_bend=r["e_bend"],
        e_stretch=r["e_stretch"],
        work=r["work"],
        shapes=r["shapes"],
        shape_t=r["shape_t"] / ts,
        q0=r["q0"],
        static_residual=float(r["static_residual"]),
        theta0=float(r["theta0"]),
        h0=float(r["h0"]),
        arch=arch,
        protocol=p,
        stats=stats,
        **m,
    )


def _measure(arch: ArchSpec, p: Protocol, t, r: dict, t_after: float) -> dict:
    """The headline values of one run (t in t* units): snap, θ_max window, θ_osc, 𝒜, G."""
    t_snap = float(r["t_snap"] / p.t_star)
    mu_snap = float(np.interp(t_snap, t, r["mu"]))
    t0w = min(p.pulse_end, t_snap)  # the forced push itself is not part of the window
    window = (t0w, t_snap + t_after)
    if p.window == "snap":
        h = r["h"]
        after = np.nonzero((t[1:-1] > t_snap) & (h[1:-1] >= h[:-2]) & (h[1:-1] >= h[2:]))[0]
        if after.size == 0:
            raise RodSolverError("no maximum of h after the snap within t_after; increase t_after")
        window = (t0w, float(t[after[0] + 1]))
    if t[-1] < window[1] - 1e-9:
        raise RodSolverError("the run ended before the end of the window; increase t_max")
    t_m, th_max, th_signed = abs_max(t, r["theta"], *window)
    t_p = p.pulse_end
    t_anti = antisymmetric_period(arch, p.mu0, p.t_star)
    w_osc = t_anti if p.theta_osc_window is None else p.theta_osc_window
    w_end = min(t_p + w_osc, t_snap)
    theta_osc = half_peak_to_peak(t, r["theta"], t_p, w_end) if w_end > t_p else 0.0
    amplification, note = None, ""
    if t_p == 0.0:
        note = NO_PRECURSOR_NOTE
    elif theta_osc > 1e-12:
        amplification = th_max / theta_osc
    else:
        note = ROUNDOFF_NOTE
    return {
        "t_snap": t_snap,
        "mu_snap": mu_snap,
        "theta_max": th_max,
        "t_theta_max": t_m,
        "theta_max_signed": th_signed,
        "theta_osc": float(theta_osc),
        "amplification": amplification,
        "growth": th_max / arch.delta_alpha if arch.dalpha != 0.0 else None,
        "window": window,
        "amplification_note": note,
        "antisymmetric_period": float(t_anti),
        "osc_window": (float(t_p), float(w_end)),
    }


def inverted_branch(arch: ArchSpec, mus) -> dict:
    """Continuation of the inverted (symmetric for δα̂ = 0) equilibria through ``mus`` (in
    the given order); returns the converged prefix (``mu``, ``q``, ``h``, ``theta``,
    ``residual``, ``negative_eigenvalues``)."""
    cfg = make_config(arch, None, mu0=float(mus[0]), branch=0)
    with translate_errors():
        return core().equilibrium_path(cfg, [float(m) for m in mus])


def _branch_from(arch: ArchSpec, mu_start: float) -> dict:
    """The inverted branch from ``mu_start`` down to 0.2. On a coarse mesh Newton from the
    continuum shape can fail at ``mu_start`` although the discrete branch exists there: the
    continuation then starts higher (up to ``mu_start + 0.3``) and keeps the part from
    ``mu_start`` down; a clear error naming ``n_nodes`` if that fails too."""
    grid = list(np.linspace(mu_start, 0.2, 201))
    path = _try_branch(arch, grid)
    for hi in (mu_start + 0.05, mu_start + 0.1, mu_start + 0.2, mu_start + 0.3):
        if path is not None and len(path["mu"]):
            return path
        prefix = list(np.linspace(hi, mu_start, 21)[:-1])
        full = _try_branch(arch, prefix + grid)
        if full is not None and len(full["mu"]) > len(prefix):
            path = {k: v[len(prefix) :] for k, v in full.items()}
    if path is not None and len(path["mu"]):
        return path
    raise ParameterError(_coarse_message(arch, f"at mu_start = {mu_start:g}"))


def _try_branch(arch: ArchSpec, mus):
    try:
        return inverted_branch(arch, mus)
    except ParameterError as exc:
        if "below the fold" in str(exc):
            return None
        raise


def _lowest_eigenvalue(arch, mu, q):
    rc = core()
    rod = rc.Rod(
        arch.n_nodes,
        arch.extensibility,
        arch.alpha * (1 + arch.dalpha / 2),
        -arch.alpha * (1 - arch.dalpha / 2),
    )
    dl = arch.alpha**2 * mu
    rod.set_ends(dl / 2, 0.0, 1 - dl / 2, 0.0)
    return float(
        eig_banded(rod.hessian_band(q), eigvals_only=True, select="i", select_range=(0, 0))[0]
    )


def critical_mu(arch: ArchSpec, *, mu_start: float = 0.30, xtol: float = 1e-9) -> float:
    """μ_c: where the lowest Hessian eigenvalue of the inverted branch crosses zero (root by
    Brent's method along the continuation; the mode is antisymmetric for δα̂ = 0)."""
    path = _branch_from(arch, mu_start)
    mus, qs = path["mu"], path["q"]
    lam = np.array([_lowest_eigenvalue(arch, m, q) for m, q in zip(mus, qs, strict=True)])
    neg = np.nonzero(lam < 0)[0]
    if neg.size and neg[0] == 0:
        raise ParameterError(_coarse_message(arch, f"at mu_start = {mu_start:g}"))
    if neg.size == 0:
        raise RodSolverError("no loss of stability found on the inverted branch")
    i = int(neg[0])
    q_ref = qs[i - 1]

    def f(mu):
        p = core().equilibrium_path(
            make_config(arch, None, mu0=float(mu)), [float(mu)], list(q_ref)
        )
        if p["q"].shape[0] == 0:
            raise RodSolverError(f"continuation failed at mu = {mu}")
        return _lowest_eigenvalue(arch, mu, p["q"][0])

    return float(brentq(f, mus[i], mus[i - 1], xtol=xtol))


def _same_branch(arch, th_new, th_old):
    # For δα̂ = 0 the branch is the symmetric one (θ = 0 up to round-off): Newton past the fold
    # can land on the nearby asymmetric saddles, which have h < 0 too. For δα̂ ≠ 0 require the
    # midpoint angle to move continuously (|Δθ| < 0.02 α per continuation step).
    if arch.dalpha == 0.0:
        return abs(th_new) < 1e-8 * arch.alpha
    return abs(th_new - th_old) < 0.02 * arch.alpha


def fold_mu(arch: ArchSpec, *, mu_start: float = 0.30, xtol: float = 1e-7) -> float:
    """μ*: the smallest μ with an inverted equilibrium on the branch continued from μ_start
    (bisection on the existence of a Newton solution continued from the neighbouring state;
    for δα̂ = 0 the symmetric branch)."""
    path = _branch_from(arch, mu_start)
    mus, qs = path["mu"], path["q"]
    ok = [0]
    for j in range(1, len(mus)):
        if not _same_branch(arch, path["theta"][j], path["theta"][j - 1]):
            break
        ok.append(j)
    mus, qs, ths = mus[: len(ok)], qs[: len(ok)], path["theta"][: len(ok)]
    hi, q_hi, th_hi = float(mus[-1]), qs[-1], ths[-1]
    step = float(mus[0] - mus[1]) if len(mus) > 1 else 1e-3
    rc = core()
    while step > xtol:  # adaptive continuation: halve the step whenever Newton fails
        mid = hi - step
        p = rc.equilibrium_path(make_config(arch, None, mu0=hi), [mid], list(q_hi))
        if p["q"].shape[0] == 1 and _same_branch(arch, p["theta"][0], th_hi):
            hi, q_hi, th_hi = mid, p["q"][0], p["theta"][0]
        else:
            step *= 0.5
    return float(hi)
