"""One clock thread for the whole server: it calls every registered callback at a fixed rate.

A playing animation needs a frame every 1/rate seconds. One thread per playing tab would cost
a thread each; this one wakes only while something is registered, and its callbacks must only
record and return (a session's callback queues one "tick" input, latest wins, so a busy
session's frames coalesce instead of piling up).
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from typing import Any

log = logging.getLogger(__name__)


class Ticker:
    """Calls each registered callback every ``1 / rate`` seconds (from one daemon thread)."""

    def __init__(self, rate: float) -> None:
        if not rate > 0:
            raise ValueError(f"expected a positive rate in Hz, got {rate!r}")
        self.period = 1.0 / rate
        self._callbacks: dict[Any, Callable[[], object]] = {}
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._thread: threading.Thread | None = None
        self.ticks = 0

    def add(self, key: Any, callback: Callable[[], object]) -> None:
        """Call ``callback`` at every tick until :meth:`remove` of ``key``."""
        with self._lock:
            self._callbacks[key] = callback
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._run, name="ticker", daemon=True)
                self._thread.start()
            self._wake.notify()

    def remove(self, key: Any) -> None:
        with self._lock:
            self._callbacks.pop(key, None)

    def __contains__(self, key: Any) -> bool:
        with self._lock:
            return key in self._callbacks

    def _run(self) -> None:
        next_tick = time.monotonic()
        while True:
            with self._lock:
                while not self._callbacks:
                    self._wake.wait()
                    next_tick = time.monotonic()
                callbacks = list(self._callbacks.values())
            for callback in callbacks:
                try:
                    callback()
                except Exception:  # noqa: BLE001 - one bad callback must not stop the clock
                    log.exception("ticker callback failed")
            self.ticks += 1
            next_tick += self.period
            delay = next_tick - time.monotonic()
            if delay < 0:  # fell behind (a loaded machine): skip the missed ticks
                next_tick = time.monotonic()
                delay = 0.0
            time.sleep(delay)
