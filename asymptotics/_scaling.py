"""The critical equation ψ̃'' = c − τ²ψ̃ and its link with the truss's time.

Near the critical time t* of the critical trajectory the coefficient of ψ_A in the reduced
equation, 2f(t), vanishes with zero slope: 2f ≈ κ Δt² with κ = f''(t*). With
Δt = τ/(t_osc² κ)^{1/4} (t in units of t_osc, the paper's t̃) and ψ_A = δα̂ ψ̃ the ψ_A-equation
becomes ψ̃'' = c − τ²ψ̃, c = a0 t_osc / √κ. In natural time t̂ = t_osc t̃ the same scaling reads
Δt̂ = τ/κ̂^{1/4} with κ̂ = κ/t_osc²; c is the same number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from truss.dynamics import critical_rate
from truss.validation import as_choice, as_positive

from ._constants import PAPER_VALUES

__all__ = ["CriticalEquation"]


@dataclass(frozen=True)
class CriticalEquation:
    """Parameters of the critical equation ψ̃'' = c − τ²ψ̃.

    Attributes
    ----------
    c : float
        Forcing (dimensionless).
    kappa : float or None
        f''(t*) per ``time_unit`` squared (None when only c is known).
    t_osc : float
        The paper's time unit, in natural time units.
    time_unit : {"t_osc", "natural"}
        Unit of ``kappa``, ``t_star`` and of the times accepted by :meth:`tau_of_time`.
    t_star : float or None
        Critical time t* of the critical trajectory, in ``time_unit``.
    rate : float or None
        Critical unloading rate |μ̇|_c, per ``time_unit``.
    source : str
        ``"truss"`` (from :func:`truss.dynamics.critical_rate`), ``"paper"`` or ``"explicit"``.
    c_error, kappa_error, rate_error : float or None
        Error estimates of ``c``, ``kappa`` and ``rate`` (from the truss's critical rate; None
        for the paper's or an explicit c, whose errors are unknown).
    """

    c: float
    kappa: float | None = None
    t_osc: float = PAPER_VALUES.t_osc
    time_unit: str = "t_osc"
    t_star: float | None = None
    rate: float | None = None
    source: str = "explicit"
    c_error: float | None = None
    kappa_error: float | None = None
    rate_error: float | None = None

    def __post_init__(self):
        as_positive("c", self.c)
        as_positive("t_osc", self.t_osc)
        as_choice("time_unit", self.time_unit, ("t_osc", "natural"))
        if self.kappa is not None:
            as_positive("kappa", self.kappa)

    @classmethod
    def paper(cls) -> CriticalEquation:
        """The paper's printed values (c = 0.385, κ = 0.819 per t_osc², t_osc = 9.477)."""
        p = PAPER_VALUES
        return cls(c=p.c, kappa=p.kappa, t_osc=p.t_osc, rate=p.rate_c, source="paper")

    @classmethod
    def from_critical_rate(cls, cr) -> CriticalEquation:
        """Build from a :class:`truss.dynamics.CriticalRate` (its c, kappa, t_star, rate, error
        estimates, and its experiment's t_osc and time unit)."""
        return cls(
            c=float(cr.c),
            kappa=float(cr.kappa),
            t_osc=float(cr.experiment.t_osc),
            time_unit=str(cr.experiment.time_unit),
            t_star=None if getattr(cr, "t_star", None) is None else float(cr.t_star),
            rate=None if getattr(cr, "rate", None) is None else float(cr.rate),
            source="truss",
            c_error=float(cr.errors["c"]),
            kappa_error=float(cr.errors["kappa"]),
            rate_error=float(cr.errors["rate"]),
        )

    @classmethod
    def from_truss(cls, **kwargs) -> CriticalEquation:
        """Compute the critical trajectory with :func:`truss.dynamics.critical_rate` (kwargs
        are passed on; its default is the protocol-free ``"adiabatic"`` start) and build the
        critical equation from it."""
        return cls.from_critical_rate(critical_rate(**kwargs))

    @property
    def time_scale(self) -> float:
        """(t_osc² κ)^{1/4} for ``time_unit="t_osc"``, κ^{1/4} for ``"natural"``: τ = scale·Δt."""
        if self.kappa is None:
            raise ValueError("the time scale needs kappa (only c is known)")
        if self.time_unit == "t_osc":
            return (self.t_osc**2 * self.kappa) ** 0.25
        return self.kappa**0.25

    def c_from_a0(self, a0: float) -> float:
        """a0 t_osc/√κ (time_unit t_osc) or a0/√κ (natural): the consistency check of c."""
        if self.kappa is None:
            raise ValueError("needs kappa")
        if self.time_unit == "t_osc":
            return a0 * self.t_osc / math.sqrt(self.kappa)
        return a0 / math.sqrt(self.kappa)

    def tau_of_time(self, t):
        """τ = (t − t*)·scale for a time t in ``time_unit``."""
        if self.t_star is None:
            raise ValueError("needs t_star")
        return (t - self.t_star) * self.time_scale

    def time_of_tau(self, tau):
        """Inverse of :meth:`tau_of_time`."""
        if self.t_star is None:
            raise ValueError("needs t_star")
        return self.t_star + tau / self.time_scale
