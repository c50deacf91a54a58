"""The interface every backend implements."""

from __future__ import annotations

import enum
from abc import ABC, abstractmethod
from collections.abc import Sequence


class Status(enum.Enum):
    SAT = "sat"
    UNSAT = "unsat"
    UNKNOWN = "unknown"  # time limit or interrupt: no answer either way


class Backend(ABC):
    """Load an :class:`~jpsd.encoding.Encoding` once, then solve repeatedly.

    ``solve`` returns the status and, when SAT, the set of *true cover
    variables* — the only part of a model the enumeration loop looks at.
    """

    name: str = "?"
    calls: int = 0

    @abstractmethod
    def add_clause(self, lits: Sequence[int]) -> None: ...

    @abstractmethod
    def solve(
        self, assumptions: Sequence[int] = (), time_limit: float | None = None
    ) -> tuple[Status, set[int]]: ...

    def close(self) -> None:  # noqa: B027 - optional hook
        pass
