"""Work functions for the exact-forms pool's tests, run in its worker processes.

A key is ``(kind, log_path, label, seconds)``: the worker appends ``label`` to the file
``log_path`` (so a test counts computations across processes), then

* ``"sleep"``: sleeps ``seconds``, sends a partial result, returns;
* ``"hang"``: never returns, busy (as sympy sometimes is): the pool's time limit must end it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from scenes.state import ExactForms, ExactValue

STEP_BUDGET = None


def labelled(label: str) -> ExactValue:
    return ExactValue(f"<mi>{label}</mi>", label, (0.0,))


def work(key: Any, budget: float | None, partial: Callable[[ExactForms], None]) -> ExactForms:
    kind, log_path, label, seconds = key
    with open(log_path, "a", encoding="utf-8") as log:
        log.write(label + "\n")
    if kind == "hang":
        while True:  # burns CPU, as a sympy computation that never ends does
            sum(range(10_000))
    partial(ExactForms(key, omega=labelled(label), complete=False))
    time.sleep(float(seconds))
    return ExactForms(key, omega=labelled(label))


def computed(log_path: str) -> list[str]:
    """The labels computed so far, in order."""
    try:
        with open(log_path, encoding="utf-8") as log:
            return log.read().split()
    except FileNotFoundError:
        return []
