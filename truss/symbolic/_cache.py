"""On-disk cache of derived expressions: JSON of ``sympy.srepr`` text, never pickle.

Location: ``$VMTRUSS_CACHE_DIR`` or ``~/.cache/vmtruss``. An entry is keyed by a SHA-256 hash of
its inputs (model, expansion order, sign convention, the hash of the derivation's source code,
the SymPy and Python versions). Loading parses the srepr text with a restricted parser (only
SymPy constructors from an allow-list, only literal arguments): no ``eval`` of file contents.
Anything unexpected (unreadable file, bad JSON, wrong key, a parse failure) makes the entry a
miss, and it is rebuilt and rewritten; writes are atomic (:func:`truss.files.atomic_write_text`).
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
import platform
from pathlib import Path

import sympy as sp

from ..files import atomic_write_text

__all__ = [
    "cache_dir",
    "source_hash",
    "cache_key",
    "load",
    "store",
    "to_text",
    "parse_srepr",
    "FORMAT",
]

FORMAT = 2
_NOT_INPUTS = ("_paper.py", "__init__.py")

_ALLOWED = {
    name: getattr(sp, name)
    for name in (
        "Add",
        "Mul",
        "Pow",
        "Symbol",
        "Integer",
        "Rational",
        "Float",
        "atan2",
        "atan",
        "tan",
        "sin",
        "cos",
        "sec",
        "sqrt",
        "Abs",
        "Tuple",
    )
}
_ALLOWED["Half"] = lambda: sp.S.Half
_ALLOWED["One"] = lambda: sp.S.One
_ALLOWED["Zero"] = lambda: sp.S.Zero
_ALLOWED["NegativeOne"] = lambda: sp.S.NegativeOne
_ALLOWED["Pi"] = lambda: sp.pi


def cache_dir() -> Path:
    """The cache directory (``$VMTRUSS_CACHE_DIR`` or ``~/.cache/vmtruss``)."""
    env = os.environ.get("VMTRUSS_CACHE_DIR")
    return Path(env) if env else Path.home() / ".cache" / "vmtruss"


def _hash_sources() -> str:
    h = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        if path.name in _NOT_INPUTS:
            continue
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


# Hashed once, when the package is imported: the key then describes the code actually loaded
# in this process even if the files change on disk while it runs.
_SOURCE_HASH = _hash_sources()


def source_hash() -> str:
    """SHA-256 of the derivation's source files (``truss/symbolic/*.py``), in name order.

    Computed at import time. ``_paper.py`` (the paper's printed formulas, used only for
    comparisons) and ``__init__.py`` are not inputs.
    """
    return _SOURCE_HASH


def cache_key(inputs: dict) -> tuple[str, dict]:
    """(hash, full inputs) for a derivation described by ``inputs`` (JSON-able)."""
    full = dict(inputs)
    full.update(
        format=FORMAT,
        source=source_hash(),
        sympy=sp.__version__,
        python=platform.python_version(),
    )
    text = json.dumps(full, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest(), full


def _convert(node):
    if isinstance(node, ast.Constant) and isinstance(node.value, int | str | bool | float):
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        value = _convert(node.operand)
        if isinstance(value, int | float):
            return -value
    if isinstance(node, ast.Tuple | ast.List):
        return tuple(_convert(e) for e in node.elts)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
        fun = _ALLOWED.get(node.func.id)
        if fun is None:
            raise ValueError(f"constructor {node.func.id!r} not allowed in a cached expression")
        args = [_convert(a) for a in node.args]
        kwargs = {kw.arg: _convert(kw.value) for kw in node.keywords}
        if node.func.id in ("Add", "Mul", "Pow"):
            # rebuild the stored tree exactly: evaluating would re-canonicalise (e.g. distribute
            # 2/3*(L0C + 2)) and the expressions would print differently from the derived ones
            return fun(*args, evaluate=False, **kwargs)
        return fun(*args, **kwargs)
    raise ValueError(f"unexpected syntax in a cached expression: {ast.dump(node)[:80]}")


def parse_srepr(text: str):
    """Rebuild a SymPy expression from ``sympy.srepr`` text (restricted, no eval)."""
    tree = ast.parse(text, mode="eval")
    expr = _convert(tree.body)
    if not isinstance(expr, sp.Basic):
        raise ValueError("a cached expression must be a SymPy object")
    return expr


def to_text(expr) -> str:
    """``srepr``-style text of ``expr`` with the arguments in SymPy's internal order.

    ``sympy.srepr`` lists the terms of a sum in *printing* order; rebuilding from that text gives
    an equal-valued but structurally different tree (``==`` fails and printing changes). Writing
    ``expr.args`` as stored keeps the round trip exact.
    """
    if expr.is_Atom:
        return sp.srepr(expr)
    name = type(expr).__name__
    if name not in _ALLOWED:
        raise ValueError(f"cannot cache an expression containing {name}")
    return f"{name}({', '.join(to_text(a) for a in expr.args)})"


def load(key: str) -> dict | None:
    """The expressions stored under ``key``, or None on any miss (absent, stale, corrupt)."""
    path = cache_dir() / f"{key}.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("key") != key or data.get("format") != FORMAT:
            return None
        return {name: _load_value(v) for name, v in data["expressions"].items()}
    except (OSError, ValueError, KeyError, TypeError, AttributeError, SyntaxError, RecursionError):
        return None


def _load_value(value):
    if isinstance(value, list):
        return tuple(parse_srepr(v) for v in value)
    return parse_srepr(value)


def store(key: str, inputs: dict, expressions: dict) -> Path | None:
    """Write the entry atomically; returns its path (None if the directory is not writable)."""
    directory = cache_dir()
    payload = {
        "key": key,
        "format": FORMAT,
        "inputs": inputs,
        "expressions": {
            name: [to_text(e) for e in v] if isinstance(v, tuple | list) else to_text(v)
            for name, v in expressions.items()
        },
    }
    try:
        directory.mkdir(parents=True, exist_ok=True)
        atomic_write_text(directory / f"{key}.json", json.dumps(payload))
    except OSError:
        return None
    return directory / f"{key}.json"
