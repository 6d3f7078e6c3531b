"""The package's layering (docs/architecture.md, "Layers"), checked over its imports: no circle of
modules, no import from a lower layer into a higher one, and the names of units, models and
geometry kinds compared only in the modules that register them.

What the rules still find is listed in KNOWN (the debts of the restructuring still open, each named
where it is); the test fails on any new finding and on any KNOWN entry that is gone, so the list
only shrinks. The findings are printed (pytest -s) with the counts docs/architecture.md quotes.
"""

from __future__ import annotations

import ast
from pathlib import Path

from aeroarma.geometry.kinds import geometry_kinds

PACKAGE = Path(__file__).parents[1] / "master" / "aeroarma"

# lowest first: a module may import its own layer and those below it
LAYERS = [
    {"__init__", "errors", "enums", "defaults", "schema", "registry", "progress", "atomic", "signals"},
    {"geometry", "fmi", "identification", "executors"},
    {"cfd"},
    {"structure"},
    {"aero"},
    {"case", "preflight", "runs", "manifest", "set_aside"},
    {"aeroelastic"},
    {"ase", "boundary"},
    {"plots"},
    {"commands", "__main__"},
]
LAYER = {part: rank for rank, parts in enumerate(LAYERS) for part in parts}

# the names the registries hold; a comparison with one belongs to the registering module
REGISTERED_NAMES = {"piston", "cfd", "typical_section", "plate_wing", "nastran", *geometry_kinds()}
REGISTRIES = {"aeroarma.aero.base", "aeroarma.structure.base", "aeroarma.geometry.kinds", "aeroarma.registry",
              "aeroarma.enums"}

# the debts still open (docs/architecture.md, "Layers"): none since the restructuring into rooms
KNOWN: set[str] = set()


def modules() -> dict[str, Path]:
    found = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def imported(module: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package's modules that `module` imports, at any depth of its code (a function's import
    is a dependency as much as the file's)."""
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    targets = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = ".".join(package[:len(package) - node.level + 1] + [node.module] if node.module else
                            package[:len(package) - node.level + 1]) if node.level else node.module or ""
            for alias in node.names:
                targets.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in known else base)
    return {t for t in targets if t in known and t != module}


def graph() -> dict[str, set[str]]:
    known = modules()
    return {module: imported(module, path, known) for module, path in known.items()}


def part(module: str) -> str:
    names = module.split(".")
    return names[1] if len(names) > 1 else "__init__"


def upward_imports(edges: dict[str, set[str]]) -> list[str]:
    return sorted(f"{a} -> {b}" for a, targets in edges.items() for b in targets
                  if LAYER[part(a)] < LAYER[part(b)])


def circles(edges: dict[str, set[str]]) -> list[str]:
    """Each strongly connected set of modules (Tarjan), as its sorted members."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            members = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                members.append(w)
                if w == v:
                    break
            if len(members) > 1:
                found.append(" <-> ".join(sorted(members)))
    for v in sorted(edges):
        if v not in index:
            visit(v)
    return sorted(found)


def name_tests() -> list[str]:
    """Comparisons (==, !=, in) of an expression with a registered name, outside the registries."""
    found = []
    for module, path in modules().items():
        if module in REGISTRIES:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.Compare):
                continue
            for operand in [node.left, *node.comparators]:
                values = operand.elts if isinstance(operand, (ast.Tuple, ast.List, ast.Set)) else [operand]
                for value in values:
                    if isinstance(value, ast.Constant) and value.value in REGISTERED_NAMES:
                        found.append(f"{module}:{node.lineno} tests {value.value!r}")
    return sorted(found)


def findings() -> list[str]:
    edges = graph()
    tests = [f"name {n.split(':')[0]} {n.split(' tests ')[1]}" for n in name_tests()]  # no line: edits move it
    return ([f"upward {a}" for a in upward_imports(edges)] + [f"circle {c}" for c in circles(edges)]
            + sorted(f"{t} x{tests.count(t)}" for t in set(tests)))


def test_every_part_of_the_package_has_a_layer():
    assert {part(m) for m in modules()} <= set(LAYER), sorted({part(m) for m in modules()} - set(LAYER))


def test_the_layering_holds_but_for_the_known_debts():
    found = findings()
    names = [f for f in found if f.startswith("name")]
    print(f"\n{sum(f.startswith('upward') for f in found)} upward imports, "
          f"{sum(f.startswith('circle') for f in found)} circles, {sum(int(f.rsplit('x', 1)[1]) for f in names)} "
          f"name tests outside the registries in {len({f.split()[1] for f in names})} modules:")
    for finding in found:
        print(f"  {finding}{'' if finding in KNOWN else '   (new)'}")
    new, gone = sorted(set(found) - KNOWN), sorted(KNOWN - set(found))
    assert not new, f"new layering findings (fix them, see docs/architecture.md): {new}"
    assert not gone, f"mended: delete these from KNOWN: {gone}"


def test_the_checks_find_what_they_look_for(tmp_path, monkeypatch):
    """The rules on a made-up package: an upward import, a circle, a name test."""
    package = tmp_path / "aeroarma"
    for name, text in {"__init__.py": "", "errors.py": "from .commands import cli\n",
                       "commands/__init__.py": "", "commands/cli.py": "from ..errors import x\n",
                       "case.py": "def f(kind):\n    return kind == 'piston'\n"}.items():
        (package / name).parent.mkdir(parents=True, exist_ok=True)
        (package / name).write_text(text)
    monkeypatch.setitem(globals(), "PACKAGE", package)
    assert upward_imports(graph()) == ["aeroarma.errors -> aeroarma.commands.cli"]
    assert circles(graph()) == ["aeroarma.commands.cli <-> aeroarma.errors"]
    assert name_tests() == ["aeroarma.case:2 tests 'piston'"]
