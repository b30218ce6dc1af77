"""The accuracy targets of a scene: a global relative target, per-quantity targets, α and
whether to verify against the next rung up."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..validation import ParameterError, as_in_range
from ._ladder import Quantity
from ._select import Request

__all__ = ["Targets", "ACCURACY_RANGE", "targets_from_scene"]

#: Allowed relative accuracy targets.
ACCURACY_RANGE = (1e-12, 0.5)


@dataclass(frozen=True)
class Targets:
    """Accuracy targets carried from a scene to its sections.

    Attributes
    ----------
    default : float or None
        ``[scene] accuracy``: the relative target of every quantity without its own.
    per_quantity : dict of str to float
        The ``[accuracy]`` table.
    verify : bool
        ``[scene] verify``: check each choice on a sample against the next rung up.
    alpha : float or None
        ``[model] alpha`` (radians): the clamp angle of the arch; None is the α → 0 limit.
    """

    default: float | None = None
    per_quantity: dict = field(default_factory=dict)
    verify: bool = False
    alpha: float | None = None

    def target(self, quantity: str) -> float | None:
        """The relative target of ``quantity`` (None: none)."""
        return self.per_quantity.get(quantity, self.default)

    def request(self, quantity: Quantity, **fixed) -> Request:
        """The engine request of ``quantity`` with the settings the scene fixed."""
        return Request(
            quantity=quantity,
            target=self.target(quantity.name),
            alpha=self.alpha,
            verify=self.verify,
            **fixed,
        )

    def as_dict(self) -> dict:
        return {
            "accuracy": self.default,
            "per_quantity": dict(self.per_quantity),
            "verify": self.verify,
            "alpha": self.alpha,
        }


def _accuracy(name: str, value) -> float:
    return as_in_range(name, value, *ACCURACY_RANGE)


def targets_from_scene(head: dict, table: dict | None, alpha, quantities) -> Targets:
    """Validate ``[scene] accuracy``/``verify``, the ``[accuracy]`` table and α.

    Parameters
    ----------
    head : dict
        The ``[scene]`` table.
    table : dict or None
        The ``[accuracy]`` table: quantity name = relative target.
    alpha : float or None
        The validated ``[model] alpha`` (radians).
    quantities : collection of str
        The names of the quantities a scene may ask for.
    """
    default = head.get("accuracy")
    if default is not None:
        default = _accuracy("scene.accuracy", default)
    verify = head.get("verify", False)
    if not isinstance(verify, bool):
        raise ParameterError(f"scene.verify must be true or false (got {verify!r})")
    per = {}
    if table is not None:
        if not isinstance(table, dict):
            raise ParameterError("accuracy must be a table of quantity = relative target")
        for key, value in table.items():
            if key not in quantities:
                raise ParameterError(
                    f"accuracy.{key} is not a known quantity (allowed: "
                    f"{', '.join(sorted(quantities))})"
                )
            per[key] = _accuracy(f"accuracy.{key}", value)
    return Targets(default=default, per_quantity=per, verify=verify, alpha=alpha)
