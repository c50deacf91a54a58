"""The package's modules follow the data flow: none imports a later stage, so there are no
import cycles (world -> beliefs -> encoding -> backends -> loop -> report), lazy imports
inside functions included. Imports under ``if TYPE_CHECKING`` are only for type hints."""

import ast
from pathlib import Path

PKG = Path(__file__).resolve().parent.parent / "jpsd"

#: every module, each after everything it may import
ORDER = [
    "errors", "resources", "interrupts", "progress", "stipulations", "world", "beliefs", "words",
    "constraints",
    "covers", "report", "checker", "almostsure", "local", "oracle", "encoding", "grow", "backends",
    "explore", "engine", "optimizer", "distinguish", "design", "tasks", "render", "htmlreport",
    "examples", "generators", "importers", "baseline", "batch", "commands", "cli",
]  # fmt: skip


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    hinted = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            hinted |= {id(n) for n in ast.walk(node)}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level and id(node) not in hinted:
            yield node


def test_no_module_imports_a_later_stage():
    bad = []
    for path in sorted(PKG.rglob("*.py")):
        name = path.relative_to(PKG).with_suffix("").parts
        top = name[0]
        if top not in ORDER:
            continue
        for node in _imports(path):
            inside = len(name) > 1 and node.level == 1  # within a subpackage
            if inside:
                continue
            base = (node.module or "").split(".")[0]
            for target in [base] if base else [a.name for a in node.names]:
                if target in ORDER and ORDER.index(target) > ORDER.index(top):
                    bad.append(f"{'/'.join(name)}.py:{node.lineno} imports {target}")
    assert not bad, "\n".join(bad)


def test_every_module_has_a_place():
    tops = {p.relative_to(PKG).parts[0].removesuffix(".py") for p in PKG.rglob("*.py")}
    missing = tops - set(ORDER) - {"__init__", "__main__", "_entry"}
    assert not missing, f"add these to ORDER where the data flow puts them: {sorted(missing)}"
