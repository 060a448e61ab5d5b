"""Nothing that answers a part reaches the browser before it is earned — checked on the wire.

For every exercise preset a websocket client (tests/loadclient.py, viser's own protocol)
opens the exercise and records every message the server sends. Before any part is earned none
of the parts' answers may be in them: neither the exact forms as the preset file writes them
(``2*sqrt(3)/3``, and the typed form of the whole answer) nor the decimals of their components
to 3, 4, 5 and 6 significant figures, nor the worked solutions' text; no results block, no
verdict in the scene, no ω / ISA / minimum-speed drawing, no arrow for a datum the question asks
for. Then the parts are revealed one by one: each one's answer and worked solution arrive,
the later parts' still do not. A second tab goes to Explore at once: everything arrives.

The data the question gives legitimately hold numbers: an answer string that also occurs in
the question's own text or given data (or in an earlier part already earned) cannot tell a
leak and is skipped (printed: run with ``-s`` to see them; e.g. Exercise 8.2 (c), whose answer
(1, 1, 1) is also a given datum).
"""

from __future__ import annotations

import asyncio
import re
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

from kinematics.display import exact_text, format_float, vector_text
from scenes.math_text import typeset
from scenes.presets import Part, Preset, load_presets
from scenes.results_html import esc, preset_heading, preset_option
from scenes.solve_html import answer_text
from scenes.view import vector_name
from tests.bench.servers import APP, Server, start_server
from tests.loadclient import Frame, ViserClient, connect_ready

PRESETS = load_presets()
EXERCISES = [pid for pid, p in PRESETS.items() if p.kind == "exercise" and p.parts]
FIGURES = (3, 4, 5, 6)
SHOWN_FIGURES = 4
"""The decimals the answer line shows (format_float's default)."""


@pytest.fixture(scope="module")
def app_server() -> Iterator[Server]:
    server = start_server(APP, name="app")
    try:
        yield server
    finally:
        server.stop()
    assert "Traceback" not in server.stderr(), server.stderr()


# ----------------------------------------------------------------------------- strings


def strings_of(obj: Any, out: list[str]) -> None:
    """Every string in a decoded message (keys too), depth first."""
    if isinstance(obj, str):
        out.append(obj)
    elif isinstance(obj, dict):
        for k, v in obj.items():
            strings_of(k, out)
            strings_of(v, out)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            strings_of(v, out)


class Recorder:
    def __init__(self) -> None:
        self.messages: list[dict[str, Any]] = []

    def __call__(self, frame: Frame) -> None:
        self.messages.extend(frame.messages)

    def text(self) -> str:
        out: list[str] = []
        for m in self.messages:
            strings_of(m, out)
        return "\n".join(out)


def _flat(values: Any) -> list[float]:
    if isinstance(values, dict):  # a line: point, direction
        return _flat(values["point"]) + _flat(values["direction"])
    return [float(x) for x in np.ravel(np.asarray(values, dtype=float))]


def _written(part: Part) -> list[str]:
    """The exact entries of the expected value as the file writes them."""
    e = part.expected
    if part.answer == "line_of_action":
        return [str(x) for key in ("point", "direction") for x in e[key]]
    if part.answer == "min_speed_set":
        return [str(x) for row in e for x in row]
    if isinstance(e, (list, tuple)):
        return [str(x) for x in e]
    return [str(e)]


def _exact_forms(part: Part) -> list[str]:
    """The entries as the app writes exact numbers (√ etc., the MathML's plain text)."""
    ex = part.expected_exact
    if ex is None:
        return []
    if part.answer == "line_of_action":
        rows = [ex["point"], ex["direction"]]
    elif part.answer == "min_speed_set":
        rows = list(ex)
    elif isinstance(ex, (list, tuple)):
        rows = [ex]
    else:
        return [exact_text(ex)]
    return [vector_text(list(r)) for r in rows] + [exact_text(x) for r in rows for x in r]


def _specific(text: str) -> bool:
    """A string that names a value, not one that occurs anywhere (0, 1, 1/2, −1, 0.5)."""
    digits = re.sub(r"[^0-9]", "", text)
    return len(digits) >= 3 or bool(re.search(r"sqrt|√", text))


def _decimals(x: float) -> list[str]:
    forms = []
    for k in FIGURES:
        s = format_float(x, k)
        forms += [s, s.replace("−", "-")]
    return forms


def answer_strings(part: Part) -> list[str]:
    """Strings that would give part's answer away (none for yes/no and choice parts: their
    words are those of the field; their verdicts are checked as the results/scene verdicts)."""
    if part.expected is None or part.input_kind in ("yes_no", "choice"):
        return []
    out = [w for w in _written(part) if _specific(w)]
    out += [f for f in _exact_forms(part) if _specific(f)]
    typed = answer_text(part)
    if typed is not None and _specific(typed):
        out.append(typed)
    for x in _flat(part.expected_value):
        out += [d for d in _decimals(x) if _specific(d)]
    return sorted(set(out))


