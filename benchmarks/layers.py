"""The package's structure, measured from its source: import cycles, imports that run from a
lower layer to a higher one, function-level imports and hand-written functions over 80 lines.

``python benchmarks/layers.py [ROOT]`` prints the counts and the offending places and exits 1
when there is a cycle, an upward import or a function over the limit. The layers, bottom up,
are those of the package docstring (``truss/__init__.py``); a module may import from its own
layer or below. Imports are read from the source (``ast``), nothing is run; ``from . import
x`` counts as an import of the module ``x`` when ``x`` is a module.
"""

from __future__ import annotations

import ast
import pathlib
import sys
from collections import defaultdict

#: The layers, bottom up: module-name prefixes (the longest matching prefix decides).
LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "truss.constants",
        "truss.validation",
        "truss._version",
        "truss._display",
        "truss._compiled",
        "truss.files",
        "truss.processes",
    ),
    ("truss.symbolic",),
    ("truss.codegen", "truss._generated"),
    ("truss.statics",),
    ("truss.dynamics",),
    ("asymptotics", "truss.rod", "truss.sweeps"),
    ("truss.engine",),
    ("truss.sections", "truss.measurement"),
    ("truss.scenes",),
    ("truss.report",),
    ("truss.job",),
    ("truss.cli",),
    ("truss",),
)

#: The longest body (lines, docstring included) of a hand-written function.
MAX_FUNCTION_LINES = 80

PACKAGES = ("truss", "asymptotics")


def modules(root: pathlib.Path) -> dict[str, pathlib.Path]:
    """Every hand-written module of the packages under ``root``, by dotted name."""
    found = {}
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            if "_generated" in path.parts:
                continue
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found[".".join(parts)] = path
    return found


def _target(module: str, node: ast.ImportFrom, is_package: bool) -> str:
    base = module.split(".") if is_package else module.split(".")[:-1]
    if node.level:
        base = base[: len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))
    return node.module or ""


def import_graph(mods: dict[str, pathlib.Path]):
    """``(edges, function_level)``: the imports between the modules, and the function-level
    import statements as ``(path, line, text)``."""
    edges, local = defaultdict(set), []
    for name, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        is_package = path.name == "__init__.py"
        inside = set()
        for fn in ast.walk(tree):
            if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                inside.update(id(n) for n in ast.walk(fn) if n is not fn)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _target(name, node, is_package)
                subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in mods]
                targets = subs if len(subs) == len(node.names) else [base, *subs]
            else:
                continue
            if id(node) in inside:
                local.append((path, node.lineno, ast.unparse(node)))
            edges[name].update(t for t in targets if t in mods and t != name)
    return edges, local


def cycles(edges, nodes) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(max(10000, sys.getrecursionlimit()))
    for v in nodes:
        if v not in index:
            visit(v)
    return out


def layer(module: str) -> int | None:
    """The layer of ``module`` (0 is the bottom); None outside the table."""
    best, length = None, -1
    for i, prefixes in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > length:
                best, length = i, len(p)
    return best


def upward(edges) -> list[tuple[str, str]]:
    """The imports from a module to one of a higher layer."""
    return sorted(
        (m, t)
        for m, ts in edges.items()
        for t in ts
        if layer(m) is not None and layer(t) is not None and layer(t) > layer(m)
    )


def long_functions(mods, limit: int = MAX_FUNCTION_LINES) -> list[tuple[int, str]]:
    """Functions whose body (docstring included) is longer than ``limit`` lines."""
    out = []
    for path in mods.values():
        for fn in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            body = fn.body  # the whole body, its docstring included
            lines = body[-1].end_lineno - body[0].lineno + 1
            if lines > limit:
                out.append((lines, f"{path}:{fn.lineno} {fn.name}"))
    return sorted(out, reverse=True)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    root = pathlib.Path(argv[0] if argv else pathlib.Path(__file__).resolve().parents[1])
    mods = modules(root)
    edges, local = import_graph(mods)
    found_cycles = cycles(edges, list(mods))
    ups = upward(edges)
    longs = long_functions(mods)
    print(f"modules: {len(mods)}")
    print(f"import cycles: {len(found_cycles)}")
    for comp in found_cycles:
        print(f"  {len(comp)} modules: {', '.join(comp)}")
    print(f"imports from a lower layer to a higher one: {len(ups)}")
    for m, t in ups:
        print(f"  {m} -> {t}")
    print(f"function-level imports: {len(local)}")
    for path, line, text in local:
        print(f"  {path.relative_to(root)}:{line}: {text}")
    print(f"functions over {MAX_FUNCTION_LINES} lines: {len(longs)}")
    for n, where in longs:
        print(f"  {n} lines: {where}")
    return 1 if found_cycles or ups or longs else 0


if __name__ == "__main__":
    raise SystemExit(main())
