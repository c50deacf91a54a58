"""The one exception type users see: bad input, reported in a single line."""

from __future__ import annotations


def quote(value: object, most: int = 80) -> str:
    """``repr(value)``, cut to ``most`` characters: a message never echoes a huge value."""
    try:
        r = repr(value)
    except Exception:  # noqa: BLE001 - a repr that fails must not hide the real error
        r = f"<{type(value).__name__}>"
    return r if len(r) <= most else r[: most - 3] + "..."


class InputError(Exception):
    """Bad input: names the file, the field and the offending value.

    The CLI prints ``str(err)`` on one line and exits with code 2.
    """

    def __init__(self, source: str, field: str, message: str) -> None:
        self.source = source
        self.field = field
        self.message = message
        where = f"{source}: " if source else ""
        at = f"field '{field[:80]}': " if field else ""
        text = f"{where}{at}{message}".replace("\n", " ")
        # one line a person reads: at most 280 characters (the CLI's line stays under
        # 300), whatever the input
        super().__init__(text if len(text) <= 280 else text[:277] + "...")


class TimeLimit(Exception):
    """The time limit ran out while building something (belief graph, encoding)."""

    #: what ``stopped_by`` says
    reason = "time limit"

    def __init__(self, phase: str) -> None:
        self.phase = phase
        super().__init__(f"time limit reached during {phase}")


class MemoryLimit(TimeLimit):
    """A size or memory bound was reached: every loop stops as it does on its time limit,
    keeping what it found, but says ``stopped_by: "memory"``."""

    reason = "memory"

    def __init__(self, phase: str) -> None:
        Exception.__init__(self, f"the memory bound was reached during {phase}")
        self.phase = phase


class Undecided(MemoryLimit):
    """One sensor's check passed ``--max-beliefs`` before its plan search decided it.

    Never a "fails": the caller treats that sensor as unknown (the partition
    search does not block on it and counts it in ``stats``)."""

    reason = "belief bound"

    def __init__(self, phase: str) -> None:
        Exception.__init__(self, phase)
        self.phase = phase
