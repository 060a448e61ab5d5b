"""Soak: 20 students for 30 s on the app, dragging, typing valid and hostile text, switching
presets, closing and reopening tabs — and the minimal viser app driven the same way, for the
memory baseline (viser itself keeps some memory per client).

``K8_SOAK_LONG=1`` makes it 50 students for 5 minutes (run by hand; a few minutes more).

One soak per server runs once for the module (:func:`soaked`); each test asserts one thing
about it, so a failure names what went wrong:

- the server logged no exception (no "Traceback", no "ERROR" on its standard error);
- no student ever received another student's text (markers in all they typed, looked for in
  every decoded message);
- no hostile snippet reached a page unescaped (every HTML element's content);
- every tab still answers at the end (a drag gets its reply) and no connection broke;
- the final state is the last input: what a student last typed into a field is what the
  field shows, and a value typed right after releasing a handle is kept (field and arrow);
- memory after every tab left grew no more than the minimal app's after the same churn, with
  the margin :func:`memory_margin_mb` explains.
"""

from __future__ import annotations

import asyncio
import os
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import pytest

from tests.bench.servers import APP, MINIMAL_APP, Server, start_server
from tests.loadclient import Frame, SceneModel
from tests.soakclient import Findings, SoakRun, Student, leave, soak

LONG = os.environ.get("K8_SOAK_LONG") == "1"
STUDENTS, SECONDS = (50, 300.0) if LONG else (20, 30.0)
WARM_SECONDS = 10.0
"""A first, short soak: the busy sessions' high-water mark and first-use caches (sympy's,
the app's), which a leak check must not count."""
TARGETS = {"app": APP, "minimal": MINIMAL_APP}


@dataclass
class Soaked:
    """One server's soak: what the students found, its stderr, its memory (MB)."""

    run: SoakRun
    stderr: str
    rss: dict[str, float] = field(default_factory=dict)


async def _sample_peak(server: Server, peak: list[float], stop: asyncio.Event) -> None:
    while not stop.is_set():
        peak[0] = max(peak[0], server.rss_mb())
        await asyncio.sleep(0.5)


