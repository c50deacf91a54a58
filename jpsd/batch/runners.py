"""Who runs the tasks: local child processes, or a Dask cluster.

Both runners take :class:`~jpsd.batch.task.Task` objects and hand back
``(task, result, files)``; neither writes a file. Each world runs through
:func:`~jpsd.batch.child.run_isolated` (a warm child process, hard time
limit), on this machine or on a Dask worker, so the result is the same.

A runner has a small interface, read by the loop in :mod:`jpsd.batch`:
``capacity()`` tasks may be in flight, ``submit(task)``, ``wait(timeout)``
for the ones done since, ``running()`` for the progress line, ``stop()`` on
Ctrl-C (abandon everything in flight, quickly) and ``close()``.

Dask is imported only inside :class:`DaskRunner`: without the ``dask`` extra
everything else works and ``--scheduler`` says what to install.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import os
import threading
import time
import uuid
from typing import Any

from ..errors import InputError
from .child import close_children, run_isolated
from .task import Files, Result, Task, failure

Done = list[tuple[Task, Result, Files]]

#: seconds to reach a scheduler, and then to see a first worker there
CONNECT_TIMEOUT = 10.0
#: a world file larger than this is scattered to a worker rather than sent in the task
SCATTER_BYTES = 1 << 20
#: how often a world's task asks whether the batch was stopped
STOP_POLL = 1.0


class BatchStopped(Exception):
    """The runner cannot go on (its Dask scheduler is gone); what finished is kept.

    ``results`` holds every result recorded when the batch stopped.
    """

    results: list[dict[str, Any]] = []  # noqa: RUF012 - set per instance by the batch loop


class ProcessRunner:
    """At most ``workers`` child processes at a time, on this machine."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.description = f"{workers} local {'process' if workers == 1 else 'processes'}"
        self.pool = cf.ThreadPoolExecutor(workers, thread_name_prefix="jpsd-world")
        self.futures: dict[cf.Future, Task] = {}
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._busy = 0

    def capacity(self) -> int:
        return 2 * self.workers  # a short queue: a finished child is replaced at once

    def inflight(self) -> int:
        return len(self.futures)

    def running(self) -> int:
        return self._busy

    def _one(self, task: Task) -> tuple[Result, Files] | None:
        with self._lock:
            self._busy += 1
        try:
            return run_isolated(task, stop=self._stop.is_set)
        finally:
            with self._lock:
                self._busy -= 1

    def submit(self, task: Task) -> None:
        self.futures[self.pool.submit(self._one, task)] = task

    def wait(self, timeout: float) -> Done:
        done, _ = cf.wait(self.futures, timeout=timeout, return_when=cf.FIRST_COMPLETED)
        out: Done = []
        for f in done:
            task = self.futures.pop(f)
            try:
                got = f.result()
            except Exception as err:  # noqa: BLE001 - e.g. no temp dir: this world only
                got = failure(task, "crash", f"{type(err).__name__}: {err}"), {}
            if got is not None:
                out.append((task, *got))
        return out

    def stop(self) -> None:
        self._stop.set()
        self.close()

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)
        close_children()


def parse_scheduler(value: str) -> tuple[str | None, int | None]:
    """``local`` / ``local:N`` -> (None, N); anything else is a scheduler address."""
    if value == "local" or value.startswith("local:"):
        n_text = value.partition(":")[2]
        if not n_text:
            return None, os.cpu_count() or 1
        try:
            n = int(n_text)
        except ValueError:
            n = 0
        if n < 1:
            raise InputError("", "--scheduler", f"local:N needs N >= 1 workers, got {n_text!r}")
        return None, n
    if not value.strip():
        raise InputError("", "--scheduler", "is empty: give local[:N] or a scheduler address")
    return value, None


def _worker_version() -> str:
    from .. import __version__

    return __version__


def _allowed_failures(dask_scheduler: Any) -> int:
    return int(dask_scheduler.allowed_failures)


