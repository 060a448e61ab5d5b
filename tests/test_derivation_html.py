"""The derivation and the worked solutions as HTML + MathML: well-formed, escaped, verdicts in
words beside their icons, offending entries marked, and the book's notation typeset without
losing a character of the text."""

from __future__ import annotations

import html
import re
import xml.etree.ElementTree as ET

from hypothesis import given, settings
from hypothesis import strategies as st

from kinematics.derivation import Derivation, Quantity, Status, Step, derive
from scenes.derivation_html import derivation_html, step_html
from scenes.math_text import typeset
from scenes.presets import load_presets

PRESETS = load_presets()


def tree(fragment: str) -> ET.Element:
    """Parse as XML: proves the fragment well-formed (every tag closed, entities valid)."""
    return ET.fromstring(f"<root>{fragment}</root>")


def derivation_of(pid: str) -> Derivation:
    p = PRESETS[pid]
    if p.moments is not None:
        return derive(p.points_text, p.moments_text, kind="wrench")
    return derive(p.points_text, p.velocities_text, p.accelerations_text)


def test_every_presets_derivation_renders_well_formed_with_a_section_per_step() -> None:
    for pid in PRESETS:
        d = derivation_of(pid)
        root = tree(derivation_html(d))
        sections = root.findall(".//section")
        assert [s.get("data-step") for s in sections] == [s.key for s in d.steps], pid
        maths = root.findall(".//{http://www.w3.org/1998/Math/MathML}math") or \
            root.findall(".//math")
        assert len(maths) >= sum(len(s.quantities) for s in d.steps), pid
        assert all(m.get("aria-label") for m in maths)
        assert all("math" in (m.get("style") or "") for m in maths)  # the math font stack


def test_verdicts_are_words_beside_icons_and_offending_entries_are_marked() -> None:
    bad = derivation_html(derivation_of("example-8.2.1a"), steps={"compatibility"})
    assert "✖</span> <b>not compatible</b>" in bad and 'data-marked="true"' in bad
    ok = derivation_html(derivation_of("example-8.2.1c"))
    assert "✔</span> <b>compatible</b>" in ok and 'data-marked' not in ok
    singular = derivation_html(derivation_of("exercise-8.2"), steps={"trace_form"})
    assert "⚠</span> <b>singular: tr P² = tr²P</b>" in singular
    fit = derivation_html(derivation_of("exercise-8.8"), steps={"acc_robust"})
    assert "best rigid fit (least squares)" in fit


def test_only_the_steps_asked_for_are_shown() -> None:
    d = derivation_of("example-8.3.1")
    root = tree(derivation_html(d, steps={"robust", "centroid"}))
    assert [s.get("data-step") for s in root.iter("section")] == ["centroid", "robust"]
    assert 'data-exact="true"' in derivation_html(d)
    floats = derive(PRESETS["example-8.3.1"].points.tolist(),
                    PRESETS["example-8.3.1"].velocities.tolist())
    assert '<p class="k8-derivation-kind">decimals</p>' in derivation_html(floats)


def test_every_text_is_escaped() -> None:
    q = Quantity("P", "P", "<b>", "<mn>1</mn>", ((1.0,),), (), "8.4 <i>")
    step = Step("matrices", "<script>alert(1)</script>", "(8.4) & more", (q,), Status.SHOWN,
                None, "a note with <img src=x>")
    out = step_html(step)
    tree(out)
    assert "<script>" not in out and "<img" not in out and "<i>" not in out
    assert "&lt;script&gt;" in out and 'aria-label="P = &lt;b&gt;"' in out


# ----------------------------------------------------------------------------- worked solutions

MATH = re.compile(r'<math display="inline" aria-label="([^"]*)"[^>]*>.*?</math>', re.S)


def plain_text(typeset_html: str) -> str:
    """The text back: each math element replaced by its label (the source it was made of)."""
    return html.unescape(MATH.sub(lambda m: m.group(1), typeset_html))


def test_matrices_and_vectors_become_mathml() -> None:
    out = typeset("PᵀṖ = (1/3)[[0, −1, 1], [1, 0, −1], [−1, 1, 0]], which is skew")
    assert out.startswith("PᵀṖ = <math") and out.endswith("</math>, which is skew")
    assert "<mtable>" in out and "<mfrac><mrow><mn>1</mn></mrow><mrow><mn>3</mn></mrow></mfrac>" \
        in out
    out = typeset("ṗ1 = (0, √3/3, √6/3) and ω = ½(−1, √2, 0)")
    assert out.count("<math") == 2 and "<msqrt><mn>3</mn></msqrt>" in out
    assert "<mfrac><mn>1</mn><mn>2</mn></mfrac>" in out  # the ½ in front
    out = typeset("c = (7, 5, 5)/12, J = ½ diag(1, 1, 2), e = (−√2, 0, −√3)/√5")
    assert out.count("<math") == 3 and out.count("<mtr>") == 3
    assert 'aria-label="½ diag(1, 1, 2)"' in out and 'aria-label="(7, 5, 5)/12"' in out
    assert 'aria-label="(−√2, 0, −√3)/√5"' in out
    out = typeset("ω̇ = 2J⁻¹(0, −1/6, −1/6) and Q(1, −1, 1)")
    assert "2J⁻¹<math" in out and "Q<math" in out  # a name before a vector is not a factor
    out = typeset("((12 − √3)/18)(√2, 1, 0)")
    assert out.startswith("<math") and 'aria-label="((12 − √3)/18)(√2, 1, 0)"' in out


def test_prose_in_parentheses_stays_text() -> None:
    for text in ("(Equivalently, the diagonal entries of PᵀṖ + ṖᵀP are not all zero.)",
                 "(tr P = 2, det D = 1/4)", "(p2 − p1)·(ṗ2 − ṗ1) = 0", "vect(−Ω²P)",
                 "(see the Exercise 8.3 demos)", "[[not, a matrix]] here"):
        assert "<math" not in typeset(text), text
        assert plain_text(typeset(text)) == text


def test_every_worked_solution_typesets_without_losing_a_character() -> None:
    count = 0
    for p in PRESETS.values():
        for part in p.parts:
            text = part.explanation.strip()
            out = typeset(text)
            tree(out)
            assert plain_text(out) == text, (p.id, part.label)
            outside = MATH.sub("", out)
            assert "[[" not in outside, (p.id, part.label, outside)  # every matrix typeset
            count += out.count("<math")
    assert count > 100


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.text(alphabet="()[], ½/√−+·0123456789.abxyPω̇ᵀ²₁<>&\"'ṗ", max_size=80))
def test_any_text_typesets_well_formed_and_loses_nothing(text: str) -> None:
    out = typeset(text)
    tree(out)
    assert plain_text(out) == text
    assert "<script" not in out.lower()
