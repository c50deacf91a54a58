"""The one exception type users see: bad input, reported in a single line."""

from __future__ import annotations


class InputError(Exception):
    """Bad input: names the file, the field and the offending value.

    The CLI prints ``str(err)`` on one line and exits with code 2.
    """

    def __init__(self, source: str, field: str, message: str) -> None:
        self.source = source
        self.field = field
        self.message = message
        where = f"{source}: " if source else ""
        at = f"field '{field}': " if field else ""
        super().__init__(f"{where}{at}{message}")


class TimeLimit(Exception):
    """The time limit ran out while building something (belief graph, encoding)."""

    def __init__(self, phase: str) -> None:
        self.phase = phase
        super().__init__(f"time limit reached during {phase}")
