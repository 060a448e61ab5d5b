"""Exact (sympy) results in worker processes: one pool and one cache for every session.

The serving process never runs sympy for a student: a session asks :func:`request` for the
exact forms of its data's key (:func:`scenes.state.exact_key`) and gets them at once from the
cache, or later through its ``deliver`` callback, as strings laid out by a worker
(:mod:`scenes.exact_worker`). Three kinds of job share the pool, told apart by their key's
first entry: the exact forms of the results (:data:`~scenes.state.ExactKey`), the exact
derivation step by step (:func:`scenes.state.derivation_key`, for "Show the steps"), and an
exercise's answers, worked solutions and given data typeset (:func:`scenes.state.
typeset_key`). One :class:`ExactPool` serves every session of the process:

* **cached** by key (least recently used dropped first), so thirty students opening the same
  preset cost one computation, and every preset is computed once at start
  (:meth:`ExactPool.prefetch`, low priority);
* **de-duplicated in flight**: a key being computed gains subscribers, not a second job;
* **latest wins**: each owner (a session) has at most one request; a newer one cancels the
  older — a queued job nobody wants any more is dropped, a running one is abandoned (its
  worker replaced) when a student's job is waiting for a worker;
* **student first**: background jobs (presets) run only on a free worker and give their
  worker up to a student's job;
* **time-limited**: a job whose worker used more than :data:`TIME_LIMIT` seconds of CPU on it
  (or ran :data:`WALL_FACTOR` times that in wall time) is abandoned (the worker killed and
  replaced) and delivered as ``timed_out`` — the decimals stay on screen. CPU time, so that a
  busy machine, where a low-priority worker waits for the CPU, does not give up on (and cache
  as timed out) data an idle one shows exactly;
* **quiet shutdown** (:meth:`ExactPool.shutdown`): queued work is dropped, the workers are
  terminated, requests after that are ignored.

Workers are ``forkserver`` processes (the server has threads: no plain ``fork``), started in
the background so the app starts at once, at low CPU priority (nice 10), ignoring Ctrl+C (the server
stops them). Deliveries run on one thread of their own, never under the pool's lock.

Environment: ``K8_EXACT_WORKERS`` (number of workers, default: cores − 1, at least 1),
``K8_EXACT_TIME_LIMIT`` (seconds, default :data:`TIME_LIMIT`).
"""

from __future__ import annotations

import atexit
import importlib
import itertools
import logging
import multiprocessing
import os
import queue
import signal
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import Any

from scenes.state import ExactResult, failed_result
from scenes.workers import usable_cores

__all__ = ["BACKGROUND", "STUDENT", "TIME_LIMIT", "WALL_FACTOR", "ExactPool", "cancel",
           "default_pool", "default_workers", "prefetch", "request", "shutdown"]

log = logging.getLogger(__name__)

STUDENT, BACKGROUND = 0, 1
"""Job priorities: a student's edit, a preset computed ahead."""
TIME_LIMIT = 8.0
"""CPU seconds after which a job is abandoned and its worker replaced (the worker's own step
budgets, :data:`scenes.exact_worker.STEP_BUDGET`, normally end a job well before)."""
WALL_FACTOR = 8.0
"""A job is abandoned after this many :data:`TIME_LIMIT` of wall time, whatever its CPU."""
POLL = 0.25
"""Seconds between looks at a running job's CPU time."""
_TICK = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
CACHE_SIZE = 2048
"""Exact results kept (distinct keys)."""
WORK = "scenes.exact_worker:compute_forms"
"""What a worker runs on a key (``module:function``, imported in the worker only)."""
NICE = 10
"""Workers' CPU priority below the server's (the server's latency matters more)."""

JobKey = Hashable
"""A job's key: :data:`~scenes.state.ExactKey`, :data:`~scenes.state.DerivationKey` or
:data:`~scenes.state.TypesetKey` (its first entry says which; the worker dispatches on it)."""
Deliver = Callable[[Any], None]


def default_workers() -> int:
    """``$K8_EXACT_WORKERS``, else the usable cores minus one (one left for the server),
    at least 1."""
    env = os.environ.get("K8_EXACT_WORKERS", "").strip()
    if env:
        return max(1, int(env))
    return max(1, usable_cores() - 1)


# ----------------------------------------------------------------------------- worker side


