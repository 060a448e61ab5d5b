"""What a tab exports: the current data as a problem file, the derivation as a web page.

* :func:`problem_document` — the JSON object ``python -m kinematics analyze`` reads
  (:mod:`kinematics.problem`): an exact vector as the text it was typed in (``"sqrt(2)/4, 0,
  1"``), any other as floats that read back to the very same numbers (``repr``), so the file
  gives the command line the data on screen, not a rounding of them.
* :func:`solution_page` — a standalone HTML page (MathML, the app's style sheet inline) of
  the chapter's computation for those data (:func:`scenes.derivation_html.derivation_html`).

Pure functions of a :class:`~scenes.state.State` (no viser).
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

from scenes.derivation_html import derivation_html
from scenes.results_html import esc
from scenes.state import State, derivation_of

if TYPE_CHECKING:
    from scenes.presets import Preset


PAGE_CSS = ("body { font-family: sans-serif; max-width: 60rem; margin: 2rem auto; "
            "padding: 0 1rem; } table.k8-data td, table.k8-data th { padding: 0.2rem 0.6rem; "
            "text-align: left; }")


def _rows(state: State, kind: str) -> list[Any]:
    rows: list[Any] = []
    for entry in state.vectors[kind]:
        if entry.exact is not None:
            rows.append(entry.text)
        else:
            rows.append([float(x) for x in entry.values])
    return rows


def problem_document(state: State, preset: Preset | None) -> dict[str, Any]:
    """The data of ``state`` as a problem object (:mod:`kinematics.problem`'s format)."""
    doc: dict[str, Any] = {}
    if preset is not None:
        doc["title"] = f"{preset.title} (from the app's preset {preset.id})"
        if preset.units:
            doc["units"] = dict(preset.units)
    doc["labels"] = list(state.labels)
    doc["points"] = _rows(state, "points")
    if state.wrench:
        doc["moments"] = _rows(state, "moments")
    else:
        doc["velocities"] = _rows(state, "velocities")
        if "accelerations" in state.vectors:
            doc["accelerations"] = _rows(state, "accelerations")
    if state.fixed_point is not None:
        doc["fixed_point"] = [float(x) for x in state.fixed_point]
    return doc


def problem_json(state: State, preset: Preset | None) -> bytes:
    return (json.dumps(problem_document(state, preset), ensure_ascii=False, indent=2,
                       allow_nan=False) + "\n").encode("utf-8")


def solution_page(state: State, preset: Preset | None, css: str = "") -> bytes:
    """The derivation of ``state`` as a page a browser shows on its own."""
    title = preset.title if preset is not None else state.preset_id
    d = derivation_of(state)
    body = (derivation_html(d, None) if d is not None
            else "<p>No derivation: the data have no result.</p>")
    data = "".join(
        f"<tr><th>{esc(label)}</th>"
        + "".join(f"<td>{esc(state.vectors[k][i].text)}</td>" for k in state.vectors)
        + "</tr>" for i, label in enumerate(state.labels))
    heads = "".join(f"<th>{esc(k)}</th>" for k in state.vectors)
    page = (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>Worked solution — {esc(title)}</title>"
        f"<style>{css}\n{PAGE_CSS}</style></head><body>"
        f"<h1>Worked solution — {esc(title)}</h1>"
        "<p>The chapter's computation (Angeles, ch. 8) for these data, step by step.</p>"
        f'<table class="k8-data"><tr><th></th>{heads}</tr>{data}</table>'
        f'<div class="k8-derivation">{body}</div></body></html>\n')
    return page.encode("utf-8")
