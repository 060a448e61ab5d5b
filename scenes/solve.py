"""Solve mode of an exercise: the student's attempt, part by part, and what it lets the browser
see (pure: no viser).

:class:`Attempt` records, per part, the answers checked (the grades from
:func:`scenes.exercise.grade_part`), the attempts counted and whether the part was revealed.
A part is *earned* once answered correctly, revealed, or (free text) attempted: its data
(:attr:`~scenes.presets.Part.reveals`) become given, its scene elements (``shows``) and its
derivation steps (``steps``) are switched on, and its answer and worked solution may be sent.
:meth:`Attempt.view` is the one place that says what may be shown (a
:class:`~scenes.state.SolveView`); in Explore it is None (everything).

Its HTML is :mod:`scenes.solve_html`'s.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from kinematics.answer_keys import Feedback, Grade, Verdict
from scenes.answer_sheet import answers_document
from scenes.exercise import grade_part
from scenes.preset_parts import ELEMENT_ANSWERS
from scenes.presets import Preset
from scenes.solve_html import PartProgress, given_html
from scenes.state import SolveView

__all__ = ["Attempt", "PartProgress", "given_html", "has_parts", "opens_in_solve"]


def has_parts(preset: Preset) -> bool:
    return bool(preset.parts)


def opens_in_solve(preset: Preset) -> bool:
    """Exercises open in Solve mode; examples and demos in Explore."""
    return preset.kind == "exercise" and has_parts(preset)


@dataclass
class Attempt:
    """One student's work on one preset's parts."""

    preset: Preset
    explore: bool = False
    progress: dict[str, PartProgress] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for part in self.preset.parts:
            self.progress.setdefault(part.label, PartProgress())

    # ---- what the student did --------------------------------------------------------

    def check(self, label: str, response: str) -> Grade:
        """Grade ``response`` to part ``label`` on the server (KeyError: no such part)."""
        part = self.preset.part(label)
        pp = self.progress[label]
        if part.answer != "text" and part.expected is None:
            g = Grade(Verdict.UNGRADED, Feedback.UNGRADED, "Not graded: this part is a proof.")
        else:
            g = grade_part(self.preset, label, response, self.earned())
        if g.verdict is Verdict.UNPARSABLE:
            pp.error = g
            return g
        pp.error = None
        pp.response = response
        pp.grade = g
        pp.attempts += 1
        if g.correct:
            pp.correct = True
        return g

    def reveal(self, label: str) -> None:
        self.preset.part(label)
        pp = self.progress[label]
        pp.revealed = True
        pp.shown_first = pp.shown_first or not pp.correct

    def to_explore(self) -> None:
        """Explore: every part counts as revealed."""
        self.explore = True
        for pp in self.progress.values():
            pp.revealed = True
            pp.shown_first = pp.shown_first or not pp.correct

    # ---- what it allows ------------------------------------------------------------------

    def earned(self) -> set[str]:
        """Labels of the parts answered correctly, revealed, or (free text) attempted."""
        out = set()
        for part in self.preset.parts:
            pp = self.progress[part.label]
            if pp.revealed or pp.correct or (not part.graded and pp.attempts > 0):
                out.add(part.label)
        return out

    def is_earned(self, label: str) -> bool:
        return label in self.earned()

    def view(self) -> SolveView | None:
        """What may be shown: None in Explore (everything), else the given data (the
        question's and the earned parts'), the scene elements and derivation steps of the
        earned parts (an element that draws an unearned part's answer not:
        :data:`~scenes.preset_parts.ELEMENT_ANSWERS`)."""
        if self.explore:
            return None
        earned = self.earned()
        given = {k: list(v) for k, v in self.preset.given.items()}
        elements: set[str] = set()
        steps: list[str] = []
        for part in self.preset.parts:
            if part.label not in earned:
                continue
            for kind, names in part.reveals.items():
                for name in names:
                    given[kind][self.preset.labels.index(name)] = True
            elements.update(part.shows)
            steps += [s for s in part.steps if s not in steps]
        unearned = {part.answer for part in self.preset.parts if part.label not in earned}
        elements = {e for e in elements if unearned.isdisjoint(ELEMENT_ANSWERS.get(e, ()))}
        return SolveView({k: tuple(v) for k, v in given.items()}, frozenset(elements),
                         tuple(steps), frozenset(earned))

    def answers(self) -> dict[str, str]:
        """The last answer of every part (for "Download my answers")."""
        return {label: pp.response for label, pp in self.progress.items() if pp.response}

    def shown_first(self) -> list[str]:
        """The graded parts whose answer was shown before they were answered correctly."""
        return [p.label for p in self.preset.parts
                if p.graded and self.progress[p.label].shown_first]

    def document(self) -> dict[str, Any]:
        return answers_document(self.preset.id, self.answers(), revealed=self.shown_first())
