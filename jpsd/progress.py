"""Progress for long runs: a tqdm bar on a terminal, a log line every few seconds otherwise.

Always on stderr, so stdout stays the answer. Nothing at all is written for
a run that ends within the first couple of seconds, and ``--quiet`` turns it
off.
"""

from __future__ import annotations

import sys
import time
from typing import Any


class Progress:
    """``phase(name)`` when a stage starts, ``found(n)`` as answers arrive, ``close()``."""

    #: seconds between log lines when stderr is not a terminal
    EVERY = 5.0
    #: nothing is shown before this many seconds
    QUIET_START = 2.0

    def __init__(self, what: str, enabled: bool = True, stream: Any = None) -> None:
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.what = what
        self.tty = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.monotonic()
        self.last = self.t0
        self.stage = "starting"
        self.n = 0
        self.bar = None

    def _show(self) -> None:
        now = time.monotonic()
        if not self.enabled or now - self.t0 < self.QUIET_START:
            return
        if self.tty:
            if self.bar is None:
                from tqdm import tqdm

                self.bar = tqdm(
                    total=None, unit=f" {self.what}", file=self.stream, desc="jpsd", leave=False
                )
            self.bar.set_postfix_str(self.stage, refresh=False)
            self.bar.n = self.n
            self.bar.refresh()
        elif now - self.last >= self.EVERY:
            self.last = now
            self.stream.write(
                f"jpsd: {self.n} {self.what} after {now - self.t0:.0f} s ({self.stage})\n"
            )
            self.stream.flush()

    def phase(self, name: str) -> None:
        self.stage = name
        self._show()

    def found(self, n: int) -> None:
        self.n = n
        self._show()

    def tick(self) -> None:
        self._show()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
