"""A second core for the work on each answer that does not steer the search: a forked
child re-checks and renders answers while the parent searches on.

An enumeration's search (seeds, growth, blocking) must stay in one process, but what it
does with each answer once found (the solver-free re-check, the plan, the report text)
steers nothing. :class:`Offload` forks a child that does that part: the parent hands it
one payload per answer (bytes, in order) and reads back one text per payload, in the
same order. On the local engine's long lists that work was two fifths of the run: the
1,721-cover list comes in 0.62 of the time on two cores (docs/history.md, stop 62).

Invariants
----------
- Texts come back in the order their payloads went, each once; a payload whose work
  raised comes back as that error, raised in the parent (:class:`OffloadError`).
- The parent never blocks on a write: its writes are non-blocking and interleaved with
  reads under ``select``, so the child, which blocks only on writing its answers, can
  always make progress; the two cannot deadlock.
- The child is forked after the run is built (it shares its belief graph copy-on-write),
  ignores Ctrl-C (the parent's to handle), dies with the parent (Linux
  ``PR_SET_PDEATHSIG``), never writes to the parent's streams and never runs its exit
  handlers; no child outlives :meth:`Offload.close`.
"""

from __future__ import annotations

import os
import select
import signal
import struct
import sys
from collections import deque
from collections.abc import Callable

#: can this platform fork a worker safely? (Linux only: macOS forks a threaded process
#: badly where system frameworks are loaded, Windows cannot fork)
CAN_FORK = hasattr(os, "fork") and sys.platform.startswith("linux")
_HEAD = struct.Struct("<I")


class OffloadError(RuntimeError):
    """The child's work on one payload raised: its message, as the child saw it."""


def prctl():
    """Linux's prctl, looked up in the parent: a child forked from a threaded process
    should import nothing (None where there is none)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        import ctypes

        return ctypes.CDLL(None).prctl
    except (OSError, AttributeError):
        return None


class Offload:
    """One forked child doing ``work(payload) -> text`` for the parent, in order."""

    def __init__(self, work: Callable[[bytes], str], in_flight: int = 32) -> None:
        from_parent, to_child = os.pipe()
        from_child, to_parent = os.pipe()
        pr = prctl()
        pid = os.fork()
        if pid == 0:  # the child: serve, and leave without cleanup
            os.close(to_child)
            os.close(from_child)
            _serve(work, from_parent, to_parent, pr)
        os.close(from_parent)
        os.close(to_parent)
        os.set_blocking(to_child, False)
        self.pid: int | None = pid
        self._w, self._r = to_child, from_child
        self._out = bytearray()  # framed payloads not written yet
        self._in = bytearray()  # bytes read, not yet whole frames
        self.waiting = 0  # payloads handed over whose texts have not come back
        #: texts come back here, in order, until :meth:`flush` writes them
        self.done: deque[str] = deque()
        self.in_flight = in_flight

    def submit(self, payload: bytes) -> None:
        """Hand one payload over; its text comes later, in :attr:`done`. Past
        ``in_flight`` payloads waiting, this waits for one text (the child keeps up)."""
        self._out += _HEAD.pack(len(payload)) + payload
        self.waiting += 1
        self._pump(1 if self.waiting > self.in_flight else 0)

    def flush(self, write: Callable[[str], None]) -> None:
        """Write the texts that are back, in order. A text leaves :attr:`done` before its
        write, so one that raises (a deferred Ctrl-C, after the text is out) loses none;
        a caller holds Ctrl-C around this as around :meth:`_pump`."""
        while self.done:
            write(self.done.popleft())

    def drain(self) -> None:
        """Wait until every text is back (in :attr:`done`)."""
        self._pump(self.waiting)

    def finish(self, write: Callable[[str], None]) -> None:
        """Wait for every text, write each, and end the child."""
        try:
            self.drain()
            self.flush(write)
        finally:
            self.close()

    def close(self) -> None:
        """End the child now (what it was doing is dropped)."""
        if self.pid is None:
            return
        pid, self.pid = self.pid, None
        for fd in (self._w, self._r):
            try:
                os.close(fd)
            except OSError:
                pass
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.waitpid(pid, 0)

    def _pump(self, wait: int) -> None:
        """Write what is pending and read what is back, until nothing is left to write
        and ``wait`` more texts came back (0: take only what is there). A caller that
        turns Ctrl-C into KeyboardInterrupt holds it around this (the CLI's output
        guard does): raised between a write and its bookkeeping, bytes would go twice."""
        got = len(self.done)
        while True:
            if not self._out and len(self.done) - got >= wait:
                if select.select([self._r], [], [], 0)[0]:
                    self._read()
                return
            r, w, _ = select.select([self._r], [self._w] if self._out else [], [])
            if w:
                try:
                    del self._out[: os.write(self._w, self._out)]
                except BlockingIOError:
                    pass
            if r:
                self._read()

    def _read(self) -> None:
        chunk = os.read(self._r, 1 << 20)
        if not chunk:
            self.close()
            raise OffloadError("the worker process ended unexpectedly")
        buf = self._in
        buf += chunk
        while len(buf) >= 4:
            (n,) = _HEAD.unpack_from(buf)
            if len(buf) < 4 + n:
                break
            frame = bytes(buf[4 : 4 + n])
            del buf[: 4 + n]
            self.waiting -= 1
            text = frame[1:].decode("utf-8")
            if frame[:1] != b"T":
                self.close()
                raise OffloadError(text)
            self.done.append(text)


def _serve(work: Callable[[bytes], str], r: int, w: int, pr) -> None:
    """The child's loop: never returns, never runs the parent's handlers or atexit."""
    code = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
        if pr is not None:
            pr(1, signal.SIGKILL)  # PR_SET_PDEATHSIG: die with the parent
        with os.fdopen(r, "rb") as inp:
            while True:
                head = inp.read(4)
                if len(head) < 4:
                    break  # the parent is done
                payload = inp.read(_HEAD.unpack(head)[0])
                try:
                    data = b"T" + work(payload).encode("utf-8", "backslashreplace")
                except BaseException as e:  # noqa: BLE001 - every error goes to the parent
                    data = b"E" + f"{type(e).__name__}: {e}".encode("utf-8", "backslashreplace")
                view = memoryview(_HEAD.pack(len(data)) + data)
                while view:
                    view = view[os.write(w, view) :]
        code = 0
    finally:
        os._exit(code)
