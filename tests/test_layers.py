"""The package's subpackages follow the data flow: none imports a later stage, lazy imports
inside functions included, and no module imports itself back through others (no import
circles). Imports under ``if TYPE_CHECKING`` are only for type hints."""

import ast
from pathlib import Path

import networkx as nx

PKG = Path(__file__).resolve().parent.parent / "jpsd"

#: every stage, each after everything it may import
ORDER = [
    "errors", "runtime", "world", "sensing", "encode", "backends", "search", "report", "tasks",
    "batch", "cli", "_entry", "__main__",
]  # fmt: skip


def _module(path: Path) -> tuple[list[str], bool]:
    parts = list(path.relative_to(PKG).with_suffix("").parts)
    if parts[-1] == "__init__":
        return parts[:-1], True
    return parts, False


def _modules() -> dict[str, Path]:
    return {".".join(_module(p)[0]): p for p in PKG.rglob("*.py")}


def _imports(path: Path, hints: bool = True):
    """(line, absolute dotted target) of each import of the package: relative or absolute
    (``jpsd.x``), lazy ones inside functions, and those under ``if TYPE_CHECKING`` (type
    hints name a module as much as a call does) unless ``hints`` is False."""
    tree = ast.parse(path.read_text())
    hinted = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            hinted |= {id(n) for n in ast.walk(node)}
    parts, is_pkg = _module(path)
    pkg = parts if is_pkg else parts[:-1]
    known = _modules()
    for node in ast.walk(tree):
        if id(node) in hinted and not hints:
            continue
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "jpsd" or a.name.startswith("jpsd."):
                    target = a.name.split(".")[1:]
                    yield node.lineno, ".".join(target)
            continue
        if not isinstance(node, ast.ImportFrom):
            continue
        if node.level:
            mod = node.module.split(".") if node.module else []
            base = pkg[: len(pkg) - node.level + 1] + mod
        elif node.module == "jpsd" or (node.module or "").startswith("jpsd."):
            base = node.module.split(".")[1:]
        else:
            continue
        for a in node.names:
            sub = ".".join([*base, a.name])
            yield node.lineno, sub if sub in known else ".".join(base)


def test_no_module_imports_a_later_stage():
    bad = []
    for path in sorted(PKG.rglob("*.py")):
        parts, _ = _module(path)
        if not parts:
            continue  # jpsd/__init__.py: the lazy public API, above every stage (its
            # imports are checked for circles below like any module's)
        for line, target in _imports(path):
            top = target.split(".")[0]
            if top and ORDER.index(top) > ORDER.index(parts[0]):
                bad.append(f"{'/'.join(parts)}.py:{line} imports {target}")
    assert not bad, "\n".join(bad)


def test_no_import_circles():
    g = nx.DiGraph()
    for name, path in _modules().items():
        for _, target in _imports(path):
            if target and target != name and not name.startswith(target + "."):
                g.add_edge(name, target)  # a module's own package __init__ is not a cycle
    cycles = [c for c in nx.simple_cycles(g) if len(c) > 1]
    assert not cycles, "\n".join(" -> ".join(c) for c in sorted(cycles)[:20])


def test_every_module_has_a_place():
    tops = {_module(p)[0][0] for p in PKG.rglob("*.py") if _module(p)[0]}
    missing = tops - set(ORDER)
    assert not missing, f"add these to ORDER where the data flow puts them: {sorted(missing)}"


#: what drawing an answer may not do: search for one, or check a sensor (issue 48)
SEARCHING = ("search", "sensing.checker", "sensing.almostsure", "sensing.certify",
             "sensing.oracle", "sensing.surely", "sensing.surely_oracle", "sensing.adversary",
             "sensing.decide", "sensing.exhaustive")  # fmt: skip


def test_the_report_only_draws():
    """``jpsd/report`` renders what ``jpsd/tasks`` computed: no module of it imports a
    search or a sufficiency check, lazily or not."""
    bad = []
    for path in sorted((PKG / "report").rglob("*.py")):
        for line, target in _imports(path):
            if any(target == s or target.startswith(s + ".") for s in SEARCHING):
                bad.append(f"{path.relative_to(PKG)}:{line} imports {target}")
    assert not bad, "\n".join(bad)


def test_no_module_is_over_600_lines():
    """Issue 48: a module past 600 lines is split along the data flow, not grown."""
    long = {
        name: n
        for name, path in _modules().items()
        if (n := len(path.read_text(encoding="utf-8").splitlines())) > 600
    }
    assert not long, long
