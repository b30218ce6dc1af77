"""The options of the discrete-elastic-rod experiment, declared once for ``vmtruss rod`` and the
rod options of ``vmtruss sweep --model rod`` (:class:`truss.rod.ArchSpec` and
:class:`truss.rod.Protocol`; times in t*, angles in rad, forces in B/L³).

The choices are written out here rather than read from :mod:`truss.rod`, whose import loads
mpmath, so that ``vmtruss --help`` stays fast.
"""

from __future__ import annotations

import dataclasses
import math

from ._args import finite, in_range, int_in_range, nonnegative, positive

__all__ = ["RodOption", "ROD_OPTIONS", "add_rod_options"]


@dataclasses.dataclass(frozen=True)
class RodOption:
    """One option of the rod experiment.

    Attributes
    ----------
    dest : str
        The parsed name (``args.<dest>``).
    flag : str
        The option.
    default : object
        Its default in ``vmtruss rod`` (stated in ``help``).
    help : str
        Help text.
    type : callable or None
        argparse ``type=``, the allowed range.
    choices : tuple of str or None
        The allowed values of a string.
    switch : bool
        A flag without a value (sets True).
    """

    dest: str
    flag: str
    default: object
    help: str
    type: object = None
    choices: tuple | None = None
    switch: bool = False


ROD_OPTIONS: tuple[RodOption, ...] = (
    RodOption(
        "alpha",
        "--alpha",
        0.1,
        "mean clamp angle (rad; default 0.1)",
        in_range("--alpha", 0, round(math.pi / 2, 7), lo_open=True, hi_open=True),
    ),
    RodOption("dalpha", "--dalpha", 0.0, "imperfection δα/α (default 0)", finite("--dalpha")),
    RodOption(
        "nodes",
        "--nodes",
        101,
        "odd number of nodes (default 101)",
        int_in_range("--nodes", 5, 100001),
    ),
    RodOption(
        "extensibility",
        "--extensibility",
        1e-7,
        "B/(EA L^2) (default 1e-7)",
        positive("--extensibility"),
    ),
    RodOption("mu0", "--mu0", 0.35, "initial end-shortening (default 0.35)", finite("--mu0")),
    RodOption("rate", "--rate", 0.1, "|dmu/dt| per t* (default 0.1)", positive("--rate")),
    RodOption(
        "loading",
        "--loading",
        "symmetric",
        "both ends at half speed (default) or the right end only",
        choices=("symmetric", "one-end"),
    ),
    RodOption(
        "t_ramp",
        "--t-ramp",
        0.0,
        "smooth start over t_ramp (t*; default 0: a sudden start)",
        nonnegative("--t-ramp"),
    ),
    RodOption(
        "force",
        "--force",
        0.0,
        "horizontal body force per unit length (B/L^3) of the precursor pulse (default 0: no "
        "pulse)",
        finite("--force"),
    ),
    RodOption(
        "force_start",
        "--force-start",
        0.0,
        "start of the pulse (t*; default 0)",
        nonnegative("--force-start"),
    ),
    RodOption(
        "t_hold",
        "--t-hold",
        0.0,
        "ends held at mu0 for this long before the unloading starts (t*; default 0; with a "
        "pulse, the hold after it sets the precursor's phase)",
        nonnegative("--t-hold"),
    ),
    RodOption(
        "force_duration",
        "--force-duration",
        0.05,
        "pulse duration (t*; default 0.05)",
        nonnegative("--force-duration"),
    ),
    RodOption(
        "damping",
        "--damping",
        0.0,
        "viscous damping rate (1/t*; default 0)",
        nonnegative("--damping"),
    ),
    RodOption(
        "scheme",
        "--scheme",
        "newmark",
        "time stepping: Newmark-beta, energy-conserving (default), or implicit Euler, dissipative",
        choices=("newmark", "implicit-euler"),
    ),
    RodOption("dt", "--dt", 0.005, "time step (t*; default 0.005)", finite("--dt")),
    RodOption(
        "window",
        "--window",
        "through-snap",
        "window of theta_max (default through-snap: to one natural-state period after the "
        "snap; to-snap; snap: to the end of the snap motion)",
        choices=("to-snap", "snap", "through-snap"),
    ),
    RodOption(
        "accuracy",
        "--accuracy",
        None,
        "requested relative accuracy of theta_max in time, in (0, 0.5]: step doubling from "
        "--dt (Richardson estimate, a few halvings at most); the estimate is reported",
        in_range("--accuracy", 0, 0.5, lo_open=True),
    ),
    RodOption(
        "mesh_error",
        "--mesh-error",
        None,
        "also estimate the mesh error (Richardson on half as many edges; needs --nodes >= 41)",
        switch=True,
    ),
)


def add_rod_options(p, names=None, *, prefix: str = "", concrete: bool = True, help=None):
    """Add rod options to ``p`` in the order of :data:`ROD_OPTIONS`.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    names : iterable of str, optional
        Only these options (their ``dest``); default all.
    prefix : str
        Put before every help text (``"rod: "`` in a sweep, whose other options are the
        truss's).
    concrete : bool
        Default to the rod's values (``vmtruss rod``); otherwise None (a sweep tells options
        given from options left out).
    help : dict, optional
        Help texts replacing some options' (by ``dest``).
    """
    wanted = None if names is None else set(names)
    help = help or {}
    for o in ROD_OPTIONS:
        if wanted is not None and o.dest not in wanted:
            continue
        kwargs = {"dest": o.dest, "help": prefix + help.get(o.dest, o.help)}
        kwargs["default"] = o.default if concrete else None
        if o.switch:
            kwargs.update(action="store_const", const=True)
        elif o.choices is not None:
            kwargs["choices"] = o.choices
        else:
            kwargs["type"] = o.type
        p.add_argument(o.flag, **kwargs)