class _PipeClosed(BaseException):
    """The pool's end of the pipe is gone (the server stopped or was killed) while a job sent
    its partial result: the worker ends quietly. A BaseException, so that the job's own
    ``except Exception`` (which logs a failure) lets it through."""


def _send_partial(conn: Connection, run: int) -> Callable[[Any], None]:
    def send(forms: Any) -> None:
        try:
            conn.send(("partial", run, forms))
        except (BrokenPipeError, OSError) as exc:
            raise _PipeClosed from exc

    return send


def _worker_main(conn: Connection, work: str, budget: float | None, nice: int) -> None:
    """A worker process: run ``work`` on each key received, send back the forms (and the
    partial forms it reports on the way), until the pipe closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl+C: the server stops us
    try:
        os.nice(nice)
    except OSError:
        pass
    module_name, _, name = work.partition(":")
    module = importlib.import_module(module_name)
    fn = getattr(module, name)
    if budget is None:
        budget = getattr(module, "STEP_BUDGET", None)
    try:
        conn.send(("ready", None, None))
    except (BrokenPipeError, OSError):
        return  # the pool shut down while this worker was starting
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        run, key = message
        try:
            result = fn(key, budget, _send_partial(conn, run))
        except _PipeClosed:
            return
        except Exception:  # noqa: BLE001 - never let one key kill the worker
            logging.getLogger(__name__).exception("exact job failed: %r", key)
            result = failed_result(key)
        try:
            conn.send(("done", run, result))
        except (BrokenPipeError, OSError):
            return


# ----------------------------------------------------------------------------- server side


def _project_on_pythonpath() -> None:
    """Let the forkserver import the project wherever the app was started from: Python
    3.11's forkserver does not take the parent's ``sys.path`` (its children do), so its
    preload of :data:`WORK` would fail silently and every new worker would import sympy
    itself (a second per worker)."""
    root = str(Path(__file__).resolve().parent.parent)
    paths = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if root not in paths:
        os.environ["PYTHONPATH"] = os.pathsep.join([root, *paths])


@dataclass(eq=False)
class _Job:
    key: JobKey
    priority: int
    seq: int
    subscribers: dict[Hashable, Deliver] = field(default_factory=dict)
    worker: _Worker | None = None
    started: float = 0.0
    cpu_started: float = 0.0
    run: int = -1
    """Which run of the job a worker's answer belongs to."""


@dataclass(eq=False)
class _Worker:
    process: Any  # multiprocessing.process.BaseProcess
    conn: Connection
    ready: bool = False
    job: _Job | None = None


