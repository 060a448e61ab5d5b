"""The exact-forms pool (scenes.exact_jobs): worker processes, the cache shared by every
session, in-flight de-duplication, latest-wins, students before presets, the time limit and a
quiet shutdown. Computations are counted in a log file the workers append to
(tests/exact_helpers.py); no speed is asserted, only what happens and in which order.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from scenes.exact_jobs import WALL_FACTOR, ExactPool
from scenes.presets import load_presets
from scenes.state import ExactForms, exact_key, state_from_preset
from tests.exact_helpers import computed

ROOT = Path(__file__).resolve().parent.parent
HELPERS = "tests.exact_helpers:work"
PRESETS = load_presets()


class Inbox:
    """What a pool delivered to one owner, in order."""

    def __init__(self) -> None:
        self.forms: list[ExactForms] = []
        self._cond = threading.Condition()

    def __call__(self, forms: ExactForms) -> None:
        with self._cond:
            self.forms.append(forms)
            self._cond.notify_all()

    def wait(self, condition: Callable[[list[ExactForms]], bool], timeout: float = 20.0
             ) -> bool:
        with self._cond:
            return self._cond.wait_for(lambda: condition(self.forms), timeout)

    def complete(self) -> list[ExactForms]:
        return [f for f in self.forms if f.complete]


@pytest.fixture
def log(tmp_path: Path) -> str:
    return str(tmp_path / "computed.txt")


@pytest.fixture
def pool_factory() -> Iterator[Callable[..., ExactPool]]:
    pools: list[ExactPool] = []

    def make(**kwargs: Any) -> ExactPool:
        pool = ExactPool(**{"workers": 1, "work": HELPERS, **kwargs}).start()
        pools.append(pool)
        assert pool.wait_ready(), "the pool's workers did not start"
        return pool

    yield make
    for pool in pools:
        pool.shutdown()


def sleep_key(log: str, label: str, seconds: float = 0.0) -> tuple[str, str, str, str]:
    return ("sleep", log, label, str(seconds))


# ----------------------------------------------------------------------------- real work


def test_the_pool_gives_the_in_process_exact_forms_of_every_preset() -> None:
    """Every preset through two real workers: the same ExactForms (strings, decimals) as the
    worker function called in this process, with ω and ω̇ delivered before the rest."""
    from scenes.exact_worker import compute_forms

    keys = {pid: exact_key(state_from_preset(p)) for pid, p in PRESETS.items()}
    pool = ExactPool(workers=2).start()
    try:
        inboxes = {pid: Inbox() for pid in keys}
        for pid, key in keys.items():
            assert key is not None, pid
            assert pool.request(key, inboxes[pid], owner=pid) is None  # nothing cached yet
        for pid, key in keys.items():
            inbox = inboxes[pid]
            assert inbox.wait(lambda forms: any(f.complete for f in forms), 60), pid
            final = inbox.complete()
            assert len(final) == 1 and final[0] == compute_forms(key), pid
            assert [f.complete for f in inbox.forms] in ([True], [False, True]), pid
            if final[0].omega is not None and len(inbox.forms) == 2:
                assert inbox.forms[0].omega == final[0].omega  # the partial: ω first
            assert pool.lookup(key) == final[0]
        # Presets with the same data (8.3.1 and 8.3.2 are one plate) share one computation.
        distinct = len(set(keys.values()))
        assert distinct < len(keys) and pool.stats["joined"] == len(keys) - distinct
        assert pool.stats["computed"] == distinct and pool.stats["replaced"] == 0
    finally:
        pool.shutdown()


# ----------------------------------------------------------------------------- cache, in flight


def test_thirty_students_on_one_key_cost_one_computation(pool_factory: Callable[..., ExactPool],
                                                        log: str) -> None:
    pool = pool_factory()
    key = sleep_key(log, "preset", 0.5)
    inboxes = [Inbox() for _ in range(30)]
    for k, inbox in enumerate(inboxes):
        assert pool.request(key, inbox, owner=f"student {k}") is None
    for inbox in inboxes:
        assert inbox.wait(lambda forms: len(forms) > 0 and forms[-1].complete)
        assert [f.omega.text for f in inbox.complete() if f.omega] == ["preset"]
    assert computed(log) == ["preset"]
    assert pool.stats["joined"] == 29
    # A 31st student, later: from the cache, at once, with no computation and no callback.
    late = Inbox()
    forms = pool.request(key, late, owner="student 30")
    assert forms is not None and forms.omega is not None and forms.omega.text == "preset"
    assert computed(log) == ["preset"] and late.forms == []
    assert pool.stats["cache_hits"] == 1


def test_presets_computed_ahead_are_answered_from_the_cache(
        pool_factory: Callable[..., ExactPool], log: str) -> None:
    pool = pool_factory()
    keys = [sleep_key(log, f"preset-{k}") for k in range(3)]
    pool.prefetch(keys)
    deadline = time.monotonic() + 20
    while any(pool.lookup(k) is None for k in keys) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert sorted(computed(log)) == ["preset-0", "preset-1", "preset-2"]
    inbox = Inbox()
    assert all(pool.request(k, inbox, owner="tab") is not None for k in keys)
    assert inbox.forms == [] and len(computed(log)) == 3


# ----------------------------------------------------------------------------- latest wins


def test_a_newer_request_of_the_same_owner_wins(pool_factory: Callable[..., ExactPool],
                                                log: str) -> None:
    """A student types three values in a row while a classmate's job runs: the first two are
    never computed (dropped from the queue) and only the last is delivered."""
    pool = pool_factory()
    busy = Inbox()
    pool.request(sleep_key(log, "classmate", 0.8), busy, owner="classmate")
    time.sleep(0.2)  # the classmate's job is running on the only worker
    inbox = Inbox()
    for value in ("first", "second", "third"):
        pool.request(sleep_key(log, value), inbox, owner="student")
    assert inbox.wait(lambda forms: any(f.complete for f in forms))
    assert busy.wait(lambda forms: any(f.complete for f in forms))
    assert [f.omega.text for f in inbox.forms if f.omega] == ["third", "third"]
    assert computed(log) == ["classmate", "third"]


def test_a_running_job_nobody_wants_gives_its_worker_to_a_waiting_student(
        pool_factory: Callable[..., ExactPool], log: str) -> None:
    pool = pool_factory()
    inbox = Inbox()
    pool.request(sleep_key(log, "old", 30.0), inbox, owner="student")
    time.sleep(0.3)  # running: 30 s of work on the only worker
    pool.request(sleep_key(log, "new"), inbox, owner="student")
    assert inbox.wait(lambda forms: any(f.complete for f in forms))
    assert [f.omega.text for f in inbox.complete() if f.omega] == ["new"]
    assert all(f.key[2] in ("old", "new") for f in inbox.forms)
    assert not any(f.key[2] == "old" and f.complete for f in inbox.forms)  # never "old"'s
    assert pool.stats["abandoned"] == 1 and pool.stats["replaced"] == 1
    assert pool.lookup(sleep_key(log, "old", 30.0)) is None  # not cached either


def test_background_work_yields_its_worker_to_a_student(
        pool_factory: Callable[..., ExactPool], log: str) -> None:
    pool = pool_factory()
    pool.prefetch([sleep_key(log, f"preset-{k}", 2.0) for k in range(4)])
    time.sleep(0.3)  # preset-0 running, three queued: 8 s of background work
    inbox = Inbox()
    pool.request(sleep_key(log, "student"), inbox, owner="student")
    assert inbox.wait(lambda forms: any(f.complete for f in forms))
    done_before_student = [k for k in range(4)
                           if pool.lookup(sleep_key(log, f"preset-{k}", 2.0)) is not None]
    assert done_before_student == []  # the student did not wait for them
    assert computed(log)[:2] == ["preset-0", "student"]  # preset-0 was interrupted


# ----------------------------------------------------------------------------- time limit


def test_a_hung_job_is_abandoned_at_its_time_limit_and_the_next_job_works(
        pool_factory: Callable[..., ExactPool], log: str) -> None:
    pool = pool_factory(time_limit=1.0)
    hung = Inbox()
    start = time.monotonic()
    pool.request(("hang", log, "hung", "0"), hung, owner="a")
    assert hung.wait(lambda forms: len(forms) > 0)
    waited = time.monotonic() - start
    assert hung.forms == [ExactForms(("hang", log, "hung", "0"), timed_out=True)]
    # Not before its limit (1 CPU s, so never before 1 s), abandoned, not awaited: at the
    # latest after WALL_FACTOR limits of wall time (a busy machine lends the worker little CPU).
    assert 1.0 <= waited < WALL_FACTOR * 1.0 + 1.0, waited
    assert pool.stats["timed_out"] == 1
    nxt = Inbox()
    pool.request(sleep_key(log, "next"), nxt, owner="b")
    assert nxt.wait(lambda forms: any(f.complete for f in forms))
    assert nxt.complete()[0].omega is not None and nxt.complete()[0].omega.text == "next"
    assert pool.alive_workers == 1
    # The same hung input again: the timed-out answer comes from the cache, no new hang.
    again = pool.request(("hang", log, "hung", "0"), Inbox(), owner="c")
    assert again is not None and again.timed_out and computed(log) == ["hung", "next"]


def test_a_real_sympy_blow_up_keeps_its_decimals_and_the_rest_comes() -> None:
    """sin(π/5) in a velocity of Example 8.2.1 (c): laying out e = ω/‖ω‖ runs sympy's
    sqrtdenest for minutes in main's in-process path; in a worker that step runs out of its
    CPU budget: e keeps its decimals (so does the axis point's velocity, 2 CPU s to lay out),
    ω, the pitch and the least speed are exact."""
    from scenes.state import read_entry

    state = state_from_preset(PRESETS["example-8.2.1c"]).with_entry(
        ("velocities", 2), read_entry("sin(pi/5), 0, 1", "v"))
    key = exact_key(state)
    assert key is not None
    pool = ExactPool(workers=1).start()
    try:
        inbox = Inbox()
        pool.request(key, inbox, owner="student")
        assert inbox.wait(lambda forms: any(f.complete for f in forms), 60)
        final = inbox.complete()[0]
        assert not final.timed_out and final.omega is not None
        # ω = (1, sin(π/5), 1), sin(π/5) = √(10 − 2√5)/4
        assert final.omega.text == "¼(4, √2·√(5 − √5), 4)"
        assert final.omega.decimals == pytest.approx((1, math.sin(math.pi / 5), 1), rel=1e-15)
        assert final.screw is not None and final.screw["direction"] is None
        assert final.screw["pitch"] is not None and final.screw["min_speed"] is not None
    finally:
        pool.shutdown()


# ----------------------------------------------------------------------------- shutdown


def test_shutdown_with_queued_jobs_is_quiet() -> None:
    """Stop a pool that has a job running and forty queued, and keep asking it things: no
    traceback, no output, a clean exit, the workers gone."""
    script = textwrap.dedent(f"""
        import os, sys, time
        sys.path.insert(0, {str(ROOT)!r})
        from scenes.exact_jobs import WALL_FACTOR, ExactPool

        def main():
            pool = ExactPool(workers=1, work={HELPERS!r}).start()
            assert pool.wait_ready()
            pids = [w.process.pid for w in pool._workers]
            for k in range(40):
                pool.request(("sleep", os.devnull, str(k), "5"), lambda f: None, owner=k)
            time.sleep(0.3)
            pool.shutdown()
            assert pool.request(("sleep", os.devnull, "late", "0"), print, owner="x") is None
            pool.cancel("x")
            pool.prefetch([("sleep", os.devnull, "later", "0")])
            for pid in pids:
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    continue
                raise SystemExit(f"worker {{pid}} still alive")

        if __name__ == "__main__":
            main()
    """)
    result = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stderr == "" and result.stdout == ""


def test_a_worker_whose_server_is_gone_ends_quietly_on_a_partial_result() -> None:
    """The server killed (signal 9) while its worker sends ω first: the send raises
    _PipeClosed (a BaseException: the job's ``except Exception`` does not log it as a
    failed computation), which ends the worker without a traceback."""
    import multiprocessing

    from scenes.exact_jobs import _PipeClosed, _send_partial

    parent, child = multiprocessing.Pipe()
    parent.close()
    with pytest.raises(_PipeClosed):
        _send_partial(child, 1)(ExactForms(("motion", ())))
    assert not issubclass(_PipeClosed, Exception)
    child.close()
