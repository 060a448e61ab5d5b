"""The exercise section of the panel: one answer field per part, Check and Reveal, the mode.

GUI handles only: what each part shows comes from :mod:`scenes.solve` (an
:class:`~scenes.solve.Attempt`, graded by the session on the server), what the student does
goes out through :class:`ExerciseCallbacks`. The answer and the worked solution of a part are
written into the page only once the part is earned (answered, revealed, or Explore); before
that its element is empty. Their exact forms come typeset from a worker process (the
session's ``answers``); until they arrive the panel writes the decimals (no sympy here).
Every element's HTML is sent only when it changes.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from scenes import fastprops
from scenes.results_html import esc
from scenes.solve_html import (
    UNANSWERED,
    PartProgress,
    answer_html,
    check_label,
    feedback_html,
    hint_of,
    solution_html,
)

if TYPE_CHECKING:
    from collections.abc import Collection, Mapping

    import viser

    from scenes.presets import Part, Preset

MODE_SOLVE_HTML = (
    '<div class="k8-mode" data-mode="solve"><b>✎ Solve mode</b> — only the given data are '
    "shown. Answer each part, then Check; Reveal shows its worked solution.</div>")
DATA_CHANGED_HTML = (
    '<div class="k8-mode" data-mode="changed" role="status"><b>⚠ Not the exercise\'s data</b>'
    " — the data were edited: the answers and worked solutions below are for the exercise's "
    "own data. <i>Reset to preset</i> brings them back.</div>")
"""Explore, after an edit or a drag: the parts' answers no longer describe the scene."""
MODE_EXPLORE_HTML = (
    '<div class="k8-mode" data-mode="explore"><b>🔍 Explore</b> — everything is shown; drag the '
    "handles or edit the data.</div>")


@dataclass(frozen=True)
class ExerciseCallbacks:
    """The student's actions (viser's thread pool; never the server's own assignments)."""

    check: Callable[[str, str], object]
    """(part label, the answer as typed or chosen)."""
    reveal: Callable[[str], object]
    explore: Callable[[], object]
    solve: Callable[[], object]
    """Back to Solve mode: the attempt starts again."""
    download: Callable[[], object]


@dataclass
class _PartWidgets:
    part: Part
    question: viser.GuiHtmlHandle
    field: Any
    check: viser.GuiButtonHandle
    reveal: viser.GuiButtonHandle
    feedback: fastprops.LazyHtml
    solution: fastprops.LazyHtml
    sent: dict[str, str]
    earned_html: str | None = None
    """The earned part's answer as last written (decimals until the typeset one comes)."""


def _question_html(part: Part) -> str:
    prompt = f' <span class="prompt">{esc(part.prompt)}</span>' if part.prompt else ""
    return (f'<div class="k8-question" data-part="{esc(part.label)}"><b>({esc(part.label)})'
            f"</b> {esc(part.question)}{prompt}</div>")


