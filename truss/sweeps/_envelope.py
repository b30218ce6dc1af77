"""Phase envelopes and the growth surface G(γ; |μ̇|) of the paper's Fig. 7b."""

from __future__ import annotations

import numpy as np

from ..validation import ParameterError, as_finite
from ._grid import phase_grid
from ._run import sweep

__all__ = ["max_over_phase", "growth_surface"]


def max_over_phase(ds):
    """Maximum over the ``phase`` dimension (the paper's appendix B envelope).

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep from :func:`truss.sweeps.sweep` with a ``phase`` dimension.

    Returns
    -------
    xarray.Dataset
        ``max_abs_psi_a`` (the envelope: max over the phase grid), ``best_phase`` (radians, the
        maximising grid phase), and ``growth`` / ``amplification`` envelopes where the sweep has
        them. The envelope is the maximum over the *grid* phases: a lower bound of the true
        maximum, converging quadratically in the grid spacing at a smooth interior maximum.
    """
    import xarray as xr  # lazy import of a heavy dependency (xarray loads pandas)

    if "phase" not in ds.dims:
        raise ParameterError("max_over_phase needs a dataset with a 'phase' dimension")
    vmax = ds["max_abs_psi_a"]
    idx = vmax.argmax("phase")
    out = {
        "max_abs_psi_a": vmax.max("phase").assign_attrs(
            units="1", long_name="phase envelope of max |psi_A| (max over the phase grid)"
        ),
        "best_phase": ds["phase"]
        .isel(phase=idx)
        .drop_vars("phase", errors="ignore")
        .assign_attrs(units="rad", long_name="maximising phase on the grid"),
    }
    for key in ("growth", "amplification"):
        if key in ds:
            out[key] = (
                ds[key]
                .isel(phase=idx)
                .drop_vars("phase", errors="ignore")
                .assign_attrs(ds[key].attrs)
            )
    env = xr.Dataset(
        out, attrs=dict(ds.attrs, envelope_over="phase", n_phase=int(ds.sizes["phase"]))
    )
    return env


def growth_surface(rate, gamma, *, dalpha: float = 0.2, nphase: int = 16, **kwargs):
    """The growth surface ``G(γ; |μ̇|) = max_φ max|ψ_A| / δα̂`` at fixed ``δα̂``.

    The paper's Fig. 7b plots this surface for the arch with ``δα̂ = 0.2``; here it is computed
    for the truss model with the phase envelope over ``nphase`` equispaced phases.

    Parameters
    ----------
    rate : sequence of float
        Rates per ``time_unit`` (default the paper's ``t_osc``).
    gamma : sequence of float
        ``γ = ψ_A⁰/δα̂ >= 0``.
    dalpha : float
        The fixed imperfection ``δα̂`` (non-zero; default 0.2 as in the paper).
    nphase : int
        Phases in ``[0, 2π)`` for the envelope (for ``γ = 0`` the phase does not matter).
    **kwargs
        Passed to :func:`truss.sweeps.sweep` (``mu0``, ``protocol``, ``model``, ``method``,
        ``time_unit``, ``window``, ``rtol``, ``progress``, ...).

    Returns
    -------
    xarray.DataArray
        ``G`` with dimensions ``(rate, gamma)`` and the sweep's settings in ``attrs``.
    """
    dalpha = as_finite("dalpha", dalpha)
    if dalpha == 0.0:
        raise ParameterError("dalpha must be non-zero for the growth G = max|psi_A|/dalpha")
    ds = sweep(rate, gamma=gamma, dalpha=dalpha, phase=phase_grid(nphase), **kwargs)
    env = max_over_phase(ds)
    g = env["growth"].isel(dalpha=0, drop=True)
    g = g.drop_vars([c for c in g.coords if c not in ("rate", "gamma", "rate_natural")])
    g.attrs = dict(
        ds.attrs,
        units="1",
        long_name=f"growth G = max_phase max|psi_A| / dalpha (dalpha = {dalpha:g})",
        dalpha=dalpha,
        n_phase=int(np.size(ds["phase"])),
    )
    return g.rename("G")