def _stop_checker(name: str):
    """``stop()`` for a task: has the client set the batch's stop event?"""
    state = {"next": time.monotonic() + STOP_POLL, "event": None}

    def stop() -> bool:
        now = time.monotonic()
        if now < state["next"]:
            return False
        state["next"] = now + STOP_POLL
        try:
            if state["event"] is None:
                from distributed import Event

                state["event"] = Event(name)
            return bool(state["event"].is_set())
        except Exception:  # noqa: BLE001 - the scheduler is gone: the hard limit still holds
            return False

    return stop


def dask_task(task: Task, stop_name: str) -> tuple[Result, Files] | None:
    """What a Dask worker runs for one world (imported there by reference)."""
    return run_isolated(task, stop=_stop_checker(stop_name))


class DaskRunner:
    """Tasks on a ``dask.distributed`` cluster: a scheduler address, or a
    :class:`~distributed.LocalCluster` of ``n_workers`` started here.

    A worker that dies is replaced by Dask and its task rerun elsewhere; after
    the scheduler's ``allowed-failures`` retries the world is recorded as
    failed. For a LocalCluster jpsd sets that bound (``--retries``); a remote
    scheduler keeps its own, which the summary names.
    """

    def __init__(
        self, address: str | None, n_workers: int | None = None, retries: int | None = None
    ) -> None:
        try:
            import dask
            import distributed
        except ImportError:
            raise InputError(
                "",
                "--scheduler",
                "needs Dask: pip install 'jpsd[dask]' (or pip install 'dask[distributed]')",
            ) from None
        self._distributed = distributed
        self.cluster = None
        # Dask logs a lost connection or a closed comm as tracebacks; the batch says
        # what happened in its own words (a failed world, STOPPED), so quiet them
        self._levels: dict[str, int] = {}
        self._quiet_logs()
        try:
            if address is None:
                bound = 3 if retries is None else retries
                with dask.config.set({"distributed.scheduler.allowed-failures": bound}):
                    self.cluster = distributed.LocalCluster(
                        n_workers=n_workers,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=":0",  # a free port: two clusters never clash
                        silence_logs=logging.ERROR,
                        preload=["jpsd.batch.worker_setup"],
                    )
                self.client = distributed.Client(self.cluster, timeout=CONNECT_TIMEOUT)
            else:
                self.client = distributed.Client(address, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as err:
            self.close()
            where = address or "a local cluster"
            raise InputError("", "--scheduler", f"cannot reach {where}: {err}") from None
        self._quiet_logs()  # again: LocalCluster's silence_logs set its own levels
        try:
            self.client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
        except TimeoutError:
            self.close()
            raise InputError(
                "",
                "--scheduler",
                f"no worker joined {address or 'the local cluster'} in {CONNECT_TIMEOUT:g} s",
            ) from None
        self._check_versions()
        self.retries = self.client.run_on_scheduler(_allowed_failures)
        nthreads = self.nthreads = sum(self.client.nthreads().values())
        where = "a local cluster" if address is None else f"the cluster at {address}"
        self.where = "the local cluster" if address is None else address
        self.lost = False
        self.description = (
            f"Dask, {where} ({nthreads} worker {'thread' if nthreads == 1 else 'threads'}, "
            f"a world retried {self.retries} times when its worker dies)"
        )
        self.futures: dict[Any, Task] = {}
        self.stop_name = f"jpsd-stop-{uuid.uuid4().hex}"
        self._capacity_at = 0.0
        self._capacity = 2

    def _quiet_logs(self) -> None:
        """Silence every ``distributed`` logger (Dask gives some their own level)."""
        names = [n for n in logging.root.manager.loggerDict if n.split(".")[0] == "distributed"]
        for name in ["distributed", *names]:
            log = logging.getLogger(name)
            self._levels.setdefault(name, log.level)
            log.setLevel(logging.CRITICAL + 1)

    def _check_versions(self) -> None:
        from .. import __version__

        try:
            seen = self.client.run(_worker_version)
        except Exception as err:  # noqa: BLE001 - e.g. jpsd not installed on the workers
            self.close()
            raise InputError(
                "", "--scheduler", f"the workers cannot run jpsd: {type(err).__name__}: {err}"
            ) from None
        other = {w: v for w, v in seen.items() if v != __version__}
        if other:
            w, v = next(iter(other.items()))
            self.close()
            raise InputError(
                "", "--scheduler", f"worker {w} runs jpsd {v}, this client {__version__}"
            )

    def capacity(self) -> int:
        # enough queued to keep every thread busy, not the whole batch on the scheduler
        now = time.monotonic()
        if now - self._capacity_at > 5.0:
            self._capacity_at = now
            self.nthreads = sum(self.client.nthreads().values())
            self._capacity = max(2, 2 * self.nthreads)
        return self._capacity

    def inflight(self) -> int:
        return len(self.futures)

    def running(self) -> int:
        try:
            busy = {k for keys in self.client.processing().values() for k in keys}
        except Exception:  # noqa: BLE001 - progress only
            return 0
        # processing includes tasks queued on a worker behind the one it runs
        return min(self.nthreads, sum(1 for f in self.futures if f.key in busy))

    def submit(self, task: Task) -> None:
        arg: Any = task
        if len(task.data) > SCATTER_BYTES:  # a big world goes to a worker, not into the graph
            arg = self.client.scatter(task, hash=False)
        f = self.client.submit(
            dask_task,
            arg,
            self.stop_name,
            key=f"jpsd-world-{task.key[:16]}-{uuid.uuid4().hex[:8]}",
            pure=False,
        )
        self.futures[f] = task

    def wait(self, timeout: float) -> Done:
        if not self.futures:
            return []
        try:
            self._distributed.wait(
                list(self.futures), timeout=timeout, return_when="FIRST_COMPLETED"
            )
        except TimeoutError:
            return []
        except cf.CancelledError:
            raise self._lost() from None
        out: Done = []
        for f in [f for f in self.futures if f.done()]:
            if f.cancelled():  # not by us: the client lost its scheduler
                raise self._lost()
            task = self.futures.pop(f)
            if f.status == "finished":
                got = f.result()
                if got is not None:
                    out.append((task, *got))
                continue
            err = f.exception()
            if isinstance(err, self._distributed.KilledWorker):
                res = failure(
                    task,
                    "failed",
                    f"its Dask worker died {self.retries + 1} times while running it",
                )
            else:
                res = failure(task, "failed", f"{type(err).__name__}: {err}"[:280])
            out.append((task, res, {}))
        return out

    def _lost(self) -> BatchStopped:
        self.lost = True
        return BatchStopped(f"lost the connection to the Dask scheduler ({self.where})")

    def stop(self) -> None:
        if self.lost:  # nobody to tell: just let go
            self.futures.clear()
            self.close()
            return
        try:
            self._distributed.Event(self.stop_name, client=self.client).set()
            self.client.cancel(list(self.futures))
        except Exception:  # noqa: BLE001 - stopping anyway
            pass
        self.futures.clear()
        self.close()

    def close(self) -> None:
        client = getattr(self, "client", None)
        if client is not None:
            try:
                client.close(timeout=5)
            except Exception:  # noqa: BLE001 - a lost scheduler: nothing left to close
                pass
        if self.cluster is not None:
            self.cluster.close()
            self.cluster = None
        for name, level in self._levels.items():
            logging.getLogger(name).setLevel(level)
        self._levels.clear()


def make_runner(
    scheduler: str | None, workers: int | None, retries: int | None
) -> ProcessRunner | DaskRunner:
    """The runner the CLI options ask for; options one cannot honour are refused."""
    if scheduler is None:
        if retries is not None:
            raise InputError(
                "", "--retries", "is for a Dask runner (a dead worker's world is retried)"
            )
        return ProcessRunner(workers or os.cpu_count() or 1)
    if workers is not None:
        raise InputError(
            "", "--workers", "is for the local process runner; with --scheduler use local:N"
        )
    address, n = parse_scheduler(scheduler)
    if address is not None and retries is not None:
        raise InputError(
            "",
            "--retries",
            f"the scheduler at {address} keeps its own bound "
            "(its distributed.scheduler.allowed-failures); jpsd cannot set it",
        )
    return DaskRunner(address, n, retries)