class ExercisePanel:
    """The exercise folder's content for one preset (rebuilt per preset and per mode)."""

    def __init__(self, gui: viser.GuiApi, folder: viser.GuiFolderHandle,
                 callbacks: ExerciseCallbacks) -> None:
        self.gui = gui
        self.folder = folder
        self.callbacks = callbacks
        self._handles: list[Any] = []
        self._parts: dict[str, _PartWidgets] = {}
        self.explore_mode = False
        self._changed: fastprops.LazyHtml | None = None

    def clear(self) -> None:
        for handle in self._handles:
            handle.remove()
        self._handles = []
        self._parts = {}
        self._changed = None

    def build(self, preset: Preset, explore: bool) -> None:
        """One block per part of ``preset``; the folder is hidden for a preset without."""
        self.clear()
        self.explore_mode = explore
        self.folder.visible = bool(preset.parts)
        if not preset.parts:
            return
        gui = self.gui
        with self.folder:
            self._handles.append(gui.add_html(MODE_EXPLORE_HTML if explore else MODE_SOLVE_HTML))
            if explore:
                self._changed = fastprops.LazyHtml(gui, self.folder)
                self._handles.append(self._changed)
                back = gui.add_button("Back to Solve (start again)", icon=None,
                                      hint="Hide the results and answer the parts yourself")
                back.on_click(self._clicked(self.callbacks.solve))
                self._handles.append(back)
            else:
                go = gui.add_button("Explore: show everything",
                                    hint="Counts as revealing every part")
                go.on_click(self._clicked(self.callbacks.explore))
                self._handles.append(go)
            for part in preset.parts:
                self._parts[part.label] = self._part(part)
            download = gui.add_button("Download my answers",
                                      hint="A JSON file that `python -m kinematics check` "
                                           "grades")
            download.on_click(self._clicked(self.callbacks.download))
            self._handles.append(download)

    def _part(self, part: Part) -> _PartWidgets:
        gui = self.gui
        question = gui.add_html(sys.intern(_question_html(part)))  # one copy for every tab
        label = f"({part.label}) answer"
        field: Any
        if part.input_kind == "yes_no":
            field = gui.add_dropdown(label, options=(UNANSWERED, "yes", "no"),
                                     initial_value=UNANSWERED, hint=part.prompt or None)
        elif part.input_kind == "choice":
            field = gui.add_dropdown(label, options=(UNANSWERED, *part.options),
                                     initial_value=UNANSWERED)
        else:
            field = gui.add_text(label, initial_value="", hint=hint_of(part),
                                 multiline=part.input_kind == "text")
        check = gui.add_button(check_label(part, PartProgress()))
        check.on_click(self._check(part.label, field))
        reveal = gui.add_button(f"Reveal ({part.label})", color="gray",
                                hint="Show this part's answer and worked solution")
        reveal.on_click(self._reveal(part.label))
        feedback = fastprops.LazyHtml(gui, self.folder)
        solution = fastprops.LazyHtml(gui, self.folder)
        self._handles += [question, field, check, reveal, feedback, solution]
        return _PartWidgets(part, question, field, check, reveal, feedback, solution, {})

    # ---- callbacks -----------------------------------------------------------------------

    def _clicked(self, action: Callable[[], object]) -> Callable[[Any], None]:
        def callback(event: Any) -> None:
            if event.client is not None:
                action()

        return callback

    def _check(self, label: str, field: Any) -> Callable[[Any], None]:
        def callback(event: Any) -> None:
            if event.client is None:
                return
            value = str(field.value)
            self.callbacks.check(label, "" if value == UNANSWERED else value)

        return callback

    def _reveal(self, label: str) -> Callable[[Any], None]:
        def callback(event: Any) -> None:
            if event.client is not None:
                self.callbacks.reveal(label)

        return callback

    # ---- per update ----------------------------------------------------------------------

    def update(self, progress: Mapping[str, PartProgress], earned: Collection[str],
               answers: Mapping[str, str] | None = None, *, data_changed: bool = False
               ) -> None:
        """Show the attempt (:class:`scenes.solve.Attempt`'s progress and earned parts):
        verdicts, attempts, and the earned parts' answers and solutions — ``answers[label]``
        as a worker typeset them, else (not arrived yet) the decimals — (only what changed
        is sent). ``data_changed``: the data on screen are no longer the exercise's (Explore):
        a note says the answers are for the exercise's own data."""
        if self._changed is not None:
            self._changed.content = DATA_CHANGED_HTML if data_changed else ""
        for label, w in self._parts.items():
            pp = progress[label]
            self._set(w, "feedback", feedback_html(w.part, pp))
            label_now = check_label(w.part, pp)
            if w.check.label != label_now:
                w.check.label = label_now
            if label in earned:
                typeset = None if answers is None else answers.get(label)
                if typeset is not None:
                    w.earned_html = typeset
                elif w.earned_html is None:  # laid out once per build, not on every drag
                    w.earned_html = answer_html(w.part, exact=False) + solution_html(w.part)
                self._set(w, "solution", w.earned_html)
            else:
                self._set(w, "solution", "")
            done = label in earned and (pp.revealed or pp.correct)
            if w.reveal.disabled != done:
                w.reveal.disabled = done

    def _set(self, w: _PartWidgets, key: str, html: str) -> None:
        if w.sent.get(key, "") == html:
            return
        handle = w.feedback if key == "feedback" else w.solution
        handle.content = sys.intern(html)  # the tabs that earned the same part share it
        w.sent[key] = html

    def labels(self) -> list[str]:
        return list(self._parts)