async def _settle(server: Server, below: float = 5.0, timeout: float = 60.0) -> None:
    """Wait until the server used under ``below`` % of a core for a whole second."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        c0, t0 = server.cpu_seconds(), time.monotonic()
        await asyncio.sleep(1.0)
        if (server.cpu_seconds() - c0) / (time.monotonic() - t0) * 100 < below:
            return


async def _warm_up(url: str) -> None:
    """One tab does one of everything (first-use imports and caches are not growth)."""
    s = Student(99, url, Findings(), seed=1)
    await s.connect()
    await s.drag(0, 5)
    await s.type_into(s.text_fields()[0], s.valid_text(), "type valid")
    await s.type_into(s.text_fields()[1], s.hostile_text(), "type hostile")
    await s.pick_preset()
    await s.client.wait_quiet(1.0, 60.0)  # type: ignore[union-attr]
    await s.close()


async def _soak_one(server: Server) -> Soaked:
    """Warm-up tab; STUDENTS idle tabs (their footprint); a short soak that leaves the
    high-water mark of busy sessions; the measured soak; everyone leaves."""
    await _warm_up(server.url)
    await _settle(server)
    await asyncio.sleep(1.0)
    rss = {"start": server.rss_mb()}
    idle = [Student(cid, server.url, Findings(), seed=2) for cid in range(STUDENTS)]
    for s in idle:
        await s.connect()
    await _settle(server)
    rss["idle tabs"] = server.rss_mb()
    for s in idle:
        await s.close()
    findings = Findings()

    async def idle_server() -> None:
        await _settle(server)

    warm = await soak(server.url, STUDENTS, WARM_SECONDS, seed=1, findings=findings,
                      before_finish=idle_server)
    await leave(warm)
    await _settle(server)
    await asyncio.sleep(2.0)
    rss["warm"] = server.rss_mb()
    peak = [rss["warm"]]
    stop = asyncio.Event()
    sampler = asyncio.create_task(_sample_peak(server, peak, stop))
    try:
        run = await soak(server.url, STUDENTS, SECONDS, findings=findings,
                         before_finish=idle_server)
        await _settle(server)
        rss["soak end"] = server.rss_mb()
        await leave(run)
    finally:
        stop.set()
        await sampler
    await _settle(server)
    await asyncio.sleep(2.0)
    rss["peak"] = peak[0]
    rss["after"] = server.rss_mb()
    run.students = warm.students + run.students
    return Soaked(run, "", rss)


@pytest.fixture(scope="module")
def soaked() -> Iterator[dict[str, Soaked]]:
    results: dict[str, Soaked] = {}
    for name, script in TARGETS.items():
        server = start_server(script, name=name, env={"K8_TIMING": "1"})
        try:
            result = asyncio.run(_soak_one(server))
        finally:
            server.stop()
        result.stderr = server.stderr()
        results[name] = result
        r, f = result.rss, result.run.findings
        print(f"\nsoak {name}: {STUDENTS} students, {result.run.seconds:.0f} s, {f.summary()}; "
              "RSS " + ", ".join(f"{k} {v:.1f}" for k, v in r.items())
              + f" MB (growth after the warm-up soak {r['after'] - r['warm']:+.1f} MB) "
              f"[load {os.getloadavg()[0]:.2f}]")
        for line in f.lost + f.unanswered + f.broken:
            print("  ", line[:300])
    yield results


def _lines(items: list[str], limit: int = 15) -> str:
    more = f"\n… and {len(items) - limit} more" if len(items) > limit else ""
    return "\n".join(items[:limit]) + more


# ----------------------------------------------------------------------------- the checks


@pytest.mark.parametrize("name", TARGETS)
def test_soak_really_churned(soaked: dict[str, Soaked], name: str) -> None:
    """The run did what a soak must: every kind of action, many times."""
    acts = soaked[name].run.findings.actions
    for action in ("drag", "drag+type", "type valid", "type hostile", "preset", "reconnect"):
        assert acts[action] >= STUDENTS // 4, (action, dict(acts))
    assert acts["final race check"] == 2 * STUDENTS, dict(acts)  # warm-up and measured soak


@pytest.mark.parametrize("name", TARGETS)
def test_soak_server_logged_no_exception(soaked: dict[str, Soaked], name: str) -> None:
    err = soaked[name].stderr
    assert "Traceback" not in err and "ERROR" not in err, err[-5000:]


@pytest.mark.parametrize("name", TARGETS)
def test_soak_no_student_received_another_students_text(soaked: dict[str, Soaked],
                                                        name: str) -> None:
    f = soaked[name].run.findings
    assert len(f.numbers) > STUDENTS and f.messages > 1000, f.summary()
    assert f.leaks == [], _lines(f.leaks)


@pytest.mark.parametrize("name", TARGETS)
def test_soak_no_hostile_snippet_reached_a_page_unescaped(soaked: dict[str, Soaked],
                                                         name: str) -> None:
    f = soaked[name].run.findings
    assert f.unescaped == [], _lines(f.unescaped)


@pytest.mark.parametrize("name", TARGETS)
def test_soak_every_tab_answers_at_the_end_and_none_broke(soaked: dict[str, Soaked],
                                                         name: str) -> None:
    f = soaked[name].run.findings
    assert f.unanswered == [], _lines(f.unanswered)
    assert f.broken == [], _lines(f.broken)


def test_soak_final_state_is_the_last_input(soaked: dict[str, Soaked]) -> None:
    """The app only: the minimal app rewrites every field on every drag update by design."""
    f = soaked["app"].run.findings
    assert f.lost == [], _lines(f.lost)


def memory_margin_mb(app: Soaked) -> float:
    """What the app may keep beyond the minimal app after the same churn without leaking:
    the memory of STUDENTS open app tabs (measured: idle tabs minus the start).

    After the warm-up soak both servers have mapped the high-water mark of STUDENTS busy
    sessions (CPython keeps freed arenas for reuse rather than giving them back at once), and
    first-use caches are filled. The measured soak reuses that memory; what it may add
    without a leak is a differently laid-out peak — at most one more set of the sessions
    open at once, and an app session is bigger than a minimal one. A leak grows with the
    tabs that came and went instead: in the measured soak several times STUDENTS (each
    student reconnects now and then), so leaking every session would exceed the margin
    several times over. Measured on the 2-core machine (December 2026): 20 app tabs take
    12 MB; the growth over a repeated 15-s soak varied between 1 and 11 MB for the app and
    4 and 9 MB for the minimal app.
    """
    return app.rss["idle tabs"] - app.rss["start"]


def test_soak_memory_after_the_churn_no_higher_than_the_minimal_apps(
        soaked: dict[str, Soaked]) -> None:
    app, minimal = soaked["app"], soaked["minimal"]
    growth = {name: s.rss["after"] - s.rss["warm"] for name, s in soaked.items()}
    margin = memory_margin_mb(app)
    connections = app.run.findings.actions["connect"]
    assert margin > 0, app.rss
    assert growth["app"] <= growth["minimal"] + margin, (
        f"RSS growth after the measured soak ({connections} tabs came and went in both "
        f"soaks): app {growth['app']:.1f} MB, minimal app {growth['minimal']:.1f} MB, "
        f"allowed margin {margin:.1f} MB ({app.rss} / {minimal.rss})")


# ----------------------------------------------------------------------------- the checker


def _student_with(messages: list[dict]) -> Student:
    s = Student(3, "http://127.0.0.1:1/", Findings(), seed=1)

    model = SceneModel()

    class _Client:
        pass

    client = _Client()
    client.model = model  # type: ignore[attr-defined]
    s.client = client  # type: ignore[assignment]
    for m in messages:
        model.apply(m)
    return s


def test_checker_finds_another_students_marker_and_unescaped_html() -> None:
    s = _student_with([{"type": "GuiHtmlMessage", "uuid": "e", "container_uuid": "root",
                        "props": {"content": "", "order": 1.0, "visible": True}}])
    s.findings.numbers["7707000123"] = 7  # typed by student 7 as 7.707000123
    s.findings.numbers["7703000053"] = 3
    frame = Frame(0.0, 0, 0, [
        {"type": "GuiUpdateMessage", "uuid": "e",
         "updates": {"content": "⚠ &lt;img src=x onerror=alert(1)&gt; zq03q4"}},  # own, escaped
        {"type": "GuiUpdateMessage", "uuid": "f", "updates": {"value": "7.703000053, 0, 0"}},
        # not a marker: one digit more
        {"type": "GuiUpdateMessage", "uuid": "f", "updates": {"value": "7.7070001233, 0, 0"}},
    ])
    s._check(frame)
    assert s.findings.leaks == [] and s.findings.unescaped == []
    s._check(Frame(0.0, 0, 0, [
        {"type": "GuiUpdateMessage", "uuid": "f", "updates": {"value": "1, 0, zq07q2"}},
        {"type": "GuiUpdateMessage", "uuid": "e",
         "updates": {"content": "<mn>7707000123</mn> <img src=x onerror=alert(1)>"}},
    ]))
    assert len(s.findings.leaks) == 2, s.findings.leaks
    assert "student 7" in s.findings.leaks[0] and "student 7" in s.findings.leaks[1]
    assert len(s.findings.unescaped) == 1 and "<img" in s.findings.unescaped[0]


def test_markers_survive_the_error_message_that_marks_the_bad_character() -> None:
    """The first bad character of every hostile text comes before the marker, so the error
    message's <mark> around it cannot split the marker."""
    from kinematics.errors import ExpressionError
    from kinematics.expressions import parse_vector_text
    from tests.soakclient import HOSTILE, LONG, MARK_ALPHA

    for template in HOSTILE:
        text = template.format(m="zq03q9", long=LONG)
        with pytest.raises(ExpressionError) as info:
            parse_vector_text(text, "velocities[0]")
        pos = info.value.position
        assert pos is None or pos < text.index("zq03q9"), (text[:80], pos)
        assert MARK_ALPHA.search(text)