def solution_snippet(part: Part) -> str | None:
    """The longest run of plain text of the typeset worked solution (what the page gets)."""
    if not part.explanation.strip():
        return None
    html = typeset(part.explanation.strip())
    runs = [r for r in re.split(r"<[^>]*>", html) if len(r.strip()) >= 12]
    return max(runs, key=len) if runs else None


def shown_strings(part: Part) -> list[str]:
    """What must arrive once the part is earned: its answer as typed, its decimals as shown,
    and its worked solution."""
    out = []
    typed = answer_text(part)
    if typed is not None and part.input_kind not in ("yes_no", "choice"):
        out.append(esc(typed))
        out += [format_float(x) for x in _flat(part.expected_value) if _specific(format_float(x))]
    snippet = solution_snippet(part)
    if snippet is not None:
        out.append(snippet)
    return out


def question_corpus(preset: Preset) -> str:
    """What the question itself shows: title, summary, questions, the given data (as written,
    as the app writes them, and their decimals)."""
    texts = [preset.title, preset.summary, preset.reconstructed or "", preset_option(preset),
             preset_heading(preset)]
    texts += [p.question + " " + (p.prompt or "") for p in preset.parts]
    given = preset.given
    for kind, flags in given.items():
        written = getattr(preset, f"{kind}_text")
        exact = getattr(preset, f"{kind}_exact")
        values = getattr(preset, kind)
        for i, ok in enumerate(flags):
            if not ok:
                continue
            texts.append(", ".join(written[i]))
            texts += list(written[i])
            if exact is not None:
                texts.append(vector_text(list(exact[i])))
                texts += [exact_text(x) for x in exact[i]]
            for x in values[i]:
                texts += _decimals(float(x))
    if preset.fixed_point is not None:
        texts += _decimals(0.0) + [str(x) for x in preset.fixed_point_text or ()]
        texts += [d for x in preset.fixed_point for d in _decimals(float(x))]
    return "\n".join(texts)


def earned_corpus(preset: Preset, labels: set[str]) -> str:
    texts = []
    for part in preset.parts:
        if part.label in labels:
            texts += [part.explanation, typeset(part.explanation.strip()),
                      answer_text(part) or ""]
            texts += shown_strings(part) + answer_strings(part)
            for kind, names in part.reveals.items():
                values = getattr(preset, kind)
                written = getattr(preset, f"{kind}_text")
                for name in names:
                    i = preset.labels.index(name)
                    texts += [", ".join(written[i]), *written[i]]
                    texts += [d for x in values[i] for d in _decimals(float(x))]
    return "\n".join(texts)


RESULT_MARKS = ('class="k8-results', 'class="k8-solution', 'class="k8-answer',
                'class="k8-derivation', 'class="solution"')
"""Markup only results blocks, answers and worked solutions carry (the Problem section's
worked solutions are <details class="solution">)."""


def label_texts(rec: Recorder) -> set[str]:
    """Every text a scene label was given (labels are drawn in the canvas)."""
    out = set()
    for m in rec.messages:
        if m.get("type") == "LabelMessage":
            out.add(str(m["props"].get("text", "")))
        elif m.get("type") == "SceneNodeUpdateMessage" and "text" in (m.get("updates") or {}):
            out.add(str(m["updates"]["text"]))
    return out


# ----------------------------------------------------------------------------- driving


async def click(client: ViserClient, label: str) -> None:
    """Press the button labelled ``label``; return once the server's reply has settled."""
    uuid, _ = client.model.gui_by_label(label)
    before = client.traffic.frames
    await client.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": True}})
    await client.wait_for(lambda: client.traffic.frames > before, 20.0,
                          f"a reply to pressing {label!r}")
    await client.wait_quiet(0.4, 20.0)


async def open_exercise(url: str, preset_id: str) -> tuple[ViserClient, Recorder]:
    client, _ = await connect_ready(url)
    # The tab opens on an example: its late exact forms are not the exercise's messages.
    await client.wait_for(lambda: "computing the exact forms" not in client.model.results_html,
                          60.0, "the first preset's exact forms")
    await client.wait_quiet(0.3, 20.0)
    rec = Recorder()
    client.add_listener(rec)
    await client.set_text("Preset", preset_option(PRESETS[preset_id]))
    await client.wait_for(lambda: any(
        preset_heading(PRESETS[preset_id]) in c for c in rec.text().splitlines()), 20.0,
        f"the panel to show {preset_id}")
    await client.wait_quiet(0.5, 20.0)
    return client, rec


def velocity_arrow_count(client: ViserClient, preset: Preset) -> int:
    """Arrows of the point-vector batch that start at a point (the ISA's arrows share the
    batch and start elsewhere)."""
    try:
        arrows = client.model.velocity_arrows()
    except KeyError:
        return 0
    points = np.asarray(preset.points, dtype=float)
    starts = arrows[:, 0]
    return int(sum(np.min(np.linalg.norm(points - s, axis=1)) < 1e-5 for s in starts))