class ExactPool:
    """Worker processes, a cache and a queue of exact jobs (see the module docstring).

    ``work``: ``"module:function"`` called in the workers as ``function(key, budget,
    partial)``; ``step_budget``: its per-step budget in CPU seconds (None: the module's
    ``STEP_BUDGET``, :data:`scenes.exact_worker.STEP_BUDGET` by default).
    """

    def __init__(self, workers: int | None = None, *, time_limit: float | None = None,
                 work: str = WORK, step_budget: float | None = None,
                 cache_size: int = CACHE_SIZE, context: str = "forkserver") -> None:
        self.workers_wanted = default_workers() if workers is None else max(1, int(workers))
        env_limit = os.environ.get("K8_EXACT_TIME_LIMIT", "").strip()
        self.time_limit = float(time_limit if time_limit is not None else
                                (env_limit or TIME_LIMIT))
        self.work = work
        self.step_budget = step_budget
        self.cache_size = cache_size
        self._ctx: Any = multiprocessing.get_context(context)
        if context == "forkserver":
            _project_on_pythonpath()
            self._ctx.set_forkserver_preload([work.partition(":")[0]])
        self._lock = threading.Lock()
        self._cache: OrderedDict[JobKey, ExactResult] = OrderedDict()
        self._jobs: dict[JobKey, _Job] = {}
        self._queue: list[_Job] = []
        self._owners: dict[Hashable, JobKey] = {}
        self._workers: list[_Worker] = []
        self._seq = itertools.count()
        self._wake_r, self._wake_w = self._ctx.Pipe(duplex=False)
        self._deliveries: queue.SimpleQueue[tuple[Deliver, ExactResult] | None] = \
            queue.SimpleQueue()
        self._started = False
        self._stopping = False
        self._threads: list[threading.Thread] = []
        self.stats = {"computed": 0, "timed_out": 0, "abandoned": 0, "replaced": 0,
                      "cache_hits": 0, "joined": 0}
        """Counts: jobs finished by a worker, over the time limit, abandoned for newer
        input, workers replaced, requests answered from the cache or by a job in flight."""

    # ---- lifecycle ------------------------------------------------------------------------

    def start(self) -> ExactPool:
        """Start the dispatcher (which starts the workers in the background) and the
        delivery thread; returns at once. Idempotent."""
        with self._lock:
            if self._started or self._stopping:
                return self
            self._started = True
        for target, name in ((self._dispatch, "exact-dispatch"),
                             (self._deliver_loop, "exact-deliver")):
            thread = threading.Thread(target=target, name=name, daemon=True)
            thread.start()
            self._threads.append(thread)
        return self

    def shutdown(self, timeout: float = 5.0) -> None:
        """Drop queued work, terminate the workers, stop the threads; quiet and idempotent.
        Requests made afterwards are ignored."""
        with self._lock:
            if self._stopping:
                return
            self._stopping = True
            self._queue.clear()
            self._jobs.clear()
            self._owners.clear()
        self._wake()
        self._deliveries.put(None)
        deadline = time.monotonic() + timeout
        for thread in self._threads:
            thread.join(max(0.0, deadline - time.monotonic()))
        if not self._started:
            self._wake_r.close()
            self._wake_w.close()

    @property
    def alive_workers(self) -> int:
        with self._lock:
            return sum(1 for w in self._workers if w.ready and w.process.is_alive())

    def wait_ready(self, timeout: float = 30.0) -> bool:
        """Block until every worker has started (for tests and benchmarks)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.alive_workers >= self.workers_wanted:
                return True
            time.sleep(0.02)
        return False

    # ---- requests -------------------------------------------------------------------------

    def lookup(self, key: JobKey) -> ExactResult | None:
        """The cached exact forms of ``key``, if computed."""
        with self._lock:
            forms = self._cache.get(key)
            if forms is not None:
                self._cache.move_to_end(key)
            return forms

    def request(self, key: JobKey, deliver: Deliver, *, owner: Hashable | None = None,
                priority: int = STUDENT) -> ExactResult | None:
        """The exact forms of ``key``: returned at once when cached (``deliver`` is then
        not called), else None and ``deliver(forms)`` is called later on the pool's delivery
        thread — with ω and ω̇ first (``forms.complete`` False), then the rest. ``owner``'s
        previous request is cancelled (latest wins)."""
        owner = object() if owner is None else owner
        with self._lock:
            if self._stopping:
                return None
            self._unsubscribe(owner)
            forms = self._cache.get(key)
            if forms is not None:
                self._cache.move_to_end(key)
                self.stats["cache_hits"] += 1
                return forms
            job = self._jobs.get(key)
            if job is None:
                job = _Job(key, priority, next(self._seq))
                self._jobs[key] = job
                self._queue.append(job)
            else:
                self.stats["joined"] += 1
                if priority < job.priority:
                    job.priority = priority
            job.subscribers[owner] = deliver
            self._owners[owner] = key
            start = not self._started
        if start:
            self.start()
        self._wake()
        return None

    def cancel(self, owner: Hashable) -> None:
        """Forget ``owner``'s request (its session closed, or its data are no longer exact)."""
        with self._lock:
            self._unsubscribe(owner)
        self._wake()

    def prefetch(self, keys: Iterable[JobKey | None]) -> None:
        """Compute ``keys`` in the background (presets at start): only on free workers,
        giving way to every student's job."""
        with self._lock:
            if self._stopping:
                return
            for key in keys:
                if key is None or key in self._cache or key in self._jobs:
                    continue
                job = _Job(key, BACKGROUND, next(self._seq))
                self._jobs[key] = job
                self._queue.append(job)
            start = not self._started
        if start:
            self.start()
        self._wake()

    def _unsubscribe(self, owner: Hashable) -> None:
        """(lock held) Drop ``owner``'s subscription; a queued student job nobody wants is
        dropped (a running one is abandoned by the dispatcher if a worker is needed)."""
        key = self._owners.pop(owner, None)
        if key is None:
            return
        job = self._jobs.get(key)
        if job is None:
            return
        job.subscribers.pop(owner, None)
        if not job.subscribers and job.worker is None and job.priority == STUDENT:
            self._queue.remove(job)
            del self._jobs[key]

    # ---- dispatcher thread --------------------------------------------------------------

    def _wake(self) -> None:
        try:
            self._wake_w.send_bytes(b"x")
        except OSError:
            pass  # shut down

    def _spawn(self) -> _Worker:
        parent, child = self._ctx.Pipe()
        process = self._ctx.Process(target=_worker_main, name="exact-worker", daemon=True,
                                    args=(child, self.work, self.step_budget, NICE))
        process.start()
        child.close()
        return _Worker(process, parent)

    def _dispatch(self) -> None:
        try:
            for _ in range(self.workers_wanted):
                if self._stopping:
                    break
                worker = self._spawn()
                with self._lock:
                    self._workers.append(worker)
            while not self._stopping:
                self._assign()
                waitables: list[Any] = [self._wake_r]
                with self._lock:
                    workers = list(self._workers)
                for w in workers:
                    waitables += [w.conn, w.process.sentinel]
                for ready in wait(waitables, timeout=self._next_deadline()):
                    if ready is self._wake_r:
                        while self._wake_r.poll():
                            self._wake_r.recv_bytes()
                        continue
                    owner = next((w for w in workers if ready in (w.conn, w.process.sentinel)),
                                 None)
                    if owner is not None:
                        self._read(owner, ready)
                self._enforce_time_limit()
        except Exception:  # noqa: BLE001 - the pool must never take the server down
            if not self._stopping:
                log.exception("exact-result dispatcher failed; exact forms are off")
        finally:
            self._stop_workers()

    def _read(self, worker: _Worker, ready: Any) -> None:
        if ready is worker.conn:
            try:
                kind, run, forms = worker.conn.recv()
            except (EOFError, OSError):
                kind = "dead"
        else:
            kind = "dead"
        if kind == "ready":
            with self._lock:
                worker.ready = True
            return
        if kind == "dead":
            if worker in self._workers:
                with self._lock:
                    job = worker.job
                log.warning("an exact-result worker died%s",
                            f" on {job.key!r}" if job is not None else "")
                self._replace(worker, failed_result(job.key) if job is not None else None)
            return
        with self._lock:
            job = worker.job
            if job is None or job.run != run:
                return  # an abandoned run's late answer
            subscribers = list(job.subscribers.values())
            if kind == "done":
                worker.job = None
                self._finish(job, forms)
                self.stats["computed"] += 1
        for deliver in subscribers:
            self._deliveries.put((deliver, forms))

    def _finish(self, job: _Job, forms: ExactResult) -> None:
        """(lock held) Cache ``forms`` and forget the job and its owners."""
        self._cache[job.key] = forms
        self._cache.move_to_end(job.key)
        while len(self._cache) > self.cache_size:
            self._cache.popitem(last=False)
        self._jobs.pop(job.key, None)
        for owner in job.subscribers:
            if self._owners.get(owner) == job.key:
                del self._owners[owner]

    def _assign(self) -> None:
        """Hand queued jobs to idle workers, students first; abandon unwanted running jobs
        when a student's job waits for a worker."""
        to_replace: list[_Worker] = []
        with self._lock:
            self._queue.sort(key=lambda j: (j.priority, j.seq))
            idle = [w for w in self._workers if w.ready and w.job is None]
            while self._queue and idle:
                job = self._queue.pop(0)
                worker = idle.pop(0)
                job.run = next(self._seq)
                try:
                    worker.conn.send((job.run, job.key))
                except (BrokenPipeError, OSError):
                    self._queue.insert(0, job)
                    to_replace.append(worker)
                    continue
                job.worker, job.started, worker.job = worker, time.monotonic(), job
                job.cpu_started = _cpu_seconds(worker)
            waiting = sum(1 for j in self._queue if j.priority == STUDENT)
            booting = sum(1 for w in self._workers if not w.ready)
            for worker in self._workers:
                if waiting <= booting + len(to_replace):
                    break
                running = worker.job
                if running is not None and not running.subscribers and worker not in to_replace:
                    worker.job = None
                    if running.priority == BACKGROUND:  # a preset: computed again later
                        running.worker = None
                        running.seq = next(self._seq)
                        self._queue.append(running)
                    else:
                        self._jobs.pop(running.key, None)
                        self.stats["abandoned"] += 1
                    to_replace.append(worker)
        for worker in to_replace:
            self._replace(worker, None)

    def _next_deadline(self) -> float | None:
        with self._lock:
            starts = [w.job.started for w in self._workers if w.job is not None]
        if not starts:
            return None
        return min(POLL, max(0.0, min(starts) + self.time_limit - time.monotonic()) + 0.01)

    def _over_limit(self, worker: _Worker, now: float) -> bool:
        job = worker.job
        if job is None:
            return False
        if now - job.started > WALL_FACTOR * self.time_limit:
            return True
        if now - job.started <= self.time_limit:
            return False  # the CPU time cannot exceed the wall time
        return _cpu_seconds(worker) - job.cpu_started > self.time_limit

    def _enforce_time_limit(self) -> None:
        now = time.monotonic()
        with self._lock:
            workers = list(self._workers)
        late = [w for w in workers if self._over_limit(w, now)]
        for worker in late:
            job = worker.job
            if job is None:
                continue
            log.warning("exact job over %.1f s, abandoned: %r", self.time_limit, job.key)
            with self._lock:
                self.stats["timed_out"] += 1
            self._replace(worker, failed_result(job.key, timed_out=True))

    def _replace(self, worker: _Worker, outcome: ExactResult | None) -> None:
        """Kill ``worker`` and start another; its job (if any) ends with ``outcome`` (None:
        the job was already taken off it)."""
        with self._lock:
            job = worker.job
            worker.job = None
            if worker in self._workers:
                self._workers.remove(worker)
            self.stats["replaced"] += 1
            if job is not None and outcome is not None:
                for deliver in job.subscribers.values():
                    self._deliveries.put((deliver, outcome))
                self._finish(job, outcome)
        _kill(worker)
        if not self._stopping:
            new = self._spawn()
            with self._lock:
                self._workers.append(new)

    def _stop_workers(self) -> None:
        with self._lock:
            workers, self._workers = list(self._workers), []
        for worker in workers:
            _kill(worker)
        for conn in (self._wake_r, self._wake_w):
            conn.close()

    # ---- delivery thread ------------------------------------------------------------------

    def _deliver_loop(self) -> None:
        while True:
            item = self._deliveries.get()
            if item is None or self._stopping:
                return
            deliver, forms = item
            try:
                deliver(forms)
            except Exception:  # noqa: BLE001 - one session's failure is not the pool's
                log.exception("delivering exact forms failed")


