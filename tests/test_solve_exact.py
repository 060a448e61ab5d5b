"""Exact forms off the serving process: "Show the steps" exact when the data are exact (the
pool's derivation job), decimals after a drag, a stale result never shown; an exercise's
answers, worked solutions and given data typeset by the pool, and no sympy typesetting (nor
exact derivation) in the serving process on Check, Reveal or "Show the steps".

Sessions run on the process's real exact pool (worker processes: forkserver children, which
the patches below do not reach)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
import viser

import kinematics.derivation
import kinematics.display
import scenes.solve_html
from kinematics.derivation import derive
from scenes import exact_jobs
from scenes.derivation_html import derivation_html
from scenes.session import _Delivered
from scenes.state import ExactDerivation, derivation_key
from tests.test_session import PRESETS, fire_gizmo, make_session
from tests.test_session import server as server  # noqa: F401 - the module's viser server

WAIT = 60.0
"""Seconds a worker's result may take to arrive (the pool's workers start, at nice 10, on a
busy machine; every job here takes well under a second of CPU)."""


def eventually(condition: Callable[[], bool], timeout: float = WAIT) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return condition()




@pytest.fixture
def no_sympy_here(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Every sympy layout function (kinematics.display) and the exact derivation's backend
    raise in this process: only the pool's worker processes may run them. Returns the names
    called (each call also fails the session's update, which is logged)."""
    called: list[str] = []

    def forbidden(name: str) -> Callable[..., Any]:
        def call(*args: Any, **kwargs: Any) -> Any:
            called.append(name)
            raise AssertionError(f"{name} ran in the serving process")

        return call

    for name in ("mathml", "exact_text", "mathml_vector", "vector_text", "mathml_matrix"):
        monkeypatch.setattr(kinematics.display, name, forbidden(f"display.{name}"))
    for name in ("mathml", "exact_text"):
        monkeypatch.setattr(scenes.solve_html, name, forbidden(f"solve_html.{name}"))
    monkeypatch.setattr(kinematics.derivation, "ExactOps", forbidden("derivation.ExactOps"))
    return called


def book_8_3_1() -> str:
    """Example 8.3.1 derived exactly in this test's own process (the values
    tests/test_derivation.py checks against the book, errata applied), as HTML."""
    p = PRESETS["example-8.3.1"]
    return derivation_html(derive(p.points_text, p.velocities_text, p.accelerations_text))


def test_show_the_steps_of_example_8_3_1_is_exact_as_the_book_prints_it(
        server: viser.ViserServer) -> None:
    want = book_8_3_1()  # before the patches: sympy runs here, in the test
    assert 'data-exact="true"' in want
    with make_session(server, "example-8.3.1") as s:
        s.set_show_derivation(True)
        assert s.wait_idle()
        assert eventually(lambda: 'data-exact="true"' in s.panel.derivation.content)
        html = s.panel.derivation.content
        assert html == want  # every step, laid out by the worker, as in-process
        # The book's entries (Example 8.3.1, the text of each quantity as aria-label).
        assert 'aria-label="D = 1/12·[[2√3, 0, 3], [√3, 3, √3], [0, 0, 3 + 2√3]]"' in html
        assert 'aria-label="P = ⅙[[3, 0, −3], [−√3, 2√3, −√3], [0, 0, 0]]"' in html
        assert "√6" in html and "<msqrt><mn>3</mn></msqrt>" in html
        assert "being computed" not in html


def test_a_drag_shows_the_decimals_with_no_job_and_a_stale_result_is_dropped(
        server: viser.ViserServer, no_sympy_here: list[str]) -> None:
    with make_session(server, "example-8.3.1") as s:
        s.set_show_derivation(True)
        assert s.wait_idle()
        assert eventually(lambda: 'data-exact="true"' in s.panel.derivation.content)
        exact_result = s.exact_derivation
        assert isinstance(exact_result, ExactDerivation) and exact_result.derivation is not None
        before = exact_jobs.default_pool().stats.copy()
        tip = s.view.gizmo_position("velocities", 0, s.state)
        fire_gizmo(s, 0, tip, "start")
        fire_gizmo(s, 0, tip + np.array([0.0, 0.05, 0.0]), "update")
        html = s.panel.derivation.content
        assert 'data-exact="false"' in html and "being computed" not in html
        assert derivation_key(s.state) is None and s.exact_derivation is None
        # No job asked of the pool for inexact data (none queued, none joined, no cache hit).
        pool = exact_jobs.default_pool()
        assert (s, "derivation") not in pool._owners
        assert pool.stats["joined"] == before["joined"]
        assert pool.stats["cache_hits"] == before["cache_hits"]
        # The exact derivation of the data before the drag, delivered late: not shown.
        s._put(("derivation_result",), _Delivered(exact_result))
        assert s.wait_idle()
        assert s.panel.derivation.content == html
        # Released, then "Reset to preset": exact data again, the exact steps again.
        fire_gizmo(s, 0, tip + np.array([0.0, 0.05, 0.0]), "end")
        s.reset()
        assert s.wait_idle()
        assert eventually(lambda: 'data-exact="true"' in s.panel.derivation.content)
    assert no_sympy_here == []


