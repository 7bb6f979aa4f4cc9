"""The package's layout contracts: no import cycles, imports go one way between the rooms,
no module reaches another module's private names, and no module grows past 600 lines."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "ndclab"
#: a room may import only rooms of lower or equal rank (course -> ... -> rig)
RANK = {"rig": 0, "linear": 1, "nonlinear": 2, "obrien2019": 3, "course": 4}
MAX_LINES = 600


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST):
    """(module, [names]) of every ndclab import, also inside functions, not under TYPE_CHECKING."""
    stack = [tree]
    while stack:
        node = stack.pop()
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                stack.extend(child.orelse)
                continue
            if isinstance(child, ast.ImportFrom) and child.module and child.level == 0 \
                    and child.module.split(".")[0] == "ndclab":
                yield child.module, [a.name for a in child.names]
            elif isinstance(child, ast.Import):
                for a in child.names:
                    if a.name.split(".")[0] == "ndclab":
                        yield a.name, []
            stack.append(child)


def _edges(name: str) -> set[str]:
    """Modules that `name` imports (a ``from pkg import sub`` counts as importing pkg.sub)."""
    out = set()
    for mod, names in _imports(ast.parse(MODULES[name].read_text())):
        subs = [f"{mod}.{n}" for n in names if f"{mod}.{n}" in MODULES]
        out.update(subs if subs and len(subs) == len(names) else [mod])
    out.discard(name)
    return {m for m in out if m in MODULES}


GRAPH = {name: _edges(name) for name in MODULES}


def _room(name: str) -> str | None:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in RANK else None


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of `graph` as a list of modules, or None."""
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(n):
        state[n] = 1
        path.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return path[path.index(m):] + [m]
            if m not in state and (c := visit(m)):
                return c
        state[n] = 2
        path.pop()
        return None

    for n in sorted(graph):
        if n not in state and (c := visit(n)):
            return c
    return None


def test_no_import_cycle():
    # a package __init__ imports its modules; a module importing its own package's __init__
    # (instead of the home module of a name) would close a cycle and is caught here too
    assert find_cycle(GRAPH) is None, f"import cycle: {' -> '.join(find_cycle(GRAPH))}"


def test_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_imports_go_downwards_between_rooms():
    wrong = []
    for name, deps in GRAPH.items():
        src = _room(name)
        for d in deps:
            dst = _room(d)
            if src and dst and RANK[dst] > RANK[src]:
                wrong.append(f"{name} -> {d}")
    assert not wrong, "imports against the layering course -> obrien2019 -> nonlinear -> " \
        f"linear -> rig: {wrong}"


def _private_reaches(name: str) -> list[str]:
    tree = ast.parse(MODULES[name].read_text())
    out = []
    room = _room(name)
    for mod, names in _imports(tree):
        for n in names:
            if not n.startswith("_"):
                continue
            target = f"{mod}.{n}"
            # a private module of the same room is shared implementation, not a private name
            if target in MODULES and _room(target) == room:
                continue
            out.append(f"from {mod} import {n}")
        leaf = mod.rsplit(".", 1)[-1]
        if leaf.startswith("_") and _room(mod) != room:
            out.append(f"import of {mod} from another room")
    return out


def test_no_private_name_crosses_modules():
    bad = {n: r for n in MODULES if (r := _private_reaches(n))}
    assert not bad, f"private names imported from other modules: {bad}"


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_size(name):
    n = len(MODULES[name].read_text().splitlines())
    assert n <= MAX_LINES, f"{name} has {n} lines (> {MAX_LINES}): split it by concept"


def test_top_level_api_is_small_and_lazy():
    import subprocess
    import sys

    import ndclab

    assert len(ndclab.__all__) <= 30
    code = "import sys, ndclab; print(sorted(m for m in ('control', 'numba', 'scipy.signal') " \
        "if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
