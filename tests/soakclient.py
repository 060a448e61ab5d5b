"""The soak driver: simulated students on a viser app, and a checker that reads every message
each of them receives (``tests/test_soak.py``; no timing, only what was received).

Each :class:`Student` (one websocket client of ``tests/loadclient.py``, seeded RNG) does, until
a deadline, a random sequence of what a student does: drag a handle (a pose every 50 ms, then
release; sometimes typing into that point's field right after the release), type a valid
value or hostile text into a data field, pick another preset, close the tab and open a new one.
The driver knows the app only through what it is sent: the text fields (their labels), the
"Preset" dropdown and the transform controls, so the same run drives ``app.py`` and the
minimal reference app (``tests/bench/minimal_app.py``).

What the checker looks for in every decoded message (:class:`Findings`):

- **another student's text**: every text a student types carries a marker of that student
  (``zq07q12`` in hostile text; the decimal ``7.70700123`` — in its exact form the whole
  number ``77070012 3`` — in valid values); a marker of student *j* in a message to student
  *i ≠ j* is a leak;
- **unescaped HTML**: a hostile snippet, or a ``<script``/``<img``/``<iframe`` tag, in the
  content of an HTML (or markdown) element;
- at the end (:meth:`Student.finish`): the tab still answers (a drag gets its reply), and the
  final state is the last input: every field shows what the student last typed into it
  (unless a later drag of its handle rewrote it), and a value typed right after a drag is
  released is the one that stays (field *and* arrow), not the released pose.
"""

from __future__ import annotations

import asyncio
import random
import re
import time
from collections import Counter
from collections.abc import Awaitable, Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tests.loadclient import DragProbe, Frame, SceneModel, ViserClient, drag_path

POSE_PERIOD = 0.05
"""The browser sends at most one pose per 50 ms while dragging."""

MARK_ALPHA = re.compile(r"zq(\d\d)q(\d+)")
MARK_NUMBER = re.compile(r"(?<![\d.])7\.?7(\d\d)(\d{5})3(?!\d)")
"""A valid value's marker as typed (``7.7ccnnnnn3``) or as the numerator of its exact form."""

HOSTILE = (
    "not a number {m}",
    "1, 2 {m}",
    "9**9**9**9, 0, 0 {m}",
    "1e999999, -1e999999, 0 {m}",
    "<img src=x onerror=alert(1)> {m}",
    "</style><script>alert(1)</script> {m}",
    "<b>bold</b>, <i>x</i>, 0 {m}",
    "__import__('os').system('echo hacked') {m}",
    "nan, inf, -inf {m}",
    "sqrt(-1), 1/0, 0 {m}",
    "{long} {m}",
)
"""Hostile text, ``{m}`` the student's marker (last: the first bad character comes before it,
where the error message marks it)."""
LONG = "x" * 5000
RAW_SNIPPETS = ("<img src=x onerror=alert(1)>", "</style><script>", "<script>alert(1)</script>",
                "<b>bold</b>", "<i>x</i>")
DANGEROUS_TAG = re.compile(r"<\s*/?\s*(script|img|iframe|object|embed)\b", re.IGNORECASE)
VALID = ("7.7{c:02d}{k:05d}3, -0.5, 0.25", "0.25, 7.7{c:02d}{k:05d}3, sqrt(2)/4",
         "-1, 0.5, 7.7{c:02d}{k:05d}3")
MAIN_SYMBOLS = ("ṗ", "n")
"""First character of the fields the handles move (velocities ṗ1…, or moments n1…)."""


def strings_in(obj: Any) -> Iterator[str]:
    """Every string in a decoded message (keys too), numpy buffers skipped."""
    stack = [obj]
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            yield item
        elif isinstance(item, dict):
            for key, value in item.items():
                if isinstance(key, str):
                    yield key
                stack.append(value)
        elif isinstance(item, (list, tuple)):
            stack.extend(item)


def html_contents(message: dict[str, Any], model: SceneModel) -> Iterator[str]:
    """The HTML or markdown a message puts into the page."""
    kind = message.get("type")
    if kind in ("GuiHtmlMessage", "GuiMarkdownMessage"):
        content = (message.get("props") or {}).get("content")
        if isinstance(content, str):
            yield content
    elif kind == "GuiUpdateMessage":
        content = (message.get("updates") or {}).get("content")
        gui = model.gui.get(str(message.get("uuid")))
        if isinstance(content, str) and (gui is None or gui.type in (
                "GuiHtmlMessage", "GuiMarkdownMessage")):
            yield content