def test_typing_exact_data_asks_for_their_exact_derivation(server: viser.ViserServer,
                                                           no_sympy_here: list[str]) -> None:
    with make_session(server, "example-8.2.1c") as s:
        s.set_show_derivation(True)
        s.edit_field("velocities", 0, "1, 0, -1/3")  # incompatible now, still exact
        assert s.wait_idle()
        key = derivation_key(s.state)
        assert key is not None
        assert eventually(lambda: 'data-exact="true"' in s.panel.derivation.content
                          and s.exact_derivation is not None
                          and s.exact_derivation.key == key)
        html = s.panel.derivation.content
        assert 'data-step="compatibility" data-status="incompatible"' in html
    assert no_sympy_here == []


def test_an_exercise_is_checked_and_revealed_with_no_sympy_in_the_serving_process(
        server: viser.ViserServer, no_sympy_here: list[str]) -> None:
    with make_session(server, "exercise-8.1") as s:
        assert s.solving
        # The given data, typeset by the pool: ṗ1 exact; ṗ3, asked for, not at all.
        assert eventually(lambda: s.typeset is not None)
        s.set_show_derivation(True)  # re-renders with the typeset given data
        assert s.wait_idle()
        given = s.panel._given_html
        assert 'aria-label="(0, √3/3, √6/3)"' in given and "2√3/3" not in given
        parts = s.panel.exercise._parts
        assert all(w.solution.content == "" for w in parts.values())
        s.check_part("d", "0, 0, 0")  # wrong: nothing earned, nothing of the answer sent
        assert s.wait_idle()
        assert parts["d"].solution.content == ""
        assert "Not right yet" in parts["d"].feedback.content
        s.reveal_part("d")
        assert s.wait_idle()
        d = parts["d"].solution.content
        assert 'aria-label="(−2√2/3, 0, −2√3/3)"' in d and "Worked solution" in d
        assert "k8-answer" in d
        assert d.endswith(scenes.solve_html.solution_html(PRESETS["exercise-8.1"].part("d")))
        assert parts["c"].solution.content == "" and parts["e"].solution.content == ""
        # The steps of the earned parts (the asked data earned too), exact, from the pool.
        s.reveal_part("a")
        s.reveal_part("c")
        assert s.wait_idle()
        assert 'aria-label="(1, 2√3/3, 0)"' in s.panel._given_html  # ṗ3, revealed by (c)
        assert eventually(lambda: 'data-exact="true"' in s.panel.derivation.content)
    assert no_sympy_here == []


def test_before_the_typeset_answers_arrive_the_decimals_are_shown(
        server: viser.ViserServer, no_sympy_here: list[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A pool that has not answered yet (its request returns nothing, delivers nothing):
    the revealed part shows its answer in decimals, the given data in decimals."""
    monkeypatch.setattr(exact_jobs, "request", lambda key, deliver, *, owner: None)
    with make_session(server, "exercise-8.1") as s:
        assert s.typeset is None
        given = s.panel._given_html
        assert '<span class="k8-num">(0, 0.5774, 0.8165)</span>' in given and "√" not in given
        s.reveal_part("d")
        assert s.wait_idle()
        d = s.panel.exercise._parts["d"].solution.content
        answer, _, solution = d.partition('<div class="k8-solution">')
        assert '<span class="k8-num">(−0.9428, 0, −1.155)</span>' in answer  # decimals
        assert "√" not in answer  # sympy's layout: not yet
        assert solution and "Worked solution" in solution  # the file's text, no sympy
    assert no_sympy_here == []


def test_session_keeps_no_typeset_of_another_preset(server: viser.ViserServer) -> None:
    with make_session(server, "exercise-8.1") as s:
        assert eventually(lambda: s.typeset is not None)
        stale = s.typeset
        s.load_preset("exercise-8.2")
        assert s.wait_idle()
        s._put(("typeset_result", stale.key), _Delivered(stale))
        assert s.wait_idle()
        assert s.typeset is None or s.typeset.key[1] == "exercise-8.2"
        assert eventually(lambda: s.typeset is not None and s.typeset.key[1] == "exercise-8.2")
