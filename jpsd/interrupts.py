"""Ctrl-C that reaches a solver deep inside C code, and never leaves half an answer.

Python runs its SIGINT handler only between bytecodes, so a long call into a
SAT or CP solver would ignore Ctrl-C until it returns — and the solvers'
own handlers turn it into errors or "time limit". Instead, :func:`install`
(main thread, once) points the signal module's wakeup fd at a pipe; the C
handler writes to it at once, and a watchdog thread stops whatever solver is
registered with :func:`solving`. The call then returns, and Python's handler
raises :class:`KeyboardInterrupt` in the main thread as usual.

:func:`deferred` holds Ctrl-C back across a critical section (imports of
compiled modules, which turn it into ``ImportError``) and re-raises it after.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Callable, Iterator

_stop: Callable[[], None] | None = None
_installed = False
_seen = threading.Event()


def install() -> bool:
    """Start the watchdog; False (and nothing done) outside the main thread."""
    global _installed
    if _installed:
        return True
    if threading.current_thread() is not threading.main_thread():
        return False
    r, w = os.pipe()
    os.set_blocking(w, False)
    try:
        signal.set_wakeup_fd(w, warn_on_full_buffer=False)
    except ValueError:
        os.close(r)
        os.close(w)
        return False

    def watch() -> None:
        while True:
            try:
                data = os.read(r, 64)
            except OSError:
                return
            if not data:
                return
            if signal.SIGINT in data:
                _seen.set()
                stop = _stop
                if stop is not None:
                    with contextlib.suppress(Exception):
                        stop()

    threading.Thread(target=watch, name="jpsd-sigint-watchdog", daemon=True).start()
    _installed = True
    return True


@contextlib.contextmanager
def solving(stop: Callable[[], None]) -> Iterator[None]:
    """While inside, Ctrl-C calls ``stop`` (e.g. ``solver.interrupt``) from the watchdog."""
    global _stop
    prev, _stop = _stop, stop
    try:
        yield
    finally:
        _stop = prev


def interrupted_since(mark: bool = False) -> bool:
    """Did a Ctrl-C arrive since the last call with ``mark=True``?"""
    seen = _seen.is_set()
    if mark:
        _seen.clear()
    return seen


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold Ctrl-C until the block ends, then raise it (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    hit: list[int] = []
    try:
        old = signal.signal(signal.SIGINT, lambda *_: hit.append(1))
    except ValueError:
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)
        if hit:
            raise KeyboardInterrupt
