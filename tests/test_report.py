"""The JSON form and its serialiser (kinematics.report): strict JSON, a non-finite value is
refused by name, and the command line turns that refusal into one `error:` line."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from kinematics import analyze, analyze_wrench
from kinematics.errors import ResultError
from kinematics.problem import analyze_problem, problem_from_data
from kinematics.report import analysis_to_json, json_text, result_to_json, wrench_to_json
from scenes import cli
from tests.test_book_answers import PLATE_A, PLATE_P, PLATE_V

NAN, INF = math.nan, math.inf


@pytest.mark.parametrize(("data", "where"), [
    ({"omega": [0.0, NAN, 0.0]}, "omega[1]"),
    ({"screw_axis": {"point": [INF, 0.0, 0.0]}}, "screw_axis.point[0]"),
    ({"velocity": {"mismatched_pairs": [{"mismatch": 0.5}, {"mismatch": -INF}]}},
     "velocity.mismatched_pairs[1].mismatch"),
    ({"pitch": np.float64("nan")}, "pitch"),
    (NAN, "the result"),
])
def test_json_text_refuses_a_non_finite_number_naming_where_it_is(data: object,
                                                                 where: str) -> None:
    with pytest.raises(ResultError) as info:
        json_text(data)
    assert info.value.where == where
    assert str(info.value).startswith(f"{where}: the result is not a finite number")


def test_json_text_of_a_real_analysis_is_strict_json_with_the_same_values() -> None:
    data = analysis_to_json(analyze(PLATE_P, PLATE_V, PLATE_A))
    text = json_text(data)
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == data
    assert data["omega"] == pytest.approx([-0.5, math.sqrt(2) / 2, 0.0], abs=1e-12)


def test_a_nan_in_an_analysis_is_refused_not_hidden_as_null() -> None:
    a = analyze(PLATE_P, PLATE_V, PLATE_A)
    broken = dataclasses.replace(a, omega=np.array([NAN, 0.0, 0.0]))
    with pytest.raises(ResultError, match=r"^omega\[0\]: "):
        json_text(analysis_to_json(broken))
    axis = a.screw_axis
    assert axis is not None
    broken = dataclasses.replace(a, screw_axis=dataclasses.replace(axis, pitch=INF))
    with pytest.raises(ResultError, match=r"^screw_axis\.pitch: "):
        json_text(analysis_to_json(broken))


def test_a_nan_in_a_wrench_is_refused() -> None:
    p = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    f = np.array([0.0, 0.0, 1.0])
    moments = [np.cross(np.asarray(x, float), f) for x in p]
    w = analyze_wrench(p, moments)
    assert json.loads(json_text(wrench_to_json(w, 3)))["compatible"] is True
    with pytest.raises(ResultError, match=r"^pitch: "):
        json_text(wrench_to_json(dataclasses.replace(w, pitch=NAN), 3))


def test_result_to_json_follows_the_kind_of_problem() -> None:
    motion = problem_from_data({"points": PLATE_P.tolist(), "velocities": PLATE_V.tolist()},
                               "test")
    assert "kind" not in result_to_json(motion, analyze_problem(motion))
    wrench = problem_from_data({"points": PLATE_P.tolist(), "moments": PLATE_V.tolist()},
                               "test")
    assert result_to_json(wrench, analyze_problem(wrench))["kind"] == "wrench"


@pytest.mark.parametrize("mode", [["--json"], []], ids=["json", "text"])
def test_the_command_line_refuses_a_non_finite_result_with_one_error_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        mode: list[str]) -> None:
    path = tmp_path / "plate.json"
    path.write_text(json.dumps({"points": PLATE_P.tolist(), "velocities": PLATE_V.tolist()}))

    def broken(*args: object, **kwargs: object) -> object:
        a = analyze(PLATE_P, PLATE_V)
        return dataclasses.replace(a, omega=np.array([0.0, NAN, 0.0]))

    monkeypatch.setattr(cli, "analyze_problem", broken)
    assert cli.main(["analyze", str(path), *mode]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err.splitlines() == [
        "error: omega[1]: the result is not a finite number (the data's magnitudes are beyond "
        "what the analysis can represent; rescale them, e.g. other units)"]
