"""The panel's HTML (scenes.results_html), rendered from plain data without a browser: what the
results say for the book's examples, the named blocks an update can send one by one, and the
escaping of every text that comes from a preset file or from the user.
"""

from __future__ import annotations

import json
import re
from html import unescape
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from kinematics.errors import ExpressionError
from scenes.exact_worker import compute_forms
from scenes.presets import load_presets
from scenes.results_html import (
    LONG_EXACT,
    Units,
    about_html,
    errors_html,
    results_blocks,
    results_html,
)
from scenes.state import (
    ExactForms,
    Results,
    State,
    VectorEntry,
    compute,
    exact_key,
    read_entry,
    state_from_preset,
)

PRESETS = load_presets()
SNAPSHOT = Path(__file__).parent / "data" / "results_html_6ab9b0a.json"


def forms_of(state: State) -> ExactForms:
    key = exact_key(state)
    assert key is not None
    return compute_forms(key)


def rendered(preset_id: str, *, exact: bool = False, pending: bool = False
             ) -> tuple[list[tuple[str, str]], str]:
    state = state_from_preset(PRESETS[preset_id])
    results = compute(state, None)
    forms = forms_of(state) if exact else None
    units = Units(PRESETS[preset_id])
    return results_blocks(results, units, forms, pending), results_html(results, units, forms,
                                                                         pending)


# ----------------------------------------------------------------------------- blocks


def test_results_html_is_its_blocks_in_order() -> None:
    for preset_id in PRESETS:
        blocks, html = rendered(preset_id)
        keys = [key for key, _ in blocks]
        assert len(keys) == len(set(keys)), (preset_id, keys)  # a key names one block
        assert all(text for _, text in blocks), preset_id  # empty blocks are left out
        assert html == '<div class="k8-results">' + "".join(t for _, t in blocks) + "</div>"


def test_blocks_of_a_motion_and_of_a_wrench() -> None:
    blocks, _ = rendered("example-8.3.1")
    keys = [key for key, _ in blocks]
    assert keys[:3] == ["velocity", "omega", "screw"]
    assert "acceleration" in keys and keys[-1] == "conditions"
    wrench, _ = rendered("exercise-8.11")
    assert [key for key, _ in wrench][:2] == ["moments", "wrench"]
    collinear, _ = rendered("demo-8.3-collinear")
    assert dict(collinear)["collinear"].startswith('<div class="verdict warn"')
    assert "screw" not in dict(collinear)  # no axis when ω is not determined


def test_a_drag_changes_only_the_blocks_whose_values_changed() -> None:
    """The seam for sending only what changed: blocks are keyed, so two renders can be
    compared block by block."""
    state = state_from_preset(PRESETS["example-8.3.1"])
    units = Units(PRESETS["example-8.3.1"])
    before = dict(results_blocks(compute(state, None), units))
    # Example 8.3.1's points lie in the plane z = 0: a change of p̈1 along z leaves every
    # (p̈i − p̈j)·(pi − pj) alone, so the accelerations stay compatible and only ω̇ changes;
    # ω and the screw axis do not depend on accelerations at all.
    acc = state.vectors["accelerations"][0]
    moved = state.with_entry(("accelerations", 0), VectorEntry(
        "moved", acc.values + np.array([0.0, 0.0, 1e-3]), None))
    after = dict(results_blocks(compute(moved, None), units))
    changed = {k for k in before.keys() | after.keys() if before.get(k) != after.get(k)}
    assert changed == {"omega"}  # the block of the ω and ω̇ rows


@pytest.mark.parametrize("preset_id", ["example-8.2.1a", "example-8.3.1"])
def test_drag_steps_of_incompatible_data_leave_the_notes_alone(preset_id: str) -> None:
    """Two drag steps of ṗ1 that leave the data incompatible (Example 8.2.1 (a) is; 8.3.1's
    accelerations become so too): the verdicts give the residuals, the headings and the ω̇
    row say 'best rigid fit', and the notes do not repeat them, so the residuals change the
    verdicts and not the notes (sent again at every step when they quoted the residuals)."""
    preset = PRESETS[preset_id]
    state = state_from_preset(preset)
    units = Units(preset)
    v = state.vectors["velocities"][0]
    steps = []
    for k in (1, 2):
        moved = state.with_entry(("velocities", 0), VectorEntry(
            "moved", v.values + k * np.array([0.0, 0.03, 0.09]), None))
        steps.append(dict(results_blocks(compute(moved, None), units)))
    first, second = steps
    assert "residual" in first["velocity"] and "best rigid fit" in first["omega"]
    assert first["velocity"] != second["velocity"]  # the residual changed
    assert first.get("notes") == second.get("notes")
    assert "not compatible" not in first.get("notes", "")
    if preset.accelerations is not None:
        assert "Accelerations incompatible" in first["acceleration"]
        assert first["acceleration"] != second["acceleration"]
        assert 'ω̇, robust form <span class="fit-badge">best rigid fit</span>' in first["omega"]