EXPLORE = "Explore: show everything"
"""The button that leaves Solve mode (scenes/exercise_panel.py)."""


@dataclass
class Findings:
    """What went wrong, across all students (each entry a sentence for the report)."""

    leaks: list[str] = field(default_factory=list)
    unescaped: list[str] = field(default_factory=list)
    broken: list[str] = field(default_factory=list)
    """Connections that failed: protocol errors, closed by the server, timeouts."""
    unanswered: list[str] = field(default_factory=list)
    lost: list[str] = field(default_factory=list)
    """Typed values the final state does not show (the release race)."""
    actions: Counter[str] = field(default_factory=Counter)
    numbers: dict[str, int] = field(default_factory=dict)
    """Every valid marker issued (digits only) → the student who typed it."""
    messages: int = 0

    def summary(self) -> str:
        acts = ", ".join(f"{k} {v}" for k, v in sorted(self.actions.items()))
        return (f"{self.messages} messages checked; actions: {acts}; leaks {len(self.leaks)}, "
                f"unescaped {len(self.unescaped)}, broken {len(self.broken)}, unanswered "
                f"{len(self.unanswered)}, lost typed values {len(self.lost)}")


class Student:
    """One simulated student: a tab (reopened now and then) and what it did."""

    def __init__(self, cid: int, url: str, findings: Findings, seed: int) -> None:
        self.cid = cid
        self.url = url
        self.findings = findings
        self.rng = random.Random(seed * 1000 + cid)
        self.client: ViserClient | None = None
        self.expected: dict[str, tuple[str, str, float]] = {}
        """Field uuid → (label, what this student last typed there, when), if nothing
        changed it since."""
        self.released: dict[str, float] = {}
        """Field uuid → when the handle that writes it was last released."""
        self.typed = 0
        self.last_pose = np.zeros(3)
        """The last pose this student's handle was dragged to."""

    # ---- markers and checks --------------------------------------------------------------

    def marker(self) -> str:
        self.typed += 1
        return f"zq{self.cid:02d}q{self.typed}"

    def valid_text(self) -> str:
        self.typed += 1
        text = self.rng.choice(VALID).format(c=self.cid, k=self.typed)
        self.findings.numbers[f"77{self.cid:02d}{self.typed:05d}3"] = self.cid
        return text

    def hostile_text(self) -> str:
        return self.rng.choice(HOSTILE).format(m=self.marker(), long=LONG)

    def _check(self, frame: Frame) -> None:
        """Listener (runs in the reader: records, never raises)."""
        assert self.client is not None
        f = self.findings
        for message in frame.messages:
            f.messages += 1
            kind = message.get("type")
            for text in strings_in(message):
                for match in MARK_ALPHA.finditer(text):
                    if int(match.group(1)) != self.cid:
                        f.leaks.append(f"student {self.cid} received {match.group(0)!r} of "
                                       f"student {int(match.group(1))} in a {kind}")
                for match in MARK_NUMBER.finditer(text):
                    owner = f.numbers.get(match.group(0).replace(".", ""))
                    if owner is not None and owner != self.cid:
                        f.leaks.append(f"student {self.cid} received {match.group(0)!r} of "
                                       f"student {owner} in a {kind}")
            for html in html_contents(message, self.client.model):
                bad = [s for s in RAW_SNIPPETS if s in html]
                tag = DANGEROUS_TAG.search(html)
                if bad or tag:
                    what = bad[0] if bad else tag.group(0) if tag else ""
                    f.unescaped.append(f"student {self.cid}: {what!r} unescaped in a {kind}: "
                                       f"{html[:300]!r}")

    # ---- the tab -------------------------------------------------------------------------

    async def connect(self, timeout: float = 120.0) -> None:
        client = ViserClient(self.url)
        self.client = client
        client.add_listener(self._check)
        await client.connect(timeout)
        await client.wait_ready(timeout)
        await client.wait_quiet(0.2, timeout)
        self.expected.clear()
        self.released.clear()
        self.findings.actions["connect"] += 1

    async def close(self) -> None:
        if self.client is not None:
            await self.client.close()
            self._note_broken("while closing")

    def _note_broken(self, when: str) -> None:
        c = self.client
        if c is not None and (c.error is not None or c.closed_by_server):
            self.findings.broken.append(f"student {self.cid} {when}: "
                                        f"{c.error!r} {c.closed_by_server or ''}")

    @property
    def model(self) -> SceneModel:
        assert self.client is not None
        return self.client.model

    def text_fields(self) -> list[str]:
        """Labels of the text fields, in panel order (without the " ⚠" error mark)."""
        found = sorted((float(g.props.get("order", 0.0)), g.label.removesuffix(" ⚠"))
                       for g in self.model.gui.values() if g.type == "GuiTextMessage")
        return [label for _, label in found]

    def main_field(self, index: int) -> str | None:
        """The field the handle of point ``index`` writes (ṗ/n of that point)."""
        main = [lab for lab in self.text_fields() if lab[:1] in MAIN_SYMBOLS]
        return main[index] if 0 <= index < len(main) else None

    def handle_arrow(self, index: int) -> np.ndarray | None:
        """The velocity arrow (2, 3) of point ``index`` (the handle's, in drag mode
        "velocities"): the app's is segment ``index`` of its batched ``…_arrows`` node, the
        minimal app's its own node ``…/vec/<index>``; None if there is none."""
        arrows = self.model.arrows()
        own = arrows.get(self.model.gizmo(index).replace("/gizmo/", "/vec/"))
        if own is not None:
            return own[0]
        try:
            batch = self.model.velocity_arrows()
        except KeyError:
            return None
        return batch[index] if 0 <= index < len(batch) else None

    def handle_offset(self, index: int, base: np.ndarray) -> np.ndarray | None:
        """How far handle ``index`` (at ``base``) sits from its arrow's tip: None (at the tip)
        when point ``index`` has a drawn arrow; else its vector is too short to draw and the
        app moves the handle off the point's label, keeping that offset while it is held: the
        offset from the point itself."""
        points = [n for n in self.model.nodes if n.endswith(f"_point{index}")]
        if not points:
            return None
        point = np.array(self.model.nodes[points[-1]].position, dtype=float)
        try:
            batch = self.model.velocity_arrows()
        except KeyError:
            return base - point
        tol = 1e-5 * max(1.0, float(np.max(np.abs(point))))
        if np.any(np.max(np.abs(batch[:, 0] - point), axis=1) <= tol):
            return None
        return base - point

    def field_value(self, label: str) -> str:
        return str(self.model.gui_by_label(label)[1].value)

    # ---- what a student does -------------------------------------------------------------

    async def drag(self, index: int, poses: int, *, type_after: str | None = None,
                   answer_within: float | None = None) -> DragProbe:
        """Drag handle ``index`` through ``poses`` poses (50 ms apart) and release it; with
        ``type_after``, type that into the handle's field right after the release; with
        ``answer_within``, wait that long for the replies to every pose (else TimeoutError).
        """
        client = self.client
        assert client is not None
        gizmo = self.model.gizmo(index)
        base = client.gizmo_position(gizmo)
        radius = 0.1
        arrow = self.handle_arrow(index)
        if arrow is not None:  # a quarter of the handle's arrow
            radius = max(1e-3, 0.25 * float(np.linalg.norm(arrow[1] - arrow[0])))
        probe = DragProbe(self.model, offset=self.handle_offset(index, base))
        client.add_listener(probe.on_frame)
        phase = self.rng.uniform(0, 1000)
        await client.drag_start(gizmo)
        for k in range(poses):
            if gizmo not in self.model.nodes:  # the page was rebuilt under the pointer
                client.remove_listener(probe.on_frame)
                self.findings.actions["drag cut short"] += 1
                return probe
            pose = drag_path(base, radius, int(phase) + k)
            self.last_pose = pose
            probe.sent(k, pose)
            await client.drag_to(gizmo, pose)
            await asyncio.sleep(POSE_PERIOD)
        if gizmo not in self.model.nodes:
            client.remove_listener(probe.on_frame)
            self.findings.actions["drag cut short"] += 1
            return probe
        await client.drag_end(gizmo)
        label = self.main_field(index)
        if label is not None:
            uuid = self.model.gui_by_label(label)[0]
            self.expected.pop(uuid, None)  # the release writes the field
            self.released[uuid] = time.perf_counter()
        if type_after is not None and label is not None:
            await client.set_text(label, type_after)
            self.expected[uuid] = (label, type_after, time.perf_counter())
        try:
            if answer_within is not None:
                await client.wait_for(lambda: not probe.pending, answer_within,
                                      f"the replies to {poses} poses of a drag")
        except TimeoutError as exc:
            seen = [("arrow" if p.arrow_at is not None else "no arrow")
                    + ("+results" if p.html_at is not None else ", no results change")
                    for p in probe.pending]
            raise TimeoutError(f"{exc} ({'; '.join(seen)})") from None
        finally:
            client.remove_listener(probe.on_frame)
        self.findings.actions["drag" if type_after is None else "drag+type"] += 1
        return probe

    async def type_into(self, label: str, text: str, kind: str) -> None:
        assert self.client is not None
        uuid = self.model.gui_by_label(label)[0]
        await self.client.set_text(label, text)
        self.expected[uuid] = (label, text, time.perf_counter())
        self.findings.actions[kind] += 1

    async def pick_preset(self) -> None:
        client = self.client
        assert client is not None
        uuid, gui = self.model.gui_by_label("Preset")
        options = [o for o in gui.props.get("options", ()) if o != gui.value]
        if not options:
            return
        choice = self.rng.choice(options)
        before = client.traffic.frames
        gui.value = choice
        await client.send({"type": "GuiUpdateMessage", "uuid": uuid,
                           "updates": {"value": choice}})
        self.expected.clear()
        self.released.clear()
        await client.wait_for(lambda: client.traffic.frames > before, 60.0,
                              f"the preset {choice!r} to be shown")
        await client.wait_quiet(0.5, 60.0)
        self.findings.actions["preset"] += 1
        # An exercise opens in Solve mode (fixed data, no handles): most students explore.
        if self.rng.random() < 0.7:
            await self.explore()

    async def explore(self) -> None:
        """Press "Explore: show everything" if the tab shows an exercise in Solve mode."""
        client = self.client
        assert client is not None
        try:
            uuid, _ = self.model.gui_by_label(EXPLORE)
        except KeyError:
            return
        if self.model.gizmos():
            return  # already exploring (the button of an earlier build)
        before = client.traffic.frames
        await client.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": True}})
        await client.wait_for(lambda: client.traffic.frames > before, 60.0,
                              "a reply to pressing Explore")
        await client.wait_quiet(0.5, 60.0)
        self.findings.actions["explore"] += 1

    async def reconnect(self) -> None:
        await self.close()
        await self.connect()
        self.findings.actions["reconnect"] += 1

    async def step(self) -> None:
        """One random action, then a pause of 0.1–0.5 s."""
        roll = self.rng.random()
        fields = self.text_fields()
        gizmos = self.model.gizmos()
        if roll < 0.40 and gizmos:
            index = self.rng.randrange(len(gizmos))
            race = self.rng.random() < 0.3
            await self.drag(index, self.rng.randint(6, 30),
                            type_after=self.valid_text() if race else None)
        elif roll < 0.60 and fields:
            await self.type_into(self.rng.choice(fields), self.valid_text(), "type valid")
        elif roll < 0.85 and fields:
            await self.type_into(self.rng.choice(fields), self.hostile_text(), "type hostile")
        elif roll < 0.93 or not gizmos:
            if not gizmos and not fields and self.rng.random() < 0.5:
                await self.explore()
            else:
                await self.pick_preset()
        else:
            await self.reconnect()
        await asyncio.sleep(self.rng.uniform(0.1, 0.5))

    async def run(self, deadline: float) -> None:
        """Act until ``deadline`` (``time.perf_counter()``)."""
        await asyncio.sleep(self.rng.uniform(0, 1.0))
        while time.perf_counter() < deadline:
            assert self.client is not None
            if not self.client.is_open:
                self._note_broken("during the run")
                await self.connect()
            try:
                await self.step()
            except (TimeoutError, ConnectionError) as exc:
                self.findings.broken.append(f"student {self.cid}: {exc}")
                await self.reconnect()

    # ---- the end -------------------------------------------------------------------------

    async def finish(self, timeout: float = 60.0) -> None:
        """The checks at the end: still answering, the final state is the last input, and a
        value typed right after a release is kept."""
        client = self.client
        assert client is not None
        f = self.findings
        if not client.is_open:
            self._note_broken("at the end")
            f.unanswered.append(f"student {self.cid}: the tab is closed at the end")
            return
        await client.wait_quiet(1.0, timeout)
        # 1. Every field shows what the student last typed into it.
        for uuid, (label, text, when) in sorted(self.expected.items()):
            gui = self.model.gui.get(uuid)
            if gui is None:  # typed while a new preset was being built: that field is gone
                f.actions["typed into a field then removed"] += 1
                continue
            shown = str(gui.value)
            if shown != text:
                since = self.released.get(uuid)
                after = ("" if since is None else
                         f", {(when - since) * 1e3:.0f} ms after its handle was released")
                f.lost.append(f"student {self.cid}: field {label} shows {shown[:60]!r}, "
                              f"last typed {text[:60]!r}{after}")
        # 2. The tab answers a drag (its reply: the arrow at the pose and the results); an
        #    exercise in Solve mode has no handles: explore it first.
        try:
            await self.explore()
            await self.drag(0, 3, answer_within=timeout)
        except (TimeoutError, ConnectionError, KeyError) as exc:
            try:
                on = f" (on {self.field_value('Preset')!r})"
            except KeyError:
                on = ""
            f.unanswered.append(f"student {self.cid}: {exc}{on}")
            return
        # 3. Typed right after the release: that value stays, not the released pose.
        main = self.main_field(0)
        if main is None:
            return

        def tip() -> np.ndarray:  # of the handle's arrow
            arrow = self.handle_arrow(0)
            if arrow is None:
                raise KeyError("the first handle has no velocity arrow")
            return arrow[1]

        first = np.array([0.5, 0.25, -0.125])
        before = tip()
        await client.set_text(main, ", ".join(f"{x:g}" for x in first))
        try:
            await client.wait_for(lambda: not np.allclose(tip(), before), timeout,
                                  "the arrow to follow a typed value")
        except TimeoutError as exc:
            f.unanswered.append(f"student {self.cid}: {exc}")
            return
        await client.wait_quiet(0.5, timeout)
        seg = self.handle_arrow(0)
        assert seg is not None
        scale = float(np.linalg.norm(seg[1] - seg[0]) / np.linalg.norm(first))
        typed = self.valid_text()
        values = np.array([float(np.sqrt(2) / 4) if "sqrt" in x else float(x)
                           for x in typed.split(",")])
        want = seg[0] + scale * values
        await self.drag(0, 4, type_after=typed)
        released = self.last_pose

        def near(a: np.ndarray, b: np.ndarray) -> bool:
            return bool(np.allclose(a, b, rtol=1e-4, atol=1e-6 * max(scale, 1e-9)))

        # Until the server has applied one of the two, or has answered and gone quiet: an
        # app without "latest wins" (the minimal app: its pool threads take the session's
        # lock in any order) may end on an earlier pose, which is a wrong final state (in
        # ``lost``, below), not a tab that stopped answering (step 2 checked that).
        sent = client.traffic.frames
        deadline = time.perf_counter() + timeout
        while not (near(tip(), want) or near(tip(), released)):
            if not client.is_open:
                f.unanswered.append(f"student {self.cid}: closed during the final race check")
                return
            settled = (client.traffic.frames > sent
                       and time.perf_counter() - client.traffic.last_frame >= 2.0)
            if settled:
                break
            if time.perf_counter() > deadline:
                if client.traffic.frames == sent:
                    f.unanswered.append(f"student {self.cid}: no reply within {timeout:g} s "
                                        "to a release and a typed value")
                    return
                break
            await asyncio.sleep(0.05)
        await client.wait_quiet(2.0, timeout)
        shown = self.field_value(main)
        if shown != typed or not near(tip(), want):
            f.lost.append(f"student {self.cid}: typed {typed!r} into {main} right after "
                          f"releasing its handle; the field shows {shown!r} and the arrow ends "
                          f"at {np.round(tip(), 4).tolist()} (the typed value: "
                          f"{np.round(want, 4).tolist()}, the released pose: "
                          f"{np.round(released, 4).tolist()})")
        f.actions["final race check"] += 1


