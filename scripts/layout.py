"""Print CONTRIBUTING.md's layout section from the package itself: each stage of
``tests/test_layers.py``'s ORDER with the first line of its docstring.

``python scripts/layout.py`` prints it, ``--write`` puts it into CONTRIBUTING.md;
``tests/test_readme.py`` checks that CONTRIBUTING.md holds exactly this, so the table
cannot drift from the code.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from test_layers import ORDER  # noqa: E402


def first_line(path: Path) -> str:
    doc = ast.get_docstring(ast.parse(path.read_text())) or ""
    return doc.split("\n\n")[0].replace("\n", " ").strip()


def layout() -> str:
    rows = ["| stage (imports only those above it) | what it holds | modules |", "|---|---|---|"]
    for name in ORDER:
        pkg = ROOT / "jpsd" / name
        path = pkg / "__init__.py" if pkg.is_dir() else pkg.with_suffix(".py")
        where = f"`jpsd/{name}/`" if pkg.is_dir() else f"`jpsd/{name}.py`"
        mods = (
            sorted(
                str(p.relative_to(pkg).with_suffix("")).replace("/", ".")
                for p in pkg.rglob("*.py")
                if p.name != "__init__.py"
            )
            if pkg.is_dir()
            else []
        )
        rows.append(f"| {where} | {first_line(path)} | {', '.join(mods)} |")
    return "\n".join(rows) + "\n"


def write_readme() -> None:
    readme = ROOT / "CONTRIBUTING.md"
    head, rest = readme.read_text().split("<!-- layout -->\n")
    tail = rest.split("<!-- /layout -->")[1]
    readme.write_text(f"{head}<!-- layout -->\n{layout()}<!-- /layout -->{tail}")


if __name__ == "__main__":
    if sys.argv[1:] == ["--write"]:
        write_readme()
    else:
        sys.stdout.write(layout())