def test_exact_forms_and_the_pending_note() -> None:
    blocks, html = rendered("example-8.3.1", exact=True)
    assert 'aria-label="½(−1, √2, 0)"' in dict(blocks)["omega"]  # Example 8.3.1: ω exact
    assert "pending" not in dict(blocks)
    pending, _ = rendered("example-8.3.1", pending=True)
    assert dict(pending)["pending"] == (
        '<p class="pending" role="status"><b>Updating…</b> computing the exact forms '
        "(the decimals shown are up to date)</p>")


def _snapshot_cases() -> list[str]:
    return sorted(json.loads(SNAPSHOT.read_text(encoding="utf-8"))["html"])


@pytest.mark.parametrize("case", _snapshot_cases())
def test_exact_forms_from_the_worker_render_as_the_in_process_path_did(
        case: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """The HTML of every preset, and of typed edits with radicals and π, with the exact
    forms laid out by the worker function and pasted as strings, is the HTML main rendered
    with sympy in the serving process (6ab9b0a; tests/data/results_html_6ab9b0a.json).
    The snapshot has the exact vectors as columns, as they were laid out then (issue 9 made
    them rows: test_exact_vectors_are_rows_as_the_decimals_are)."""
    import kinematics.display
    import scenes.exact_worker

    monkeypatch.setattr(scenes.exact_worker, "mathml_row_vector",
                        kinematics.display.mathml_vector)
    expected = json.loads(SNAPSHOT.read_text(encoding="utf-8"))["html"][case]
    preset_id, _, edit = case.partition(" ")
    state = state_from_preset(PRESETS[preset_id])
    if edit:
        field, _, text = edit.partition(" = ")
        kind, index = field.rstrip("]").split("[")
        state = state.with_entry((kind, int(index)), read_entry(text, field))
    html = results_html(compute(state, None), Units(PRESETS[preset_id]), forms_of(state))
    for before, now in RENAMED_SINCE_SNAPSHOT:
        expected = expected.replace(before, now)
    # Since the snapshot: a long exact form is set in a box of its own (scrolls sideways).
    boxed = re.findall(r'<span class="long-exact"><math aria-label="([^"]*)">', html)
    assert all(len(unescape(label)) > LONG_EXACT for label in boxed)
    html = re.sub(r'<span class="long-exact">(<math .*?</math>)</span>', r"\1", html)
    # Since the snapshot: the conditions' matrix is shown in a panel folder of its own (its
    # title is the folder's), not in a <details> that closed at every update.
    expected = re.sub(r'<details class="conditions"><summary>[^<]*</summary>(.*?)</details>',
                      r'<div class="conditions">\1</div>', expected)
    # ... and the note "The velocities are not compatible…" is not repeated under Notes
    # (the verdict gives the residual, the headings' badge the best rigid fit).
    expected = re.sub(r"<li>⚠ The velocities are not compatible with a rigid motion[^<]*</li>",
                      "", expected)
    # ... nor the accelerations' when ω̇ is their best fit: the ω̇ row says it.
    acc_note = re.compile(r"<li>⚠ The accelerations are not compatible with a rigid motion "
                          r"[^<]*ω̇ shown is the best rigid fit[^<]*</li>")
    if acc_note.search(expected):
        expected = acc_note.sub("", expected).replace(
            "ω̇, robust form<br>", 'ω̇, robust form <span class="fit-badge">best rigid fit'
            "</span><br>")
    expected = expected.replace('<h4>Notes</h4><ul class="warnings"></ul>', "")
    # ... and a vector of decimals is its text in the formulas' fonts, not MathML.
    expected = FLOAT_VECTOR_MATHML.sub(r'<span class="k8-num">\1</span>', expected)
    # ... and a matrix of decimals an HTML table of their text.
    expected = FLOAT_MATRIX_MATHML.sub(_as_table, expected)
    assert html == expected


FLOAT_VECTOR_MATHML = re.compile(
    r'<math aria-label="([^"]*)"><mo>\(</mo>'
    r"(?:<mn>[^<]*</mn>|<mrow><mo>−</mo><mn>[^<]*</mn></mrow>|<mo>,</mo>)*<mo>\)</mo></math>")
"""A vector of decimals as main rendered it at the snapshot (MathML with an <mn> each)."""
FLOAT_MATRIX_MATHML = re.compile(
    r'<math aria-label="[^"(][^"]*"><mrow><mo>\[</mo><mtable>(.*?)</mtable><mo>\]</mo></mrow>'
    r"</math>")
"""... and a matrix of decimals (its label has no parentheses, an exact column vector's has)."""


def _as_table(match: re.Match[str]) -> str:
    cells = re.sub(r"<mrow><mo>−</mo><mn>([^<]*)</mn></mrow>", r"<mn>−\1</mn>", match[1])
    for mathml, html in (("<mtr>", "<tr>"), ("</mtr>", "</tr>"), ("<mtd><mn>", "<td>"),
                         ("</mn></mtd>", "</td>")):
        cells = cells.replace(mathml, html)
    return f'<table class="k8-mat">{cells}</table>'


RENAMED_SINCE_SNAPSHOT = (
    # Issue 9: the axis's speed is not the body's slowest speed (stated under the axis);
    # every ω/ω̇ row names its equation.
    ("minimum speed |p|‖ω‖", "speed on the axis |p|‖ω‖"),
    ("ω̇, robust form<br><small>(8.33)</small>",
     "ω̇, robust form<br><small>ω̇ = 2J⁻¹vect(P̈Pᵀ − Ω²R) (8.33)</small>"),
)
"""The row names changed on purpose since the snapshot; nothing else in it may change."""


def test_a_timed_out_exact_form_leaves_the_decimals_and_says_so() -> None:
    state = state_from_preset(PRESETS["example-8.3.1"])
    key = exact_key(state)
    assert key is not None
    floats, _ = rendered("example-8.3.1")
    blocks = dict(results_blocks(compute(state, None), Units(PRESETS["example-8.3.1"]),
                                 ExactForms(key, timed_out=True)))
    assert blocks.pop("pending").startswith('<p class="pending">no exact forms: they took too')
    assert blocks == dict(floats)


def test_a_refused_state_renders_the_core_s_message() -> None:
    state = state_from_preset(PRESETS["example-8.2.1c"])
    results = Results(state, error="points[1]: expected 3 components, got 2")
    blocks = results_blocks(results, Units(None))
    assert [key for key, _ in blocks] == ["error"]
    assert "Cannot analyse these data:" in blocks[0][1]
    assert "points[1]: expected 3 components, got 2" in blocks[0][1]


# ----------------------------------------------------------------------------- escaping


def test_preset_text_is_escaped() -> None:
    evil = "<img src=x onerror=alert(1)>"
    preset = SimpleNamespace(
        id="x", kind="demo", number="1", title=evil, summary=evil, units={"length": evil},
        reconstructed=evil,
        parts=(SimpleNamespace(label=evil, question=evil),))
    html = about_html(preset)
    assert "<img" not in html and "&lt;img src=x onerror=alert(1)&gt;" in html


def test_user_text_is_escaped_in_errors() -> None:
    state = State("x", ["<b>P1</b>"], {"velocities": [VectorEntry("", np.zeros(3), None)]})
    err = ExpressionError("bad <script>", "<script>alert(1)</script>", 0)
    html = errors_html({("velocities", 0): err}, state.labels)
    assert "<script>" not in html and "&lt;script&gt;" in html and "<b>P1" not in html


def test_a_long_refused_entry_is_quoted_around_its_fault_not_whole() -> None:
    """A 5 000-character paste: the message quotes 60 characters around the character at
    fault (marked), with ellipses, and says which character it is."""
    from scenes.results_html import EXCERPT

    state = State("x", ["P1"], {"velocities": [VectorEntry("", np.zeros(3), None)]})
    text = "1" * 3000 + "x" + "2" * 1999
    html = errors_html({("velocities", 0): ExpressionError("unknown", text, 3000)},
                       state.labels)
    quoted = html.split("<code>")[1].split("</code>")[0]
    assert quoted.startswith("…") and quoted.endswith("…")
    assert '<mark class="bad-char">x</mark>' in quoted and "at character 3001" in html
    assert quoted.count("1") + quoted.count("2") == EXCERPT - 1
    whole = errors_html({("velocities", 0): ExpressionError("too long", text, None)},
                        state.labels)
    assert "1" * EXCERPT + "…" in whole and "1" * (EXCERPT + 1) not in whole
    short = errors_html({("velocities", 0): ExpressionError("unknown", "1, x, 2", 3)},
                        state.labels)
    assert '<code>1, <mark class="bad-char">x</mark>, 2</code>' in short


def test_results_escape_labels() -> None:
    state = State("x", ["<i>A</i>", "B", "C"], {
        "points": [VectorEntry("", np.array(p, float), None)
                   for p in ([0, 0, 0], [0, 1, 0], [0, 1, 1])],
        "velocities": [VectorEntry("", np.array(v, float), None)
                       for v in ([1, 1, 0], [1, 0, 1], [-1, 0, 1])],
    })
    results = compute(state, None)
    assert isinstance(results, Results) and not results.analysis.velocity.compatible
    html = results_html(results, Units(None))
    assert "<i>A</i>" not in html and "&lt;i&gt;A&lt;/i&gt;" in html


def test_units_of_exercise_8_13() -> None:
    units = Units(PRESETS["exercise-8.13"])
    assert (units.length, units.velocity, units.omega) == ("mm", "mm/s", "rad/s")


def test_worked_solutions_are_shown_folded_and_escaped() -> None:
    preset = PRESETS["example-8.3.1"]
    html = about_html(preset)
    assert html.count('<details class="solution">') == len(preset.parts)
    assert "Worked solution" in html
    from types import SimpleNamespace

    evil = SimpleNamespace(**{**{k: getattr(preset, k) for k in ("kind", "number", "title",
                                                                "summary", "units")},
                              "reconstructed": None,
                              "parts": (SimpleNamespace(
                                  label="a", question="q",
                                  explanation="<img src=x onerror=alert(1)>"),)})
    assert "<img" not in about_html(evil)


def test_exact_vectors_are_rows_as_the_decimals_are() -> None:
    """One orientation in the results: an exact vector is written as a row, ½(−1, √2, 0),
    like its decimals (−0.5, 0.7071, 0) beside it — no column vectors (no <mtable>)."""
    blocks, _ = rendered("example-8.3.1", exact=True)
    for key in ("omega", "screw"):
        assert "<mtable>" not in dict(blocks)[key], key
    omega = dict(blocks)["omega"]
    assert ('<math aria-label="½(−1, √2, 0)"><mrow><mfrac><mrow><mn>1</mn></mrow><mrow><mn>2'
            '</mn></mrow></mfrac><mo>⁢</mo><mrow><mo>(</mo><mrow><mo>−</mo><mn>1</mn></mrow>'
            '<mo>,</mo><msqrt><mn>2</mn></msqrt><mo>,</mo><mn>0</mn><mo>)</mo></mrow></mrow>'
            '</math>') in omega, omega


def test_a_long_exact_form_gets_a_box_of_its_own_a_short_one_does_not() -> None:
    """A long exact form (Example 8.3.1's P₀′ after ṗ1 = (0, 0, √2/3)) is set smaller in a
    box that scrolls sideways, so that it neither runs off the panel nor squeezes the names'
    column; a short one stays inline."""
    from scenes.results_html import exact_math
    from scenes.state import ExactValue

    long = ExactValue("<mn>1</mn>", "(1600675376 + 732093948√2 − 36472644√3)/705754194036",
                      (0.0022,))
    short = ExactValue("<mn>1</mn>", "(1, −1, 1)", (1.0, -1.0, 1.0))
    assert exact_math(long).startswith('<span class="long-exact"><math')
    assert exact_math(short).startswith("<math")