def _cpu_seconds(worker: _Worker) -> float:
    """The CPU time (user + system) ``worker``'s process has used; 0 where /proc cannot tell
    (then only the wall-clock limit holds)."""
    try:
        with open(f"/proc/{worker.process.pid}/stat", "rb") as stat:
            fields = stat.read().rsplit(b")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / _TICK
    except (OSError, IndexError, ValueError, TypeError):
        return 0.0


def _kill(worker: _Worker) -> None:
    """End a worker process at once (it may be deep in sympy) and close its pipe."""
    try:
        worker.conn.close()
    except OSError:
        pass
    process = worker.process
    if process.is_alive():
        process.kill()
    process.join(timeout=2.0)


# ----------------------------------------------------------------------------- the process's pool

_DEFAULT: ExactPool | None = None
_DEFAULT_LOCK = threading.Lock()


def default_pool() -> ExactPool:
    """The pool of this process (created, not yet started, on first use; shut down at
    exit)."""
    global _DEFAULT
    with _DEFAULT_LOCK:
        if _DEFAULT is None:
            _DEFAULT = ExactPool()
            atexit.register(_DEFAULT.shutdown)
        return _DEFAULT


def request(key: JobKey, deliver: Deliver, *, owner: Hashable) -> ExactResult | None:
    """:meth:`ExactPool.request` on the process's pool."""
    return default_pool().request(key, deliver, owner=owner)


def cancel(owner: Hashable) -> None:
    """:meth:`ExactPool.cancel` on the process's pool."""
    default_pool().cancel(owner)


def prefetch(keys: Iterable[JobKey | None]) -> None:
    """:meth:`ExactPool.prefetch` on the process's pool (starting it)."""
    default_pool().prefetch(keys)


def shutdown() -> None:
    """Shut the process's pool down (if it was ever used)."""
    with _DEFAULT_LOCK:
        pool = _DEFAULT
    if pool is not None:
        pool.shutdown()
