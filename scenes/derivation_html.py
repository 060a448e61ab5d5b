"""The derivation step by step as HTML with MathML (pure functions, no viser).

:func:`derivation_html` lays out a :class:`~kinematics.derivation.Derivation` — the data of
:func:`kinematics.derivation.derive`, computed in a worker — as the chapter's examples do: per
step a heading with its equations, each quantity as ``symbol = value`` in display MathML (the
value's fragment as the builder made it, matrices as ``<mtable>`` in stretchy brackets, the
offending entries boxed), the system row by row, and the step's verdict as an icon *and*
words. No sympy runs here: every number is already a string. Text that is ours (titles,
notes) is escaped all the same.
"""

from __future__ import annotations

from collections.abc import Collection

from kinematics.derivation import SYMBOLS, Derivation, Quantity, Reason, Status, Step, System
from scenes.math_text import math_element
from scenes.results_html import esc

__all__ = ["derivation_html", "quantity_html", "step_html", "system_html"]

_STATUS = {
    Status.COMPATIBLE: ("ok", "✔", "compatible"),
    Status.INCOMPATIBLE: ("bad", "✖", "not compatible"),
    Status.SOLVED: ("ok", "✔", "solved"),
    Status.SINGULAR: ("warn", "⚠", "singular"),
    Status.UNDETERMINED: ("warn", "⚠", "not determined"),
}
_REASONS = {
    Reason.TRACE_ZERO: "tr P = 0",
    Reason.TRACE_BRACKET: "tr P² = tr²P",
    Reason.COLLINEAR: "collinear points",
    Reason.NOT_THREE_POINTS: "needs exactly 3 points",
    Reason.ZERO: "zero",
    Reason.FIT: "best rigid fit (least squares)",
}


def quantity_html(q: Quantity) -> str:
    """``symbol = value`` in MathML (a block of its own), with its equation number beside."""
    symbol = SYMBOLS[q.key][1]
    fragment = f"<mrow>{symbol}<mo>=</mo>{q.mathml}</mrow>"
    eq = f' <span class="eq">({esc(q.equation)})</span>' if q.equation else ""
    marked = ' data-marked="true"' if q.marked else ""
    return (f'<div class="k8-quantity" data-key="{esc(q.key)}"{marked}>'
            f"{math_element(fragment, f'{q.symbol} = {q.text}')}{eq}</div>")


def system_html(system: System) -> str:
    """The equations one per row, aligned left."""
    rows = "".join(f"<mtr><mtd>{row}</mtd></mtr>" for row in system.rows_mathml)
    fragment = f'<mtable columnalign="left">{rows}</mtable>'
    return (f'<div class="k8-system">'
            f"{math_element(fragment, '; '.join(system.rows_text))}</div>")


def _status_html(step: Step) -> str:
    if step.status not in _STATUS:
        return ""
    cls, icon, word = _STATUS[step.status]
    if step.reason is not None:
        word += f": {_REASONS[step.reason]}"
        if step.reason is Reason.FIT:
            cls = "warn"
    return (f'<div class="verdict {cls}" role="status"><span class="icon" aria-hidden="true">'
            f"{icon}</span> <b>{esc(word)}</b></div>")


def step_html(step: Step) -> str:
    """One step: heading, verdict, quantities, system, note."""
    parts = [f'<h4>{esc(step.title)} <span class="eq">{esc(step.equations)}</span></h4>',
             _status_html(step)]
    parts += [quantity_html(q) for q in step.quantities]
    if step.system is not None:
        parts.append(system_html(step.system))
    if step.note:
        parts.append(f'<p class="note">{esc(step.note)}</p>')
    return (f'<section class="k8-step" data-step="{esc(step.key)}" '
            f'data-status="{esc(step.status.value)}">' + "".join(parts) + "</section>")


def derivation_html(d: Derivation, steps: Collection[str] | None = None,
                    pending: bool = False) -> str:
    """The whole derivation (or only the ``steps`` named, in the derivation's order);
    ``pending``: the exact one is being computed (the decimals are shown meanwhile)."""
    shown = [s for s in d.steps if steps is None or s.key in steps]
    kind = "exact" if d.exact else "decimals"
    head = f'<p class="k8-derivation-kind">{kind}'
    if d.fallback:
        head += f" — {esc(d.fallback)}"
    elif pending and not d.exact:
        head += " — the exact form is being computed…"
    head += "</p>"
    return (f'<div class="k8-derivation" data-exact="{str(d.exact).lower()}">{head}'
            + "".join(step_html(s) for s in shown) + "</div>")