def check_absent(text: str, preset: Preset, parts: list[Part], legit: str,
                 when: str) -> list[str]:
    """Assert no specific answer string of ``parts`` is in ``text``; returns those skipped."""
    skipped = []
    for part in parts:
        for s in answer_strings(part):
            if s in legit:
                skipped.append(f"({part.label}) {s!r}")
                continue
            assert s not in text, (f"{preset.id} {when}: the answer {s!r} of part "
                                   f"({part.label}) was sent")
        snippet = solution_snippet(part)
        if snippet is not None and snippet not in legit:
            assert snippet not in text, (f"{preset.id} {when}: the worked solution of "
                                         f"({part.label}) was sent")
    return skipped


def check_present(text: str, preset: Preset, parts: list[Part], when: str) -> None:
    for part in parts:
        for s in shown_strings(part):
            assert s in text, f"{preset.id} {when}: {s!r} of part ({part.label}) is missing"


@pytest.mark.parametrize("preset_id", EXERCISES)
def test_nothing_answering_a_part_is_sent_before_it_is_earned(app_server: Server,
                                                               preset_id: str) -> None:
    preset = PRESETS[preset_id]
    parts = list(preset.parts)
    given_corpus = question_corpus(preset)

    async def run() -> None:
        client, rec = await open_exercise(app_server.url, preset_id)
        try:
            text = rec.text()
            skipped = check_absent(text, preset, parts, given_corpus, "in Solve mode")
            # Skipped (they occur in the question itself, so they cannot tell a leak),
            # e.g. Exercise 8.2 (c), whose answer (1, 1, 1) is also a given datum.
            if skipped:
                print(f"{preset_id}: skipped (in the question's own text or data): {skipped}")
            # Always checked: every part's worked solution; for Exercise 8.2 (ω = (1, 1, 1),
            # pitch 1) nothing of the values is specific enough, only the solutions and the
            # absence of results, verdicts and drawings below.
            for mark in RESULT_MARKS:
                assert mark not in text, f"{preset_id}: {mark!r} sent in Solve mode"
            # Scene labels: the points' names, the origin, a fixed point, the points the
            # question names (marks), the names of the GIVEN data's arrows (ṗ1 when ṗ1 is
            # given); no verdict, no ω, no ISA, no minimum speed, no centroid, no name of an
            # arrow the question asks for.
            symbols = {"velocities": "ṗ", "accelerations": "p̈", "moments": "n"}
            arrow_names = {vector_name(symbols[kind], label)
                           for kind, flags in preset.given.items() if kind in symbols
                           for label, given in zip(preset.labels, flags) if given}
            allowed = {*preset.labels, "O", "fixed point", "", *arrow_names,
                       *(mark for mark, _ in preset.marks)}
            assert label_texts(rec) <= allowed, (preset_id, label_texts(rec) - allowed)
            # No arrow for a datum the question asks for; no ω, ω̇ or force drawn.
            main = "moments" if preset.moments is not None else "velocities"
            field = np.asarray(getattr(preset, main), dtype=float)
            drawn = np.linalg.norm(field, axis=1) > 0  # a zero vector has no arrow
            assert velocity_arrow_count(client, preset) == int(
                sum(drawn & np.asarray(preset.given[main]))), preset_id
            omega = [n for n in client.model.arrows() if n.endswith("_omega")]
            assert all(len(client.model.arrows()[n]) == 0 for n in omega), preset_id
            assert not client.model.gizmos(), f"{preset_id}: drag handles in Solve mode"
            # Presentation mode draws the scene again, as Solve mode drew it: a drag handle
            # at the tip of an asked-for arrow would show where the arrow ends.
            await click(client, "Presentation mode")
            assert not client.model.gizmos(), f"{preset_id}: drag handles when presenting"
            assert label_texts(rec) <= allowed, (preset_id, label_texts(rec) - allowed)
            assert velocity_arrow_count(client, preset) == int(
                sum(drawn & np.asarray(preset.given[main]))), preset_id

            earned: set[str] = set()
            for k, part in enumerate(parts):
                before = len(rec.messages)
                await click(client, f"Reveal ({part.label})")
                assert len(rec.messages) > before, f"{preset_id}: nothing after Reveal"
                earned.add(part.label)
                text = rec.text()
                check_present(text, preset, [part], f"after Reveal ({part.label})")
                legit = given_corpus + "\n" + earned_corpus(preset, earned)
                check_absent(text, preset, parts[k + 1:], legit,
                             f"after Reveal ({part.label})")
            # Every part revealed: the asked data are all given now.
            assert velocity_arrow_count(client, preset) == int(sum(drawn)), preset_id
        finally:
            await client.close()

        # A second tab goes to Explore at once: everything arrives.
        client, rec = await open_exercise(app_server.url, preset_id)
        try:
            await click(client, "Explore: show everything")
            await client.wait_for(lambda: "k8-results" in rec.text(), 20.0, "the results")
            text = rec.text()
            check_present(text, preset, parts, "after Explore")
            assert client.model.gizmos(), f"{preset_id}: no drag handles in Explore"
        finally:
            await client.close()

    asyncio.run(run())
