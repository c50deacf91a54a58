"""The README's Python example runs as written."""

import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_python_example_runs(capsys, monkeypatch):
    monkeypatch.chdir(README.parent)
    (code,) = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "True {pL,pR}" in out


def test_the_layout_table_is_the_generated_one():
    """CONTRIBUTING.md's layout table is what scripts/layout.py prints from the package."""
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    table = subprocess.run(
        [sys.executable, str(root / "scripts" / "layout.py")],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    readme = (root / "CONTRIBUTING.md").read_text()
    held = readme.split("<!-- layout -->\n")[1].split("<!-- /layout -->")[0]
    assert held == table, "run: python scripts/layout.py --write"


def test_the_readme_is_the_users_part():
    """Issue 48: the README is what a user reads (about 150 lines at most); the layout
    and the tests are in CONTRIBUTING.md."""
    text = README.read_text()
    assert len(text.splitlines()) <= 160
    assert "<!-- layout -->" not in text and "CONTRIBUTING.md" in text