@dataclass
class SoakRun:
    """A whole soak: the students and what was found."""

    findings: Findings
    students: list[Student]
    seconds: float


async def soak(url: str, students: int, duration: float, seed: int = 8, *,
               findings: Findings | None = None,
               before_finish: Callable[[], Awaitable[None]] | None = None) -> SoakRun:
    """``students`` students act for ``duration`` seconds, then (after ``before_finish``,
    e.g. waiting until the server is idle) :meth:`Student.finish`; their tabs are left open
    (the caller measures, then :func:`leave`)."""
    findings = Findings() if findings is None else findings
    crowd = [Student(cid, url, findings, seed) for cid in range(students)]
    gate = asyncio.Semaphore(10)

    async def first_connect(s: Student) -> None:
        async with gate:
            await s.connect()

    await asyncio.gather(*(first_connect(s) for s in crowd))
    t0 = time.perf_counter()
    await asyncio.gather(*(s.run(t0 + duration) for s in crowd))
    seconds = time.perf_counter() - t0
    if before_finish is not None:
        await before_finish()
    await asyncio.gather(*(s.finish() for s in crowd))
    return SoakRun(findings, crowd, seconds)


async def leave(run: SoakRun) -> None:
    """Every student closes the tab."""
    await asyncio.gather(*(s.close() for s in run.students))
