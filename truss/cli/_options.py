"""The experiment's options, declared once: built from the fields of :class:`truss.Experiment`.

Each field's metadata (``truss.dynamics._experiment._option``) gives its unit, allowed range or
choices, help text and option name; :func:`add_experiment_options` turns the fields into the
argparse options of a command and :func:`experiment_from_args` turns the parsed options back
into an :class:`~truss.Experiment`. A new field with metadata is an option of every command
taking the experiment's options (``vmtruss simulate``, ``critical-rate``, ``sweep``) and may be
given in an ``--experiment`` file, with nothing else to change.

Options that are fields of the experiment default to None on the command line: the value is then
taken from ``--experiment FILE``, the command's own default, or the Experiment's default, in this
order; the help text states the default the command uses.
"""

from __future__ import annotations

import dataclasses

from .. import validation as v
from ..dynamics import Experiment, as_experiment
from ._args import UserError, read_experiment_file, renamed, typed

__all__ = [
    "ExperimentOption",
    "experiment_options",
    "add_experiment_options",
    "experiment_from_args",
]


@dataclasses.dataclass(frozen=True)
class ExperimentOption:
    """The command-line option of one field of :class:`truss.Experiment`.

    Attributes
    ----------
    name : str
        The field (the option's ``dest``).
    flag : str
        The option, e.g. ``--psi-a0``.
    help : str
        Help text; ``{default}`` stands for the command's default.
    check : callable or None
        ``check(name, value)``, the allowed range of a number.
    choices : tuple of str or None
        The allowed values of a string.
    describe : dict
        How the help text describes some default values.
    switch : bool
        A flag without a value that sets the field to False.
    unit : str
        The unit of the value (see ``truss.dynamics._experiment._option``).
    default : object
        The field's default.
    """

    name: str
    flag: str
    help: str
    check: object
    choices: tuple | None
    describe: dict
    switch: bool
    unit: str
    default: object

    def default_text(self, value, note: str | None = None) -> str:
        """How the help text states the default ``value`` (and a command's ``note``)."""
        if isinstance(value, float):
            text = f"{value:g}"
        else:
            text = self.describe.get(value, str(value))
        return text if note is None else f"{text}; {note}"

    def argument(self, default, *, concrete: bool, note=None, **override) -> dict:
        """The keyword arguments of ``parser.add_argument(self.flag, ...)``.

        ``default`` is the command's default of the field, stated in the help; the option's own
        default is that value with ``concrete`` (a command without an experiment, e.g.
        ``vmtruss statics``), None otherwise. ``override`` replaces the ``help`` template, the
        ``choices`` or (``type``, an argparse type) the range of a command whose option
        differs.
        """
        template = override.get("help", self.help)
        kwargs = {
            "dest": self.name,
            "default": default if concrete else None,
            "help": template.replace("{default}", self.default_text(default, note)),
        }
        if self.switch:
            kwargs.update(action="store_const", const=False)
        elif override.get("choices", self.choices) is not None:
            kwargs["choices"] = override.get("choices", self.choices)
        else:
            kwargs["type"] = override.get("type") or typed(self.check, self.flag)
        return kwargs


def experiment_options() -> tuple[ExperimentOption, ...]:
    """The options of the fields of :class:`truss.Experiment` that are command-line options, in
    the order of the fields."""
    out = []
    for f in dataclasses.fields(Experiment):
        m = f.metadata
        if not m.get("cli", False):
            continue
        out.append(
            ExperimentOption(
                name=f.name,
                flag=m["flag"] or "--" + f.name.replace("_", "-"),
                help=m["help"],
                check=m["check"],
                choices=None if m["choices"] is None else tuple(m["choices"]),
                describe=dict(m["describe"]),
                switch=m["switch"],
                unit=m["unit"],
                default=f.default,
            )
        )
    return tuple(out)


def add_experiment_options(
    parser,
    fields=None,
    *,
    exclude=(),
    defaults: dict | None = None,
    concrete: bool = False,
    notes: dict | None = None,
    overrides: dict | None = None,
) -> None:
    """Add the options of the experiment's fields to ``parser``, in the order of the fields.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        A sub-command's parser (or an argument group).
    fields : iterable of str, optional
        Only these fields (default: every field that is a command-line option).
    exclude : iterable of str
        Fields the command does not take, or declares itself (a sweep's axes).
    defaults : dict, optional
        The command's defaults of some fields (e.g. ``CRITICAL_DEFAULTS``), stated in the help
        instead of the Experiment's.
    concrete : bool
        The options default to the (command's) default values instead of None; for commands
        without an experiment (``vmtruss statics``, ``derive``, ``asymptotics``).
    notes : dict, optional
        A remark added to the default in the help of a field, e.g. ``{"psi_a0": "exclusive
        with --gamma"}``.
    overrides : dict, optional
        Per field, a ``help`` template, ``choices`` or a ``type`` (argparse type: the range)
        replacing the field's, for a command whose option means a little more or less (e.g. a
        sweep's ``--model`` that also takes ``rod``).
    """
    options = experiment_options()
    known = {o.name for o in options}
    wanted = known if fields is None else set(fields)
    unknown = (wanted | set(exclude) | set(overrides or {})) - known
    if unknown:
        raise ValueError(f"not experiment options: {', '.join(sorted(unknown))}")
    defaults, notes, overrides = defaults or {}, notes or {}, overrides or {}
    for o in options:
        if o.name in wanted and o.name not in exclude:
            default = defaults.get(o.name, o.default)
            kwargs = o.argument(
                default, concrete=concrete, note=notes.get(o.name), **overrides.get(o.name, {})
            )
            parser.add_argument(o.flag, **kwargs)


def _flags() -> dict:
    return {o.name: o.flag for o in experiment_options()}


def experiment_from_args(args, defaults: dict | None = None, *, skip=(), **fixed) -> Experiment:
    """The :class:`truss.Experiment` of a command: ``--experiment FILE``, then the command's
    ``defaults``, then every experiment option given on the command line (except those named
    in ``skip``, e.g. the axes of a sweep), then ``fixed``.

    Raises
    ------
    truss.ParameterError
        For an invalid field; a field given on the command line is named by its option
        (``--rate ...``), a field of the file by its name (``mu0: expected a number, ...``).
    UserError
        For a file that cannot be read or holds unknown fields.
    """
    fields = {f.name for f in dataclasses.fields(Experiment)}
    given = {k: x for k, x in vars(args).items() if k in fields and k not in skip and x is not None}
    path = getattr(args, "experiment", None)
    flags = {k: f for k, f in _flags().items() if k in given}
    try:
        if path is None:
            return as_experiment(None, {**given, **fixed}, defaults)
        base = read_experiment_file(path)
        unknown = sorted(set(base) - fields)
        if unknown:
            raise UserError(
                f"--experiment: unknown field(s) {', '.join(unknown)} in {path} "
                f"(allowed: {', '.join(sorted(fields))})"
            )
        return as_experiment(None, {**base, **given, **fixed}, None)
    except v.ParameterError as exc:
        raise renamed(exc, flags) from None
