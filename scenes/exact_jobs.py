"""Exact (sympy) results off the session's lock: one cache and one small pool for all sessions.

sympy is slow and many students open the same preset, so results are cached by the exact
input (:func:`scenes.state.exact_key`). :func:`submit` runs :func:`scenes.state.compute_exact`
on a worker thread and hands the result to a callback; the caller decides whether it is still
wanted (a newer edit makes it stale).
"""

from __future__ import annotations

import logging
import threading
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

from scenes.state import ExactForms, State, compute_exact, exact_key

log = logging.getLogger(__name__)

CACHE_SIZE = 128
"""Exact results kept (distinct exact inputs; least recently used dropped first)."""

_POOL = ThreadPoolExecutor(max_workers=2, thread_name_prefix="exact")
_CACHE: OrderedDict[tuple[Any, ...], ExactForms | None] = OrderedDict()
_CACHE_LOCK = threading.Lock()


def cached_exact(state: State) -> ExactForms | None:
    """:func:`~scenes.state.compute_exact` of ``state``, from the cache when it was done."""
    key = exact_key(state)
    if key is None:
        return None
    with _CACHE_LOCK:
        if key in _CACHE:
            _CACHE.move_to_end(key)
            return _CACHE[key]
    result = compute_exact(state)
    with _CACHE_LOCK:
        _CACHE[key] = result
        while len(_CACHE) > CACHE_SIZE:
            _CACHE.popitem(last=False)
    return result


def submit(state: State, wanted: Callable[[], bool],
           deliver: Callable[[ExactForms | None], None]) -> Future[None]:
    """Compute the exact forms of ``state`` on a worker; ``deliver`` gets them.

    ``wanted()`` is asked before the work starts (skipped if the data changed meanwhile);
    ``deliver`` must itself check again under its own lock. A failure is logged and delivered
    as None (the floats stay on screen).
    """

    def work() -> None:
        if not wanted():
            return
        try:
            result = cached_exact(state)
        except Exception:  # noqa: BLE001 - keep the floats, drop the "computing" note
            log.exception("exact computation failed")
            result = None
        deliver(result)

    future = _POOL.submit(work)
    future.add_done_callback(_log_failure)
    return future


def _log_failure(future: Future[None]) -> None:
    exc = future.exception()
    if exc is not None:
        log.error("exact-result worker failed", exc_info=exc)
