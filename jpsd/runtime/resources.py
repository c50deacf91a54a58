"""The files that ship with jpsd: example worlds, constraint encodings, JSON Schemas.

There is one copy of each, in the repository's top-level ``instances/``, ``encodings/``
and ``docs/*.schema.json``. A wheel carries them as ``jpsd/_data/`` (``setup.py`` copies
them at build time); a checkout or an editable install reads them where they are.

An *example name* is a path under ``instances/`` without its suffix
(``motivating/harmful``), or under ``encodings/`` with the prefix
(``encodings/never_share``). ``example:NAME`` names one wherever a file is accepted.

>>> "motivating/harmful" in names()
True
>>> resolve("example:motivating/harmful").name
'harmful.json'
>>> resolve("my/world.json")
'my/world.json'
"""

from __future__ import annotations

import shutil
from pathlib import Path

from ..errors import InputError

PREFIX = "example:"
_SUFFIXES = (".json", ".yaml", ".yml", ".map", ".txt", ".py", ".POMDP", ".nm", ".prism", ".drn")
SCHEMAS = {"world": "world.schema.json", "catalogue": "catalogue.schema.json"}


def root() -> Path:
    """The folder holding ``instances/``, ``encodings/`` and ``schemas/`` (or ``docs/``)."""
    here = Path(__file__).resolve().parent.parent  # jpsd/, above runtime/
    packaged = here / "_data"
    return packaged if packaged.is_dir() else here.parent


def _folders() -> dict[str, Path]:
    r = root()
    return {"": r / "instances", "encodings/": r / "encodings"}


def names() -> list[str]:
    """Every example name, sorted: worlds, maps and catalogues first, then encodings."""
    out = []
    for prefix, folder in _folders().items():
        for f in sorted(folder.rglob("*")):
            if f.is_file() and f.suffix in _SUFFIXES and not f.name.startswith("_"):
                out.append(prefix + f.relative_to(folder).with_suffix("").as_posix())
    return out


def path_of(name: str) -> Path:
    """The file of one example name; an unknown name lists what there is."""
    for prefix, folder in _folders().items():
        if prefix and not name.startswith(prefix):
            continue
        stem = folder / name[len(prefix) :]
        for suffix in ("", *_SUFFIXES):
            f = stem.with_name(stem.name + suffix) if suffix else stem
            if f.is_file():
                return f
    some = ", ".join(names()[:6])
    raise InputError(
        PREFIX + name, "", f"no such example (`jpsd examples` lists them; some: {some}, ...)"
    )


def resolve(path: str | Path) -> str | Path:
    """``example:NAME`` -> the packaged file; any other path is returned as it is."""
    text = str(path)
    return path_of(text[len(PREFIX) :]) if text.startswith(PREFIX) else path


def copy_to(dest: str | Path) -> list[Path]:
    """Write every example world and encoding under ``dest`` (worlds at the top,
    encodings in ``encodings/``); refuses to overwrite a file that differs."""
    dest = Path(dest)
    written = []
    for prefix, folder in _folders().items():
        for f in sorted(folder.rglob("*")):
            if not f.is_file() or "__pycache__" in f.parts:
                continue
            target = dest / prefix / f.relative_to(folder)
            if target.exists() and target.read_bytes() != f.read_bytes():
                raise InputError(str(target), "", "exists and differs; not overwritten")
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(f, target)
            written.append(target)
    return written


def schema_path(which: str = "world") -> Path:
    """The JSON Schema of a world file (``world``) or a parts catalogue (``catalogue``)."""
    r = root()
    for folder in (r / "schemas", r / "docs"):
        f = folder / SCHEMAS[which]
        if f.is_file():
            return f
    raise InputError(SCHEMAS[which], "", "the schema is missing from this installation")
